// pilot/http.h — the server's plain HTTP part (private to src/pilot): the
// token check, the static files of the web bundle, and their content types.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include <boost/beast/http.hpp>

namespace afford::pilot::internal {

namespace http = boost::beast::http;
using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

// Beast 1.74's string_view is boost's.
inline std::string_view Std(boost::beast::string_view s) { return {s.data(), s.size()}; }

// The path part of a request target ("/ws?token=x" -> "/ws").
std::string_view TargetPath(std::string_view target);
// The percent-decoded value of `name` in the target's query, or "".
std::string QueryParam(std::string_view target, std::string_view name);

// True when `token` is empty, or the request carries it as ?token= or as
// "Authorization: Bearer <token>".
bool Authorized(const Request& request, const std::string& token);

// The bundle's file for a request path ("/" -> "index.html"), relative to
// the web root; nullopt for anything that could leave it (a ".." or "."
// segment, "//", a backslash, a NUL, a bad %-escape).
std::optional<std::string> SafePath(std::string_view path);

// "text/html; charset=utf-8" for .html, … ; application/octet-stream else.
std::string_view ContentType(std::string_view file);

// A reply with a short plain-text (or HTML) body, keep-alive as the request.
Response Reply(const Request& request, http::status status, std::string body,
               std::string_view type = "text/plain; charset=utf-8");
// 401 with WWW-Authenticate: Bearer.
Response Unauthorized(const Request& request);
// GET/HEAD of a file under `root`: 200, 400 (a path refused by SafePath),
// 404, 405 (another method); "/" without index.html gives a page saying how
// to build the bundle.
// The request's Accept-Encoding names gzip: ServeFile then sends FILE.gz
// (Content-Encoding: gzip) where the web root has one.
bool AcceptsGzip(const Request& request);
Response ServeFile(const Request& request, const std::string& root);

}  // namespace afford::pilot::internal
