// The 3D Primitive Human Body (3DPHB, paper section 3.1): an ellipsoid
// head, tapered cylinders for neck and limbs, spheres at the joints, two
// tapered elliptic cylinders for the upper and lower torso (or one, for the
// ablation), ellipsoid hands and tapered feet. Each primitive is rigidly
// attached to one joint ("bone") and labelled with the body part it draws.
//
// Primitive frame conventions (all lengths metres):
//   sphere            centre at the frame origin, radius radii.x()
//   ellipsoid         centre at the origin, semi-axes radii along x, y, z
//   tapered cylinder  axis along +y from y = 0 to y = length; the cross
//                     section at height y is the ellipse with semi-axes
//                     (radii.x(), radii.z()) * (1 + (taper - 1) * y / length)
//                     in x and z, closed by flat elliptic caps.
#pragma once

#include <optional>
#include <random>
#include <string_view>
#include <vector>

#include "mannequin/body/forward_kinematics.h"

namespace mannequin::body {

enum class PrimitiveKind { kSphere, kEllipsoid, kTaperedCylinder };

// Labels of the drawn body parts (sketch strokes, masks, mesh colours).
enum class BodyPart : int {
  kHead = 0,
  kNeck,
  kUpperTorso,
  kLowerTorso,
  kLeftUpperArm,
  kRightUpperArm,
  kLeftForearm,
  kRightForearm,
  kLeftHand,
  kRightHand,
  kLeftThigh,
  kRightThigh,
  kLeftShin,
  kRightShin,
  kLeftFoot,
  kRightFoot,
};
inline constexpr int kBodyPartCount = 16;

std::string_view bodyPartName(BodyPart part);  // "left_forearm", ...
std::optional<BodyPart> bodyPartFromName(std::string_view name);
BodyPart mirroredBodyPart(BodyPart part);

struct Primitive {
  PrimitiveKind kind = PrimitiveKind::kSphere;
  BodyPart part = BodyPart::kHead;
  int bone = kPelvis;  // joint whose world transform moves the primitive
  int joint = -1;      // for a sphere drawn at a joint, that joint; else -1
  Eigen::Isometry3d local = Eigen::Isometry3d::Identity();  // primitive frame in bone frame
  Eigen::Vector3d radii = Eigen::Vector3d::Ones();
  double length = 0.0;  // tapered cylinder only
  double taper = 1.0;   // tapered cylinder only: top radii / bottom radii
};

struct PrimitiveOptions {
  bool two_piece_torso = true;  // false: one tapered cylinder for the whole torso
  bool joint_spheres = true;
};

struct PrimitiveBody {
  std::vector<Primitive> primitives;
};

PrimitiveBody buildPrimitiveBody(const BodyShape& shape, const PrimitiveOptions& options = {});

// A primitive placed in the world by a pose.
struct PosedPrimitive {
  const Primitive* primitive = nullptr;
  Eigen::Isometry3d world = Eigen::Isometry3d::Identity();  // primitive frame -> world
};

// The posed primitives point into `body`, which must outlive them (so a
// temporary body is refused at compile time).
std::vector<PosedPrimitive> posePrimitives(const PrimitiveBody& body,
                                           const JointTransforms& transforms);
std::vector<PosedPrimitive> posePrimitives(PrimitiveBody&& body, const JointTransforms& transforms) = delete;

// Nearest ray parameter t > t_min at which origin + t * direction (world)
// meets the primitive's closed surface; nullopt if it does not.
std::optional<double> intersectRay(const PosedPrimitive& primitive,
                                   const Eigen::Vector3d& origin,
                                   const Eigen::Vector3d& direction, double t_min = 1e-9);

struct RayHit {
  double t = 0.0;
  int primitive = -1;  // index into the posed list
};
// Nearest hit over all primitives.
std::optional<RayHit> intersectRay(const std::vector<PosedPrimitive>& primitives,
                                   const Eigen::Vector3d& origin,
                                   const Eigen::Vector3d& direction, double t_min = 1e-9);

// Is the world point inside (or on) the primitive's solid?
bool containsPoint(const PosedPrimitive& primitive, const Eigen::Vector3d& point,
                   double margin = 0.0);

// The lowest world y over all primitives' surfaces (metres): where the floor
// touches a grounded mannequin.
double lowestPoint(const std::vector<PosedPrimitive>& primitives);

// Surface area of a primitive (metres^2); caps included.
double surfaceArea(const Primitive& primitive);

// Area-uniform random points on the primitives' surfaces (each primitive's
// whole closed surface). Construction measures each surface chart once;
// sample() then works for any pose of the same PrimitiveBody.
class SurfaceSampler {
 public:
  explicit SurfaceSampler(const PrimitiveBody& body);
  // count x 3 points, metres, world; `posed` must come from the same body.
  Eigen::MatrixX3d sample(const std::vector<PosedPrimitive>& posed, int count,
                          std::mt19937_64& rng) const;

 private:
  struct Chart {
    int primitive, chart;
    double area, max_element;
  };
  std::vector<Chart> charts_;
  std::vector<double> areas_;
};

// One-off form of SurfaceSampler::sample.
Eigen::MatrixX3d sampleSurface(const PrimitiveBody& body, const std::vector<PosedPrimitive>& posed,
                               int count, std::mt19937_64& rng);

}  // namespace mannequin::body
