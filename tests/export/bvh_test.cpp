// The BVH exporter, checked by reading its own text back: the hierarchy
// (names, nesting, offsets, channels), the Z-X-Y Euler decomposition at and
// near gimbal lock, and world joint positions recomposed the way three.js
// BVHLoader does against body::forwardKinematics. BVHLoader itself runs on
// the same files in node_checks.cmake.
#include "mannequin/export/bvh.h"

#include <cmath>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "export_test_poses.h"
#include "mannequin/core/error.h"

namespace mannequin::exporter {
namespace {

using testing::about;
using testing::exportTestPoses;

struct BvhNode {
  std::string name;
  int parent = -1;  // index into BvhFile::nodes
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<std::string> channels;
  std::optional<Eigen::Vector3d> end_site;
};

struct BvhFile {
  std::vector<BvhNode> nodes;  // in file order
  int frames = 0;
  double frame_time = 0;
  std::vector<std::vector<double>> motion;
};

std::string expectToken(std::istream& in, const std::string& expected) {
  std::string token;
  in >> token;
  if (token != expected)
    throw std::runtime_error("expected '" + expected + "', got '" + token + "'");
  return token;
}

Eigen::Vector3d readVector(std::istream& in) {
  Eigen::Vector3d v;
  if (!(in >> v.x() >> v.y() >> v.z())) throw std::runtime_error("bad number");
  return v;
}

// A strict reader of the subset the exporter writes.
BvhFile parseBvh(const std::string& text) {
  std::istringstream in(text);
  BvhFile file;
  expectToken(in, "HIERARCHY");
  std::vector<int> open;  // stack of node indices whose '}' is pending (-1 = End Site)
  std::string token;
  while (in >> token && token != "MOTION") {
    if (token == "ROOT" || token == "JOINT") {
      BvhNode node;
      in >> node.name;
      node.parent = open.empty() ? -1 : open.back();
      if ((token == "ROOT") != open.empty()) throw std::runtime_error("ROOT must be outermost");
      expectToken(in, "{");
      expectToken(in, "OFFSET");
      node.offset = readVector(in);
      expectToken(in, "CHANNELS");
      int n = 0;
      in >> n;
      node.channels.resize(n);
      for (auto& c : node.channels) in >> c;
      file.nodes.push_back(node);
      open.push_back(static_cast<int>(file.nodes.size()) - 1);
    } else if (token == "End") {
      expectToken(in, "Site");
      expectToken(in, "{");
      expectToken(in, "OFFSET");
      file.nodes.at(open.back()).end_site = readVector(in);
      expectToken(in, "}");
    } else if (token == "}") {
      if (open.empty()) throw std::runtime_error("unbalanced }");
      open.pop_back();
    } else {
      throw std::runtime_error("unexpected token " + token);
    }
  }
  if (!open.empty()) throw std::runtime_error("unclosed joint");
  expectToken(in, "Frames:");
  in >> file.frames;
  expectToken(in, "Frame");
  expectToken(in, "Time:");
  in >> file.frame_time;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream values(line);
    std::vector<double> frame;
    for (double v; values >> v;) frame.push_back(v);
    if (!frame.empty()) file.motion.push_back(frame);
  }
  return file;
}

double degrees(double radians) {
  return radians * 180 / std::numbers::pi;
}
double radians(double degrees) {
  return degrees * std::numbers::pi / 180;
}

TEST(Bvh, HierarchyIsTheJointLayoutWithRestOffsets) {
  for (const auto& c : exportTestPoses()) {
    SCOPED_TRACE(c.name);
    const BvhFile file = parseBvh(bvhText(c.pose, c.shape));
    ASSERT_EQ(file.nodes.size(), size_t(body::kJointCount));
    const body::Skeleton skeleton = body::Skeleton::fromShape(c.shape);
    for (const BvhNode& node : file.nodes) {
      SCOPED_TRACE(node.name);
      const auto joint = body::jointFromName(node.name);
      ASSERT_TRUE(joint.has_value());
      const int parent = body::jointParent(*joint);
      if (parent < 0) {
        EXPECT_EQ(node.parent, -1);
        EXPECT_EQ(node.channels, (std::vector<std::string>{"Xposition", "Yposition", "Zposition",
                                                           "Zrotation", "Xrotation", "Yrotation"}));
      } else {
        ASSERT_GE(node.parent, 0);
        EXPECT_EQ(file.nodes[node.parent].name, body::jointName(parent));
        EXPECT_EQ(node.channels, (std::vector<std::string>{"Zrotation", "Xrotation", "Yrotation"}));
      }
      EXPECT_LT((node.offset - skeleton.offset[*joint]).norm(), 2e-6);  // 6 decimals
      const bool leaf = *joint == body::kHead || *joint == body::kLeftHand ||
                        *joint == body::kRightHand || *joint == body::kLeftFoot ||
                        *joint == body::kRightFoot;
      EXPECT_EQ(node.end_site.has_value(), leaf);
      if (node.end_site) {
        EXPECT_GT(node.end_site->norm(), 0.03);
      }
    }
    EXPECT_EQ(file.frames, 1);
    EXPECT_NEAR(file.frame_time, 0.033333, 1e-9);
    ASSERT_EQ(file.motion.size(), 1u);
    EXPECT_EQ(file.motion[0].size(), 6u + 3u * (body::kJointCount - 1));
  }
}

// The joint world positions a BVH player computes (each joint: parent
// world * translate(OFFSET [+ position channels]) * Rz * Rx * Ry, channels
// composed in the listed order, like three.js BVHLoader) equal FK.
TEST(Bvh, MotionReproducesForwardKinematics) {
  for (const auto& c : exportTestPoses()) {
    SCOPED_TRACE(c.name);
    const BvhFile file = parseBvh(bvhText(c.pose, c.shape));
    const std::vector<double>& frame = file.motion.at(0);
    size_t next = 0;
    std::vector<Eigen::Affine3d> world(file.nodes.size());
    const body::JointTransforms fk =
        body::forwardKinematics(body::Skeleton::fromShape(c.shape), c.pose);
    for (size_t n = 0; n < file.nodes.size(); ++n) {
      const BvhNode& node = file.nodes[n];
      Eigen::Vector3d position = node.offset;
      Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
      for (const std::string& channel : node.channels) {
        const double v = frame.at(next++);
        const int axis = channel[0] - 'X';
        if (channel.substr(1) == "position")
          position[axis] += v;
        else
          rotation = rotation * Eigen::AngleAxisd(radians(v), Eigen::Vector3d::Unit(axis));
      }
      const Eigen::Affine3d local = Eigen::Translation3d(position) * rotation;
      world[n] = node.parent < 0 ? local : world[node.parent] * local;
      const int joint = *body::jointFromName(node.name);
      EXPECT_LT((world[n].translation() - fk.position[joint]).norm(), 1e-5) << node.name;
      EXPECT_LT(Eigen::Quaterniond(world[n].rotation()).angularDistance(fk.rotation[joint]), 1e-6)
          << node.name;
    }
    EXPECT_EQ(next, frame.size());
  }
}

TEST(Bvh, EulerZXYRoundTripsEverywhereIncludingGimbalLock) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> angle(-180, 180);
  std::vector<Eigen::Quaterniond> rotations;
  for (int i = 0; i < 2000; ++i)
    rotations.push_back(
        Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized());
  // At and within rounding of the lock x = +-90 deg, and the identity.
  for (double x : {90.0, -90.0, 89.9999999, -89.9999999, 90.0000001, 89.999999999})
    for (int i = 0; i < 50; ++i)
      rotations.push_back(about(angle(rng), Eigen::Vector3d::UnitZ()) *
                          about(x, Eigen::Vector3d::UnitX()) *
                          about(angle(rng), Eigen::Vector3d::UnitY()));
  rotations.push_back(Eigen::Quaterniond::Identity());

