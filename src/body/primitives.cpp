#include "mannequin/body/primitives.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "mannequin/core/error.h"

namespace mannequin::body {
namespace {

constexpr std::array<std::string_view, kBodyPartCount> kPartNames = {
    "head",          "neck",          "upper_torso",   "lower_torso",
    "left_upper_arm", "right_upper_arm", "left_forearm", "right_forearm",
    "left_hand",     "right_hand",    "left_thigh",    "right_thigh",
    "left_shin",     "right_shin",    "left_foot",     "right_foot"};

// A frame whose +y axis points along `axis` and whose +x axis is as close
// as possible to `x_hint` (both world/bone-frame directions).
Eigen::Matrix3d frameAlong(const Eigen::Vector3d& axis, const Eigen::Vector3d& x_hint) {
  const Eigen::Vector3d y = axis.normalized();
  Eigen::Vector3d x = x_hint - x_hint.dot(y) * y;
  if (x.norm() < 1e-9) x = y.unitOrthogonal();
  x.normalize();
  Eigen::Matrix3d m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = x.cross(y);
  return m;
}

class Builder {
 public:
  Builder(const BodyShape& shape) : rest_(restJointPositions(shape)), H_(shape.stature) {}

  // A tapered cylinder from `from` to `to` (rest world), bone `bone`;
  // bottom semi-axes rx (along x_hint) and rz, top = bottom * taper.
  void cylinder(BodyPart part, int bone, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                double rx, double rz, double taper, const Eigen::Vector3d& x_hint) {
    Primitive p;
    p.kind = PrimitiveKind::kTaperedCylinder;
    p.part = part;
    p.bone = bone;
    p.local.linear() = frameAlong(to - from, x_hint);
    p.local.translation() = from - rest_[bone];
    p.radii = Eigen::Vector3d(rx, 0.0, rz);
    p.length = (to - from).norm();
    p.taper = taper;
    out_.primitives.push_back(p);
  }

  void ellipsoid(BodyPart part, int bone, const Eigen::Vector3d& centre, const Eigen::Matrix3d& axes,
                 const Eigen::Vector3d& radii) {
    Primitive p;
    p.kind = PrimitiveKind::kEllipsoid;
    p.part = part;
    p.bone = bone;
    p.local.linear() = axes;
    p.local.translation() = centre - rest_[bone];
    p.radii = radii;
    out_.primitives.push_back(p);
  }

  void jointSphere(BodyPart part, int joint, double radius) {
    Primitive p;
    p.kind = PrimitiveKind::kSphere;
    p.part = part;
    p.bone = joint;
    p.joint = joint;
    p.radii = Eigen::Vector3d::Constant(radius);
    out_.primitives.push_back(p);
  }

  const Eigen::Vector3d& rest(int j) const { return rest_[j]; }
  double H() const { return H_; }
  PrimitiveBody take() { return std::move(out_); }

