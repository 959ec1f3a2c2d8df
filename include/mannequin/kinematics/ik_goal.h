// What an IK solve is asked to achieve: goals on joints.
//
// Every goal contributes a residual r(x) (x = the pose) and a weight w; the
// solver minimises sum_g w_g |r_g(x)|^2 plus a weak pull towards a reference
// pose (ik_solver.h). The residuals, all in the world frame of the pose:
//
//   position     r = p_j - target                       (3, metres)
//   pin          the same, with a high weight: "stay where you are"
//   orientation  r = log(R_j * R_target^-1)             (3, radians, rotation vector)
//   image point  r = (project(p_j) - target_pixel) / s  (2, metres at the figure's scale)
//
// p_j and R_j are joint j's world position and frame rotation from
// body::forwardKinematics. Dividing the image residual by the camera scale s
// (pixels per metre) puts it in metres, so one weight scale serves all goals:
// a 2D goal of weight 1 pulls as hard per metre of image error as a 3D goal
// of weight 1 pulls per metre of 3D error. The reported remaining error of a
// goal (IkResult::goal_errors) is |p_j - target| in metres, the angle of
// R_j * R_target^-1 in radians, or the image distance in pixels.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "mannequin/body/forward_kinematics.h"

namespace mannequin::kinematics {

// An orthographic (weak-perspective) camera, the model the sketch
// interpreter fits with. A world point p maps to image pixels
//
//   u = u0 + s * (R p).x,   v = v0 - s * (R p).y
//
// R: world -> camera rotation (camera x right, y up, z toward the viewer);
// s: pixels per metre; (u0, v0): the pixel the world origin lands on. Image
// v points down (SVG / raster convention), hence the minus sign. A weak-
// perspective camera is this model with s = focal length / depth.
struct ImageCamera {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // world -> camera
  double scale = 1.0;                                      // s, pixels per metre, > 0
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();        // (u0, v0), pixels

  // Pixels (u, v) of a world point (metres).
  Eigen::Vector2d project(const Eigen::Vector3d& world) const;
  // d(u, v) / d(world point): 2 x 3, pixels per metre; the same at every point.
  Eigen::Matrix<double, 2, 3> projectionJacobian() const;
  // R orthonormal with det +1 (within 1e-6), s > 0 and everything finite.
  bool isValid(std::string* why = nullptr) const;
};

enum class GoalKind { kPosition, kOrientation, kImagePoint };

// Default weight of a pin relative to a goal of weight 1: a pin then moves
// about 1e-4 of what the competing goals miss by (well under a millimetre).
inline constexpr double kDefaultPinWeight = 1e4;

struct IkGoal {
  GoalKind kind = GoalKind::kPosition;
  int joint = body::kPelvis;  // index in the SMPL 24-joint layout
  double weight = 1.0;        // > 0
  bool is_pin = false;        // made by pinGoal(): a position goal at the joint's own position

  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // kPosition: target, metres, world
  // kOrientation: target world rotation of the joint's frame (as
  // JointTransforms::rotation: rest-aligned frame -> world).
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector2d image_point = Eigen::Vector2d::Zero();  // kImagePoint: target pixels (y down)
  ImageCamera camera;                                     // kImagePoint: the camera

  // Rows this goal adds to the residual: 3 (position, orientation) or 2 (image).
  int residualSize() const { return kind == GoalKind::kImagePoint ? 2 : 3; }
  // Joint in range, weight positive and finite, target finite (a nonzero
  // quaternion; a valid camera). Otherwise *why says what is wrong.
  bool isValid(std::string* why = nullptr) const;
};

IkGoal positionGoal(int joint, const Eigen::Vector3d& target, double weight = 1.0);
IkGoal orientationGoal(int joint, const Eigen::Quaterniond& target, double weight = 1.0);
IkGoal imageGoal(int joint, const ImageCamera& camera, const Eigen::Vector2d& target_pixel,
                 double weight = 1.0);
// A pin holds `joint` at `position` (metres, world). For a drag, take the
// position once when the drag starts (pinGoals below) and keep passing the
// same goal every frame, so small misses do not add up over frames.
IkGoal pinGoal(int joint, const Eigen::Vector3d& position, double weight = kDefaultPinWeight);
// Pins for `joints` at their positions in `transforms` (FK of the pose to hold).
std::vector<IkGoal> pinGoals(const body::JointTransforms& transforms,
                             const std::vector<int>& joints, double weight = kDefaultPinWeight);

// The goal's remaining error in its reporting unit (metres, radians or
// pixels) for a posed skeleton.
double goalError(const IkGoal& goal, const body::JointTransforms& transforms);

}  // namespace mannequin::kinematics
