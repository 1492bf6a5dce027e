// cloud_io.cc — PCD / PLY loading through PCL's readers into afford's Cloud.
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "cloud_header.h"
#include "pcl_console.h"
#include "afford/perception/cloud.h"
#include "afford/perception/registration.h"
#include "afford/core/file.h"

#include <nlohmann/json.hpp>

namespace afford::perception {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Reads one scalar of a PCLPointField datatype as double.
double ReadScalar(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::UINT8: { std::uint8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return std::numeric_limits<double>::quiet_NaN();
  }
}

int ScalarSize(std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: case pcl::PCLPointField::UINT8: return 1;
    case pcl::PCLPointField::INT16: case pcl::PCLPointField::UINT16: return 2;
    case pcl::PCLPointField::INT32: case pcl::PCLPointField::UINT32:
    case pcl::PCLPointField::FLOAT32: return 4;
    case pcl::PCLPointField::FLOAT64: return 8;
    default: return 0;
  }
}

// A label keeps its 32 bits (a UINT32 above 2^31 wraps to a negative int, as
// C++20 defines); a float label that is NaN or outside 32 bits becomes 0.
std::int32_t LabelValue(double d) {
  if (!(d >= -2147483648.0 && d < 4294967296.0)) return 0;
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(static_cast<std::int64_t>(d)));
}

const pcl::PCLPointField* FindField(const pcl::PCLPointCloud2& blob, const char* name) {
  for (const auto& f : blob.fields)
    if (f.name == name) return &f;
  return nullptr;
}

}  // namespace

void internal::QuietPcl() {
  static const bool once = [] {
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    return true;
  }();
  (void)once;
}

Status LoadOptions::Validate() const {
  if (pose && (!pose->R.allFinite() || !pose->t.allFinite())) return Fail("pose: expected finite numbers");
  return {};
}

Result<RigidPose> ParsePose(const std::string& text) {
  std::string t = text;
  std::replace(t.begin(), t.end(), ',', ' ');
  std::istringstream in(t);
  std::vector<double> v;
  std::string tok;
  while (in >> tok) {
    char* end = nullptr;
    double x = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0' || !std::isfinite(x))
      return Fail("pose '", text, "': expected numbers, got '", tok, "'");
    v.push_back(x);
  }
  RigidPose X;
  if (v.size() == 7) {
    Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (q.norm() < 1e-9) return Fail("pose '", text, "': zero quaternion");
    q.normalize();
    X.R = q.toRotationMatrix();
    X.t = Eigen::Vector3d(v[0], v[1], v[2]);
  } else if (v.size() == 16) {
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) M(r, c) = v[4 * r + c];
    Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || R.determinant() < 0)
      return Fail("pose '", text, "': the 3x3 block is not a rotation");
    X.R = R;
    X.t = M.topRightCorner<3, 1>();
  } else {
    return Fail("pose '", text, "': expected 7 numbers (tx ty tz qw qx qy qz) or 16 (4x4 matrix), got ",
                v.size());
  }
  return X;
}