 private:
  JointPositions rest_;
  double H_;
  PrimitiveBody out_;
};

// Unit-sphere / unit-cone helpers in the primitive frame.
std::optional<double> smallestRoot(double a, double b, double c, double t_min,
                                   const auto& accept) {
  std::optional<double> best;
  auto consider = [&](double t) {
    if (t > t_min && accept(t) && (!best || t < *best)) best = t;
  };
  if (std::abs(a) < 1e-14) {
    if (std::abs(b) > 1e-14) consider(-c / b);
    return best;
  }
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return best;
  const double s = std::sqrt(disc);
  const double q = -0.5 * (b + std::copysign(s, b));
  if (std::abs(q) > 1e-300) {
    consider(q / a);
    consider(c / q);
  } else {
    consider(-b / (2 * a));
  }
  return best;
}

// Parametric surface point of a primitive (primitive frame), (u, v) in [0,1]^2.
// The tapered cylinder uses three charts: lateral, bottom cap, top cap.
Eigen::Vector3d surfacePoint(const Primitive& p, int chart, double u, double v) {
  const double phi = 2 * std::numbers::pi * u;
  switch (p.kind) {
    case PrimitiveKind::kSphere:
    case PrimitiveKind::kEllipsoid: {
      const double theta = std::numbers::pi * v;
      const Eigen::Vector3d r = p.kind == PrimitiveKind::kSphere
                                    ? Eigen::Vector3d::Constant(p.radii.x())
                                    : p.radii;
      return {r.x() * std::sin(theta) * std::cos(phi), r.y() * std::cos(theta),
              r.z() * std::sin(theta) * std::sin(phi)};
    }
    case PrimitiveKind::kTaperedCylinder: {
      if (chart == 0) {
        const double s = 1 + (p.taper - 1) * v;
        return {p.radii.x() * s * std::cos(phi), p.length * v, p.radii.z() * s * std::sin(phi)};
      }
      const double s = (chart == 1 ? 1.0 : p.taper) * v;  // v = radial fraction
      return {p.radii.x() * s * std::cos(phi), chart == 1 ? 0.0 : p.length,
              p.radii.z() * s * std::sin(phi)};
    }
  }
  return Eigen::Vector3d::Zero();
}

double areaElement(const Primitive& p, int chart, double u, double v) {
  constexpr double h = 1e-5;
  const double u0 = std::clamp(u, h, 1 - h), v0 = std::clamp(v, h, 1 - h);
  const Eigen::Vector3d du = (surfacePoint(p, chart, u0 + h, v0) - surfacePoint(p, chart, u0 - h, v0)) / (2 * h);
  const Eigen::Vector3d dv = (surfacePoint(p, chart, u0, v0 + h) - surfacePoint(p, chart, u0, v0 - h)) / (2 * h);
  return du.cross(dv).norm();
}

int chartCount(const Primitive& p) { return p.kind == PrimitiveKind::kTaperedCylinder ? 3 : 1; }

// Area of one chart by midpoint quadrature (accurate to well under 1%).
double chartArea(const Primitive& p, int chart) {
  constexpr int n = 48;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < n; ++k) sum += areaElement(p, chart, (i + 0.5) / n, (k + 0.5) / n);
  }
  return sum / (n * n);
}

double maxAreaElement(const Primitive& p, int chart) {
  constexpr int n = 24;
  double m = 0;
  for (int i = 0; i <= n; ++i) {
    for (int k = 0; k <= n; ++k) m = std::max(m, areaElement(p, chart, double(i) / n, double(k) / n));
  }
  return 1.05 * m;
}

}  // namespace

std::string_view bodyPartName(BodyPart part) { return kPartNames.at(static_cast<int>(part)); }

std::optional<BodyPart> bodyPartFromName(std::string_view name) {
  for (int i = 0; i < kBodyPartCount; ++i) {
    if (kPartNames[i] == name) return static_cast<BodyPart>(i);
  }
  return std::nullopt;
}

BodyPart mirroredBodyPart(BodyPart part) {
  const std::string_view name = bodyPartName(part);
  if (name.starts_with("left_")) return *bodyPartFromName("right_" + std::string(name.substr(5)));
  if (name.starts_with("right_")) return *bodyPartFromName("left_" + std::string(name.substr(6)));
  return part;
}

