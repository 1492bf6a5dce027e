#include "afford/core/file.h"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace afford {

Result<std::string> ReadFile(const std::string& path, std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (what.empty()) return Fail(path, ": cannot open (", std::strerror(errno), ")");
    return Fail(path, ": cannot open ", what);
  }
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Fail(path, ": read error");
  return ss.str();
}

}  // namespace afford
