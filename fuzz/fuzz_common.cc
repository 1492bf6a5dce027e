// fuzz_common.cc — helpers shared by the fuzz targets.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "fuzz_target.h"

namespace afford::fuzz {

std::string WriteTemp(const std::uint8_t* data, std::size_t size, const char* extension) {
  std::error_code ec;
  auto dir = std::filesystem::temp_directory_path(ec);
  if (ec) return "";
  const std::string path =
      (dir / ("afford_fuzz_" + std::to_string(::getpid()) + extension)).string();
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  return out ? path : "";
}

}  // namespace afford::fuzz
