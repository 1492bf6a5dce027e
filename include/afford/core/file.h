// afford/core/file.h — reading a whole file, with afford's one-line errors.
#pragma once

#include <string>
#include <string_view>

#include "afford/core/result.h"

namespace afford {

// The bytes of the file at `path` (binary, no newline conversion).
// Errors (one line, naming the file):
//   "<path>: cannot open <what>"          when `what` is given, e.g. "robot file";
//   "<path>: cannot open (<strerror>)"    when it is empty;
//   "<path>: read error"                  when reading fails after opening.
Result<std::string> ReadFile(const std::string& path, std::string_view what = {});

}  // namespace afford
