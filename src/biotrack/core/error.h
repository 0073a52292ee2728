#pragma once
// The three error tiers:
//  - a broken internal invariant: BIOTRACK_CHECK aborts with a message (a bug in biotrack);
//  - bad user input: InputError, whose message names the file, key or column, the line where
//    known, what was expected and what was found (exit code 1);
//  - numerical outcomes (a loop that diverged, an optimizer out of budget) are returned in result
//    structs; NumericalError is only for a numerical library failing outright (exit code 3).

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace biotrack {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

[[noreturn]] inline void CheckFailed(const char* cond, const char* file, int line) {
  std::fprintf(stderr, "biotrack internal error: %s failed at %s:%d\n", cond, file, line);
  std::abort();
}

}  // namespace biotrack

#define BIOTRACK_CHECK(cond) \
  ((cond) ? static_cast<void>(0) : ::biotrack::CheckFailed(#cond, __FILE__, __LINE__))
