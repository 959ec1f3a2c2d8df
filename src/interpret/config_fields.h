// Reading a config's JSON keys into its fields, for the training and the
// network configs: each field is named once, in a visitor (visit(key,
// field) for every field), and the reader here checks each key against it,
// so an unknown key or a value of the wrong type is an error that names it.
// Internal to the interpret module.
#pragma once

#include <string>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "mannequin/core/error.h"

namespace mannequin::interpret::detail {

// `context` begins every message ("train config"); `what` names a key's kind
// ("field", "loss weight").
template <typename Target, typename VisitFields>
void readFields(const nlohmann::json& j, Target& target, VisitFields&& visit_fields, const std::string& context,
                const std::string& what) {
  if (!j.is_object()) throw InputError(context + " must be a JSON object; see models/configs/*.json for examples");
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    std::string names;
    visit_fields(target, [&](const char* name, auto& field) {
      names += (names.empty() ? "" : ", ") + std::string(name);
      if (key != name) return;
      known = true;
      try {
        field = value.template get<std::decay_t<decltype(field)>>();
      } catch (const nlohmann::json::exception&) {
        throw InputError(context + ": " + what + " \"" + key + "\" has the wrong type (" + value.dump() +
                         "); see models/configs/*.json for examples");
      }
    });
    if (!known) throw InputError(context + ": unknown " + what + " \"" + key + "\" (known: " + names + ")");
  }
}

// A config whose fields are all plain JSON values, written through its visitor.
template <typename Config, typename VisitFields>
nlohmann::json writeFields(const Config& config, VisitFields&& visit_fields) {
  nlohmann::json j = nlohmann::json::object();
  visit_fields(config, [&](const char* key, const auto& value) { j[key] = value; });
  return j;
}

// Such a config read from JSON (the keys not given keep their defaults),
// then checked with its isValid; throws InputError naming what is wrong.
template <typename Config, typename VisitFields>
Config readConfig(const nlohmann::json& j, VisitFields&& visit_fields, const std::string& context) {
  Config config;
  readFields(j, config, visit_fields, context, "field");
  std::string why;
  if (!config.isValid(&why)) throw InputError(why);
  return config;
}

}  // namespace mannequin::interpret::detail