  double worst = 0;
  for (const Eigen::Quaterniond& q : rotations) {
    const EulerZXY e = eulerZXY(q);
    ASSERT_TRUE(std::isfinite(e.z) && std::isfinite(e.x) && std::isfinite(e.y));
    EXPECT_LE(std::abs(e.x), std::numbers::pi / 2 + 1e-12);
    EXPECT_LE(std::abs(e.z), std::numbers::pi + 1e-12);
    EXPECT_LE(std::abs(e.y), std::numbers::pi + 1e-12);
    worst = std::max(worst, fromEulerZXY(e).angularDistance(q));
  }
  EXPECT_LT(worst, 1e-9);

  // The composition order is Rz * Rx * Ry (not Ry * Rx * Rz).
  const EulerZXY e{radians(30), radians(20), radians(10)};
  const Eigen::Quaterniond zxy = about(30, Eigen::Vector3d::UnitZ()) *
                                 about(20, Eigen::Vector3d::UnitX()) *
                                 about(10, Eigen::Vector3d::UnitY());
  EXPECT_LT(fromEulerZXY(e).angularDistance(zxy), 1e-12);
  const EulerZXY back = eulerZXY(zxy);
  EXPECT_NEAR(degrees(back.z), 30, 1e-9);
  EXPECT_NEAR(degrees(back.x), 20, 1e-9);
  EXPECT_NEAR(degrees(back.y), 10, 1e-9);
}

TEST(Bvh, BadInputThrowsInputError) {
  const auto c = exportTestPoses()[1];
  try {
    writeBvh("/nonexistent-folder/pose.bvh", c.pose, c.shape);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder/pose.bvh"), std::string::npos);
  }
  body::BodyShape bad_shape;
  bad_shape.girth = 0.1;
  EXPECT_THROW(bvhText(c.pose, bad_shape), InputError);
  body::Pose bad_pose = c.pose;
  bad_pose.rotation[body::kHead].w() = INFINITY;
  EXPECT_THROW(bvhText(bad_pose, c.shape), InputError);
}

}  // namespace
}  // namespace mannequin::exporter
