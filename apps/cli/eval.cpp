// mannequin eval [--model FILE] [--count N] [--seed S] [--input vector|scan] [--style held-out|training] [--json OUT]
//                [--baseline EARLIER.json]
#include <cstdio>
#include <string>
#include <vector>

#include "command.h"
#include "mannequin/body/skeleton.h"
#include "mannequin/core/error.h"
#include "mannequin/eval/metrics.h"
#include "mannequin/export/pose_json.h"
#include "mannequin/interpret/evaluation.h"
#include "mannequin/interpret/training.h"

namespace mannequin::cli {
namespace {

class EvalCommand : public Command {
 public:
  CLI::App* add(CLI::App& parent) override {
    CLI::App* sub = parent.add_subcommand(
        "eval", "Measure a model on a synthetic test split in a held-out style (the paper's Table 2 metrics)");
    sub->add_option("--model", model_, "Interpreter model")->capture_default_str();
    sub->add_option("--count", count_, "Sketches in the split")->capture_default_str()->check(CLI::Range(1, 100000));
    sub->add_option("--seed", seed_, "Seed of the split")->capture_default_str();
    sub->add_option("--json", json_, "Also write the numbers to this JSON file");
    sub->add_option("--baseline", baseline_,
                    "An earlier --json record of the same split (another model or other options): also print "
                    "this run's error minus that one's, sketch by sketch, with its standard error")
        ->check(CLI::ExistingFile);
    sub->add_option("--sheet", sheet_, "Also draw test sketches next to their predicted and true mannequins (PNG)");
    sub->add_option("--sheet-count", sheet_count_, "Rows of the sheet")->capture_default_str()->check(CLI::Range(1, 200));
    sub->add_option("--prior-weight", options_.prior_weight, "Fitting: pull towards the lifted pose")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    sub->add_option("--refine-iterations", options_.refine_iterations,
                    "Fitting: times the joints are read again near the fitted mannequin (0: off)")
        ->capture_default_str()
        ->check(CLI::Range(0, 10));
    sub->add_option("--joint-depth-blend", options_.joint_depth_blend,
                    "Fitting, for models with a joint lifter: its share of the depth (0: the network's own)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1.0));
    sub->add_option("--sign-confidence", options_.sign_confidence,
                    "Fitting: flip a limb to the side the network believes with more than this (1 never flips)")
        ->capture_default_str()
        ->check(CLI::Range(0.5, 1.0));
    sub->add_option("--peak-window", options_.peak_window_cells,
                    "Fitting: read each 2D joint from the heatmap cells this near its peak (0: the whole map)")
        ->capture_default_str()
        ->check(CLI::Range(0, 16));
    sub->add_option("--alternatives", options_.max_alternatives,
                    "Other readings offered with the answer, the figure turned around among them (the one-click "
                    "figure is the best of these and the answer)")
        ->capture_default_str()
        ->check(CLI::Range(0, 8));
    sub->add_flag("--no-fit", no_fit_, "Skip the 2D fitting step");
    sub->add_flag("--no-mirror-average", no_mirror_, "Read each sketch once, not also its mirror image");
    sub->add_flag("--no-pose-refiner", no_refiner_,
                  "For models with a pose refiner: keep the fit's answer, without the refiner's correction");
    sub->add_option("--input", input_,
                    "vector: the strokes as they are (SVG, sketch JSON); scan: each drawn into a 768 px image and "
                    "traced back, as infer reads a PNG")
        ->capture_default_str()
        ->check(CLI::IsMember({"vector", "scan"}));
    sub->add_option("--style", style_,
                    "held-out: the test style (docs/model-card.md); training: the model's own training style, "
                    "new samples (how much of the error is the style gap)")
        ->capture_default_str()
        ->check(CLI::IsMember({"held-out", "training"}));
    sub->add_option("--key-pose-set", key_pose_set_,
                    "Key poses the split's poses come from: core (the first 78, the default) or all (core and "
                    "extended)")
        ->check(CLI::IsMember({"core", "all"}));
    sub->add_option("--key-poses", key_poses_,
                    "Draw the split's key and blended poses from these presets only, e.g. the held_out_poses of a "
                    "training config (how a model reads poses it never trained on)")
        ->delimiter(',');
    sub->add_flag("--key-pose-contacts", key_pose_contacts_,
                  "Keep the contacts a key pose has as authored (a hand on the head, legs crossed) in the split's "
                  "poses; without it such poses come up only when perturbed apart");
    return sub;
  }

  int run() override {
    options_.fit = !no_fit_;
    options_.mirror_average = !no_mirror_;
    options_.pose_refiner = !no_refiner_;
    const synth::SynthOptions split = splitOptions();
    const interpret::EvalInput input = input_ == "scan" ? interpret::EvalInput::kScan : interpret::EvalInput::kVector;
    const nlohmann::json split_record = interpret::describeSplit(split, input);
    // The baseline is checked before the minutes of evaluating, not after.
    std::vector<interpret::SketchError> baseline;
    if (!baseline_.empty()) baseline = readBaseline(split_record);
    const interpret::EvalResult e = interpret::evaluateModel(model_, split, count_, options_, input);
    std::printf("%s style split: %d sketches (seed %llu, %s input)", style_.c_str(), e.count,
                static_cast<unsigned long long>(seed_), input_.c_str());
    if (e.unreadable > 0) std::printf(", %d refused as unreadable", e.unreadable);
    std::printf("\n\n");
    std::printf("| Chamfer (m) | MPJPE (m) | Joint2D (px) | MPVPE (m) | PA-MPJPE (m) | PA-MPJPE 12 limbs (m) |\n");
    std::printf("|---|---|---|---|---|---|\n");
    std::printf("| %.4f | %.4f | %.2f | %.4f | %.4f | %.4f |\n\n", e.chamfer, e.mpjpe, e.joint2d_px, e.mpvpe, e.pa_mpjpe,
                e.pa_mpjpe_limbs);
    std::printf("lifted (before fitting) PA-MPJPE 12 limbs: %.4f m\n", e.lifted_pa_mpjpe_limbs);
    std::printf("reference, perfect 2D with zero depth:     %.4f m\n", e.flat_pa_mpjpe_limbs);
    std::printf("best of answer and alternatives:           %.4f m (an alternative is better for %.0f%% of sketches)\n",
                e.best_offered_pa_mpjpe_limbs, 100 * e.alternative_picked_share);
    std::printf("with the true depth put in (2D error left): %.4f m\n", e.true_depth_pa_mpjpe_limbs);
    std::printf("with the true 2D put in (depth error left):  %.4f m\n", e.true_2d_pa_mpjpe_limbs);
    std::printf("depth signs right on foreshortened limbs:  %.1f%% of %d\n", 100 * e.depth_sign_accuracy,
                e.depth_sign_segments);
    std::printf("median interpretation time: %.1f ms\n\n", e.median_ms);
    std::printf("| view | sketches | PA-MPJPE 12 limbs (m) | Joint2D (px) | depth signs right |\n");
    std::printf("|---|---|---|---|---|\n");
    for (const interpret::ViewGroupError& g : e.by_view) {
      if (g.count == 0) continue;
      std::printf("| %s | %d | %.4f | %.2f | %.1f%% of %d |\n", g.view.c_str(), g.count, g.pa_mpjpe_limbs,
                  g.joint2d_px, 100 * g.depth_sign_accuracy, g.depth_sign_segments);
    }
    std::printf("\nPA-MPJPE by limb joint (m):");
    for (std::size_t k = 0; k < e.limb_joint_errors.size(); ++k) {
      std::printf("%s %s %.4f", k ? "," : "", std::string(body::jointName(eval::limbJoints()[k])).c_str(),
                  e.limb_joint_errors[k]);
    }
    std::printf("\n");
    nlohmann::json record = e.toJson();
    record["split"] = split_record;
    if (!baseline_.empty()) {
      const interpret::PairedComparison paired = interpret::comparePaired(baseline, e.sketches);
      printPaired(paired);
      record["paired_against"] = {{"baseline", baseline_}, {"difference", paired.toJson()}};
    }
    if (!json_.empty()) exporter::writeTextFile(json_, record.dump(2) + "\n");
    if (!sheet_.empty()) {
      interpret::writeEvalSheet(sheet_, model_, split, sheet_count_);
      std::printf("wrote %s\n", sheet_.c_str());
    }
    return 0;
  }

 private:
  // The baseline's sketch records, once its split is known to be this run's.
  std::vector<interpret::SketchError> readBaseline(const nlohmann::json& split_record) const {
    const nlohmann::json earlier = exporter::readJsonFile(baseline_);
    if (!earlier.is_object() || !earlier.contains("split")) {
      throw InputError(baseline_ + " records no split (it is not an `eval --json` record, or one written before "
                       "records said their split): evaluate the baseline again with --json");
    }
    if (earlier["split"] != split_record) {
      std::string differing;  // the JSON pointers of what differs, as the library's patch names them
      for (const nlohmann::json& change : nlohmann::json::diff(earlier["split"], split_record)) {
        differing += " " + change.value("path", std::string());
      }
      throw InputError(baseline_ + " is of another split (differs in:" + differing +
                       "): give the same --seed, --style and --input, for a model trained in the same style");
    }
    try {
      return interpret::sketchErrorsFromJson(earlier);
    } catch (const InputError& error) {
      throw InputError(baseline_ + ": " + error.what());
    }
  }

  void printPaired(const interpret::PairedComparison& paired) const {
    auto line = [](const char* what, const interpret::PairedDifference& d, double scale, const char* unit) {
      std::printf("%s %+.2f %s (SE %.2f), lower on %.0f%% of %d sketches\n", what, scale * d.mean, unit,
                  scale * d.standard_error, 100 * d.better_share, d.count);
    };
    std::printf("\nagainst %s, sketch by sketch (this run minus that one; negative: this run is better):\n",
                baseline_.c_str());
    line("PA-MPJPE 12 limbs:", paired.pa_mpjpe_limbs, 1000, "mm");
    line("Joint2D:          ", paired.joint2d_px, 1, "px");
    std::printf("\n| view | sketches | PA-MPJPE 12 limbs (mm) | SE (mm) | lower on |\n|---|---|---|---|---|\n");
    for (const auto& [view, d] : paired.by_view) {
      std::printf("| %s | %d | %+.2f | %.2f | %.0f%% |\n", view.c_str(), d.count, 1000 * d.mean,
                  1000 * d.standard_error, 100 * d.better_share);
    }
  }

  synth::SynthOptions splitOptions() const {
    synth::SynthOptions o;
    if (style_ == "held-out") {
      o = interpret::heldOutStyle(seed_);
    } else {
      nlohmann::json metadata;
      interpret::loadModel(model_, &metadata);
      if (!metadata.contains("train_config")) throw InputError(model_ + " does not record its training config");
      o = interpret::trainingSynthOptions(interpret::TrainConfig::fromJson(metadata["train_config"]), seed_);
      o.raster = false;  // the interpreter draws its own raster; the training targets are not needed
    }
    if (!key_pose_set_.empty()) o.poses.key_pose_set = key_pose_set_;
    if (!key_poses_.empty()) {
      o.poses.key_poses = key_poses_;
      o.poses.held_out_poses.clear();  // the named poses are the test
    }
    if (key_pose_contacts_) o.poses.allow_key_pose_contacts = true;
    std::string why;
    if (!o.poses.isValid(&why)) throw InputError(why);
    return o;
  }

  std::string style_ = "held-out", key_pose_set_;
  std::vector<std::string> key_poses_;
  bool key_pose_contacts_ = false;
  std::string model_ = MANNEQUIN_DEFAULT_MODEL, json_, sheet_, baseline_, input_ = "vector";
  int sheet_count_ = 8;
  interpret::InterpretOptions options_;
  bool no_fit_ = false, no_mirror_ = false, no_refiner_ = false;
  int count_ = 500;
  std::uint64_t seed_ = 900001;
};

MANNEQUIN_REGISTER_COMMAND(EvalCommand, 70)

}  // namespace
}  // namespace mannequin::cli
