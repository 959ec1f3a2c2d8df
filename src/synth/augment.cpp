#include "mannequin/synth/augment.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mannequin/core/error.h"

namespace mannequin::synth {
namespace {

using body::BodyPart;
using sketch::Stroke;
constexpr double kDeg = std::numbers::pi / 180.0;

struct Random {
  std::mt19937_64& rng;
  std::normal_distribution<double> normal{0.0, 1.0};
  std::uniform_real_distribution<double> unit{0.0, 1.0};
  double n() { return normal(rng); }
  double u() { return unit(rng); }
  bool chance(double p) { return u() < p; }
};

bool isClosed(const Stroke& s) {
  return s.size() > 3 && (s.points.front() - s.points.back()).norm() < 1e-6;
}

// Limb segments whose drawn length is distorted, proximal first: the
// segment's own part stretches along its axis, everything distal moves.
struct Segment {
  BodyPart part;
  int proximal, distal;
  std::vector<BodyPart> distal_parts;
  std::vector<int> distal_joints;
};

const std::vector<Segment>& limbSegments() {
  using namespace body;
  static const std::vector<Segment> segments = {
      {BodyPart::kLeftUpperArm, kLeftShoulder, kLeftElbow, {BodyPart::kLeftForearm, BodyPart::kLeftHand}, {kLeftElbow, kLeftWrist, kLeftHand}},
      {BodyPart::kLeftForearm, kLeftElbow, kLeftWrist, {BodyPart::kLeftHand}, {kLeftWrist, kLeftHand}},
      {BodyPart::kRightUpperArm, kRightShoulder, kRightElbow, {BodyPart::kRightForearm, BodyPart::kRightHand}, {kRightElbow, kRightWrist, kRightHand}},
      {BodyPart::kRightForearm, kRightElbow, kRightWrist, {BodyPart::kRightHand}, {kRightWrist, kRightHand}},
      {BodyPart::kLeftThigh, kLeftHip, kLeftKnee, {BodyPart::kLeftShin, BodyPart::kLeftFoot}, {kLeftKnee, kLeftAnkle, kLeftFoot}},
      {BodyPart::kLeftShin, kLeftKnee, kLeftAnkle, {BodyPart::kLeftFoot}, {kLeftAnkle, kLeftFoot}},
      {BodyPart::kRightThigh, kRightHip, kRightKnee, {BodyPart::kRightShin, BodyPart::kRightFoot}, {kRightKnee, kRightAnkle, kRightFoot}},
      {BodyPart::kRightShin, kRightKnee, kRightAnkle, {BodyPart::kRightFoot}, {kRightAnkle, kRightFoot}},
  };
  return segments;
}

class Augmenter {
 public:
  Augmenter(const RenderedSketch& clean, const AugmentOptions& o, std::mt19937_64& rng)
      : o_(o), r_{rng} {
    out_.rendered = clean;
    const Eigen::AlignedBox2d box = sketch::boundingBox(clean.sketch);
    figure_ = box.isEmpty() ? 1.0 : std::max(1.0, box.sizes().maxCoeff());
    centre_ = box.isEmpty() ? Eigen::Vector2d::Zero() : Eigen::Vector2d(box.center());
  }

  AugmentedSketch run() {
    const double k = o_.severity;
    if (k > 0) {
      if (!o_.part_aware) {
        syndraw(k);
      } else {
        distortLimbs(k);
        distortHead(k);
        translateParts(k);
        hide(k);
        styleStrokes(k);
      }
      rotate(k);
    }
    dropInvisible();
    return out_;
  }

 private:
  std::vector<Stroke>& strokes() { return out_.rendered.sketch.strokes; }
  std::vector<double>& occlusion() { return out_.rendered.occlusion; }

