// Helpers of the command-line tests (afford_cli_test.cc, sim_cli_test.cc):
// run the afford binary (AFFORD_BIN) and capture exit code, stdout, stderr.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

namespace afford::testing_cli {

// A path in the temporary folder, per process: ctest runs the cases of a
// test file as separate processes, side by side.
inline std::string Tmp(const std::string& name) {
  return ::testing::TempDir() + "afford_cli_" + std::to_string(::getpid()) + "_" + name;
}

struct CmdResult {
  int code;
  std::string out, err;
};

// Runs `afford ARGS` through the shell.
inline CmdResult Afford(const std::string& args) {
  const std::string errfile = Tmp("stderr.txt");
  const std::string cmd = std::string(AFFORD_BIN) + " " + args + " 2>" + errfile;
  CmdResult r{};
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(errfile);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  return r;
}

}  // namespace afford::testing_cli
