// Multi-view captures and their files: PCD frames, labels.json, views.json,
// PNG pictures; resolving bundled world names.
#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "afford/sim/camera.h"
#include "afford/perception/registration.h"

namespace afford::sim {
namespace {

namespace fs = std::filesystem;

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

nlohmann::json PoseJson(const RigidPose& X) {
  Eigen::Quaterniond q(X.R);
  return {X.t.x(), X.t.y(), X.t.z(), q.w(), q.x(), q.y(), q.z()};
}

Status WriteJson(const std::string& path, const nlohmann::json& j) {
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) return Fail(path, ": cannot write");
  return {};
}

std::uint32_t Crc32(const unsigned char* p, std::size_t n, std::uint32_t crc = 0xFFFFFFFFu) {
  for (std::size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return crc;
}

void PutBE(std::vector<unsigned char>& v, std::uint32_t x) {
  for (int s = 24; s >= 0; s -= 8) v.push_back(static_cast<unsigned char>(x >> s));
}

void Chunk(std::string& out, const char* type, const std::vector<unsigned char>& data) {
  std::vector<unsigned char> buf;
  PutBE(buf, std::uint32_t(data.size()));
  buf.insert(buf.end(), type, type + 4);
  buf.insert(buf.end(), data.begin(), data.end());
  std::uint32_t crc = Crc32(buf.data() + 4, buf.size() - 4) ^ 0xFFFFFFFFu;
  PutBE(buf, crc);
  out.append(reinterpret_cast<const char*>(buf.data()), buf.size());
}

// zlib stream of stored (uncompressed) deflate blocks.
std::vector<unsigned char> StoredZlib(const std::vector<unsigned char>& raw) {
  std::vector<unsigned char> z = {0x78, 0x01};
  std::uint32_t a = 1, b = 0;
  for (unsigned char c : raw) a = (a + c) % 65521, b = (b + a) % 65521;
  std::size_t at = 0;
  do {  // at least one block, also for an empty image
    std::size_t n = std::min<std::size_t>(65535, raw.size() - at);
    z.push_back(at + n >= raw.size() ? 1 : 0);  // BFINAL, BTYPE = stored
    z.push_back(n & 255), z.push_back(n >> 8 & 255);
    z.push_back(~n & 255), z.push_back(~n >> 8 & 255);
    z.insert(z.end(), raw.begin() + long(at), raw.begin() + long(at + n));
    at += n;
  } while (at < raw.size());
  PutBE(z, b << 16 | a);
  return z;
}

}  // namespace

std::string EncodePng(int width, int height, const std::vector<std::uint32_t>& rgb) {
  if (width <= 0 || height <= 0 || rgb.size() != std::size_t(width) * std::size_t(height)) return {};
  std::vector<unsigned char> raw;
  raw.reserve(std::size_t(height) * (3 * std::size_t(width) + 1));
  for (int v = 0; v < height; ++v) {
    raw.push_back(0);  // filter: none
    for (int u = 0; u < width; ++u) {
      std::uint32_t c = rgb[std::size_t(v) * std::size_t(width) + std::size_t(u)];
      raw.push_back(c >> 16 & 255), raw.push_back(c >> 8 & 255), raw.push_back(c & 255);
    }
  }
  std::string out = {char(137), 'P', 'N', 'G', 13, 10, 26, 10};
  std::vector<unsigned char> ihdr;
  PutBE(ihdr, std::uint32_t(width));
  PutBE(ihdr, std::uint32_t(height));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8-bit RGB, deflate, no filter, no interlace
  Chunk(out, "IHDR", ihdr);
  Chunk(out, "IDAT", StoredZlib(raw));
  Chunk(out, "IEND", {});
  return out;
}

Status WritePng(const std::string& path, int width, int height, const std::vector<std::uint32_t>& rgb) {
  const std::string png = EncodePng(width, height, rgb);
  if (png.empty()) return Fail(path, ": image size does not match its pixels");
  std::ofstream out(path, std::ios::binary);
  if (!out) return Fail(path, ": cannot write");
  out.write(png.data(), std::streamsize(png.size()));
  if (!out) return Fail(path, ": cannot write");
  return {};
}

Result<std::vector<View>> CaptureViews(const World& world, const CaptureRequest& r) {
  std::vector<std::string> names;
  if (r.camera) {
    names = {"camera"};
  } else if (!r.view.empty()) {
    if (!world.CameraPose(r.view).ok()) {
      auto heads = world.HeadViews();
      return Fail(world.name(), ": no camera '", r.view, "' (head views: ",
                  heads.empty() ? std::string("none") : Join(heads), ")");
    }
    names = {r.view};
  } else {
    names = world.HeadViews();
    if (names.empty()) return Fail(world.name(), ": no head views (cameras named head*, SPEC §11)");
  }
  std::vector<View> views;
  for (std::size_t k = 0; k < names.size(); ++k) {
    RigidPose X = r.camera ? *r.camera : *world.CameraPose(names[k]);
    CameraOptions o = r.camera_options;
    o.seed += k;
    auto cloud = Capture(world, X, o);
    if (!cloud) return cloud.error();
    views.push_back({names[k], std::move(*cloud)});
  }
  return views;
}

Result<perception::Cloud> CaptureRegistered(const World& world, const CaptureRequest& request, std::size_t* views) {
  auto v = CaptureViews(world, request);
  if (!v) return v.error();
  std::vector<perception::Cloud> clouds;
  for (auto& x : *v) clouds.push_back(std::move(x.cloud));
  if (views) *views = clouds.size();
  return perception::Register(std::move(clouds), {});
}

Status WriteCapture(const World& world, const std::vector<View>& views, const std::string& dir, bool images,
                    const CameraOptions& o) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Fail(dir, ": cannot create output folder (", ec.message(), ")");
  nlohmann::json vj = nlohmann::json::array();
  for (const View& v : views) {
    std::string base = (fs::path(dir) / v.name).string();
    if (auto s = perception::SavePcd(v.cloud, base + ".pcd", "binary"); !s) return s;
    if (images) {
      if (auto s = WritePng(base + ".png", o.width, o.height, Render(world, v.cloud.X_WS, o)); !s) return s;
    }
    vj.push_back({{"name", v.name}, {"file", v.name + ".pcd"}, {"pose", PoseJson(v.cloud.X_WS)},
                  {"points", v.cloud.finite()}});
  }
  std::map<int, std::vector<std::string>> by_label;
  by_label[0] = {"(no return)"};
  for (auto& [label, name] : world.LabelNames()) by_label[label].push_back(name);
  nlohmann::json lj = nlohmann::json::object();
  for (auto& [label, names] : by_label) lj[std::to_string(label)] = names;
  nlohmann::json labels = {{"schema", "afford.sim-labels/1"}, {"world", world.name()}, {"labels", lj}};
  if (auto s = WriteJson((fs::path(dir) / "labels.json").string(), labels); !s) return s;
  nlohmann::json camera = {{"width", o.width}, {"height", o.height}, {"fx", o.fx}, {"fy", o.fy},
                           {"cx", o.cx}, {"cy", o.cy}, {"min_range", o.min_range},
                           {"max_range", o.max_range}, {"max_incidence_deg", o.max_incidence_deg},
                           {"noise", o.noise}, {"sigma_coeff", o.sigma_coeff},
                           {"baseline", o.baseline}, {"disparity_step", o.disparity_step},
                           {"seed", o.seed}};
  nlohmann::json all = {{"schema", "afford.sim-views/1"}, {"world", world.name()}, {"camera", camera}, {"views", vj}};
  return WriteJson((fs::path(dir) / "views.json").string(), all);
}

Result<std::string> ResolveWorldPath(const std::string& w, const std::string& data_dir) {
  std::error_code ec;
  if (fs::is_regular_file(w, ec)) return w;
  const fs::path worlds = fs::path(data_dir) / "worlds";
  for (const std::string& name : {w, w + ".xml"})
    if (w.find('/') == std::string::npos && fs::is_regular_file(worlds / name, ec)) return (worlds / name).string();
  std::vector<std::string> bundled;
  for (const auto& e : fs::directory_iterator(worlds, ec))
    if (e.path().extension() == ".xml") bundled.push_back(e.path().stem().string());
  std::sort(bundled.begin(), bundled.end());
  return Fail("unknown world '", w, "' (bundled: ", bundled.empty() ? std::string("none") : Join(bundled),
              "; or a path to an MJCF file)");
}

}  // namespace afford::sim
