// cloud_header.cc — strict PCD / PLY header checks before PCL reads a file.
#include "cloud_header.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <vector>

namespace afford::perception::internal {
namespace {

constexpr std::uint64_t kMaxPoints = (std::uint64_t{1} << 31) - 1;  // PCL counts points in int
constexpr std::uint64_t kMaxPointStep = std::uint64_t{1} << 20;
constexpr std::size_t kMaxHeaderBytes = std::size_t{1} << 20;
// LZF (binary_compressed) expands at most ~88× (a 3-byte back reference
// stands for up to 264 bytes); anything beyond this ratio is a lie.
constexpr std::uint64_t kMaxLzfRatio = 100;

// Splits like PCL: at spaces, tabs and CRs, empty tokens dropped.
std::vector<std::string> Tokens(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ' ' || c == '\t' || c == '\r') {
      if (!cur.empty()) out.push_back(std::move(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(std::move(cur));
  return out;
}

// A whole token as an integer in [lo, hi].
bool ParseInt(const std::string& s, long long lo, long long hi, long long* v) {
  if (s.empty() || s.size() > 20) return false;
  char* end = nullptr;
  errno = 0;
  const long long x = std::strtoll(s.c_str(), &end, 10);
  if (errno != 0 || *end != '\0' || x < lo || x > hi) return false;
  *v = x;
  return true;
}

bool ParseFinite(const std::string& s, double* v) {
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(x)) return false;
  *v = x;
  return true;
}

// Reads header lines (up to `terminator`, which must start a line) and the
// byte offset just after it. Lines keep their trailing CR.
struct RawHeader {
  std::vector<std::string> lines;
  std::uint64_t data_offset = 0;
  bool complete = false;
};
RawHeader ReadLines(const std::string& path, bool (*is_last)(const std::vector<std::string>&)) {
  RawHeader h;
  std::ifstream in(path, std::ios::binary);
  std::string line;
  std::uint64_t pos = 0;
  while (pos < kMaxHeaderBytes && std::getline(in, line)) {
    pos += line.size() + (in.eof() ? 0 : 1);
    h.lines.push_back(line);
    if (is_last(Tokens(line))) {
      h.data_offset = pos;
      h.complete = true;
      break;
    }
  }
  return h;
}

std::string Quote(const std::string& s) {
  std::string q = s.substr(0, 40);
  for (char& c : q)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
  return "'" + q + (s.size() > 40 ? "...'" : "'");
}

// ---------------------------------------------------------------- PCD

// PCL matches keywords by prefix ("WIDTHS" is WIDTH); so do we.
const char* const kPcdKeys[] = {"VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT",
                                "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
std::string PcdKey(const std::string& first) {
  for (const char* k : kPcdKeys)
    if (first.compare(0, std::strlen(k), k) == 0) return std::string(k) == "COLUMNS" ? "FIELDS" : k;
  return "";
}

struct PcdFields {
  std::vector<std::string> names;
  std::vector<long long> size, count;
  std::vector<char> type;
};

Status CheckFieldLists(const std::map<std::string, std::vector<std::string>>& kv, PcdFields* f) {
  auto get = [&](const char* k) -> const std::vector<std::string>* {
    auto it = kv.find(k);
    return it == kv.end() ? nullptr : &it->second;
  };
  const auto* names = get("FIELDS");
  const auto* sizes = get("SIZE");
  const auto* types = get("TYPE");
  const auto* counts = get("COUNT");
  if (!names || names->empty()) return Fail("FIELDS: missing or empty");
  if (!sizes || !types) return Fail("SIZE and TYPE: required");
  const std::size_t n = names->size();
  if (sizes->size() != n || types->size() != n || (counts && counts->size() != n))
    return Fail("SIZE, TYPE and COUNT: expected one entry per field (", n, " fields)");
  f->names = *names;
  for (std::size_t i = 0; i < n; ++i) {
    long long s = 0, c = 1;
    if (!ParseInt((*sizes)[i], 1, 8, &s) || (s != 1 && s != 2 && s != 4 && s != 8))
      return Fail("SIZE: expected 1, 2, 4 or 8 per field, got ", Quote((*sizes)[i]));
    const std::string& t = (*types)[i];
    if (t.size() != 1 || (t[0] != 'I' && t[0] != 'U' && t[0] != 'F'))
      return Fail("TYPE: expected I, U or F per field, got ", Quote(t));
    if ((t[0] == 'F' && s < 4) || (t[0] != 'F' && s == 8))
      return Fail("TYPE ", t, " with SIZE ", s, ": not a supported field type");
    if (counts && !ParseInt((*counts)[i], 1, 1 << 20, &c))
      return Fail("COUNT: expected 1 to 1048576 per field, got ", Quote((*counts)[i]));
    f->size.push_back(s);
    f->count.push_back(c);
    f->type.push_back(t[0]);
  }
  return {};
}

Status CheckPcdBytes(const PcdHeader& h, std::uint64_t elems, std::uint64_t data_offset,
                     std::uint64_t file_size, const std::string& path) {
  const std::uint64_t avail = file_size - data_offset;
  if (h.data == PcdHeader::Data::kAscii) {
    // Each value is at least one character and one separator.
    if (h.points * elems * 2 > avail + 1)
      return Fail("POINTS ", h.points, " of ", elems, " values need at least ", h.points * elems * 2 - 1,
                  " bytes of text, the file has ", avail);
    return {};
  }
  const std::uint64_t need = h.points * h.point_step;
  if (h.data == PcdHeader::Data::kBinary) {
    if (need > avail) return Fail("POINTS ", h.points, " need ", need, " bytes, the file has ", avail);
    return {};
  }
  // binary_compressed: two little-endian uint32 sizes, then the LZF block.
  unsigned char sizes[8] = {};
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(data_offset));
  if (avail < 8 || !in.read(reinterpret_cast<char*>(sizes), 8))
    return Fail("DATA binary_compressed: missing the compressed and uncompressed sizes");
  auto u32 = [&](int o) {
    return std::uint64_t{sizes[o]} | std::uint64_t{sizes[o + 1]} << 8 | std::uint64_t{sizes[o + 2]} << 16 |
           std::uint64_t{sizes[o + 3]} << 24;
  };
  const std::uint64_t compressed = u32(0), uncompressed = u32(4);
  if (compressed == 0 || compressed > avail - 8)
    return Fail("DATA binary_compressed: compressed size ", compressed, ", the file has ", avail - 8,
                " bytes after it");
  if (uncompressed != need)
    return Fail("DATA binary_compressed: uncompressed size ", uncompressed, ", POINTS ", h.points,
                " need ", need);
  if (need > compressed * kMaxLzfRatio)
    return Fail("DATA binary_compressed: ", compressed, " compressed bytes cannot hold POINTS ",
                h.points, " (", need, " bytes)");
  return {};
}

bool PcdIsLast(const std::vector<std::string>& t) {
  return !t.empty() && t[0][0] != '#' && PcdKey(t[0]) == "DATA";
}

Result<PcdHeader> ParsePcd(const std::string& path, std::uint64_t file_size) {
  const RawHeader raw = ReadLines(path, PcdIsLast);
  if (!raw.complete) return Fail("no DATA line (bad or truncated header)");
  std::map<std::string, std::vector<std::string>> kv;
  const char* order[] = {"FIELDS", "SIZE", "TYPE", "COUNT"};
  int last_order = -1;
  for (const auto& line : raw.lines) {
    auto t = Tokens(line);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string key = PcdKey(t[0]);
    if (key.empty()) return Fail("unknown line ", Quote(line));
    if (kv.count(key)) return Fail(key, ": given twice");
    for (int k = 0; k < 4; ++k)
      if (key == order[k]) {
        if (k < last_order) return Fail(key, ": expected FIELDS, SIZE, TYPE, COUNT in this order");
        last_order = k;
      }
    kv[key].assign(t.begin() + 1, t.end());
  }
  PcdFields f;
  if (Status s = CheckFieldLists(kv, &f); !s) return s.error();
  PcdHeader h;
  std::uint64_t elems = 0;
  for (std::size_t i = 0; i < f.names.size(); ++i) {
    h.point_step += static_cast<std::uint64_t>(f.size[i] * f.count[i]);
    elems += static_cast<std::uint64_t>(f.count[i]);
  }
  if (h.point_step > kMaxPointStep) return Fail("SIZE x COUNT: ", h.point_step, " bytes per point (at most ", kMaxPointStep, ")");
  auto one = [&](const char* k, long long lo, long long* v) -> Status {
    auto it = kv.find(k);
    if (it == kv.end()) return {};
    if (it->second.size() != 1 || !ParseInt(it->second[0], lo, static_cast<long long>(kMaxPoints), v))
      return Fail(k, ": expected a whole number from ", lo, " to ", kMaxPoints, ", got ",
                  Quote(it->second.empty() ? "" : it->second[0]));
    return {};
  };
  long long points = -1, width = -1, height = -1;
  if (Status s = one("POINTS", 1, &points); !s) return s.error();
  if (Status s = one("WIDTH", 1, &width); !s) return s.error();
  if (Status s = one("HEIGHT", 1, &height); !s) return s.error();
  if (points < 0) return Fail("POINTS: missing");
  if (width < 0) width = points, height = height < 0 ? 1 : height;
  if (height < 0) height = 1;
  if (static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height) != static_cast<std::uint64_t>(points))
    return Fail("WIDTH ", width, " x HEIGHT ", height, " != POINTS ", points);
  h.points = static_cast<std::uint64_t>(points);
  h.width = static_cast<std::uint64_t>(width);
  h.height = static_cast<std::uint64_t>(height);
  if (auto it = kv.find("VIEWPOINT"); it != kv.end()) {
    double v = 0;
    if (it->second.size() != 7) return Fail("VIEWPOINT: expected 7 numbers (tx ty tz qw qx qy qz)");
    for (const auto& s : it->second)
      if (!ParseFinite(s, &v) || std::abs(v) > 1e6) return Fail("VIEWPOINT: expected finite numbers, got ", Quote(s));
  }
  const auto& data = kv["DATA"];
  if (data.size() != 1) return Fail("DATA: expected ascii, binary or binary_compressed");
  if (data[0] == "ascii") h.data = PcdHeader::Data::kAscii;
  else if (data[0] == "binary") h.data = PcdHeader::Data::kBinary;
  else if (data[0] == "binary_compressed") h.data = PcdHeader::Data::kCompressed;
  else return Fail("DATA: expected ascii, binary or binary_compressed, got ", Quote(data[0]));
  if (Status s = CheckPcdBytes(h, elems, raw.data_offset, file_size, path); !s) return s.error();
  return h;
}

// ---------------------------------------------------------------- PLY

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::uint64_t min_binary_row = 0;  // bytes: scalars + list length fields
  std::uint64_t min_tokens = 0;      // ascii: scalars + list lengths
  bool has_list = false;
};

int PlyTypeSize(const std::string& t) {
  static const std::map<std::string, int> kSizes = {
      {"char", 1},   {"uchar", 1},  {"int8", 1},   {"uint8", 1},   {"short", 2},   {"ushort", 2},
      {"int16", 2},  {"uint16", 2}, {"int", 4},    {"uint", 4},    {"int32", 4},   {"uint32", 4},
      {"float", 4},  {"float32", 4}, {"double", 8}, {"float64", 8}};
  auto it = kSizes.find(t);
  return it == kSizes.end() ? 0 : it->second;
}

bool PlyIsLast(const std::vector<std::string>& t) { return t.size() == 1 && t[0] == "end_header"; }

Status ParsePlyLine(const std::vector<std::string>& t, std::vector<PlyElement>* elements) {
  if (t[0] == "comment" || t[0] == "obj_info") return {};
  if (t[0] == "element") {
    long long n = 0;
    if (t.size() != 3 || !ParseInt(t[2], 0, static_cast<long long>(kMaxPoints), &n))
      return Fail("element: expected 'element NAME COUNT' with COUNT from 0 to ", kMaxPoints);
    for (const auto& e : *elements)
      if (e.name == t[1]) return Fail("element ", Quote(t[1]), ": given twice");
    elements->push_back({t[1], static_cast<std::uint64_t>(n)});
    return {};
  }
  if (t[0] != "property") return Fail("unknown line starting ", Quote(t[0]));
  if (elements->empty()) return Fail("property before any element");
  PlyElement& e = elements->back();
  if (t.size() == 3 && PlyTypeSize(t[1]) > 0) {
    e.min_binary_row += static_cast<std::uint64_t>(PlyTypeSize(t[1]));
    e.min_tokens += 1;
    return {};
  }
  if (t.size() == 5 && t[1] == "list" && PlyTypeSize(t[2]) > 0 && PlyTypeSize(t[3]) > 0) {
    if (t[2] == "float" || t[2] == "double" || t[2] == "float32" || t[2] == "float64")
      return Fail("property list ", t[4], ": the length type must be an integer type");
    e.min_binary_row += static_cast<std::uint64_t>(PlyTypeSize(t[2]));
    e.min_tokens += 1;
    e.has_list = true;
    return {};
  }
  return Fail("property: expected 'property TYPE NAME' or 'property list TYPE TYPE NAME'");
}

Result<PlyHeader> ParsePly(const std::string& path, std::uint64_t file_size) {
  const RawHeader raw = ReadLines(path, PlyIsLast);
  if (!raw.complete) return Fail("no end_header line (bad or truncated header)");
  if (raw.lines.size() < 2 || Tokens(raw.lines[0]) != std::vector<std::string>{"ply"})
    return Fail("the first line is not 'ply'");
  const auto fmt = Tokens(raw.lines[1]);
  PlyHeader h;
  if (fmt.size() != 3 || fmt[0] != "format" || fmt[2] != "1.0" ||
      (fmt[1] != "ascii" && fmt[1] != "binary_little_endian" && fmt[1] != "binary_big_endian"))
    return Fail("format: expected ascii, binary_little_endian or binary_big_endian 1.0");
  h.binary = fmt[1] != "ascii";
  std::vector<PlyElement> elements;
  for (std::size_t i = 2; i + 1 < raw.lines.size(); ++i) {
    const auto t = Tokens(raw.lines[i]);
    if (t.empty()) return Fail("empty header line");
    if (Status s = ParsePlyLine(t, &elements); !s) return s.error();
  }
  const std::uint64_t avail = file_size - raw.data_offset;
  std::uint64_t need = 0;
  for (const auto& e : elements) {
    if (e.name == "vertex") {
      if (e.has_list) return Fail("element vertex: list properties are not supported");
      h.vertices = e.count;
    }
    need += e.count * (h.binary ? e.min_binary_row : std::max<std::uint64_t>(1, 2 * e.min_tokens));
    if (need > avail + (h.binary ? 0 : 1))
      return Fail("element ", e.name, " ", e.count, ": the elements need at least ", need,
                  " bytes, the file has ", avail);
  }
  if (h.vertices == 0) return Fail("element vertex: missing or 0 vertices");
  return h;
}

}  // namespace

Result<PcdHeader> CheckPcdHeader(const std::string& path, std::uint64_t file_size) {
  auto h = ParsePcd(path, file_size);
  if (!h) return Fail(path, ": PCD header: ", h.message());
  return h;
}

Result<PlyHeader> CheckPlyHeader(const std::string& path, std::uint64_t file_size) {
  auto h = ParsePly(path, file_size);
  if (!h) return Fail(path, ": PLY header: ", h.message());
  return h;
}

}  // namespace afford::perception::internal
