// afford/pilot/server.h — the pilot interface's transport (docs/PILOT.md,
// "Transport" and "Roles"): HTTP for the web bundle and one WebSocket per
// client at /ws, the token, size and rate limits, hello/welcome, control
// (one pilot at a time), ping, the emergency stop and per-client stats.
// Every other message goes to the Handler (handler.h) on one worker thread,
// in arrival order.
//
//   pilot::Server server({.bind = "127.0.0.1", .port = 8080});
//   if (auto st = server.Start(&service); !st) ...;
//   std::printf("%s\n", server.url().c_str());
//   ... server.Stop();
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "afford/core/result.h"
#include "afford/pilot/handler.h"

namespace afford::pilot {

inline constexpr const char* kProtocol = "afford.pilot/1";

struct ServerOptions {
  std::string bind = "127.0.0.1";  // an IPv4 or IPv6 address
  int port = 8080;                 // 0 = any free port (Server::port() says which)
  // "" = none on exactly 127.0.0.1; on any other bind a 128-bit random hex
  // token is generated (Server::token()). When set, every request needs it.
  std::string token;
  std::string web_root;                   // "" = WebRoot()
  std::size_t max_message = 64 * 1024;    // bytes; larger closes with 1009
  int rate = 200;                         // messages per second per client
  int max_clients = 64;                   // WebSocket clients at once
  std::size_t max_pending = 32u << 20;    // queued outgoing bytes per client; above: dropped
  int threads = 2;                        // I/O threads (the handler has its own one)
  double stats_period_s = 1.0;            // `stats` to every client
};

// Where the web bundle is served from: $AFFORD_WEB_DIR when set and not
// empty; else DataDir()/web when it exists (installed); else the build
// tree's web/ folder (build/web, compiled in).
std::string WebRoot();

// 32 hex digits from std::random_device.
std::string RandomToken();

class Server {
 public:
  explicit Server(ServerOptions options = {});
  ~Server();  // Stop()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds, listens and starts the I/O threads and the worker. The handler
  // must outlive Stop(). Fails (one line) on a bad address, a port in use,
  // bad options, or a second Start.
  Status Start(Handler* handler);
  // Stops the running OAC (Handler::Stop), closes every connection, joins
  // the threads. Idempotent.
  void Stop();

  int port() const;                  // the bound port (after Start)
  const std::string& token() const;  // "" = none
  // http://BIND:PORT/ with ?token=… when a token is needed.
  std::string url() const;
  const ServerOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace afford::pilot
