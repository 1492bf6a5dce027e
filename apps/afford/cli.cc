#include "cli.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace afford::cli {

Parser::Parser(std::string command, std::string summary)
    : command_(std::move(command)), summary_(std::move(summary)) {}

Parser& Parser::Option(const std::string& name, const std::string& metavar, const std::string& help,
                       std::string* out, bool required) {
  opts_.push_back({name, metavar, help, Opt::kString, out, required});
  return *this;
}
Parser& Parser::Repeated(const std::string& name, const std::string& metavar,
                         const std::string& help, std::vector<std::string>* out) {
  opts_.push_back({name, metavar, help, Opt::kRepeated, out});
  return *this;
}
Parser& Parser::Number(const std::string& name, const std::string& metavar, const std::string& help,
                       double* out) {
  opts_.push_back({name, metavar, help, Opt::kNumber, out});
  return *this;
}
Parser& Parser::Integer(const std::string& name, const std::string& metavar,
                        const std::string& help, long* out) {
  opts_.push_back({name, metavar, help, Opt::kInteger, out});
  return *this;
}
Parser& Parser::Flag(const std::string& name, const std::string& help, bool* out) {
  opts_.push_back({name, "", help, Opt::kFlag, out});
  return *this;
}
Parser& Parser::Positional(const std::string& metavar, const std::string& help,
                           std::vector<std::string>* out, std::size_t min_count) {
  pos_metavar_ = metavar;
  pos_help_ = help;
  positional_ = out;
  pos_min_ = min_count;
  return *this;
}

std::string Parser::Usage() const {
  std::string s = "usage: " + command_;
  if (positional_) s += " " + pos_metavar_ + (pos_min_ ? "..." : " [...]");
  for (const auto& o : opts_) {
    std::string one = o.name + (o.kind == Opt::kFlag ? "" : " " + o.metavar);
    s += o.required ? " " + one : " [" + one + "]";
  }
  s += "\n\n" + summary_ + "\n\n";
  if (positional_) s += "  " + pos_metavar_ + "\n      " + pos_help_ + "\n";
  for (const auto& o : opts_) {
    s += "  " + o.name + (o.kind == Opt::kFlag ? "" : " " + o.metavar) + "\n      " + o.help + "\n";
  }
  s += "  --help\n      show this help and exit\n";
  return s;
}

int Parser::Parse(int argc, char** argv, int first) {
  auto usage_error = [&](const std::string& msg) {
    std::fprintf(stderr, "%s: %s (see --help)\n", command_.c_str(), msg.c_str());
    return 2;
  };
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(Usage().c_str(), stdout);
      return -1;  // caller maps to exit 0
    }
    if (a.rfind("--", 0) == 0) {
      std::string value;
      bool has_inline = false;
      if (auto eq = a.find('='); eq != std::string::npos) {
        value = a.substr(eq + 1);
        a = a.substr(0, eq);
        has_inline = true;
      }
      Opt* o = nullptr;
      for (auto& c : opts_) if (c.name == a) o = &c;
      if (!o) return usage_error("unknown option " + a);
      o->seen = true;
      if (o->kind == Opt::kFlag) {
        if (has_inline) return usage_error(a + " takes no value");
        *static_cast<bool*>(o->out) = true;
        continue;
      }
      if (!has_inline) {
        if (i + 1 >= argc) return usage_error(a + " expects " + o->metavar);
        value = argv[++i];
      }
      switch (o->kind) {
        case Opt::kString: *static_cast<std::string*>(o->out) = value; break;
        case Opt::kRepeated: static_cast<std::vector<std::string>*>(o->out)->push_back(value); break;
        case Opt::kNumber: {
          char* end = nullptr;
          errno = 0;
          double v = std::strtod(value.c_str(), &end);
          if (value.empty() || *end != '\0' || errno != 0)
            return usage_error(a + " expects a number, got '" + value + "'");
          *static_cast<double*>(o->out) = v;
          break;
        }
        case Opt::kInteger: {
          char* end = nullptr;
          errno = 0;
          long v = std::strtol(value.c_str(), &end, 10);
          if (value.empty() || *end != '\0' || errno != 0)
            return usage_error(a + " expects an integer, got '" + value + "'");
          *static_cast<long*>(o->out) = v;
          break;
        }
        case Opt::kFlag: break;
      }
      continue;
    }
    if (!positional_) return usage_error("unexpected argument '" + a + "'");
    positional_->push_back(a);
  }
  for (const auto& o : opts_)
    if (o.required && !o.seen) return usage_error("missing " + o.name + " " + o.metavar);
  if (positional_ && positional_->size() < pos_min_) return usage_error("missing " + pos_metavar_);
  return 0;
}

int Fail(const std::string& message) {
  std::fprintf(stderr, "afford: %s\n", message.c_str());
  return 1;
}

}  // namespace afford::cli
