#include "afford/core/check.h"

#include <cstdio>
#include <cstdlib>

namespace afford::internal {

void CheckFailed(const char* expression, const char* file, int line, const char* message) {
  std::fprintf(stderr, "afford: internal check failed: %s (%s:%d)%s%s\n", expression, file, line,
               message ? ": " : "", message ? message : "");
  std::fflush(stderr);
  std::abort();
}

}  // namespace afford::internal
