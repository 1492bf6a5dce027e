// afford/strategy/pilot.h — pilot commands (thesis §6.2; docs/FORMATS.md
// "afford.pilot-script/1"): the vocabulary with which a pilot drives the
// robot through the affordance system — the same commands the browser pilot
// sends. A script is a JSON list of them, run in order by `afford run walkman
// --pilot FILE` (or any scenario's world with --pilot).
//
//   {"command": "perceive"}                       perceive again from the current base
//   {"command": "select", "primitive": 3}         select a primitive of the latest scene by id,
//   {"command": "select", "point": [x, y, z]}     or the one whose surface is nearest a point (a click)
//   {"command": "oac", "name": "remove"}          choose an OAC for the selected primitive
//   {"command": "proposal", "index": 0}           choose one of its proposals (default 0, the best)
//   {"command": "shift", "delta": [dx, dy, dz], "hand": 0}
//                                                 shift the chosen pose of a hand (W, metres)
//   {"command": "base", "position": [x, y, z], "yaw": 0.0}
//                                                 set the robot base (SPEC §11); omitted: placed by rule
//   {"command": "execute", "parameters": {"lift_height": 0.2}, "force": false}
//                                                 run the chosen OAC (proposal or shifted poses)
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "afford/core/result.h"

namespace afford::strategy {

struct PilotCommand {
  enum class Type { kPerceive, kSelect, kOac, kProposal, kShift, kBase, kExecute } type = Type::kPerceive;
  int primitive = 0;                           // select by id (0: by point)
  std::optional<Eigen::Vector3d> point;        // select by point; base position
  std::string name;                            // oac
  int index = 0;                               // proposal
  int hand = 0;                                // shift
  Eigen::Vector3d delta = Eigen::Vector3d::Zero();  // shift
  double yaw = 0;                              // base
  std::map<std::string, double> parameters;    // execute
  bool force = false;                          // execute
};

// {"schema": "afford.pilot-script/1", "commands": [...]} or a bare list.
// Errors name the source and the command: "p.json: commands[2].command:
// 'grab' is not a pilot command (perceive, select, oac, proposal, shift,
// base, execute)".
Result<std::vector<PilotCommand>> ParsePilotScript(std::string_view json_text, std::string_view source);

}  // namespace afford::strategy