  // Keeps the strokes for which keep(stroke, o_s) is true (it may edit the
  // stroke), with their occlusion ratings still aligned; called in order.
  template <typename Keep>
  void keepStrokes(Keep&& keep) {
    std::vector<Stroke> kept;
    std::vector<double> kept_occlusion;
    for (size_t i = 0; i < strokes().size(); ++i) {
      if (!keep(strokes()[i], occlusion()[i])) continue;
      kept.push_back(std::move(strokes()[i]));
      kept_occlusion.push_back(occlusion()[i]);
    }
    strokes() = std::move(kept);
    occlusion() = std::move(kept_occlusion);
  }

  template <typename F>
  void forPart(BodyPart part, F&& f) {
    for (Stroke& s : strokes()) {
      if (s.part == part) {
        for (Eigen::Vector2d& p : s.points) f(p);
      }
    }
  }

  void distortLimbs(double k) {
    auto& joints = out_.rendered.joints_image;
    for (const Segment& seg : limbSegments()) {
      const double f = std::clamp(1.0 + k * o_.limb_length_sigma * r_.n(), 0.7, 1.4);
      const Eigen::Vector2d axis = joints[seg.distal] - joints[seg.proximal];
      const double length = axis.norm();
      if (length < 0.02 * figure_) continue;  // strongly foreshortened: no visible length to change
      const Eigen::Vector2d dir = axis / length, origin = joints[seg.proximal];
      forPart(seg.part, [&](Eigen::Vector2d& p) { p += (f - 1) * (p - origin).dot(dir) * dir; });
      const Eigen::Vector2d shift = (f - 1) * axis;
      for (BodyPart part : seg.distal_parts) forPart(part, [&](Eigen::Vector2d& p) { p += shift; });
      for (int j : seg.distal_joints) joints[j] += shift;
    }
  }

  void distortHead(double k) {
    const double f = std::clamp(std::exp(k * o_.head_size_sigma * r_.n()), 0.7, 1.5);
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    int n = 0;
    forPart(BodyPart::kHead, [&](Eigen::Vector2d& p) { centre += p, ++n; });
    if (n == 0) return;
    centre /= n;
    forPart(BodyPart::kHead, [&](Eigen::Vector2d& p) { p = centre + f * (p - centre); });
  }

  void translateParts(double k) {
    for (int i = 0; i < body::kBodyPartCount; ++i) {
      const double angle = 2 * std::numbers::pi * r_.u();
      const Eigen::Vector2d dir(std::cos(angle), std::sin(angle));
      const Eigen::Vector2d t = k * figure_ *
                                (o_.part_translate_mean * dir +
                                 o_.part_translate_sigma * Eigen::Vector2d(r_.n(), r_.n()));
      forPart(BodyPart(i), [&](Eigen::Vector2d& p) { p += t; });
    }
  }

  void hide(double k) {
    bool part_hidden[body::kBodyPartCount];
    for (bool& h : part_hidden) h = r_.chance(k * o_.hide_part_probability);
    keepStrokes([&](const Stroke& s, double os) {
      bool hidden = s.part && part_hidden[static_cast<int>(*s.part)];
      hidden |= r_.chance(k * o_.hide_stroke_probability);
      if (s.line_type == sketch::LineType::kJoint) hidden |= r_.chance(k * o_.hide_joint_probability);
      hidden |= r_.chance(std::min(1.0, k * o_.hide_occluded_probability * std::pow(os, o_.occluded_gamma)));
      out_.hidden_strokes += hidden;
      return !hidden;
    });
  }

  void jitter(Stroke& s, double sigma) {
    if (sigma <= 0) return;
    std::vector<Eigen::Vector2d> noise(s.points.size());
    for (auto& v : noise) v = sigma * Eigen::Vector2d(r_.n(), r_.n());
    for (size_t i = 0; i < s.points.size(); ++i) {
      // 1-2-1 smoothing keeps the line a line rather than a zig-zag.
      const Eigen::Vector2d a = noise[i == 0 ? 0 : i - 1], b = noise[std::min(i + 1, noise.size() - 1)];
      s.points[i] += (a + 2 * noise[i] + b) / 4 * 1.6;
    }
  }

