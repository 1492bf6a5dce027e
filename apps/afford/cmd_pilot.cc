// afford pilot — serves the browser pilot interface (docs/PILOT.md): the web
// bundle and the afford.pilot/1 WebSocket (afford::pilot::Server) over the
// pilot service of a simulated world (afford::pilot::Service), until SIGINT
// or SIGTERM.
#include <csignal>
#include <cstdio>
#include <memory>
#include <pthread.h>
#include <string>

#include "afford/pilot/server.h"
#include "afford/pilot/service.h"
#include "cli.h"
#include "commands.h"

namespace afford::cmd {
namespace {

struct PilotArgs {
  std::string world, db, robot, out;
  long seed = 1;
};

// What answers the messages: the pilot service over the world (or memory).
Result<std::unique_ptr<pilot::Handler>> OpenHandler(const PilotArgs& a) {
  pilot::ServiceOptions so;
  so.world = a.world;
  so.db = a.db;
  so.robot = a.robot;
  so.seed = static_cast<std::uint64_t>(a.seed);
  so.out = a.out;
  auto s = pilot::Service::Open(so);
  if (!s) return s.error();
  return std::unique_ptr<pilot::Handler>(std::move(*s));
}

// SIGINT and SIGTERM blocked in this thread and in every thread started
// after it (the service's, the server's), so that sigwait receives them.
sigset_t BlockStopSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

std::string WorldName(pilot::Handler& h, const PilotArgs& a) {
  const pilot::Json w = h.Welcome();
  if (w.is_object() && w.contains("world") && w["world"].is_string()) return w["world"].get<std::string>();
  return !a.world.empty() ? a.world : a.db;
}

}  // namespace

int Pilot(int argc, char** argv) {
  PilotArgs a;
  pilot::ServerOptions o;
  long port = o.port;
  cli::Parser p("afford pilot",
                "Serves the pilot interface (docs/PILOT.md) on http://BIND:PORT/: a web page and the\n"
                "afford.pilot/1 WebSocket at /ws over a simulated world. Any --bind but 127.0.0.1 needs a\n"
                "token on every request (--token, or a random one printed in the address). Ctrl-C stops.");
  p.Option("--world", "W", "MJCF file or bundled world (default walkman)", &a.world);
  p.Option("--db", "F", "observation memory to continue in (kept; default: a fresh OUT/memory.db)", &a.db);
  p.Option("--robot", "R", "robot name or file (default: the world's)", &a.robot);
  p.Option("--bind", "A", "address to listen on (default 127.0.0.1)", &o.bind);
  p.Integer("--port", "P", "port, 0 = any free one (default 8080)", &port);
  p.Option("--token", "T", "token every request must carry (default: none on 127.0.0.1, else random)", &o.token);
  p.Integer("--seed", "N", "camera noise seed (default 1)", &a.seed);
  p.Option("--out", "DIR", "folder for the session's memory and report (default out/pilot)", &a.out);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  if (a.world.empty()) a.world = "walkman";
  if (a.out.empty()) a.out = "out/pilot";
  if (port < 0 || port > 65535) return cli::Fail("pilot: --port: expected 0..65535");
  if (a.seed < 0) return cli::Fail("pilot: --seed: expected >= 0");
  o.port = static_cast<int>(port);
  const sigset_t stop = BlockStopSignals();
  auto handler = OpenHandler(a);
  if (!handler) return cli::Fail("pilot: " + handler.message());
  pilot::Server server(o);
  if (auto st = server.Start(handler->get()); !st) return cli::Fail(st.message());
  std::printf("afford pilot: serving %s on %s (Ctrl-C stops)\n", WorldName(**handler, a).c_str(),
              server.url().c_str());
  std::fflush(stdout);
  int sig = 0;
  sigwait(&stop, &sig);
  std::printf("afford pilot: stopping (%s)\n", sig == SIGINT ? "SIGINT" : "SIGTERM");
  server.Stop();
  return 0;
}

}  // namespace afford::cmd