Result<Cloud> LoadCloud(const std::string& path, const LoadOptions& options) {
  if (Status s = options.Validate(); !s) return Fail(path, ": ", s.message());
  internal::QuietPcl();
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) return Fail(path, ": cannot open (No such file or directory)");
  if (fs::is_directory(path, ec)) return Fail(path, ": cannot open (is a directory)");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) return Fail(path, ": cannot open (", std::strerror(errno), ")");
  }
  const auto bytes = fs::file_size(path, ec);
  if (ec || bytes == 0) return Fail(path, ": empty file (expected a point cloud)");

  const std::string ext = Lower(fs::path(path).extension().string());
  // Our own strict header check first: PCL trusts sizes and counts.
  if (ext == ".pcd") {
    if (auto h = internal::CheckPcdHeader(path, bytes); !h) return h.error();
  } else if (ext == ".ply") {
    if (auto h = internal::CheckPlyHeader(path, bytes); !h) return h.error();
  }
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  int rc = -1;
  try {
    if (ext == ".pcd") {
      pcl::PCDReader reader;
      int version = 0;
      int data_type = 0;
      unsigned int data_idx = 0;
      // Header first, so that a bad header gets its own message.
      pcl::PCLPointCloud2 header;
      if (reader.readHeader(path, header, origin, orientation, version, data_type, data_idx) < 0)
        return Fail(path, ": not a PCD file (bad or truncated header)");
      if (header.width * header.height == 0)
        return Fail(path, ": empty cloud or not a PCD file (header gives 0 points)");
      rc = reader.read(path, blob, origin, orientation, version);
      if (rc < 0)
        return Fail(path, ": truncated or corrupt data (expected ", header.width * header.height,
                    " points)");
    } else if (ext == ".ply") {
      pcl::PLYReader reader;
      int version = 0;
      rc = reader.read(path, blob, origin, orientation, version);
      if (rc < 0) return Fail(path, ": not a readable PLY file (bad header or truncated data)");
    } else {
      return Fail(path, ": unknown extension '", ext, "' (expected .pcd or .ply)");
    }
  } catch (const std::exception& e) {
    return Fail(path, ": cannot read (", e.what(), ")");
  }

  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (n == 0) return Fail(path, ": empty cloud (0 points)");
  if (blob.data.size() < n * blob.point_step)
    return Fail(path, ": truncated data (expected ", n, " points of ", blob.point_step, " bytes)");
  const pcl::PCLPointField* fx = FindField(blob, "x");
  const pcl::PCLPointField* fy = FindField(blob, "y");
  const pcl::PCLPointField* fz = FindField(blob, "z");
  if (!fx || !fy || !fz) return Fail(path, ": no x/y/z fields (expected float x y z)");
  for (const auto* f : {fx, fy, fz})
    if (f->datatype != pcl::PCLPointField::FLOAT32 && f->datatype != pcl::PCLPointField::FLOAT64)
      return Fail(path, ": field ", f->name, " is not float or double");
  for (const auto& f : blob.fields)
    if (std::uint64_t{f.offset} + ScalarSize(f.datatype) > blob.point_step)
      return Fail(path, ": field ", f.name, " lies outside the point (offset ", f.offset, ", ",
                  blob.point_step, " bytes per point)");
  const pcl::PCLPointField* fc = FindField(blob, "rgba");
  if (!fc) fc = FindField(blob, "rgb");
  if (fc && ScalarSize(fc->datatype) != 4) fc = nullptr;  // not packed colour
  const pcl::PCLPointField* fl = FindField(blob, "label");
  if (fl && (ScalarSize(fl->datatype) == 0 || fl->datatype == pcl::PCLPointField::FLOAT64))
    return Fail(path, ": field label has an unsupported type");

  Cloud cloud;
  cloud.source = path;
  cloud.width = static_cast<int>(blob.width);
  cloud.height = static_cast<int>(blob.height);
  if (options.pose) {
    cloud.X_WS = *options.pose;
  } else {
    Eigen::Quaterniond q = orientation.cast<double>();
    if (q.norm() < 1e-9) q = Eigen::Quaterniond::Identity();
    q.normalize();
    cloud.X_WS.R = q.toRotationMatrix();
    cloud.X_WS.t = origin.head<3>().cast<double>();
  }
  const Eigen::Matrix3f R = cloud.X_WS.R.cast<float>();
  const Eigen::Vector3f t = cloud.X_WS.t.cast<float>();
  const bool identity = R.isIdentity(0) && t.isZero(0);
  cloud.points.resize(n);
  if (fc) cloud.rgb.resize(n);
  if (fl) cloud.labels.resize(n);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const bool fast_xyz = fx->datatype == pcl::PCLPointField::FLOAT32 &&
                        fy->datatype == pcl::PCLPointField::FLOAT32 &&
                        fz->datatype == pcl::PCLPointField::FLOAT32;
  std::size_t dropped = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = blob.data.data() + i * blob.point_step;
    Eigen::Vector3f v;
    if (fast_xyz) {
      std::memcpy(&v[0], p + fx->offset, 4);
      std::memcpy(&v[1], p + fy->offset, 4);
      std::memcpy(&v[2], p + fz->offset, 4);
    } else {
      v = Eigen::Vector3f(static_cast<float>(ReadScalar(p + fx->offset, fx->datatype)),
                          static_cast<float>(ReadScalar(p + fy->offset, fy->datatype)),
                          static_cast<float>(ReadScalar(p + fz->offset, fz->datatype)));
    }
    if (!identity && v.allFinite()) v = R * v + t;
    // Non-finite and absurdly far points (beyond kMaxCoordinate, e.g. 3e38
    // that overflows kd-trees) are invalid alike.
    if (!v.allFinite() || v.cwiseAbs().maxCoeff() > kMaxCoordinate) {
      v.setConstant(nan);
      ++dropped;
    }
    cloud.points[i] = v;
    if (fc) {
      std::uint32_t c;
      std::memcpy(&c, p + fc->offset, 4);
      cloud.rgb[i] = c & 0x00FFFFFFu;
    }
    if (fl) cloud.labels[i] = LabelValue(ReadScalar(p + fl->offset, fl->datatype));
  }
  cloud.dropped = dropped;
  if (dropped == n)
    return Fail(path, ": no finite points within ", kMaxCoordinate, " m (all ", n,
                " are NaN, Inf or farther)");
  return cloud;
}

