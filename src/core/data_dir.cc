#include "afford/core/data_dir.h"

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace afford {
namespace {

namespace fs = std::filesystem;

bool IsDir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

// <dir of /proc/self/exe>/../share/afford, or "" when unknown.
fs::path BesideExecutable() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec || exe.empty()) return {};
  return (exe.parent_path() / ".." / "share" / "afford").lexically_normal();
}

}  // namespace

std::string DataDir() {
  if (const char* env = std::getenv("AFFORD_DATA_DIR"); env && *env) return env;
  if (const fs::path p = BesideExecutable(); !p.empty() && IsDir(p)) return p.string();
  if (IsDir(AFFORD_SOURCE_DATA_DIR)) return AFFORD_SOURCE_DATA_DIR;
  return AFFORD_INSTALL_DATA_DIR;
}

}  // namespace afford
