#include "mannequin/sketch/stroke.h"

#include <array>
#include <cmath>
#include <string>

#include "mannequin/body/skeleton.h"
#include "mannequin/core/error.h"

namespace mannequin::sketch {

namespace {

constexpr std::array<std::string_view, kLineTypeCount> kLineTypeNames = {
    "silhouette", "contour", "crease", "border", "head_cross", "joint", "unknown"};

bool inRange(double v) {
  return std::isfinite(v) && std::abs(v) <= kMaxCoordinate;
}

}  // namespace

std::string_view lineTypeName(LineType type) {
  return kLineTypeNames.at(static_cast<int>(type));
}

std::optional<LineType> lineTypeFromName(std::string_view name) {
  for (int i = 0; i < kLineTypeCount; ++i) {
    if (kLineTypeNames[i] == name) return static_cast<LineType>(i);
  }
  return std::nullopt;
}

bool Stroke::anyNodeVisible() const {
  for (int i = 0; i < size(); ++i) {
    if (nodeVisible(i)) return true;
  }
  return false;
}

Eigen::AlignedBox2d visibleBoundingBox(const Sketch& sketch) {
  Eigen::AlignedBox2d box;  // empty
  for (const Stroke& stroke : sketch.strokes) {
    for (int i = 0; i < stroke.size(); ++i) {
      if (stroke.nodeVisible(i)) box.extend(stroke.points[i]);
    }
  }
  return box;
}

Eigen::AlignedBox2d boundingBox(const Sketch& sketch) {
  Eigen::AlignedBox2d box;
  for (const Stroke& stroke : sketch.strokes) {
    for (const Eigen::Vector2d& p : stroke.points) box.extend(p);
  }
  return box;
}

void validateSketch(const Sketch& sketch, std::string_view source) {
  const std::string where(source);
  if (!(std::isfinite(sketch.width) && sketch.width > 0 && sketch.width <= kMaxCoordinate) ||
      !(std::isfinite(sketch.height) && sketch.height > 0 && sketch.height <= kMaxCoordinate)) {
    throw InputError(where + ": the canvas must have a positive, finite width and height (got " +
                     std::to_string(sketch.width) + " x " + std::to_string(sketch.height) + ")");
  }
  for (size_t s = 0; s < sketch.strokes.size(); ++s) {
    const Stroke& stroke = sketch.strokes[s];
    const std::string at = where + ": stroke " + std::to_string(s);
    const size_t n = stroke.points.size();
    if (n == 0) throw InputError(at + " has no points");
    for (size_t i = 0; i < n; ++i) {
      if (!inRange(stroke.points[i].x()) || !inRange(stroke.points[i].y())) {
        throw InputError(at + ", point " + std::to_string(i) +
                         ": coordinates must be finite numbers within +-1e9 px");
      }
    }
    auto checkLength = [&](size_t length, const char* what) {
      if (length != 0 && length != n) {
        throw InputError(at + ": " + what + " has " + std::to_string(length) +
                         " values but the stroke has " + std::to_string(n) + " points");
      }
    };
    checkLength(stroke.pressure.size(), "pressure");
    checkLength(stroke.time.size(), "t (time)");
    checkLength(stroke.visible.size(), "visible");
    for (size_t i = 0; i < stroke.pressure.size(); ++i) {
      if (!(stroke.pressure[i] >= 0.0 && stroke.pressure[i] <= 1.0)) {
        throw InputError(at + ", point " + std::to_string(i) + ": pressure must be in [0, 1]");
      }
    }
    for (size_t i = 0; i < stroke.time.size(); ++i) {
      if (!std::isfinite(stroke.time[i])) {
        throw InputError(at + ", point " + std::to_string(i) + ": t must be a finite number");
      }
    }
    if (stroke.joint && (*stroke.joint < 0 || *stroke.joint >= body::kJointCount)) {
      throw InputError(at + ": joint index " + std::to_string(*stroke.joint) +
                       " is out of range 0.." + std::to_string(body::kJointCount - 1));
    }
    if (!(std::isfinite(stroke.width) && stroke.width >= 0 && stroke.width <= kMaxCoordinate)) {
      throw InputError(at + ": width must be a finite number >= 0");
    }
    if (static_cast<int>(stroke.line_type) < 0 ||
        static_cast<int>(stroke.line_type) >= kLineTypeCount) {
      throw InputError(at + ": bad line type");
    }
    if (stroke.part && (static_cast<int>(*stroke.part) < 0 ||
                        static_cast<int>(*stroke.part) >= body::kBodyPartCount)) {
      throw InputError(at + ": bad body part");
    }
  }
}

}  // namespace mannequin::sketch
