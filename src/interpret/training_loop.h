// What the training loops share: durations as h:mm:ss for progress lines,
// and the cosine learning-rate decay. Internal to the interpret module.
#pragma once

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

namespace mannequin::interpret::detail {

inline std::string clock(double seconds) {
  const int s = int(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%d:%02d:%02d", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

// From `peak` at t = 0 down to `floor` at t = 1, along half a cosine.
inline double cosineDecay(double peak, double floor, double t) {
  return floor + 0.5 * (peak - floor) * (1 + std::cos(std::numbers::pi * t));
}

}  // namespace mannequin::interpret::detail
