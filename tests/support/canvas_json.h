// What the web canvas posts to /api/interpret: the strokes' points only, no
// labels, pressure or times. Shared by the tests that speak to the server.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "mannequin/sketch/stroke.h"

namespace mannequin::test_support {

inline nlohmann::json canvasJson(const sketch::Sketch& sketch) {
  nlohmann::json strokes = nlohmann::json::array();
  for (const sketch::Stroke& stroke : sketch.strokes) {
    nlohmann::json points = nlohmann::json::array();
    for (const Eigen::Vector2d& p : stroke.points) points.push_back({p.x(), p.y()});
    strokes.push_back({{"points", points}});
  }
  return {{"width", sketch.width}, {"height", sketch.height}, {"strokes", strokes}};
}

}  // namespace mannequin::test_support
