// C exports of the body model and the IK solver for WebAssembly (the
// typed JavaScript API over them is wasm/mannequin_kinematics.mjs; build:
// scripts/build-wasm.sh). Plain C functions over float64 arrays in the wasm
// heap; nothing here throws (bad input returns -1 or null and sets the
// message mk_last_error() returns).
//
// Arrays (all float64 unless stated):
//   shape[7]        stature, arm_length, leg_length, shoulder_width,
//                   hip_width, head_size, girth (body::BodyShape)
//   axis_angle[72]  24 joint-major axis-angle vectors, radians (SMPL order)
//   translation[3]  pelvis world position, metres
//   positions[72]   24 x 3 world joint positions, metres
//   rotations[96]   24 x 4 world joint-frame quaternions (x, y, z, w)
//   options[12]     max_iterations, position_tolerance, orientation_tolerance,
//                   image_tolerance, regularization, translation_regularization,
//                   initial_damping, min_damping, max_damping, max_step,
//                   function_tolerance, restarts (kinematics::IkOptions)
//   goals[20 * n]   one record of kMkGoalStride numbers per goal:
//     [0] kind: 0 position, 1 orientation, 2 image point, 3 pin
//     [1] joint index, [2] weight (> 0)
//     position/pin: [3..5] target x, y, z (metres, world)
//     orientation:  [3..6] target world quaternion x, y, z, w
//     image point:  [3..4] target u, v (pixels); [5..13] camera rotation
//                   world -> camera, row-major; [14] scale (pixels per
//                   metre); [15..16] offset u0, v0 (pixels)
#include <emscripten/emscripten.h>

#include <cmath>
#include <string>

#include "mannequin/body/body.h"
#include "mannequin/kinematics/kinematics.h"

namespace body = mannequin::body;
namespace kin = mannequin::kinematics;

namespace {

constexpr int kMkGoalStride = 20;
constexpr int kMkOptionCount = 12;

std::string& lastError() {
  static std::string message;
  return message;
}

int fail(const std::string& message) {
  lastError() = message;
  return -1;
}

bool validJoint(int joint) {
  return joint >= 0 && joint < body::kJointCount;
}

}  // namespace

struct MkMannequin {
  body::BodyShape shape;
  body::Skeleton skeleton;
  body::Pose pose;
  kin::IkOptions options;
  kin::IkSolver solver;

  explicit MkMannequin(const body::BodyShape& s)
      : shape(s), skeleton(body::Skeleton::fromShape(s)), solver(skeleton) {}
};

namespace {

bool readShape(const double* values, body::BodyShape* shape) {
  double body::BodyShape::*fields[] = {
      &body::BodyShape::stature,        &body::BodyShape::arm_length, &body::BodyShape::leg_length,
      &body::BodyShape::shoulder_width, &body::BodyShape::hip_width,  &body::BodyShape::head_size,
      &body::BodyShape::girth};
  if (values) {
    for (int k = 0; k < 7; ++k) shape->*fields[k] = values[k];
  }
  std::string why;
  if (!shape->isValid(&why)) {
    fail(why);
    return false;
  }
  return true;
}

void writeOptions(const kin::IkOptions& o, double* out) {
  const double values[kMkOptionCount] = {double(o.max_iterations),
                                         o.position_tolerance,
                                         o.orientation_tolerance,
                                         o.image_tolerance,
                                         o.regularization,
                                         o.translation_regularization,
                                         o.initial_damping,
                                         o.min_damping,
                                         o.max_damping,
                                         o.max_step,
                                         o.function_tolerance,
                                         double(o.restarts)};
  for (int k = 0; k < kMkOptionCount; ++k) out[k] = values[k];
}

body::Pose poseFrom(const double* axis_angle, const double* translation) {
  body::AxisAngleVector aa{};
  for (int k = 0; k < 3 * body::kJointCount; ++k) aa[k] = axis_angle[k];
  return body::fromAxisAngle(aa, Eigen::Vector3d(translation[0], translation[1], translation[2]));
}

bool finite(const double* values, int count) {
  for (int k = 0; k < count; ++k) {
    if (!std::isfinite(values[k])) return false;
  }
  return true;
}

}  // namespace

