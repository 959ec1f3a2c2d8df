// Progress lines of long work (training): durations as h:mm:ss. Internal
// to the interpret module.
#pragma once

#include <cstdio>
#include <string>

namespace mannequin::interpret::detail {

inline std::string clock(double seconds) {
  const int s = int(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%d:%02d:%02d", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

}  // namespace mannequin::interpret::detail
