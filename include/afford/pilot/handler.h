// afford/pilot/handler.h — the seam between the pilot server's transport
// (server.h: HTTP, WebSocket, tokens, limits, roles) and what the messages
// mean (service.h: the pilot session over a simulated world and a memory).
// docs/PILOT.md is the protocol.
//
// The server owns connections and control. It answers `hello`,
// `take_control`, `release_control`, `ping` and `stop` itself (stop also
// calls Handler::Stop at once, from the connection's thread), refuses a
// viewer's messages of a type for which NeedsControl() is true, and passes
// every other parsed message to Handler::Handle on one worker thread, one
// message at a time, in arrival order. Handle replies and broadcasts
// through `send`; it may run for seconds (an OAC executes) and must return
// soon after Stop().
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace afford::pilot {

using Json = nlohmann::json;

// Send a JSON text message to one client (client id > 0) or to every
// connected client (kBroadcast). Safe to call from any thread.
inline constexpr int kBroadcast = 0;
using Send = std::function<void(int client, const Json& message)>;

// Message types only the pilot in control may send (docs/PILOT.md "Roles").
bool NeedsControl(std::string_view type);

class Handler {
 public:
  virtual ~Handler() = default;
  // The handler's part of `welcome` (world, robot, oacs, affordances,
  // presets, views); the server adds protocol, client and role.
  virtual Json Welcome() = 0;
  // Messages a newly connected client receives after `welcome` (the
  // current `state`, the latest `scene`, the `selection`), in order.
  // Called on the worker thread.
  virtual std::vector<Json> Snapshot() = 0;
  // One message (already parsed, `type` a string). Validation of its fields
  // is the handler's: a bad one gets {"type": "error", "id": …, "message": …}
  // sent to `client`, never an exception.
  virtual void Handle(int client, const Json& message, const Send& send) = 0;
  // Emergency stop: any thread, any time; the running OAC (if any) stops
  // within one physics step and its outcome is "stopped".
  virtual void Stop() = 0;
};

}  // namespace afford::pilot
