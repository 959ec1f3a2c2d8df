// mannequin: sketch a cylinder-person figure, get a posed 3D mannequin.
#include <algorithm>
#include <cstdio>
#include <vector>

#include "command.h"
#include "mannequin/core/error.h"

namespace mannequin::cli {
namespace {

struct Entry {
  int order;
  CommandFactory factory;
};

std::vector<Entry>& registry() {
  static std::vector<Entry> r;
  return r;
}

}  // namespace

bool registerCommand(int order, CommandFactory factory) {
  registry().push_back({order, factory});
  return true;
}

}  // namespace mannequin::cli

int main(int argc, char** argv) {
  using namespace mannequin::cli;
  CLI::App app{"mannequin: turn cylinder-person sketches into posed, editable 3D mannequins"};
  app.require_subcommand(1);
  std::vector<Entry> entries = registry();
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.order < b.order; });
  std::vector<std::pair<CLI::App*, std::unique_ptr<Command>>> commands;
  for (const Entry& e : entries) {
    auto command = e.factory();
    CLI::App* sub = command->add(app);
    commands.emplace_back(sub, std::move(command));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  for (auto& [sub, command] : commands) {
    if (!sub->parsed()) continue;
    try {
      return command->run();
    } catch (const mannequin::InputError& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "error: %s\n", e.what());
      return 2;
    }
  }
  return 0;
}
