// afford/core/version.h — the library's version (CMake project VERSION).
#pragma once

namespace afford {

// "MAJOR.MINOR.PATCH", e.g. "0.2.0"; the installed package's version
// (find_package(afford 0.2)).
const char* Version();

}  // namespace afford
