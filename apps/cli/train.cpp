// mannequin train --config FILE [--resume]
#include <iostream>

#include "command.h"
#include "mannequin/export/pose_json.h"
#include "mannequin/interpret/training.h"

namespace mannequin::cli {
namespace {

class TrainCommand : public Command {
 public:
  CLI::App* add(CLI::App& parent) override {
    CLI::App* sub = parent.add_subcommand("train", "Train the Sketch Interpreter on synthetic sketches made on the fly");
    sub->add_option("--config", config_, "Training config JSON (models/configs/*.json; docs/model-card.md)")->required();
    sub->add_flag("--resume", resume_, "Continue from the run folder's last checkpoint");
    sub->add_option("--steps", steps_, "Override the config's number of steps")->check(CLI::Range(1, 100000000));
    sub->add_option("--run-dir", run_dir_, "Override the config's run folder");
    sub->add_option("--model-out", model_out_, "Override where the final model is written");
    return sub;
  }

  int run() override {
    nlohmann::json j = exporter::readJsonFile(config_);
    if (steps_ > 0) j["steps"] = steps_;
    if (!run_dir_.empty()) j["run_dir"] = run_dir_;
    if (!model_out_.empty()) j["model_out"] = model_out_;
    const interpret::TrainConfig config = interpret::TrainConfig::fromJson(j);
    const interpret::TrainSummary s = interpret::train(config, resume_, std::cerr);
    std::cout << "trained " << s.steps_done << " steps in " << s.seconds << " s, final loss " << s.final_loss << "\n";
    return 0;
  }

 private:
  std::string config_, run_dir_, model_out_;
  bool resume_ = false;
  int steps_ = 0;
};

MANNEQUIN_REGISTER_COMMAND(TrainCommand, 50)

}  // namespace
}  // namespace mannequin::cli
