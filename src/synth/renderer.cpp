#include "mannequin/synth/renderer.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace mannequin::synth {
namespace {

using body::PosedPrimitive;
using body::Primitive;
using body::PrimitiveKind;
using sketch::LineType;
constexpr double kTwoPi = 2 * std::numbers::pi;
constexpr double kRayStart = 1e-5;  // metres: ignore hits at the node's own surface

// A world-space bounding sphere (centre, radius) of a posed primitive.
Eigen::Vector4d boundingSphere(const PosedPrimitive& pp) {
  const Primitive& p = *pp.primitive;
  switch (p.kind) {
    case PrimitiveKind::kSphere: {
      const Eigen::Vector3d c = pp.world.translation();
      return {c.x(), c.y(), c.z(), p.radii.x()};
    }
    case PrimitiveKind::kEllipsoid: {
      const Eigen::Vector3d c = pp.world.translation();
      return {c.x(), c.y(), c.z(), p.radii.maxCoeff()};
    }
    case PrimitiveKind::kTaperedCylinder: {
      const Eigen::Vector3d c = pp.world * Eigen::Vector3d(0, p.length / 2, 0);
      const double r = std::max(p.radii.x(), p.radii.z()) * std::max(1.0, p.taper);
      return {c.x(), c.y(), c.z(), std::hypot(p.length / 2, r)};
    }
  }
  return Eigen::Vector4d::Zero();
}

class Scene {
 public:
  Scene(const PosedBody& body, const OrthoCamera& camera)
      : body_(body), toward_viewer_(camera.towardViewer()) {
    for (const PosedPrimitive& pp : body.posed) bounds_.push_back(boundingSphere(pp));
  }

  // Is the world point hidden from the viewer? `skip` (optional) lists
  // primitives to ignore.
  bool occluded(const Eigen::Vector3d& p, const std::vector<int>* skip = nullptr) const {
    const Eigen::Vector3d& d = toward_viewer_;
    for (size_t i = 0; i < body_.posed.size(); ++i) {
      const Eigen::Vector3d c = bounds_[i].head<3>();
      const double r = bounds_[i].w();
      const Eigen::Vector3d oc = c - p;
      const double along = oc.dot(d);
      if (along < -r) continue;  // entirely behind the node
      if (oc.squaredNorm() - along * along > r * r) continue;
      if (skip && std::find(skip->begin(), skip->end(), int(i)) != skip->end()) continue;
      if (body::intersectRay(body_.posed[i], p, d, kRayStart)) return true;
    }
    return false;
  }

  bool insideAnother(const Eigen::Vector3d& p, int self) const {
    for (size_t i = 0; i < body_.posed.size(); ++i) {
      if (int(i) == self) continue;
      if ((bounds_[i].head<3>() - p).norm() > bounds_[i].w()) continue;
      if (body::containsPoint(body_.posed[i], p, -1e-4)) return true;
    }
    return false;
  }

  const Eigen::Vector3d& towardViewer() const { return toward_viewer_; }

 private:
  const PosedBody& body_;
  Eigen::Vector3d toward_viewer_;
  std::vector<Eigen::Vector4d> bounds_;
};

struct Emitter {
  const Scene& scene;
  const OrthoCamera& camera;
  const RenderOptions& options;
  RenderedSketch& out;

  // Projects world nodes into a labelled stroke with visibility and o_s.
  void emit(const std::vector<Eigen::Vector3d>& nodes, body::BodyPart part, LineType type,
            std::optional<int> joint = std::nullopt) {
    if (nodes.size() < 2) return;
    sketch::Stroke s;
    s.part = part;
    s.line_type = type;
    s.joint = joint;
    s.points.reserve(nodes.size());
    s.visible.reserve(nodes.size());
    int hidden = 0;
    for (const Eigen::Vector3d& p : nodes) {
      s.points.push_back(camera.project(p));
      const bool h = scene.occluded(p);
      hidden += h;
      s.visible.push_back(options.draw_hidden || !h);
    }
    out.occlusion.push_back(double(hidden) / double(nodes.size()));
    out.sketch.strokes.push_back(std::move(s));
  }
};

// Ellipsoid (or sphere) outline: points x = M u with u on the great circle
// of the unit sphere perpendicular to M^-1 d (d: view direction, primitive frame).
std::vector<Eigen::Vector3d> ellipsoidOutline(const PosedPrimitive& pp, const Eigen::Vector3d& radii,
                                              const Eigen::Vector3d& toward_viewer, int n) {
  const Eigen::Vector3d d = pp.world.linear().transpose() * toward_viewer;
  const Eigen::Vector3d w = d.cwiseQuotient(radii).normalized();
  const Eigen::Vector3d e1 = w.unitOrthogonal(), e2 = w.cross(e1);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i <= n; ++i) {
    const double t = kTwoPi * i / n;
    pts.push_back(pp.world * (radii.cwiseProduct(std::cos(t) * e1 + std::sin(t) * e2)));
  }
  return pts;
}

