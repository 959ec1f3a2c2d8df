#include "mannequin/body/primitives.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "mannequin/body/joint_limits.h"
#include "mannequin/body/mesh.h"

namespace mannequin::body {
namespace {

struct Fixture {
  BodyShape shape;
  Skeleton skeleton = Skeleton::fromShape(shape);
  PrimitiveBody body = buildPrimitiveBody(shape);
};

Pose somePose() {
  Pose p;
  p.rotation[kLeftShoulder] = fromAnatomical(kLeftShoulder, {0.5, -1.2, 0.3});
  p.rotation[kLeftElbow] = fromAnatomical(kLeftElbow, {1.2, 0, 0});
  p.rotation[kRightHip] = fromAnatomical(kRightHip, {0.9, 0.1, 0});
  p.rotation[kRightKnee] = fromAnatomical(kRightKnee, {1.0, 0, 0});
  p.rotation[kSpine2] = fromAnatomical(kSpine2, {0.2, 0, 0.2});
  p.rotation[kPelvis] = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitY()));
  p.translation = {0.1, 0.95, 0.0};
  return p;
}

TEST(Primitives, EveryPartAndTorsoOptions) {
  const Fixture f;
  std::vector<int> count(kBodyPartCount, 0);
  int joints = 0;
  for (const Primitive& p : f.body.primitives) {
    ++count[static_cast<int>(p.part)];
    joints += p.joint >= 0;
  }
  for (int i = 0; i < kBodyPartCount; ++i) EXPECT_GT(count[i], 0) << bodyPartName(BodyPart(i));
  EXPECT_EQ(joints, 12);  // shoulders, elbows, wrists, hips, knees, ankles
  EXPECT_EQ(f.body.primitives[0].kind, PrimitiveKind::kEllipsoid);  // the head
  PrimitiveOptions single;
  single.two_piece_torso = false;
  int torso_pieces = 0;
  for (const Primitive& p : buildPrimitiveBody(f.shape, single).primitives) {
    torso_pieces += p.part == BodyPart::kUpperTorso || p.part == BodyPart::kLowerTorso;
  }
  EXPECT_EQ(torso_pieces, 1);
}

TEST(Primitives, SizesFollowTheShape) {
  BodyShape big;
  big.girth = 1.3;
  big.head_size = 1.2;
  const PrimitiveBody a = buildPrimitiveBody(BodyShape{}), b = buildPrimitiveBody(big);
  ASSERT_EQ(a.primitives.size(), b.primitives.size());
  EXPECT_NEAR(b.primitives[0].radii.y() / a.primitives[0].radii.y(), 1.2, 1e-9);
  for (size_t i = 0; i < a.primitives.size(); ++i) {
    if (a.primitives[i].part == BodyPart::kLeftThigh && a.primitives[i].kind == PrimitiveKind::kTaperedCylinder) {
      EXPECT_NEAR(b.primitives[i].radii.x() / a.primitives[i].radii.x(), 1.3, 1e-9);
    }
  }
}

TEST(Primitives, RayHitsLieOnTheSurfaceAndMissesMiss) {
  const Fixture f;
  const auto posed = posePrimitives(f.body, forwardKinematics(f.skeleton, somePose()));
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0, 1);
  int hits = 0;
  for (size_t i = 0; i < posed.size(); ++i) {
    // Aim at the primitive's centre from random directions: always a hit,
    // on the surface (inside with a small margin, outside with a negative one).
    const Eigen::Vector3d centre = posed[i].world * (posed[i].primitive->kind == PrimitiveKind::kTaperedCylinder
                                                         ? Eigen::Vector3d(0, posed[i].primitive->length / 2, 0)
                                                         : Eigen::Vector3d::Zero());
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d dir = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
      const Eigen::Vector3d origin = centre - 3.0 * dir;
      const auto t = intersectRay(posed[i], origin, dir);
      ASSERT_TRUE(t.has_value());
      const Eigen::Vector3d hit = origin + *t * dir;
      EXPECT_TRUE(containsPoint(posed[i], hit, 1e-7));
      EXPECT_FALSE(containsPoint(posed[i], hit - 1e-4 * dir, 0.0));  // just before: outside
      ++hits;
      // A ray pointing away never hits.
      EXPECT_FALSE(intersectRay(posed[i], origin, -dir).has_value());
    }
  }
  EXPECT_EQ(hits, 20 * static_cast<int>(posed.size()));
}

TEST(Primitives, NearestHitOverTheBodyIsTheFrontmost) {
  const Fixture f;
  Pose p;
  p.translation = {0, 1, 0};
  const auto posed = posePrimitives(f.body, forwardKinematics(f.skeleton, p));
  // A ray from the front through the chest hits the upper torso first.
  const Eigen::Vector3d chest = forwardKinematics(f.skeleton, p).position[kSpine3];
  const auto hit = intersectRay(posed, chest + Eigen::Vector3d(0, 0, 5), -Eigen::Vector3d::UnitZ());
  ASSERT_TRUE(hit.has_value());
  EXPECT_EQ(posed[hit->primitive].primitive->part, BodyPart::kUpperTorso);
  EXPECT_LT(std::abs(5 - hit->t - f.body.primitives[hit->primitive].radii.z() * 1.0), 0.1);
}

