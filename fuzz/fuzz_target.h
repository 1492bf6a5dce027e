// fuzz_target.h — what every afford fuzz target shares (docs/ROBUSTNESS.md).
//
// A target is one file defining LLVMFuzzerTestOneInput(data, size): it hands
// the bytes to one reader and checks the reader's contract — an error with a
// one-line message, or a result whose invariants hold. A broken contract calls
// AFFORD_FUZZ_CHECK, which aborts so that libFuzzer (make fuzz) and the
// sanitizer replay (ctest fuzz_replay_*) both report it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "afford/core/result.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace afford::fuzz {

[[noreturn]] inline void CheckFailed(const char* what, const char* file, int line) {
  std::fprintf(stderr, "%s:%d: fuzz contract broken: %s\n", file, line, what);
  std::abort();
}

#define AFFORD_FUZZ_CHECK(cond) \
  ((cond) ? (void)0 : ::afford::fuzz::CheckFailed(#cond, __FILE__, __LINE__))

inline std::string_view Text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// An error message is one non-empty line.
inline bool OneLine(const std::string& message) {
  return !message.empty() && message.find('\n') == std::string::npos;
}

// Readers that take a path get the bytes through a per-process file.
// Returns the path, or "" when the file cannot be written.
std::string WriteTemp(const std::uint8_t* data, std::size_t size, const char* extension);

// Checks a reader result: ok, or an error of one line.
template <class T>
void CheckResult(const Result<T>& r) {
  if (!r.ok()) AFFORD_FUZZ_CHECK(OneLine(r.message()));
}

}  // namespace afford::fuzz
