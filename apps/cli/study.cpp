// mannequin study report --db FILE [--csv OUT]
// mannequin study replay --db FILE --session ID [--model FILE] [--tolerance MM]
// mannequin study plan --participant P [--rounds N]
#include <cstdio>

#include "command.h"
#include "mannequin/core/error.h"
#include "mannequin/export/pose_json.h"
#include "mannequin/study/replay.h"
#include "mannequin/study/report.h"
#include "mannequin/study/study_api.h"
#include "mannequin/study/task_plan.h"
#if MANNEQUIN_HAS_INTERPRET
#include "mannequin/interpret/interpreter.h"
#include "mannequin/sketch/sketch_json.h"
#endif

namespace mannequin::cli {
namespace {

using nlohmann::json;

class StudyCommand : public Command {
 public:
  CLI::App* add(CLI::App& parent) override {
    CLI::App* sub = parent.add_subcommand(
        "study", "User-study records of `serve --study-db`: the paper's Table 1, replays, task plans (docs/study.md)");
    sub->require_subcommand(1);

    report_ = sub->add_subcommand("report", "Print Table 1 (Chamfer, Joint3D, time per condition) from a study database");
    report_->add_option("--db", db_, "Study database (from `mannequin serve --study-db FILE`)")->required();
    report_->add_option("--csv", csv_, "Also write the rows as CSV to this file");
    report_->add_option("--samples", metrics_.surface_samples, "Surface points per body for the Chamfer distance")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));

    replay_ = sub->add_subcommand("replay", "Interpret a session's recorded sketches again and check the results reproduce");
    replay_->add_option("--db", db_, "Study database")->required();
    replay_->add_option("--session", session_, "Session id")->required();
    replay_->add_option("--model", model_, "Interpreter model")->capture_default_str();
    replay_->add_option("--tolerance", tolerance_mm_, "Largest joint difference that still reproduces (mm)")
        ->capture_default_str()
        ->check(CLI::PositiveNumber);

    plan_ = sub->add_subcommand("plan", "Print a participant's task plan (order of modes and references)");
    plan_->add_option("--participant", participant_, "Participant id")->required();
    plan_->add_option("--rounds", plan_options_.rounds, "Tasks per mode")->capture_default_str();
    return sub;
  }

  int run() override {
    if (report_->parsed()) return report();
    if (replay_->parsed()) return replay();
    return plan();
  }

 private:
  int report() {
    const study::StudyStore store(db_, /*create_if_missing=*/false);
    const study::StudyReport r = study::studyReport(store, metrics_);
    std::printf("%s", study::reportTable(r).c_str());
    if (!csv_.empty()) {
      exporter::writeTextFile(csv_, study::reportCsv(r));
      std::printf("wrote %s\n", csv_.c_str());
    }
    return 0;
  }

  int replay() {
#if MANNEQUIN_HAS_INTERPRET
    const study::StudyStore store(db_, /*create_if_missing=*/false);
    const std::optional<study::Session> s = store.session(session_);
    if (!s) throw InputError("no study session " + std::to_string(session_) + " in " + db_);
    interpret::Interpreter interpreter(model_);
    const auto interpret = [&](const json& sketch_json, const json& query) {
      interpret::InterpretOptions options;
      if (query.contains("fit")) options.fit = query["fit"].get<bool>();
      if (query.contains("alternatives")) options.max_alternatives = query["alternatives"].get<int>();
      return interpret::resultToJson(interpreter.interpret(sketch::sketchFromJson(sketch_json), options));
    };
    const study::ReplayResult r = study::replaySession(store, session_, interpret, tolerance_mm_ / 1000.0);
    std::printf("session %lld (%s, participant %s, reference %s): %zu interpretation(s), model %s\n",
                static_cast<long long>(session_), std::string(study::modeName(s->mode)).c_str(),
                s->participant.c_str(), s->reference.c_str(), r.steps.size(),
                interpreter.metadata().value("name", std::string("unnamed")).c_str());
    for (const study::ReplayStep& step : r.steps) {
      if (!step.error.empty()) {
        std::printf("  batch %lld event %d  t %8.1f s  cannot interpret: %s\n", static_cast<long long>(step.seq),
                    step.index, step.t / 1000.0, step.error.c_str());
      } else {
        std::printf("  batch %lld event %d  t %8.1f s  largest joint difference %8.3f mm  %s\n",
                    static_cast<long long>(step.seq), step.index, step.t / 1000.0, 1000.0 * step.max_joint_error,
                    step.reproduced ? "reproduced" : "DIFFERS");
      }
    }
    const std::string model = interpreter.metadata().value("name", std::string("unnamed"));
    for (const study::ReplayStep& step : r.steps) {
      if (!step.recorded_model.empty() && step.recorded_model != model) {
        std::printf("note: recorded with the model %s, replayed with %s: expect differences\n",
                    step.recorded_model.c_str(), model.c_str());
        break;
      }
    }
    std::printf("%d of %zu reproduce within %.3g mm\n", r.reproducedCount(), r.steps.size(), tolerance_mm_);
    return r.allReproduced() ? 0 : 3;
#else
    throw InputError("this build has no interpreter (built without libtorch); `study replay` needs it");
#endif
  }

  int plan() {
    const json p = study::planJson(participant_, plan_options_);
    std::printf("participant %s: %zu tasks, %.0f s each\n", participant_.c_str(), p["tasks"].size(),
                plan_options_.time_limit_s);
    for (const json& t : p["tasks"]) {
      std::printf("  %d. %-6s  %-14s %s\n", t["task"].get<int>(), t["mode"].get<std::string>().c_str(),
                  t["reference"].get<std::string>().c_str(), t["description"].get<std::string>().c_str());
    }
    return 0;
  }

  CLI::App *report_ = nullptr, *replay_ = nullptr, *plan_ = nullptr;
  std::string db_, csv_, participant_;
  std::string model_ = MANNEQUIN_DEFAULT_MODEL;
  std::int64_t session_ = 0;
  double tolerance_mm_ = 1.0;
  study::MetricOptions metrics_;
  study::PlanOptions plan_options_;
};

MANNEQUIN_REGISTER_COMMAND(StudyCommand, 75)

}  // namespace
}  // namespace mannequin::cli