PrimitiveBody buildPrimitiveBody(const BodyShape& shape, const PrimitiveOptions& options) {
  Builder b(shape);
  const double H = shape.stature, g = shape.girth, hs = shape.head_size;
  const double sw = shape.shoulder_width, hw = shape.hip_width;
  const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                        Z = Eigen::Vector3d::UnitZ();
  auto up = [&](int joint, double dy) { return Eigen::Vector3d(b.rest(joint) + dy * H * Y); };

  // Head and neck.
  b.ellipsoid(BodyPart::kHead, kHead, b.rest(kHead) + H * Eigen::Vector3d(0, 0.055 * hs, 0.010 * hs),
              Eigen::Matrix3d::Identity(), H * hs * Eigen::Vector3d(0.046, 0.068, 0.056));
  b.cylinder(BodyPart::kNeck, kNeck, up(kNeck, -0.012), up(kHead, 0.010), 0.0335 * H * g,
             0.0335 * H * g, 0.92, X);

  // Torso: lower (hips to waist), an abdomen piece at the waist, upper (waist to shoulders).
  const Eigen::Vector3d hip_level = up(kPelvis, -0.080);
  const Eigen::Vector3d neck_level = up(kNeck, -0.008);
  if (options.two_piece_torso) {
    b.cylinder(BodyPart::kLowerTorso, kPelvis, hip_level, up(kSpine1, 0.015), 0.098 * H * hw * g,
               0.066 * H * g * std::sqrt(hw), 0.88 / hw, X);
    b.ellipsoid(BodyPart::kLowerTorso, kSpine1, up(kSpine1, 0.040), Eigen::Matrix3d::Identity(),
                H * g * Eigen::Vector3d(0.074, 0.046, 0.054));
    b.cylinder(BodyPart::kUpperTorso, kSpine3, up(kSpine2, -0.005), neck_level, 0.078 * H * g,
               0.058 * H * g, 1.15 * sw, X);
  } else {
    b.cylinder(BodyPart::kUpperTorso, kSpine2, hip_level, neck_level, 0.098 * H * hw * g,
               0.066 * H * g, 0.92 * sw / hw, X);
  }

  for (int side : {+1, -1}) {
    const bool left = side > 0;
    auto J = [&](Joint l, Joint r) { return left ? l : r; };
    auto P = [&](BodyPart l, BodyPart r) { return left ? l : r; };
    const int shoulder = J(kLeftShoulder, kRightShoulder), elbow = J(kLeftElbow, kRightElbow);
    const int wrist = J(kLeftWrist, kRightWrist), hand = J(kLeftHand, kRightHand);
    const int hip = J(kLeftHip, kRightHip), knee = J(kLeftKnee, kRightKnee);
    const int ankle = J(kLeftAnkle, kRightAnkle), foot = J(kLeftFoot, kRightFoot);
    const BodyPart upper_arm = P(BodyPart::kLeftUpperArm, BodyPart::kRightUpperArm);
    const BodyPart forearm = P(BodyPart::kLeftForearm, BodyPart::kRightForearm);
    const BodyPart hand_part = P(BodyPart::kLeftHand, BodyPart::kRightHand);
    const BodyPart thigh = P(BodyPart::kLeftThigh, BodyPart::kRightThigh);
    const BodyPart shin = P(BodyPart::kLeftShin, BodyPart::kRightShin);
    const BodyPart foot_part = P(BodyPart::kLeftFoot, BodyPart::kRightFoot);

    // Arms: the cylinders' x axis points forward (+Z) so palms lie in x.
    b.cylinder(upper_arm, shoulder, b.rest(shoulder), b.rest(elbow), 0.0285 * H * g, 0.0285 * H * g,
               0.84, Z);
    b.cylinder(forearm, elbow, b.rest(elbow), b.rest(wrist), 0.0257 * H * g, 0.0257 * H * g, 0.64, Z);
    const double la = shape.arm_length;
    const Eigen::Vector3d along = side * X;
    b.ellipsoid(hand_part, wrist, b.rest(wrist) + along * (0.026 * H * la),
                Eigen::Matrix3d::Identity(), H * Eigen::Vector3d(0.030 * la, 0.012 * g, 0.024 * g));
    b.ellipsoid(hand_part, hand, b.rest(hand) + along * (0.026 * H * la),
                Eigen::Matrix3d::Identity(), H * Eigen::Vector3d(0.032 * la, 0.010 * g, 0.022 * g));

    // Legs.
    b.cylinder(thigh, hip, b.rest(hip), b.rest(knee), 0.053 * H * g, 0.053 * H * g, 0.64, X);
    b.cylinder(shin, knee, b.rest(knee), b.rest(ankle), 0.034 * H * g, 0.034 * H * g, 0.61, X);
    const Eigen::Vector3d heel = b.rest(ankle) + H * Eigen::Vector3d(0, -0.024, -0.035);
    const Eigen::Vector3d ball(b.rest(foot).x(), heel.y(), b.rest(foot).z());
    b.cylinder(foot_part, ankle, heel, ball, 0.022 * H * g, 0.015 * H, 1.15, X);
    b.ellipsoid(foot_part, foot, b.rest(foot) + H * Eigen::Vector3d(0, 0.005, 0.022),
                Eigen::Matrix3d::Identity(), H * Eigen::Vector3d(0.025 * g, 0.011, 0.030));

    if (options.joint_spheres) {
      b.jointSphere(upper_arm, shoulder, 0.031 * H * g);
      b.jointSphere(forearm, elbow, 0.025 * H * g);
      b.jointSphere(hand_part, wrist, 0.0175 * H * g);
      b.jointSphere(thigh, hip, 0.050 * H * g);
      b.jointSphere(shin, knee, 0.035 * H * g);
      b.jointSphere(foot_part, ankle, 0.022 * H * g);
    }
  }
  return b.take();
}

