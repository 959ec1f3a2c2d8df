// Error policy shared by every module.
//
// A library function that is handed bad input (a malformed file, a value out
// of range, an unknown name) throws InputError with a message a user can act
// on. The CLI prints it and exits non-zero; the server answers 4xx with it.
// Broken invariants inside the library are programming errors and are
// checked with MANNEQUIN_CHECK, which names the file and line.
#pragma once

#include <stdexcept>
#include <string>

namespace mannequin {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] void failCheck(const char* condition, const char* file, int line);

}  // namespace mannequin

#define MANNEQUIN_CHECK(condition) \
  ((condition) ? (void)0 : ::mannequin::failCheck(#condition, __FILE__, __LINE__))
