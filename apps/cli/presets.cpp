// mannequin presets [--describe] [--sheet FILE.png]
#include <cstdio>

#include "command.h"
#include "mannequin/export/preview.h"
#include "mannequin/poses/pose_library.h"

namespace mannequin::cli {
namespace {

class PresetsCommand : public Command {
 public:
  CLI::App* add(CLI::App& parent) override {
    CLI::App* sub = parent.add_subcommand("presets", "List the built-in key poses, one name per line");
    sub->add_flag("--describe", describe_, "Also print each pose's tags and description");
    sub->add_option("--sheet", sheet_, "Draw every preset into a contact sheet PNG");
    return sub;
  }

  int run() override {
    const auto& poses = poses::builtinPoses();
    for (const poses::KeyPose& k : poses) {
      if (!describe_) {
        std::printf("%s\n", k.name.c_str());
        continue;
      }
      std::string tags;
      for (const std::string& t : k.tags) tags += (tags.empty() ? "" : ",") + t;
      std::printf("%-24s [%s] %s\n", k.name.c_str(), tags.c_str(), k.description.c_str());
    }
    if (!sheet_.empty()) {
      const body::BodyShape shape;
      std::vector<exporter::SheetItem> items;
      for (const poses::KeyPose& k : poses) items.push_back({k.name, poses::placeKeyPose(k, shape)});
      exporter::writeContactSheet(sheet_, items, shape);
      std::fprintf(stderr, "wrote %s (%zu poses)\n", sheet_.c_str(), items.size());
    }
    return 0;
  }

 private:
  bool describe_ = false;
  std::string sheet_;
};

MANNEQUIN_REGISTER_COMMAND(PresetsCommand, 10)

}  // namespace
}  // namespace mannequin::cli

