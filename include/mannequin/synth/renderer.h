// The vector renderer of the paper (section 3.2): 3DPHB -> labelled strokes.
//
// Every cylinder gives two silhouette lines (its outline generators) and
// two end-cap ellipses (contours; "border" where the cap sits inside
// another primitive, as between the torso pieces), plus a crease ring
// where it enters a joint sphere; every ellipsoid its outline; every joint
// sphere a circle; the head its eye line and centre line. Each node's
// visibility comes from a ray cast toward the viewer against all
// primitives; a stroke's occlusion rating is o_s = v / n (v occluded nodes
// of n).
#pragma once

#include <vector>

#include "mannequin/body/body.h"
#include "mannequin/sketch/stroke.h"
#include "mannequin/synth/camera.h"

namespace mannequin::synth {

struct RenderOptions {
  bool draw_hidden = false;  // keep occluded nodes visible (hidden-line drawing)
  int cylinder_nodes = 10;   // nodes along a silhouette line
  int ellipse_nodes = 20;    // nodes around a cap, outline or circle
};

struct RenderedSketch {
  sketch::Sketch sketch;          // strokes in image pixels, labelled
  std::vector<double> occlusion;  // per stroke, o_s in [0, 1]
  body::JointArray<Eigen::Vector2d> joints_image;  // 24 projected joints, px
  body::JointArray<bool> joint_visible;            // not hidden behind another part
  body::JointArray<Eigen::Vector3d> joints_camera; // camera frame, metres, relative to the pelvis
};

// The body posed and placed in the world, ready to render.
struct PosedBody {
  const body::PrimitiveBody* primitives = nullptr;
  body::JointTransforms transforms;
  std::vector<body::PosedPrimitive> posed;

  PosedBody(const body::PrimitiveBody& body, const body::Skeleton& skeleton, const body::Pose& pose);
};

RenderedSketch renderSketch(const PosedBody& body, const OrthoCamera& camera,
                            const RenderOptions& options = {});

// Part masks: the z-buffered silhouettes of the primitives, drawn by ray
// casting. image_to_mask maps image pixels (the camera's projection) to
// mask pixels: mask = linear * image + translation, a similarity (it may
// rotate). Output: size x size labels, row-major, row 0 at the top,
// 0 = background, 1 + BodyPart otherwise.
void renderPartMasks(const PosedBody& body, const OrthoCamera& camera,
                     const Eigen::Affine2d& image_to_mask, int size, std::vector<uint8_t>& out);

}  // namespace mannequin::synth