Status SavePcd(const Cloud& cloud, const std::string& path, const std::string& encoding) {
  internal::QuietPcl();
  pcl::PointCloud<pcl::PointXYZRGBL> pc;
  pc.width = static_cast<std::uint32_t>(cloud.width);
  pc.height = static_cast<std::uint32_t>(cloud.height);
  pc.is_dense = cloud.dropped == 0;
  pc.resize(cloud.size());
  pc.width = static_cast<std::uint32_t>(cloud.width);
  pc.height = static_cast<std::uint32_t>(cloud.height);
  const RigidPose X_SW = cloud.X_WS.inverse();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    auto& q = pc[i];
    Eigen::Vector3f p = cloud.valid(i) ? Eigen::Vector3f((X_SW * cloud.points[i].cast<double>()).cast<float>())
                                       : cloud.points[i];
    q.x = p.x(); q.y = p.y(); q.z = p.z();
    q.rgba = cloud.has_rgb() ? (cloud.rgb[i] | 0xFF000000u) : 0xFFFFFFFFu;
    q.label = cloud.has_labels() ? static_cast<std::uint32_t>(cloud.labels[i]) : 0u;
  }
  pc.sensor_origin_ = Eigen::Vector4f::Zero();
  pc.sensor_origin_.head<3>() = cloud.X_WS.t.cast<float>();
  pc.sensor_orientation_ = Eigen::Quaternionf(cloud.X_WS.R.cast<float>());
  pcl::PCDWriter w;
  int rc = -1;
  try {
    if (encoding == "ascii") rc = w.writeASCII(path, pc);
    else if (encoding == "binary") rc = w.writeBinary(path, pc);
    else if (encoding == "binary_compressed") rc = w.writeBinaryCompressed(path, pc);
    else return Fail("encoding '", encoding, "': expected ascii, binary or binary_compressed");
  } catch (const std::exception& e) {
    return Fail(path, ": cannot write (", e.what(), ")");
  }
  if (rc < 0) return Fail(path, ": cannot write");
  return {};
}

// The pose list of `afford detect --poses` (afford.poses/1).
Result<std::vector<PosedFile>> LoadPoseList(const std::string& path) {
  auto text = ReadFile(path, "pose list");
  if (!text) return text.error();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(*text);
  } catch (const std::exception& e) {
    return Fail(path, ": not valid JSON (", e.what(), ")");
  }
  if (!j.is_object() || !j.contains("schema") || j["schema"] != "afford.poses/1")
    return Fail(path, ": expected {\"schema\": \"afford.poses/1\", \"clouds\": [...]}");
  if (!j.contains("clouds") || !j["clouds"].is_array() || j["clouds"].empty())
    return Fail(path, ": clouds: expected a non-empty list");
  const auto dir = std::filesystem::path(path).parent_path();
  std::vector<PosedFile> out;
  for (std::size_t k = 0; k < j["clouds"].size(); ++k) {
    const auto& c = j["clouds"][k];
    const std::string where = path + ": clouds[" + std::to_string(k) + "]";
    if (!c.is_object() || !c.contains("file") || !c["file"].is_string())
      return Fail(where, ".file: expected a file name");
    PosedFile pf;
    std::filesystem::path f = c["file"].get<std::string>();
    pf.file = f.is_absolute() ? f.string() : (dir / f).string();
    if (c.contains("pose")) {
      const auto& p = c["pose"];
      if (!p.is_array()) return Fail(where, ".pose: expected 7 or 16 numbers");
      std::string text;
      for (const auto& v : p) {
        if (!v.is_number()) return Fail(where, ".pose: expected numbers");
        text += std::to_string(v.get<double>()) + " ";
      }
      auto pose = ParsePose(text);
      if (!pose.ok()) return Fail(where, ".pose: ", pose.message());
      pf.pose = *pose;
    }
    out.push_back(std::move(pf));
  }
  return out;
}

}  // namespace afford::perception
