// cli.h — the small argument parser every `afford` subcommand uses, so that
// all of them share one style: `--name VALUE` options, `--flag` switches,
// positional arguments, `--help` on each, and one-line errors.
#pragma once

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace afford::cli {

class Parser {
 public:
  Parser(std::string command, std::string summary);

  // --name VALUE (string). `required` makes it mandatory.
  Parser& Option(const std::string& name, const std::string& metavar, const std::string& help,
                 std::string* out, bool required = false);
  // --name VALUE, may repeat; appended to *out.
  Parser& Repeated(const std::string& name, const std::string& metavar, const std::string& help,
                   std::vector<std::string>* out);
  Parser& Number(const std::string& name, const std::string& metavar, const std::string& help,
                 double* out);
  Parser& Integer(const std::string& name, const std::string& metavar, const std::string& help,
                  long* out);
  Parser& Flag(const std::string& name, const std::string& help, bool* out);
  // Positional arguments collected into *out (min_count required).
  Parser& Positional(const std::string& metavar, const std::string& help,
                     std::vector<std::string>* out, std::size_t min_count = 0);

  // Parses argv[first..argc). Returns 0 to continue, -1 after --help was
  // printed (the command should exit 0), or 2 after a usage error (a one-line
  // message went to stderr). Use: if (int rc = p.Parse(argc, argv)) return Done(rc);
  int Parse(int argc, char** argv, int first = 1);
  std::string Usage() const;

 private:
  struct Opt {
    std::string name, metavar, help;
    enum Kind { kString, kRepeated, kNumber, kInteger, kFlag } kind;
    void* out;
    bool required = false;
    bool seen = false;
  };
  std::string command_, summary_;
  std::vector<Opt> opts_;
  std::string pos_metavar_, pos_help_;
  std::vector<std::string>* positional_ = nullptr;
  std::size_t pos_min_ = 0;
};

// Exit code for a non-zero Parse() result.
inline int Done(int parse_rc) { return parse_rc < 0 ? 0 : parse_rc; }

// Prints "afford: <message>" to stderr and returns 1.
int Fail(const std::string& message);

}  // namespace afford::cli