Eigen::Vector3d cylinderPoint(const Primitive& p, double phi, double v) {
  const double s = 1 + (p.taper - 1) * v;
  return {p.radii.x() * s * std::cos(phi), p.length * v, p.radii.z() * s * std::sin(phi)};
}

void renderCylinder(int index, const PosedBody& body, const Scene& scene, Emitter& emit) {
  const PosedPrimitive& pp = body.posed[index];
  const Primitive& p = *pp.primitive;
  const RenderOptions& o = emit.options;
  const Eigen::Vector3d d = pp.world.linear().transpose() * scene.towardViewer();
  // Outline generators: A cos(phi) + B sin(phi) = C (normal perpendicular to the view).
  const double k = p.taper - 1;
  const double A = p.length * p.radii.z() * d.x(), B = p.length * p.radii.x() * d.z();
  const double C = p.radii.x() * p.radii.z() * k * d.y();
  const double R = std::hypot(A, B);
  if (R > 1e-12 && std::abs(C) < R) {
    const double phi0 = std::atan2(B, A), delta = std::acos(C / R);
    for (double phi : {phi0 + delta, phi0 - delta}) {
      std::vector<Eigen::Vector3d> line;
      for (int i = 0; i < o.cylinder_nodes; ++i) {
        line.push_back(pp.world * cylinderPoint(p, phi, double(i) / (o.cylinder_nodes - 1)));
      }
      emit.emit(line, p.part, LineType::kSilhouette);
    }
  }
  auto ring = [&](double v) {
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i <= o.ellipse_nodes; ++i) pts.push_back(pp.world * cylinderPoint(p, kTwoPi * i / o.ellipse_nodes, v));
    return pts;
  };
  for (double v : {0.0, 1.0}) {
    const Eigen::Vector3d centre = pp.world * Eigen::Vector3d(0, v * p.length, 0);
    emit.emit(ring(v), p.part, scene.insideAnother(centre, index) ? LineType::kBorder : LineType::kContour);
  }
  // Creases: where the cylinder enters a joint sphere centred on one of its ends.
  const double mean_radius = 0.5 * (p.radii.x() + p.radii.z());
  for (size_t j = 0; j < body.posed.size(); ++j) {
    const Primitive& q = *body.posed[j].primitive;
    if (q.kind != PrimitiveKind::kSphere) continue;
    const Eigen::Vector3d local = pp.world.inverse() * body.posed[j].world.translation();
    if (std::hypot(local.x(), local.z()) > 1e-3) continue;
    const bool at_start = std::abs(local.y()) < 1e-3, at_end = std::abs(local.y() - p.length) < 1e-3;
    if (!at_start && !at_end) continue;
    const double r_end = mean_radius * (at_start ? 1.0 : p.taper);
    if (q.radii.x() <= r_end * 1.02) continue;
    const double h = std::sqrt(q.radii.x() * q.radii.x() - r_end * r_end) / p.length;
    if (h >= 0.45) continue;
    emit.emit(ring(at_start ? h : 1 - h), p.part, LineType::kCrease);
  }
}

}  // namespace

PosedBody::PosedBody(const body::PrimitiveBody& body, const body::Skeleton& skeleton, const body::Pose& pose)
    : primitives(&body), transforms(body::forwardKinematics(skeleton, pose)) {
  posed = body::posePrimitives(body, transforms);
}