std::vector<PosedPrimitive> posePrimitives(const PrimitiveBody& body,
                                           const JointTransforms& transforms) {
  std::vector<PosedPrimitive> out;
  out.reserve(body.primitives.size());
  for (const Primitive& p : body.primitives) {
    Eigen::Isometry3d bone = Eigen::Isometry3d::Identity();
    bone.linear() = transforms.rotation[p.bone].toRotationMatrix();
    bone.translation() = transforms.position[p.bone];
    out.push_back({&p, bone * p.local});
  }
  return out;
}

std::optional<double> intersectRay(const PosedPrimitive& posed, const Eigen::Vector3d& origin,
                                   const Eigen::Vector3d& direction, double t_min) {
  const Primitive& p = *posed.primitive;
  const Eigen::Isometry3d inv = posed.world.inverse();
  Eigen::Vector3d o = inv * origin;
  Eigen::Vector3d d = inv.linear() * direction;
  switch (p.kind) {
    case PrimitiveKind::kSphere:
    case PrimitiveKind::kEllipsoid: {
      const Eigen::Vector3d r =
          p.kind == PrimitiveKind::kSphere ? Eigen::Vector3d::Constant(p.radii.x()) : p.radii;
      o = o.cwiseQuotient(r);
      d = d.cwiseQuotient(r);
      return smallestRoot(d.squaredNorm(), 2 * o.dot(d), o.squaredNorm() - 1, t_min,
                          [](double) { return true; });
    }
    case PrimitiveKind::kTaperedCylinder: {
      // Scale x and z so the bottom section is the unit circle: x^2 + z^2 = (1 + k y)^2.
      o.x() /= p.radii.x(), o.z() /= p.radii.z();
      d.x() /= p.radii.x(), d.z() /= p.radii.z();
      const double k = (p.taper - 1) / p.length;
      const double base = 1 + k * o.y();
      auto y_at = [&](double t) { return o.y() + t * d.y(); };
      std::optional<double> best = smallestRoot(
          d.x() * d.x() + d.z() * d.z() - k * k * d.y() * d.y(),
          2 * (o.x() * d.x() + o.z() * d.z() - k * d.y() * base),
          o.x() * o.x() + o.z() * o.z() - base * base, t_min, [&](double t) {
            const double y = y_at(t);
            return y >= 0 && y <= p.length;
          });
      if (std::abs(d.y()) > 1e-14) {
        for (const auto& [y_cap, r_cap] : {std::pair{0.0, 1.0}, std::pair{p.length, p.taper}}) {
          const double t = (y_cap - o.y()) / d.y();
          if (t <= t_min || (best && t >= *best)) continue;
          const double x = o.x() + t * d.x(), z = o.z() + t * d.z();
          if (x * x + z * z <= r_cap * r_cap) best = t;
        }
      }
      return best;
    }
  }
  return std::nullopt;
}

std::optional<RayHit> intersectRay(const std::vector<PosedPrimitive>& primitives,
                                   const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                   double t_min) {
  std::optional<RayHit> best;
  for (int i = 0; i < static_cast<int>(primitives.size()); ++i) {
    const auto t = intersectRay(primitives[i], origin, direction, t_min);
    if (t && (!best || *t < best->t)) best = RayHit{*t, i};
  }
  return best;
}

