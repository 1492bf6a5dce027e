// result.cc — error messages are one line (result.h).
#include "afford/core/result.h"

#include <cstdio>

namespace afford {

std::string OneLineMessage(std::string s) {
  auto control = [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; };
  bool any = false;
  for (char c : s) any = any || control(c);
  if (!any) return s;  // the common case: nothing to copy
  std::string out;
  out.reserve(s.size() + 8);
  for (char c : s) {
    if (!control(c)) {
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", static_cast<unsigned char>(c));
      out += buf;
    }
  }
  return out;
}

}  // namespace afford
