#pragma once
// An invariant of a fuzz target: when it does not hold, say which and abort, so that
// libFuzzer records the input as a crash and the replay test fails.
#include <cstdio>
#include <cstdlib>
#include <string>

namespace fes::fuzz {

[[noreturn]] inline void fail(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz invariant violated: %s\n%s\n", what, detail.c_str());
  std::abort();
}

inline void check(bool holds, const char* what) {
  if (!holds) fail(what, {});
}

// `detail` (a callable returning the text) runs only when the invariant fails: building
// the text for every check would cost more than the parser does.
template <class Detail>
void check(bool holds, const char* what, Detail&& detail) {
  if (!holds) fail(what, detail());
}

}  // namespace fes::fuzz
