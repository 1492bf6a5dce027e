// afford/core/check.h — the always-on check for "cannot happen" conditions
// (docs/ARCHITECTURE.md, "Errors"): unlike assert() it stays in release
// builds. Not for user input — bad files and options return Result/Status.
//
//   AFFORD_CHECK(k < n);
//   AFFORD_CHECK_MSG(ok, "field count changed during the pass");
//
// On failure prints one line to stderr,
//   "afford: internal check failed: k < n (src/x/y.cc:42)"  [": message"]
// and aborts (a bug in afford, never a consequence of input).
#pragma once

namespace afford::internal {
[[noreturn]] void CheckFailed(const char* expression, const char* file, int line, const char* message);
}  // namespace afford::internal

#define AFFORD_CHECK(condition) \
  ((condition) ? void(0) : ::afford::internal::CheckFailed(#condition, __FILE__, __LINE__, nullptr))
#define AFFORD_CHECK_MSG(condition, message) \
  ((condition) ? void(0) : ::afford::internal::CheckFailed(#condition, __FILE__, __LINE__, (message)))
