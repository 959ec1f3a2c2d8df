// mannequin synth --count N --out DIR [--augment P] [--seed S] [--raster]
// mannequin synth --contact-sheet FILE.png [--count 64] [--augment P]
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "command.h"
#include "mannequin/core/error.h"
#include "mannequin/export/pose_json.h"
#include "mannequin/sketch/svg.h"
#include "mannequin/synth/sample.h"

namespace mannequin::cli {
namespace {

class SynthCommand : public Command {
 public:
  CLI::App* add(CLI::App& parent) override {
    CLI::App* sub = parent.add_subcommand(
        "synth", "Make synthetic cylinder-person sketches with exact labels (SVG + JSON [+ PNG])");
    sub->add_option("--count", count_, "Number of sketches")->check(CLI::Range(1, 10000000));
    sub->add_option("--out", out_, "Output folder (created if needed): 00000.svg, 00000.json, ...");
    sub->add_option("--augment", augment_, "none, syndraw, light, default or heavy")->capture_default_str();
    sub->add_option("--severity", severity_, "Scale the preset's augmentation (0..3)");
    sub->add_option("--seed", seed_, "Random seed; the same seed gives the same files")->capture_default_str();
    sub->add_flag("--raster", raster_, "Also write the normalised raster 00000.png and masks 00000_masks.png");
    sub->add_flag("--hidden-lines", hidden_lines_, "Draw occluded lines too");
    sub->add_flag("--single-torso", single_torso_, "One-piece torso (ablation)");
    sub->add_option("--contact-sheet", sheet_, "Draw a grid of sketches coloured by part into this PNG");
    return sub;
  }

  int run() override {
    if (out_.empty() && sheet_.empty()) throw InputError("synth: give --out DIR or --contact-sheet FILE.png");
    synth::SynthOptions options;
    options.seed = seed_;
    options.augment = synth::AugmentOptions::preset_named(augment_);
    if (severity_ >= 0) options.augment.severity *= severity_;
    options.raster = raster_;
    options.render.draw_hidden = hidden_lines_;
    options.primitives.two_piece_torso = !single_torso_;
    synth::SampleGenerator generator(options);
    if (!sheet_.empty()) {
      const int n = count_ > 0 ? count_ : 64;
      std::vector<synth::SyntheticSample> samples;
      for (int i = 0; i < n; ++i) samples.push_back(generator.generate(i));
      synth::writeSynthContactSheet(sheet_, samples);
      std::fprintf(stderr, "wrote %s (%d sketches, augment %s)\n", sheet_.c_str(), n, augment_.c_str());
      if (out_.empty()) return 0;
    }
    const int n = count_ > 0 ? count_ : 100;
    std::error_code ec;
    std::filesystem::create_directories(out_, ec);
    if (ec) throw InputError("cannot create " + out_ + ": " + ec.message());
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) {
      const synth::SyntheticSample s = generator.generate(i);
      char stem[32];
      std::snprintf(stem, sizeof stem, "%05d", i);
      const std::string base = (std::filesystem::path(out_) / stem).string();
      sketch::writeSvgFile(base + ".svg", s.drawn.rendered.sketch);
      exporter::writeTextFile(base + ".json", synth::sampleLabels(s).dump(1) + "\n");
      if (raster_ && !s.raster.pixels.empty()) {
        sketch::writeRasterPng(base + ".png", s.raster);
        sketch::RasterImage masks;
        masks.width = masks.height = options.mask_size;
        for (std::uint8_t m : s.masks) masks.pixels.push_back(m == 0 ? 0.0f : 0.25f + 0.75f * m / 16.0f);
        sketch::writeRasterPng(base + "_masks.png", masks);
      }
      if ((i + 1) % 500 == 0 || i + 1 == n) {
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::fprintf(stderr, "\rsynth %d/%d  %.0f sketches/s  ETA %.0f s   ", i + 1, n, (i + 1) / secs,
                     (n - i - 1) * secs / (i + 1));
      }
    }
    std::fprintf(stderr, "\nwrote %d sketches to %s\n", n, out_.c_str());
    return 0;
  }

 private:
  int count_ = 0;
  std::string out_, augment_ = "default", sheet_;
  double severity_ = -1;
  std::uint64_t seed_ = 1;
  bool raster_ = false, hidden_lines_ = false, single_torso_ = false;
};

MANNEQUIN_REGISTER_COMMAND(SynthCommand, 30)

}  // namespace
}  // namespace mannequin::cli
