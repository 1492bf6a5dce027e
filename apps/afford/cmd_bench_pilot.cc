// afford bench pilot — the pilot server's load test on loopback
// (afford::pilot::RunLoad; docs/RESULTS.md): one pilot and N viewers, a
// broadcast per pilot command; errors and the send-to-receipt latency.
#include <cstdio>

#include "afford/pilot/load.h"
#include "cli.h"
#include "commands.h"

namespace afford::cmd {

int BenchPilot(int argc, char** argv) {
  pilot::LoadOptions o;
  long viewers = o.viewers, payload = o.payload, threads = o.server_threads;
  double period_ms = o.period_s * 1000;
  cli::Parser p("afford bench pilot",
                "Load test of the pilot server on 127.0.0.1 (any free port) with a built-in handler: one pilot\n"
                "sends a command every --period-ms, each answered by a broadcast to all; N viewers receive.\n"
                "Prints the errors and the 50th/99th-percentile latency from the pilot's send to each\n"
                "viewer's receipt. Exit status 1 when a broadcast was lost or an error came back.");
  p.Integer("--viewers", "N", "viewers (default 20)", &viewers);
  p.Number("--seconds", "S", "duration (default 60)", &o.seconds);
  p.Number("--period-ms", "MS", "between two pilot commands (default 50)", &period_ms);
  p.Integer("--payload", "B", "padding bytes in each broadcast (default 1024)", &payload);
  p.Integer("--threads", "N", "server I/O threads (default 2)", &threads);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  o.viewers = static_cast<int>(viewers);
  o.payload = static_cast<int>(payload);
  o.server_threads = static_cast<int>(threads);
  o.period_s = period_ms / 1000;
  auto r = pilot::RunLoad(o);
  if (!r) return cli::Fail(r.message());
  std::printf("bench pilot: %d viewers + 1 pilot, %.1f s, %ld commands (every %.0f ms)\n", r->viewers, r->seconds,
              r->sent, period_ms);
  std::printf("broadcasts received %ld of %ld, errors %ld\n", r->received, r->expected, r->errors);
  for (const auto& e : r->first_errors) std::printf("  error: %s\n", e.c_str());
  std::printf("latency send -> viewer receipt (ms): p50 %.2f | p99 %.2f | max %.2f\n", r->p50_ms, r->p99_ms,
              r->max_ms);
  std::printf("bytes to one viewer: %llu\n", static_cast<unsigned long long>(r->bytes_out));
  return r->errors == 0 && r->received == r->expected ? 0 : 1;
}

}  // namespace afford::cmd
