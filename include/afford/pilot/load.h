// afford/pilot/load.h — the pilot server's bounded load test on loopback
// (`afford bench pilot`, docs/RESULTS.md): one pilot and `viewers` viewers
// for `seconds`; the pilot sends a command every `period_s` to which the
// handler answers with a broadcast; the latency is from the pilot's send to
// each viewer's receipt of that broadcast (one process, one steady clock).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "afford/core/result.h"

namespace afford::pilot {

struct LoadOptions {
  int viewers = 20;
  double seconds = 60;
  double period_s = 0.05;      // between two pilot commands
  int payload = 1024;          // bytes of padding in each broadcast
  int server_threads = 2;      // ServerOptions::threads
};

struct LoadReport {
  int viewers = 0;
  double seconds = 0;            // as run
  long sent = 0;                 // pilot commands
  long expected = 0;             // broadcasts due to viewers: sent × viewers
  long received = 0;             // broadcasts the viewers received
  long errors = 0;               // error replies, failed or cut connections
  std::vector<std::string> first_errors;  // up to 5, one line each
  double p50_ms = 0, p99_ms = 0, max_ms = 0;
  std::uint64_t bytes_out = 0;   // to one viewer, from its last `stats`
};

// Runs the server with a built-in handler (a broadcast per command) on
// 127.0.0.1, any free port. Fails only when the server cannot start.
Result<LoadReport> RunLoad(const LoadOptions& options);

}  // namespace afford::pilot