  void wobble(Stroke& s, double amplitude) {
    if (amplitude <= 0 || s.size() < 3) return;
    const double a = amplitude * r_.n(), cycles = 1 + 2 * r_.u(), phase = 2 * std::numbers::pi * r_.u();
    double arc = 0;
    std::vector<Eigen::Vector2d> moved = s.points;
    for (int i = 0; i < s.size(); ++i) {
      if (i > 0) arc += (s.points[i] - s.points[i - 1]).norm();
      const Eigen::Vector2d t = s.points[std::min(i + 1, s.size() - 1)] - s.points[std::max(i - 1, 0)];
      if (t.norm() < 1e-9) continue;
      const Eigen::Vector2d normal(-t.y() / t.norm(), t.x() / t.norm());
      moved[i] += a * std::sin(2 * std::numbers::pi * cycles * arc / figure_ + phase) * normal;
    }
    s.points = std::move(moved);
  }

  void extend(Stroke& s, bool at_end, double length) {
    const int n = s.size();
    const Eigen::Vector2d tip = at_end ? s.points[n - 1] : s.points[0];
    const Eigen::Vector2d prev = at_end ? s.points[n - 2] : s.points[1];
    const Eigen::Vector2d dir = tip - prev;
    if (dir.norm() < 1e-9) return;
    const Eigen::Vector2d added = tip + length * dir.normalized();
    const bool vis = s.visible.empty() || (at_end ? s.visible.back() : s.visible.front());
    if (at_end) {
      s.points.push_back(added);
      if (!s.visible.empty()) s.visible.push_back(vis);
    } else {
      s.points.insert(s.points.begin(), added);
      if (!s.visible.empty()) s.visible.insert(s.visible.begin(), vis);
    }
  }

  void styleStrokes(double k) {
    std::vector<Stroke> out;
    std::vector<double> out_occlusion;
    const double width_factor = std::exp(k * o_.line_width_sigma * r_.n());
    for (size_t i = 0; i < strokes().size(); ++i) {
      Stroke s = strokes()[i];
      s.width *= width_factor;
      if (isClosed(s)) {
        const int n = s.size() - 1;  // distinct nodes around the loop
        if (r_.chance(k * o_.ellipse_overdraw_probability)) {
          const int extra = std::max(1, int(n * (0.1 + 0.3 * r_.u())));
          for (int e = 1; e <= extra; ++e) {
            s.points.push_back(s.points[e % n]);
            if (!s.visible.empty()) s.visible.push_back(s.visible[e % n]);
          }
        } else if (r_.chance(k * o_.ellipse_unclosed_probability)) {
          const int drop = std::max(1, int(n * (0.05 + 0.2 * r_.u())));
          s.points.resize(s.points.size() - drop);
          if (!s.visible.empty()) s.visible.resize(s.points.size());
        }
      } else if (r_.chance(k * o_.overshoot_probability)) {
        const double len = k * o_.overshoot_length * figure_ * (0.3 + 0.7 * r_.u());
        extend(s, r_.chance(0.5), len);
      }
      wobble(s, k * o_.wobble_amplitude * figure_);
      jitter(s, k * o_.jitter_sigma * figure_);
      if (s.size() >= 6 && r_.chance(k * o_.break_probability)) {
        const int cut = 2 + int(r_.u() * (s.size() - 4));
        Stroke tail = s;
        tail.points.erase(tail.points.begin(), tail.points.begin() + cut + 1);
        if (!tail.visible.empty()) tail.visible.erase(tail.visible.begin(), tail.visible.begin() + cut + 1);
        s.points.resize(cut);
        if (!s.visible.empty()) s.visible.resize(cut);
        if (tail.size() >= 2) {
          out.push_back(std::move(tail));
          out_occlusion.push_back(occlusion()[i]);
        }
      }
      if (s.size() >= 2) {
        out.push_back(std::move(s));
        out_occlusion.push_back(occlusion()[i]);
      }
    }
    strokes() = std::move(out);
    occlusion() = std::move(out_occlusion);
  }

