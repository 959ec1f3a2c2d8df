#include "mannequin/core/error.h"

#include <cstdio>
#include <cstdlib>

namespace mannequin {

void failCheck(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: check failed: %s\n", file, line, condition);
  std::abort();
}

}  // namespace mannequin
