// mannequin infer [--model FILE] [--out DIR] [--glb] FILE...
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "command.h"
#include "mannequin/core/error.h"
#include "mannequin/export/glb.h"
#include "mannequin/export/pose_json.h"
#include "mannequin/interpret/interpreter.h"
#include "mannequin/sketch/sketch_file.h"

namespace mannequin::cli {
namespace {

namespace fs = std::filesystem;

class InferCommand : public Command {
 public:
  CLI::App* add(CLI::App& parent) override {
    CLI::App* sub = parent.add_subcommand("infer", "Read sketches (SVG, sketch JSON, or a PNG or JPEG scan or photo, traced) and write posed mannequins (pose JSON)");
    sub->add_option("files", files_, "Sketch files: .svg, .json, .png or .jpg")->required();
    sub->add_option("--out", out_, "Output folder (created if needed); writes <stem>.json")->capture_default_str();
    sub->add_option("--model", model_, "Interpreter model")->capture_default_str();
    sub->add_flag("--glb", glb_, "Also write <stem>.glb (the mannequin in the sketch's camera frame)");
    sub->add_flag("--no-fit", no_fit_, "Skip the 2D fitting step (the network's lifted pose)");
    sub->add_flag("--no-mirror-average", no_mirror_,
                  "Read each sketch once, not also its mirror image (faster, a little less accurate)");
    return sub;
  }

  int run() override {
    std::error_code ec;
    fs::create_directories(out_, ec);
    if (ec) throw InputError("cannot create " + out_ + ": " + ec.message());
    interpret::Interpreter interpreter(model_);
    interpret::InterpretOptions options;
    options.fit = !no_fit_;
    options.mirror_average = !no_mirror_;
    int failures = 0;
    for (const std::string& file : files_) {
      try {
        const sketch::Sketch sk = sketch::readSketchFile(file);
        const interpret::InterpretResult r = interpreter.interpret(sk, options);
        const std::string stem = (fs::path(out_) / fs::path(file).stem()).string();
        exporter::writeTextFile(stem + ".json", interpret::resultToJson(r).dump(1) + "\n");
        if (glb_) exporter::writeGlb(stem + ".glb", r.pose, r.shape);
        std::printf("%s -> %s.json (%.1f ms)\n", file.c_str(), stem.c_str(), r.total_ms);
      } catch (const InputError& e) {
        std::fprintf(stderr, "error: %s: %s\n", file.c_str(), e.what());
        ++failures;
      }
    }
    if (failures > 0) std::fprintf(stderr, "%d of %zu files failed\n", failures, files_.size());
    return failures > 0 ? 1 : 0;
  }

 private:
  std::vector<std::string> files_;
  std::string out_ = "out", model_ = MANNEQUIN_DEFAULT_MODEL;
  bool glb_ = false, no_fit_ = false, no_mirror_ = false;
};

MANNEQUIN_REGISTER_COMMAND(InferCommand, 60)

}  // namespace
}  // namespace mannequin::cli