extern "C" {

EMSCRIPTEN_KEEPALIVE int mk_abi_version() {
  return 1;
}
EMSCRIPTEN_KEEPALIVE int mk_goal_stride() {
  return kMkGoalStride;
}
EMSCRIPTEN_KEEPALIVE int mk_option_count() {
  return kMkOptionCount;
}
EMSCRIPTEN_KEEPALIVE const char* mk_last_error() {
  return lastError().c_str();
}

// --- skeleton layout and limits (no mannequin needed) ---

EMSCRIPTEN_KEEPALIVE int mk_joint_count() {
  return body::kJointCount;
}

// Static NUL-terminated name; "" for an index out of range.
EMSCRIPTEN_KEEPALIVE const char* mk_joint_name(int joint) {
  static std::string names[body::kJointCount];
  if (!validJoint(joint)) return "";
  if (names[joint].empty()) names[joint] = std::string(body::jointName(joint));
  return names[joint].c_str();
}

EMSCRIPTEN_KEEPALIVE int mk_joint_parent(int joint) {
  return validJoint(joint) ? body::jointParent(joint) : -2;
}

EMSCRIPTEN_KEEPALIVE int mk_mirrored_joint(int joint) {
  return validJoint(joint) ? body::mirroredJoint(joint) : -1;
}

// out[8]: limited (0/1), min/max flexion, min/max abduction, min/max twist
// (radians), superellipse exponent.
EMSCRIPTEN_KEEPALIVE int mk_joint_range(int joint, double* out) {
  if (!validJoint(joint)) return fail("joint index must be in [0, 23]");
  const body::JointRange& r = body::jointRange(joint);
  const double values[8] = {r.limited ? 1.0 : 0.0, r.min_flexion, r.max_flexion, r.min_abduction,
                            r.max_abduction,       r.min_twist,   r.max_twist,   r.exponent};
  for (int k = 0; k < 8; ++k) out[k] = values[k];
  return 0;
}

// out[9]: flexion axis, abduction axis, twist axis (unit, parent frame).
EMSCRIPTEN_KEEPALIVE int mk_joint_axes(int joint, double* out) {
  if (!validJoint(joint)) return fail("joint index must be in [0, 23]");
  const body::JointAxes& a = body::jointAxes(joint);
  for (int k = 0; k < 3; ++k) {
    out[k] = a.flexion_axis[k];
    out[3 + k] = a.abduction_axis[k];
    out[6 + k] = a.twist_axis[k];
  }
  return 0;
}

// --- a mannequin: shape, pose, solver ---

// shape may be null (the default shape). Null on an invalid shape.
EMSCRIPTEN_KEEPALIVE MkMannequin* mk_create(const double* shape) {
  body::BodyShape s;
  if (!readShape(shape, &s)) return nullptr;
  return new MkMannequin(s);
}

EMSCRIPTEN_KEEPALIVE void mk_destroy(MkMannequin* m) {
  delete m;
}

// Changes the shape (bone lengths); the pose is kept.
EMSCRIPTEN_KEEPALIVE int mk_set_shape(MkMannequin* m, const double* shape) {
  body::BodyShape s;
  if (!readShape(shape, &s)) return -1;
  m->shape = s;
  m->skeleton = body::Skeleton::fromShape(s);
  m->solver = kin::IkSolver(m->skeleton, m->options);
  return 0;
}

EMSCRIPTEN_KEEPALIVE void mk_get_shape(const MkMannequin* m, double* out) {
  const body::BodyShape& s = m->shape;
  const double values[7] = {s.stature,   s.arm_length, s.leg_length, s.shoulder_width,
                            s.hip_width, s.head_size,  s.girth};
  for (int k = 0; k < 7; ++k) out[k] = values[k];
}

// Height of the rest pelvis above the floor (metres).
EMSCRIPTEN_KEEPALIVE double mk_pelvis_height(const MkMannequin* m) {
  return body::pelvisHeight(m->shape);
}

// The pose as given (not clamped: see mk_within_limits, mk_clamp_to_limits).
EMSCRIPTEN_KEEPALIVE int mk_set_pose(MkMannequin* m, const double* axis_angle,
                                     const double* translation) {
  if (!finite(axis_angle, 72) || !finite(translation, 3)) {
    return fail("pose: axis-angle and translation must be finite numbers");
  }
  m->pose = poseFrom(axis_angle, translation);
  return 0;
}

EMSCRIPTEN_KEEPALIVE void mk_get_pose(const MkMannequin* m, double* axis_angle,
                                      double* translation) {
  const body::AxisAngleVector aa = body::toAxisAngle(m->pose);
  for (int k = 0; k < 72; ++k) axis_angle[k] = aa[k];
  for (int k = 0; k < 3; ++k) translation[k] = m->pose.translation[k];
}

// Parent-relative joint quaternions (x, y, z, w), 96 numbers.
EMSCRIPTEN_KEEPALIVE void mk_get_local_rotations(const MkMannequin* m, double* out) {
  for (int j = 0; j < body::kJointCount; ++j) {
    const Eigen::Quaterniond& q = m->pose.rotation[j];
    out[4 * j] = q.x(), out[4 * j + 1] = q.y(), out[4 * j + 2] = q.z(), out[4 * j + 3] = q.w();
  }
}

EMSCRIPTEN_KEEPALIVE void mk_rest_positions(const MkMannequin* m, double* out) {
  for (int j = 0; j < body::kJointCount; ++j) {
    for (int k = 0; k < 3; ++k) out[3 * j + k] = m->skeleton.rest[j][k];
  }
}

EMSCRIPTEN_KEEPALIVE void mk_joint_positions(const MkMannequin* m, double* out) {
  const body::JointTransforms fk = body::forwardKinematics(m->skeleton, m->pose);
  for (int j = 0; j < body::kJointCount; ++j) {
    for (int k = 0; k < 3; ++k) out[3 * j + k] = fk.position[j][k];
  }
}

EMSCRIPTEN_KEEPALIVE void mk_joint_rotations(const MkMannequin* m, double* out) {
  const body::JointTransforms fk = body::forwardKinematics(m->skeleton, m->pose);
  for (int j = 0; j < body::kJointCount; ++j) {
    const Eigen::Quaterniond& q = fk.rotation[j];
    out[4 * j] = q.x(), out[4 * j + 1] = q.y(), out[4 * j + 2] = q.z(), out[4 * j + 3] = q.w();
  }
}

EMSCRIPTEN_KEEPALIVE int mk_within_limits(const MkMannequin* m, double tolerance) {
  return body::withinLimits(m->pose, tolerance) ? 1 : 0;
}

EMSCRIPTEN_KEEPALIVE void mk_clamp_to_limits(MkMannequin* m) {
  m->pose = body::clampToLimits(m->pose);
}

// out[3]: flexion, abduction, twist (radians) of the joint's rotation.
EMSCRIPTEN_KEEPALIVE int mk_anatomical_angles(const MkMannequin* m, int joint, double* out) {
  if (!validJoint(joint)) return fail("joint index must be in [0, 23]");
  const body::AnatomicalAngles a = body::toAnatomical(joint, m->pose.rotation[joint]);
  out[0] = a.flexion, out[1] = a.abduction, out[2] = a.twist;
  return 0;
}

// Sets a joint from anatomical angles (radians), clamped into its range.
EMSCRIPTEN_KEEPALIVE int mk_set_anatomical_angles(MkMannequin* m, int joint, double flexion,
                                                  double abduction, double twist) {
  if (!validJoint(joint)) return fail("joint index must be in [0, 23]");
  if (!std::isfinite(flexion) || !std::isfinite(abduction) || !std::isfinite(twist)) {
    return fail("anatomical angles must be finite");
  }
  m->pose.rotation[joint] =
      body::clampJointToLimits(joint, body::fromAnatomical(joint, {flexion, abduction, twist}));
  return 0;
}

// frame: 0 world, 1 parent, 2 local (kinematics::RotationFrame). Clamped.
EMSCRIPTEN_KEEPALIVE int mk_rotate_joint(MkMannequin* m, int joint, double ax, double ay, double az,
                                         double angle, int frame) {
  if (!validJoint(joint)) return fail("joint index must be in [0, 23]");
  if (frame < 0 || frame > 2) return fail("frame must be 0 (world), 1 (parent) or 2 (local)");
  const kin::RotationFrame f = frame == 0   ? kin::RotationFrame::kWorld
                               : frame == 1 ? kin::RotationFrame::kParent
                                            : kin::RotationFrame::kLocal;
  m->pose = kin::rotateJoint(m->pose, joint, Eigen::Vector3d(ax, ay, az), angle, f);
  return 0;
}

EMSCRIPTEN_KEEPALIVE void mk_mirror(MkMannequin* m) {
  m->pose = kin::mirroredPose(m->pose);
}

// source: 1 left, 2 right.
EMSCRIPTEN_KEEPALIVE int mk_symmetrize(MkMannequin* m, int source) {
  if (source != 1 && source != 2) return fail("source side must be 1 (left) or 2 (right)");
  m->pose = kin::symmetrizedPose(m->pose, source == 1 ? body::Side::kLeft : body::Side::kRight);
  return 0;
}

EMSCRIPTEN_KEEPALIVE void mk_reset_to_t_pose(MkMannequin* m) {
  m->pose = kin::resetToTPose(m->pose);
}

EMSCRIPTEN_KEEPALIVE int mk_reset_joint(MkMannequin* m, int joint) {
  if (!validJoint(joint)) return fail("joint index must be in [0, 23]");
  m->pose = kin::resetJoint(m->pose, joint);
  return 0;
}

EMSCRIPTEN_KEEPALIVE int mk_reset_subtree(MkMannequin* m, int joint) {
  if (!validJoint(joint)) return fail("joint index must be in [0, 23]");
  m->pose = kin::resetSubtree(m->pose, joint);
  return 0;
}

// --- the solver ---

EMSCRIPTEN_KEEPALIVE void mk_get_options(const MkMannequin* m, double* out) {
  writeOptions(m->options, out);
}

EMSCRIPTEN_KEEPALIVE int mk_set_options(MkMannequin* m, const double* in) {
  kin::IkOptions o = m->options;  // keeps the stiffness
  if (!finite(in, kMkOptionCount)) return fail("IK options must be finite numbers");
  o.max_iterations = static_cast<int>(in[0]);
  o.position_tolerance = in[1];
  o.orientation_tolerance = in[2];
  o.image_tolerance = in[3];
  o.regularization = in[4];
  o.translation_regularization = in[5];
  o.initial_damping = in[6];
  o.min_damping = in[7];
  o.max_damping = in[8];
  o.max_step = in[9];
  o.function_tolerance = in[10];
  o.restarts = static_cast<int>(in[11]);
  std::string why;
  if (!o.isValid(&why)) return fail(why);
  m->options = o;
  m->solver.setOptions(o);
  return 0;
}

// out[25]: the 24 joints' stiffness, then the translation's.
EMSCRIPTEN_KEEPALIVE void mk_get_stiffness(const MkMannequin* m, double* out) {
  for (int j = 0; j < body::kJointCount; ++j) out[j] = m->options.joint_stiffness[j];
  out[body::kJointCount] = m->options.translation_stiffness;
}

// in[25]: as mk_get_stiffness (kinematics::IkOptions::joint_stiffness).
EMSCRIPTEN_KEEPALIVE int mk_set_stiffness(MkMannequin* m, const double* in) {
  kin::IkOptions o = m->options;
  for (int j = 0; j < body::kJointCount; ++j) o.joint_stiffness[j] = in[j];
  o.translation_stiffness = in[body::kJointCount];
  std::string why;
  if (!o.isValid(&why)) return fail(why);
  m->options = o;
  m->solver.setOptions(o);
  return 0;
}

// Solves from the current pose and makes the result the current pose.
//   goals: goal_count records (see the top of this file)
//   free_joints: 24 int32 flags (nonzero: may rotate), or null for all
//   free_translation: nonzero if the root may translate
//   reference: 75 numbers (72 axis-angle + 3 translation) the regulariser
//              pulls towards, or null for the start pose
//   errors: goal_count remaining errors out (metres, radians or pixels)
//   info: 3 numbers out: iterations, converged (0/1), final cost
EMSCRIPTEN_KEEPALIVE int mk_solve(MkMannequin* m, const double* goals, int goal_count,
                                  const int* free_joints, int free_translation,
                                  const double* reference, double* errors, double* info) {
  if (goal_count < 0) return fail("goal count must be >= 0");
  kin::IkProblem problem;
  problem.goals.reserve(goal_count);
  for (int i = 0; i < goal_count; ++i) {
    const double* g = goals + kMkGoalStride * i;
    if (!finite(g, 3) || std::abs(g[1]) > 1e6) {
      return fail("goal " + std::to_string(i) + ": kind, joint and weight must be finite numbers");
    }
    const int kind = static_cast<int>(g[0]);
    const int joint = static_cast<int>(g[1]);
    const double weight = g[2];
    switch (kind) {
      case 0:
        problem.goals.push_back(kin::positionGoal(joint, {g[3], g[4], g[5]}, weight));
        break;
      case 1:
        problem.goals.push_back(
            kin::orientationGoal(joint, Eigen::Quaterniond(g[6], g[3], g[4], g[5]), weight));
        break;
      case 2: {
        kin::ImageCamera camera;
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) camera.rotation(r, c) = g[5 + 3 * r + c];
        }
        camera.scale = g[14];
        camera.offset = {g[15], g[16]};
        problem.goals.push_back(kin::imageGoal(joint, camera, {g[3], g[4]}, weight));
        break;
      }
      case 3:
        problem.goals.push_back(kin::pinGoal(joint, {g[3], g[4], g[5]}, weight));
        break;
      default:
        return fail("goal " + std::to_string(i) + ": kind must be 0, 1, 2 or 3");
    }
  }
  if (free_joints) {
    for (int j = 0; j < body::kJointCount; ++j) problem.free_joints[j] = free_joints[j] != 0;
  }
  problem.free_translation = free_translation != 0;
  if (reference) {
    if (!finite(reference, 75)) return fail("reference pose must be finite numbers");
    problem.reference = poseFrom(reference, reference + 72);
  }
  std::string why;
  if (!problem.isValid(&why)) return fail("IK problem: " + why);
  const kin::IkResult result = m->solver.solve(m->pose, problem);
  m->pose = result.pose;
  for (int i = 0; i < goal_count; ++i) errors[i] = result.goal_errors[i];
  info[0] = result.iterations;
  info[1] = result.converged ? 1.0 : 0.0;
  info[2] = result.cost;
  return 0;
}

}  // extern "C"
