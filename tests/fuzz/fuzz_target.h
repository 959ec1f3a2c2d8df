// What every fuzz target shares. A target is one function,
//
//   extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);
//
// built twice (tests/fuzz/CMakeLists.txt): with libFuzzer's main under
// `make fuzz` (clang), and with replay_main.cpp as a ctest that runs it over
// the seed corpus and every crash found so far (corpus/<target>/ and
// regressions/<target>/), so a fixed crash stays fixed in `make test` and
// under the sanitizers.
//
// A target returns normally for input the library refuses with InputError,
// which is what bad input must get. Anything else escaping (another
// exception, a crash, a failed invariant below) is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string_view>

namespace mannequin::fuzz {

inline std::string_view asText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// A property the library promises that the input broke: print it and abort,
// so libFuzzer saves the input and the replay test fails.
[[noreturn]] inline void broken(const char* what) {
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what);
  std::abort();
}

inline void expect(bool holds, const char* what) {
  if (!holds) broken(what);
}

}  // namespace mannequin::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
