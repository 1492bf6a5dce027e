#include "pilot/http.h"

#include <array>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <system_error>

#include "afford/core/data_dir.h"
#include "afford/core/file.h"
#include "afford/pilot/server.h"

namespace afford::pilot {

std::string WebRoot() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("AFFORD_WEB_DIR"); env && *env) return env;
  std::error_code ec;
  if (const fs::path p = fs::path(DataDir()) / "web"; fs::is_directory(p, ec)) return p.string();
  return AFFORD_BUILD_WEB_DIR;
}

std::string RandomToken() {
  std::random_device rd;
  std::string s;
  for (int i = 0; i < 4; ++i) {
    char buf[9];
    std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(rd()));
    s += buf;
  }
  return s;
}

namespace internal {
namespace {

int Hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// %XX decoding ('+' stays '+'); nullopt on a bad escape.
std::optional<std::string> PercentDecode(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      out += s[i];
      continue;
    }
    if (i + 2 >= s.size()) return std::nullopt;
    const int hi = Hex(s[i + 1]), lo = Hex(s[i + 2]);
    if (hi < 0 || lo < 0) return std::nullopt;
    out += static_cast<char>(hi * 16 + lo);
    i += 2;
  }
  return out;
}

// Compares without an early exit, so that the time does not tell how much of
// a guessed token was right.
bool SameSecret(std::string_view a, std::string_view b) {
  unsigned diff = a.size() != b.size();
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) diff |= unsigned(a[i] ^ b[i]);
  return diff == 0;
}

constexpr const char* kMissingBundle =
    "<!doctype html><meta charset=utf-8><title>afford pilot</title>"
    "<h1>afford pilot</h1><p>The web front end is not built. Build it with "
    "<code>make pilot</code> (web/ is bundled into <code>build/web/</code>), or point "
    "<code>$AFFORD_WEB_DIR</code> at a built bundle. The WebSocket API at "
    "<code>/ws</code> works without it (docs/PILOT.md).</p>\n";

}  // namespace

std::string_view TargetPath(std::string_view target) { return target.substr(0, target.find('?')); }

std::string QueryParam(std::string_view target, std::string_view name) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return "";
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const std::string_view item = rest.substr(0, amp);
    if (item.size() > name.size() && item.substr(0, name.size()) == name && item[name.size()] == '=')
      return PercentDecode(item.substr(name.size() + 1)).value_or("");
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return "";
}

bool Authorized(const Request& request, const std::string& token) {
  if (token.empty()) return true;
  if (SameSecret(QueryParam(Std(request.target()), "token"), token)) return true;
  const std::string_view auth = Std(request[http::field::authorization]);
  constexpr std::string_view kBearer = "Bearer ";
  return auth.size() > kBearer.size() && auth.substr(0, kBearer.size()) == kBearer &&
         SameSecret(auth.substr(kBearer.size()), token);
}

std::optional<std::string> SafePath(std::string_view path) {
  if (path.empty() || path.front() != '/') return std::nullopt;
  auto decoded = PercentDecode(path.substr(1));
  if (!decoded) return std::nullopt;
  const std::string& p = *decoded;
  if (p.empty()) return "index.html";
  if (p.front() == '/' || p.find('\\') != std::string::npos || p.find('\0') != std::string::npos)
    return std::nullopt;
  std::size_t start = 0;
  while (start <= p.size()) {
    const auto end = std::min(p.find('/', start), p.size());
    const std::string_view seg(p.data() + start, end - start);
    if (seg.empty() ? end != p.size() : seg == "." || seg == "..") return std::nullopt;
    start = end + 1;
  }
  return p.back() == '/' ? p + "index.html" : p;
}

std::string_view ContentType(std::string_view file) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 16> kTypes{{
      {".html", "text/html; charset=utf-8"},        {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},   {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},                {".map", "application/json"},
      {".png", "image/png"},                        {".jpg", "image/jpeg"},
      {".svg", "image/svg+xml"},                    {".ico", "image/x-icon"},
      {".wasm", "application/wasm"},                {".txt", "text/plain; charset=utf-8"},
      {".woff2", "font/woff2"},                     {".glb", "model/gltf-binary"},
      {".webp", "image/webp"},                      {".ttf", "font/ttf"},
  }};
  for (const auto& [ext, type] : kTypes)
    if (file.size() >= ext.size() && file.substr(file.size() - ext.size()) == ext) return type;
  return "application/octet-stream";
}

Response Reply(const Request& request, http::status status, std::string body, std::string_view type) {
  Response r{status, request.version()};
  r.set(http::field::server, "afford-pilot");
  r.set(http::field::content_type, std::string(type));
  r.set(http::field::cache_control, "no-cache");
  r.set("X-Content-Type-Options", "nosniff");
  r.keep_alive(request.keep_alive());
  r.body() = std::move(body);
  r.prepare_payload();
  if (request.method() == http::verb::head) r.body().clear();
  return r;
}

Response Unauthorized(const Request& request) {
  Response r = Reply(request, http::status::unauthorized,
                     "afford pilot: a token is needed (?token=T or Authorization: Bearer T)\n");
  r.set(http::field::www_authenticate, "Bearer");
  return r;
}

bool AcceptsGzip(const Request& request) {
  const std::string_view accept = Std(request[http::field::accept_encoding]);
  return accept.find("gzip") != std::string_view::npos;
}

Response ServeFile(const Request& request, const std::string& root) {
  if (request.method() != http::verb::get && request.method() != http::verb::head) {
    Response r = Reply(request, http::status::method_not_allowed, "afford pilot: only GET and HEAD\n");
    r.set(http::field::allow, "GET, HEAD");
    return r;
  }
  const auto rel = SafePath(TargetPath(Std(request.target())));
  if (!rel) return Reply(request, http::status::bad_request, "afford pilot: path refused\n");
  const std::filesystem::path file = std::filesystem::path(root) / *rel;
  std::error_code ec;
  if (AcceptsGzip(request)) {  // a precompressed sibling (web/build.mjs writes them)
    std::filesystem::path gz = file;
    gz += ".gz";
    auto body = std::filesystem::is_regular_file(gz, ec) ? afford::ReadFile(gz.string()) : Fail("no sibling");
    if (body) {
      Response r = Reply(request, http::status::ok, std::move(*body), ContentType(*rel));
      r.set(http::field::content_encoding, "gzip");
      r.set(http::field::vary, "Accept-Encoding");
      return r;
    }
  }
  auto body = std::filesystem::is_regular_file(file, ec) ? afford::ReadFile(file.string()) : Fail("no file");
  if (body) return Reply(request, http::status::ok, std::move(*body), ContentType(*rel));
  if (*rel == "index.html")
    return Reply(request, http::status::ok, kMissingBundle, "text/html; charset=utf-8");
  return Reply(request, http::status::not_found, "afford pilot: not found\n");
}

}  // namespace internal
}  // namespace afford::pilot
