// mannequin ik --pose IN.json --goal JOINT=x,y,z [--goal ...] [--pin JOINT ...] --out OUT.json
//
// Moves joints of a pose JSON to goal positions with the IK solver (joint
// limits hold), optionally keeping other joints pinned where they are, and
// writes the solved pose JSON. Goal coordinates are in the same terms as the
// pose JSON's joint "position": metres, in the file's frame, relative to the
// pelvis of the INPUT pose (so a goal equal to a joint's current "position"
// asks it to stay put). The pelvis itself may move; pins and goals are
// kept in that fixed frame. The output's per-joint "image" coordinates are
// dropped (they no longer match the moved joints); other keys are kept.
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "command.h"
#include "mannequin/core/error.h"
#include "mannequin/export/pose_json.h"
#include "mannequin/kinematics/kinematics.h"

namespace mannequin::cli {
namespace {

std::string knownJointNames() {
  std::string names;
  for (int j = 0; j < body::kJointCount; ++j) {
    names += (j ? ", " : "") + std::string(body::jointName(j));
  }
  return names;
}

int jointOrThrow(const std::string& name, const std::string& option) {
  const std::optional<int> joint = body::jointFromName(name);
  if (!joint) {
    throw InputError(option + ": unknown joint \"" + name + "\" (known: " + knownJointNames() +
                     ")");
  }
  return *joint;
}

struct GoalArgument {
  int joint;
  Eigen::Vector3d position;  // relative to the input pelvis, metres, file frame
};

GoalArgument parseGoal(const std::string& text) {
  const std::string usage =
      "--goal " + text +
      ": expected JOINT=x,y,z (three numbers, metres), e.g. left_wrist=0.3,0.2,0.4";
  const size_t equals = text.find('=');
  if (equals == std::string::npos || equals == 0) throw InputError(usage);
  GoalArgument goal;
  goal.joint = jointOrThrow(text.substr(0, equals), "--goal " + text);
  const char* cursor = text.c_str() + equals + 1;
  for (int k = 0; k < 3; ++k) {
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(cursor, &end);
    if (end == cursor || errno != 0 || !std::isfinite(value)) throw InputError(usage);
    goal.position[k] = value;
    cursor = end;
    if (k < 2) {
      if (*cursor != ',') throw InputError(usage);
      ++cursor;
    }
  }
  if (*cursor != '\0') throw InputError(usage);
  return goal;
}

class IkCommand : public Command {
 public:
  CLI::App* add(CLI::App& parent) override {
    CLI::App* sub = parent.add_subcommand(
        "ik", "Move joints of a pose to goal positions (inverse kinematics with joint limits)");
    sub->add_option("--pose", pose_file_, "Input pose JSON (mannequin-pose/1)")->required();
    sub->add_option(
           "--goal", goals_,
           "JOINT=x,y,z: where the joint should go, metres, in the pose file's frame, "
           "relative to the input pose's pelvis (like the joints' \"position\"); repeatable")
        ->required();
    sub->add_option("--pin", pins_,
                    "Joint that must stay where it is in the input pose; repeatable");
    sub->add_option("--max-iterations", max_iterations_, "Solver iterations per start")
        ->check(CLI::Range(1, 100000));
    sub->add_option("--out", out_, "Output pose JSON")->required();
    return sub;
  }

  int run() override {
    std::vector<GoalArgument> goals;
    for (const std::string& text : goals_) goals.push_back(parseGoal(text));
    std::vector<int> pins;
    for (const std::string& name : pins_) pins.push_back(jointOrThrow(name, "--pin"));

    exporter::PoseDocument document = exporter::readPoseFile(pose_file_);
    const body::Skeleton skeleton = body::Skeleton::fromShape(document.shape);
    const body::JointTransforms before = body::forwardKinematics(skeleton, document.pose);
    const Eigen::Vector3d pelvis = before.position[body::kPelvis];

    kinematics::IkProblem problem;
    for (const GoalArgument& g : goals) {
      problem.goals.push_back(kinematics::positionGoal(g.joint, pelvis + g.position));
    }
    for (const kinematics::IkGoal& pin : kinematics::pinGoals(before, pins)) {
      problem.goals.push_back(pin);
    }
    kinematics::IkOptions options;
    if (max_iterations_ > 0) options.max_iterations = max_iterations_;
    const kinematics::IkResult result =
        kinematics::solveIk(skeleton, document.pose, problem, options);

    for (size_t i = 0; i < problem.goals.size(); ++i) {
      const kinematics::IkGoal& g = problem.goals[i];
      const std::string name(body::jointName(g.joint));
      if (g.is_pin) {
        std::printf("pin   %-15s moved     %.4f m\n", name.c_str(), result.goal_errors[i]);
      } else {
        const Eigen::Vector3d& p = goals[i].position;
        std::printf("goal  %-15s (%.3f, %.3f, %.3f)  remaining %.4f m\n", name.c_str(), p.x(),
                    p.y(), p.z(), result.goal_errors[i]);
      }
    }
    if (!result.converged) {
      std::printf("not every goal was reached: the pose is the closest the joint limits allow\n");
    }
    document.pose = result.pose;
    document.image.fill(std::nullopt);
    exporter::writePoseFile(out_, document);
    std::fprintf(stderr, "wrote %s (%d iterations)\n", out_.c_str(), result.iterations);
    return 0;
  }

 private:
  std::string pose_file_, out_;
  std::vector<std::string> goals_, pins_;
  int max_iterations_ = 0;
};

MANNEQUIN_REGISTER_COMMAND(IkCommand, 40)

}  // namespace
}  // namespace mannequin::cli