TEST(Primitives, SurfaceSamplingIsUniformByArea) {
  const Fixture f;
  const auto posed = posePrimitives(f.body, forwardKinematics(f.skeleton, somePose()));
  std::mt19937_64 rng(2);
  const int N = 60000;
  const Eigen::MatrixX3d pts = SurfaceSampler(f.body).sample(posed, N, rng);
  // Every point lies on some primitive's surface; counts per primitive follow the areas.
  double total_area = 0;
  for (const Primitive& p : f.body.primitives) total_area += surfaceArea(p);
  std::vector<int> count(posed.size(), 0);
  for (int i = 0; i < N; ++i) {
    const Eigen::Vector3d x = pts.row(i).transpose();
    int on = -1;
    for (size_t k = 0; k < posed.size() && on < 0; ++k) {
      if (containsPoint(posed[k], x, 1e-6) && !containsPoint(posed[k], x, -1e-4)) on = int(k);
    }
    ASSERT_GE(on, 0) << "sample " << i << " is on no surface";
    ++count[on];
  }
  // Chi-square-like check on the largest primitives (the head and torso pieces).
  for (size_t k = 0; k < posed.size(); ++k) {
    const double expected = N * surfaceArea(f.body.primitives[k]) / total_area;
    if (expected < 2000) continue;
    EXPECT_NEAR(count[k], expected, 5 * std::sqrt(expected)) << bodyPartName(f.body.primitives[k].part);
  }
  // Analytic check of the area quadrature: a sphere of radius r has 4 pi r^2.
  Primitive sphere;
  sphere.radii = Eigen::Vector3d::Constant(0.1);
  EXPECT_NEAR(surfaceArea(sphere), 4 * M_PI * 0.01, 1e-3 * 4 * M_PI * 0.01);
  Primitive cyl;
  cyl.kind = PrimitiveKind::kTaperedCylinder;
  cyl.radii = {0.1, 0, 0.1};
  cyl.length = 0.5;
  EXPECT_NEAR(surfaceArea(cyl), 2 * M_PI * 0.1 * 0.5 + 2 * M_PI * 0.01, 1e-3);
}

TEST(Primitives, LowestPointIsTheSupportOfTheSurfaces) {
  const Fixture f;
  const auto posed = posePrimitives(f.body, forwardKinematics(f.skeleton, somePose()));
  const double lowest = lowestPoint(posed);
  const Mesh fine = posedMesh(f.body, f.skeleton, somePose(), MeshOptions{96, 64});
  EXPECT_GE(fine.vertices.col(1).minCoeff(), lowest - 1e-9);
  EXPECT_LT(fine.vertices.col(1).minCoeff(), lowest + 5e-4);
}

TEST(Mesh, SameVertexCountForEveryPoseAndShape) {
  const Fixture f;
  const Mesh rest = restMesh(f.body, f.skeleton);
  const Mesh posed = posedMesh(f.body, f.skeleton, somePose());
  BodyShape other;
  other.stature = 1.6;
  other.girth = 1.3;
  const Mesh shaped = posedMesh(buildPrimitiveBody(other), Skeleton::fromShape(other), somePose());
  EXPECT_EQ(rest.vertices.rows(), posed.vertices.rows());
  EXPECT_EQ(rest.vertices.rows(), shaped.vertices.rows());
  EXPECT_EQ(rest.triangles, posed.triangles);
  EXPECT_GT(rest.vertices.rows(), 5000);
  // Rigid skinning: each vertex keeps its distance to its bone's joint.
  const JointTransforms t = forwardKinematics(f.skeleton, somePose());
  for (int i = 0; i < rest.vertices.rows(); i += 97) {
    const int b = rest.vertex_bone[i];
    const double d0 = (rest.vertices.row(i).transpose() - f.skeleton.rest[b]).norm();
    const double d1 = (posed.vertices.row(i).transpose() - t.position[b]).norm();
    EXPECT_NEAR(d0, d1, 1e-9);
  }
}

TEST(Mesh, NormalsPointOutwardAndWindingIsCounterClockwise) {
  const Fixture f;
  const Mesh m = restMesh(f.body, f.skeleton);
  int agree = 0;
  for (int t = 0; t < m.triangles.rows(); ++t) {
    const Eigen::Vector3d a = m.vertices.row(m.triangles(t, 0)), b = m.vertices.row(m.triangles(t, 1)),
                          c = m.vertices.row(m.triangles(t, 2));
    const Eigen::Vector3d face = (b - a).cross(c - a);
    const Eigen::Vector3d n = m.normals.row(m.triangles(t, 0));
    agree += face.dot(n) > 0;
  }
  EXPECT_GT(agree, 0.99 * m.triangles.rows());
  for (int i = 0; i < m.normals.rows(); ++i) ASSERT_NEAR(m.normals.row(i).norm(), 1.0, 1e-9);
}

}  // namespace
}  // namespace mannequin::body
