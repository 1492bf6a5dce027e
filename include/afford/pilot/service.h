// afford/pilot/service.h — what the afford.pilot/1 messages mean
// (docs/PILOT.md): a pilot::Handler over a strategy::PilotSession on a
// simulated world and a memory. The server (server.h) owns transport,
// tokens, limits and roles and passes the pilot's messages here, one at a
// time on one worker thread; Stop() may come from any thread.
//
// Message types handled: command, pipeline (camera or cloud file, crop;
// continuous is one perception per message), evaluate, explain, field,
// cloud, image, undo. Every field is validated; a bad message, one that does
// not apply now (execute before an OAC is chosen) or an unknown type gets
// {"type": "error", "id", "message"} — one line naming the field, e.g.
// "command.delta: expected [x, y, z]" — and changes nothing. Effects are
// broadcast (scene, selection, proposals, progress, outcome, log).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "afford/core/result.h"
#include "afford/pilot/handler.h"
#include "afford/strategy/pilot.h"

namespace afford::pilot {

struct ServiceOptions {
  std::string world = "walkman";  // bundled name or path
  std::string robot;              // "" = strategy::DefaultRobot(world)
  std::string db;                 // "" = a fresh OUT/memory.db; else that memory, kept
  std::uint64_t seed = 1;         // camera noise of every perception
  std::string out;                // output folder (required; report.json, memory.db)
  int threads = 0;                // capture and perception (0 = all cores)
};

class Service : public Handler {
 public:
  using Options = ServiceOptions;
  // Opens the session (world, robot, memory) and perceives once. Errors:
  // those of strategy::PilotSession::Open.
  static Result<std::unique_ptr<Service>> Open(const ServiceOptions& options);

  Json Welcome() override;
  std::vector<Json> Snapshot() override;
  void Handle(int client, const Json& message, const Send& send) override;
  void Stop() override { session_->Stop(); }

  // The messages (also for tests and Snapshot).
  Json StateMessage();
  Json SceneMessage() const;
  Json SelectionMessage() const;
  strategy::PilotSession& session() { return *session_; }

 private:
  Service() = default;
  Result<Json> Dispatch(const Json& m);
  Result<Json> Command(const Json& m);
  Result<Json> Pipeline(const Json& m);
  Result<Json> Evaluate(const Json& m);
  Result<Json> Explain(const Json& m);
  Result<Json> Field(const Json& m);
  Result<Json> Cloud(const Json& m);
  Result<Json> Image(const Json& m);
  Result<Json> Undo();
  Result<Json> ProposalsMessage();
  void Broadcast(const strategy::PilotResult& r);
  void Emit(const Json& message) const;
  void Log(const std::string& line) const;

  std::unique_ptr<strategy::PilotSession> session_;
  std::string world_;
  const Send* send_ = nullptr;   // during Handle: where broadcasts go
  std::string captured_;         // ISO time of the latest scene's frame
};

}  // namespace afford::pilot