  void syndraw(double k) {
    keepStrokes([&](Stroke& s, double) {
      if (r_.chance(k * o_.syndraw_delete_probability)) {
        ++out_.hidden_strokes;
        return false;
      }
      const Eigen::Vector2d offset = k * o_.syndraw_offset_sigma * figure_ * Eigen::Vector2d(r_.n(), r_.n());
      for (Eigen::Vector2d& p : s.points) p += offset;
      jitter(s, k * o_.syndraw_jitter_sigma * figure_);
      return true;
    });
  }

  void rotate(double k) {
    const double deg = k * o_.rotation_sigma_deg * r_.n();
    if (deg == 0) return;
    // Counter-clockwise on screen; with y down that is a negative angle in (u, v).
    const Eigen::Rotation2Dd rot(-deg * kDeg);
    auto apply = [&](Eigen::Vector2d& p) { p = centre_ + rot * (p - centre_); };
    for (Stroke& s : strokes()) {
      for (Eigen::Vector2d& p : s.points) apply(p);
    }
    for (Eigen::Vector2d& j : out_.rendered.joints_image) apply(j);
    out_.rotation_deg = deg;
    out_.rotation_centre = centre_;
  }

  void dropInvisible() {
    keepStrokes([](const Stroke& s, double) { return s.anyNodeVisible(); });
  }

  const AugmentOptions& o_;
  Random r_;
  AugmentedSketch out_;
  double figure_ = 1.0;
  Eigen::Vector2d centre_;
};

}  // namespace

AugmentOptions AugmentOptions::preset_named(const std::string& name) {
  AugmentOptions o;
  o.preset = name;
  if (name == "default") return o;
  if (name == "light") {
    o.severity = 0.9;
  } else if (name == "heavy") {
    o.severity = 1.1;
  } else if (name == "none") {
    o.severity = 0.0;
  } else if (name == "syndraw") {
    o.part_aware = false;
    o.rotation_sigma_deg = 0.0;
  } else {
    throw InputError("unknown augmentation \"" + name + "\" (use none, syndraw, light, default or heavy)");
  }
  return o;
}

bool AugmentOptions::isValid(std::string* why) const {
  const double values[] = {severity, part_translate_sigma, jitter_sigma, hide_part_probability,
                           hide_stroke_probability, hide_joint_probability, hide_occluded_probability,
                           occluded_gamma, limb_length_sigma, head_size_sigma, overshoot_probability,
                           overshoot_length, wobble_amplitude, ellipse_overdraw_probability,
                           ellipse_unclosed_probability, break_probability, line_width_sigma,
                           rotation_sigma_deg, syndraw_delete_probability, syndraw_offset_sigma,
                           syndraw_jitter_sigma};
  for (double v : values) {
    if (!(v >= 0) || !std::isfinite(v)) {
      if (why) *why = "augmentation: every magnitude and probability must be a finite number >= 0";
      return false;
    }
  }
  if (severity > 3) {
    if (why) *why = "augmentation: severity must be in [0, 3]";
    return false;
  }
  return true;
}

nlohmann::json AugmentOptions::toJson() const {
  return {{"preset", preset},
          {"severity", severity},
          {"part_aware", part_aware},
          {"part_translate_sigma", part_translate_sigma},
          {"jitter_sigma", jitter_sigma},
          {"hide_part_probability", hide_part_probability},
          {"hide_stroke_probability", hide_stroke_probability},
          {"hide_joint_probability", hide_joint_probability},
          {"hide_occluded_probability", hide_occluded_probability},
          {"limb_length_sigma", limb_length_sigma},
          {"head_size_sigma", head_size_sigma},
          {"rotation_sigma_deg", rotation_sigma_deg}};
}

AugmentedSketch augmentSketch(const RenderedSketch& clean, const AugmentOptions& options,
                              std::mt19937_64& rng) {
  std::string why;
  if (!options.isValid(&why)) throw InputError(why);
  return Augmenter(clean, options, rng).run();
}

}  // namespace mannequin::synth
