// BVH (Biovision Hierarchy) export of a posed mannequin: one frame, for
// three.js BVHLoader, Blender and other motion tools.
//
// HIERARCHY: ROOT pelvis and a JOINT per joint of the SMPL 24-joint layout,
// named body::jointName(j), nested as the layout. OFFSET = the rest offset
// from the parent joint in metres (the file's unit; importers that expect
// centimetres need a scale of 100); the root's OFFSET is the rest pelvis,
// the origin. Channels:
//
//   pelvis   Xposition Yposition Zposition Zrotation Xrotation Yrotation
//   others   Zrotation Xrotation Yrotation
//
// Angles are degrees. The rotation channels compose in the listed order as
// intrinsic rotations about the joint's rest-aligned (world-aligned) axes,
// R = Rz(z) * Rx(x) * Ry(y), which is how three.js BVHLoader builds them
// (q = qz * qx * qy); R is the pose's parent-relative rotation. The position
// channels are pose.translation (the pelvis world position, metres). Leaf
// joints (head, hands, feet) end in an End Site at the head top, fingertips
// and toe tips (Drillis & Contini fractions of stature; cosmetic only).
//
// MOTION: "Frames: 1", "Frame Time: 0.033333", one line of 75 values.
#pragma once

#include <string>

#include "mannequin/body/body.h"

namespace mannequin::exporter {

// Intrinsic Z-X-Y Euler angles, radians: R = Rz(z) * Rx(x) * Ry(y).
struct EulerZXY {
  double z = 0.0;  // (-pi, pi]
  double x = 0.0;  // [-pi/2, pi/2]
  double y = 0.0;  // (-pi, pi]
};

// The angles of a rotation. Robust at gimbal lock (x = +-90 deg, where only
// z + y or z - y is defined; z then takes it all and y is about 0):
// fromEulerZXY(eulerZXY(q)) equals q up to sign within about 1e-9 rad for
// every unit q.
EulerZXY eulerZXY(const Eigen::Quaterniond& rotation);
Eigen::Quaterniond fromEulerZXY(const EulerZXY& angles);

// The BVH file's text. Throws InputError if the shape is invalid or the
// pose holds a zero or non-finite rotation or a non-finite translation.
std::string bvhText(const body::Pose& pose, const body::BodyShape& shape);

// bvhText written to `path`; throws InputError if the file cannot be written.
void writeBvh(const std::string& path, const body::Pose& pose, const body::BodyShape& shape);

}  // namespace mannequin::exporter
