// afford/core/result.h — value-or-error return type used at every boundary
// where user input can be wrong (files, command line, checked constructors).
//
// A failed Result carries a one-line message that names the file, line or
// field and says what was expected, e.g.
//   "scene.json: primitives[2].radius: expected a positive number, got -0.1".
// Internal invariants use assertions instead; see docs/ARCHITECTURE.md.
#pragma once

#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>

namespace afford {

struct Error {
  std::string message;  // one line, no trailing newline
};

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}            // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}        // NOLINT
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  const T& value() const& { return std::get<0>(v_); }
  T& value() & { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  T&& operator*() && { return std::move(*this).value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }
  const Error& error() const { return std::get<1>(v_); }
  const std::string& message() const { return error().message; }

 private:
  std::variant<T, Error> v_;
};

// Result<void> equivalent.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}    // NOLINT
  static Status Ok() { return {}; }
  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const std::string& message() const { return error_->message; }
  const Error& error() const { return *error_; }

 private:
  std::optional<Error> error_;
};

inline std::string to_piece(const std::string& s) { return s; }
inline std::string to_piece(const char* s) { return s; }
inline std::string to_piece(std::string_view s) { return std::string(s); }
template <class N>
  requires std::is_arithmetic_v<N>
std::string to_piece(N n) {
  if constexpr (std::is_floating_point_v<N>) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", static_cast<double>(n));
    return buf;
  } else {
    return std::to_string(n);
  }
}

// An error message is one line whatever its pieces hold: control characters
// (a newline in a JSON key a file names, a NUL in a header) are written as
// C escapes ("\n", "\x00").
std::string OneLineMessage(std::string s);

// Builds an Error from pieces: Fail("file.json: ", field, ": expected ...").
template <class... Parts>
Error Fail(const Parts&... parts) {
  std::string s;
  ((s += to_piece(parts)), ...);
  return Error{OneLineMessage(std::move(s))};
}

}  // namespace afford
