// What the training loops share: durations as h:mm:ss for progress lines,
// the cosine learning-rate decay and the check of its fields. Internal to
// the interpret module.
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

// The small trainers' shared rule for their schedule fields (the joint
// lifter's and the pose refiner's), and what a config breaking it is told.
inline bool scheduleIsValid(double learning_rate, double min_learning_rate, int log_every) {
  return learning_rate > 0 && min_learning_rate >= 0 && log_every >= 1;
}
inline constexpr const char* kScheduleRule =
    "learning_rate must be > 0, min_learning_rate >= 0 and log_every >= 1";

}  // namespace mannequin::interpret::detail