bool containsPoint(const PosedPrimitive& posed, const Eigen::Vector3d& point, double margin) {
  const Primitive& p = *posed.primitive;
  const Eigen::Vector3d x = posed.world.inverse() * point;
  switch (p.kind) {
    case PrimitiveKind::kSphere: return x.norm() <= p.radii.x() + margin;
    case PrimitiveKind::kEllipsoid:
      return x.cwiseQuotient(p.radii + Eigen::Vector3d::Constant(margin)).squaredNorm() <= 1.0;
    case PrimitiveKind::kTaperedCylinder: {
      if (x.y() < -margin || x.y() > p.length + margin) return false;
      const double s = 1 + (p.taper - 1) * std::clamp(x.y() / p.length, 0.0, 1.0);
      const double rx = p.radii.x() * s + margin, rz = p.radii.z() * s + margin;
      return (x.x() / rx) * (x.x() / rx) + (x.z() / rz) * (x.z() / rz) <= 1.0;
    }
  }
  return false;
}

double lowestPoint(const std::vector<PosedPrimitive>& primitives) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const PosedPrimitive& pp : primitives) {
    const Primitive& p = *pp.primitive;
    // Support function in -y: the primitive frame's axes as seen along world y.
    const Eigen::Vector3d up = pp.world.linear().row(1).transpose();  // world y of each local axis
    switch (p.kind) {
      case PrimitiveKind::kSphere:
        lowest = std::min(lowest, pp.world.translation().y() - p.radii.x());
        break;
      case PrimitiveKind::kEllipsoid:
        lowest = std::min(lowest, pp.world.translation().y() - up.cwiseProduct(p.radii).norm());
        break;
      case PrimitiveKind::kTaperedCylinder:
        for (double v : {0.0, 1.0}) {
          const double s = 1 + (p.taper - 1) * v;
          const double centre = (pp.world * Eigen::Vector3d(0, v * p.length, 0)).y();
          lowest = std::min(lowest, centre - s * std::hypot(p.radii.x() * up.x(), p.radii.z() * up.z()));
        }
        break;
    }
  }
  return lowest;
}

double surfaceArea(const Primitive& p) {
  double area = 0;
  for (int c = 0; c < chartCount(p); ++c) area += chartArea(p, c);
  return area;
}

SurfaceSampler::SurfaceSampler(const PrimitiveBody& body) {
  for (int i = 0; i < static_cast<int>(body.primitives.size()); ++i) {
    const Primitive& p = body.primitives[i];
    for (int c = 0; c < chartCount(p); ++c) {
      charts_.push_back({i, c, chartArea(p, c), maxAreaElement(p, c)});
      areas_.push_back(charts_.back().area);
    }
  }
}

Eigen::MatrixX3d SurfaceSampler::sample(const std::vector<PosedPrimitive>& posed, int count,
                                        std::mt19937_64& rng) const {
  MANNEQUIN_CHECK(count >= 0);
  Eigen::MatrixX3d out = Eigen::MatrixX3d::Zero(count, 3);
  if (charts_.empty()) return out;
  std::discrete_distribution<int> pick(areas_.begin(), areas_.end());
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < count; ++i) {
    const Chart& ch = charts_[pick(rng)];
    MANNEQUIN_CHECK(ch.primitive < static_cast<int>(posed.size()));
    const PosedPrimitive& pp = posed[ch.primitive];
    // Rejection on the chart's area element makes the density uniform by area.
    for (;;) {
      const double u = unit(rng), v = unit(rng);
      if (unit(rng) * ch.max_element <= areaElement(*pp.primitive, ch.chart, u, v)) {
        out.row(i) = (pp.world * surfacePoint(*pp.primitive, ch.chart, u, v)).transpose();
        break;
      }
    }
  }
  return out;
}

Eigen::MatrixX3d sampleSurface(const PrimitiveBody& body, const std::vector<PosedPrimitive>& posed,
                               int count, std::mt19937_64& rng) {
  return SurfaceSampler(body).sample(posed, count, rng);
}

}  // namespace mannequin::body