RenderedSketch renderSketch(const PosedBody& body, const OrthoCamera& camera, const RenderOptions& options) {
  RenderedSketch out;
  const Scene scene(body, camera);
  Emitter emit{scene, camera, options, out};
  for (int i = 0; i < static_cast<int>(body.posed.size()); ++i) {
    const PosedPrimitive& pp = body.posed[i];
    const Primitive& p = *pp.primitive;
    switch (p.kind) {
      case PrimitiveKind::kTaperedCylinder:
        renderCylinder(i, body, scene, emit);
        break;
      case PrimitiveKind::kSphere:
        emit.emit(ellipsoidOutline(pp, Eigen::Vector3d::Constant(p.radii.x()), scene.towardViewer(),
                                   options.ellipse_nodes),
                  p.part, LineType::kJoint, p.joint);
        break;
      case PrimitiveKind::kEllipsoid: {
        emit.emit(ellipsoidOutline(pp, p.radii, scene.towardViewer(), options.ellipse_nodes + 8), p.part,
                  LineType::kSilhouette);
        if (p.part == body::BodyPart::kHead) {
          std::vector<Eigen::Vector3d> eye, centre;
          const int n = options.ellipse_nodes / 2 + 2;
          for (int k = 0; k < n; ++k) {
            const double t = std::numbers::pi * (0.12 + 0.76 * k / (n - 1));
            eye.push_back(pp.world * Eigen::Vector3d(p.radii.x() * std::cos(t), 0, p.radii.z() * std::sin(t)));
            const double s = std::numbers::pi * (0.15 + 0.75 * k / (n - 1));
            centre.push_back(pp.world * Eigen::Vector3d(0, p.radii.y() * std::cos(s), p.radii.z() * std::sin(s)));
          }
          emit.emit(eye, p.part, LineType::kHeadCross);
          emit.emit(centre, p.part, LineType::kHeadCross);
        }
        break;
      }
    }
  }
  // Joint labels: projected, visible unless a primitive not containing the joint hides it.
  const Eigen::Vector3d pelvis = body.transforms.position[body::kPelvis];
  for (int j = 0; j < body::kJointCount; ++j) {
    const Eigen::Vector3d& p = body.transforms.position[j];
    out.joints_image[j] = camera.project(p);
    out.joints_camera[j] = camera.rotation * (p - pelvis);
    std::vector<int> containing;
    for (int i = 0; i < static_cast<int>(body.posed.size()); ++i) {
      if (body::containsPoint(body.posed[i], p, 1e-4)) containing.push_back(i);
    }
    out.joint_visible[j] = !scene.occluded(p, &containing);
  }
  return out;
}

void renderPartMasks(const PosedBody& body, const OrthoCamera& camera,
                     const Eigen::Affine2d& image_to_mask, int size, std::vector<uint8_t>& out) {
  const Eigen::Affine2d mask_to_image = image_to_mask.inverse();
  const double to_mask_scale = std::sqrt(std::abs(image_to_mask.linear().determinant()));
  out.assign(size_t(size) * size, 0);
  std::vector<float> depth(size_t(size) * size, -1e30f);
  const Eigen::Vector3d toward = camera.towardViewer();
  for (const PosedPrimitive& pp : body.posed) {
    const Eigen::Vector4d b = boundingSphere(pp);
    const Eigen::Vector2d centre = image_to_mask * camera.project(b.head<3>());
    const double r = to_mask_scale * camera.scale * b.w();
    const int x0 = std::max(0, int(std::floor(centre.x() - r))), x1 = std::min(size - 1, int(std::ceil(centre.x() + r)));
    const int y0 = std::max(0, int(std::floor(centre.y() - r))), y1 = std::min(size - 1, int(std::ceil(centre.y() + r)));
    const double centre_depth = (camera.rotation * b.head<3>()).z();
    const uint8_t label = uint8_t(1 + static_cast<int>(pp.primitive->part));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d uv = mask_to_image * Eigen::Vector2d(x + 0.5, y + 0.5);
        const double start_depth = centre_depth + b.w() + 1.0;
        const Eigen::Vector3d origin = camera.unproject(uv, start_depth);
        const auto t = body::intersectRay(pp, origin, -toward, 0.0);
        if (!t) continue;
        const float z = float(start_depth - *t);
        float& zb = depth[size_t(y) * size + x];
        if (z > zb) {
          zb = z;
          out[size_t(y) * size + x] = label;
        }
      }
    }
  }
}

}  // namespace mannequin::synth
