#include "mannequin/export/bvh.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>
#include <vector>

#include "mannequin/core/error.h"
#include "mannequin/export/pose_json.h"

namespace mannequin::exporter {
namespace {

constexpr double kDegrees = 180.0 / std::numbers::pi;

std::string format(const char* pattern, double a, double b, double c) {
  char buf[128];
  std::snprintf(buf, sizeof buf, pattern, a, b, c);
  return buf;
}

// End Site offsets of the leaf joints (head top, fingertips, toe tips), from
// Drillis & Contini fractions of stature; other joints have none.
std::optional<Eigen::Vector3d> endSite(int joint, const body::BodyShape& s) {
  const double H = s.stature;
  switch (joint) {
    case body::kHead:
      return Eigen::Vector3d(0, 0.117 * H * s.head_size, 0);
    case body::kLeftHand:
      return Eigen::Vector3d(0.063 * H * s.arm_length, 0, 0);
    case body::kRightHand:
      return Eigen::Vector3d(-0.063 * H * s.arm_length, 0, 0);
    case body::kLeftFoot:
    case body::kRightFoot:
      return Eigen::Vector3d(0, 0, 0.045 * H);
    default:
      return std::nullopt;
  }
}

// HIERARCHY lines of `joint` and its subtree, in depth-first order; `order`
// collects the joints in the order their channels appear in MOTION.
void writeJoint(int joint, int depth, const body::Skeleton& skeleton, const body::BodyShape& shape,
                std::string& out, std::vector<int>& order) {
  const std::string indent(2 * depth, ' ');
  const Eigen::Vector3d& offset = skeleton.offset[joint];
  out += indent + (joint == body::kPelvis ? "ROOT " : "JOINT ") +
         std::string(body::jointName(joint)) + "\n" + indent + "{\n";
  out += indent + format("  OFFSET %.6f %.6f %.6f\n", offset.x(), offset.y(), offset.z());
  out +=
      indent + (joint == body::kPelvis
                    ? "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                    : "  CHANNELS 3 Zrotation Xrotation Yrotation\n");
  order.push_back(joint);
  for (int child = joint + 1; child < body::kJointCount; ++child)
    if (body::jointParent(child) == joint)
      writeJoint(child, depth + 1, skeleton, shape, out, order);
  if (const auto site = endSite(joint, shape)) {
    out += indent + "  End Site\n" + indent + "  {\n";
    out += indent + format("    OFFSET %.6f %.6f %.6f\n", site->x(), site->y(), site->z());
    out += indent + "  }\n";
  }
  out += indent + "}\n";
}

}  // namespace

EulerZXY eulerZXY(const Eigen::Quaterniond& rotation) {
  // R = Rz Rx Ry has R(2,1) = sin x, R(0,1) = -sin z cos x, R(1,1) = cos z cos x.
  const Eigen::Matrix3d R = rotation.normalized().toRotationMatrix();
  const double cos_x = std::hypot(R(0, 1), R(1, 1));
  EulerZXY e;
  e.x = std::atan2(R(2, 1), cos_x);
  // At gimbal lock (x = +-90 deg) only z +- y is defined: R(0,0) = cos(z +- y),
  // R(1,0) = sin(z +- y); it all goes into z.
  e.z = cos_x > 1e-9 ? std::atan2(-R(0, 1), R(1, 1)) : std::atan2(R(1, 0), R(0, 0));
  // y from the residual Ry(y) = (Rz Rx)^T R, so that any error in z near the
  // lock is compensated and Rz Rx Ry reproduces R to rounding.
  const Eigen::Matrix3d residual = (Eigen::AngleAxisd(e.z, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(e.x, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix()
                                       .transpose() *
                                   R;
  e.y = std::atan2(residual(0, 2), residual(0, 0));
  return e;
}

Eigen::Quaterniond fromEulerZXY(const EulerZXY& a) {
  return Eigen::AngleAxisd(a.z, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(a.x, Eigen::Vector3d::UnitX()) *
         Eigen::AngleAxisd(a.y, Eigen::Vector3d::UnitY());
}

std::string bvhText(const body::Pose& pose, const body::BodyShape& shape) {
  std::string why;
  if (!shape.isValid(&why)) throw InputError(why);
  checkPoseIsUsable(pose);
  const body::Skeleton skeleton = body::Skeleton::fromShape(shape);

  std::string out = "HIERARCHY\n";
  std::vector<int> order;
  writeJoint(body::kPelvis, 0, skeleton, shape, out, order);

  out += "MOTION\nFrames: 1\nFrame Time: 0.033333\n";
  const Eigen::Vector3d& t = pose.translation;
  std::string frame = format("%.6f %.6f %.6f", t.x(), t.y(), t.z());
  for (int joint : order) {
    const EulerZXY e = eulerZXY(pose.rotation[joint]);
    frame += format(" %.6f %.6f %.6f", e.z * kDegrees, e.x * kDegrees, e.y * kDegrees);
  }
  return out + frame + "\n";
}

void writeBvh(const std::string& path, const body::Pose& pose, const body::BodyShape& shape) {
  writeTextFile(path, bvhText(pose, shape));
}

}  // namespace mannequin::exporter
