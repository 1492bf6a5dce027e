// afford/hierarchy/embodiment.h — body-scaled parameters of a robot (thesis
// Table A.1; SPEC §7). Shipped robots live in data/robots/<name>.json; a user
// robot is a file of the same schema (docs/FORMATS.md):
//   {"schema": "afford.robot/1", "name": "myrobot",
//    "hand_length": 0.17, "hand_breadth": 0.10, "hand_aperture": 0.13,
//    "forehand_length": 0.095, "shoulder_length": 0.40}
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "afford/core/result.h"

namespace afford::hierarchy {

// Where the robot's hands can go (used by sim/reach.h; never changes belief,
// SPEC §11). Frame B: the robot base (site robot_base: x forward, y left, z up).
// File object "reach" (optional; docs/FORMATS.md). Defaults: the human's
// envelope scaled by hand_length / 0.1971 (DefaultReach).
struct ReachModel {
  std::vector<std::array<double, 3>> shoulders;  // p_B of each shoulder (m); [0] left, [1] right
  double min_reach = 0.2;    // min |contact − shoulder| (m)
  double max_reach = 0.75;   // max |contact − shoulder| (m)
  double min_height = 0.0;   // contact height above the base (m): lowest a hand gets
  double max_height = 2.0;   // highest (m)
  // Allowed grasp directions z (pose frame, SPEC §3) as unit vectors in B; a
  // pose is allowed when its z is within approach_cone (rad) of one of them.
  std::vector<std::array<double, 3>> approach;
  double approach_cone = 1.0471975511965976;  // 60°
};

// Force limits and distances of the validation actions (sim/actions.h).
// File object "actions" (optional, each field optional; docs/FORMATS.md).
struct ActionLimits {
  double weight = 75;            // robot mass (kg): Support presses support_share·weight·g
  double support_share = 0.25;   // share of the weight put on one hand
  double lean_force = 60;        // Lean: sideways press (N)
  double push_force = 60;        // Push: F_max (N)
  double pull_force = 60;        // Pull: F_max (N)
  double turn_force = 60;        // Turn: F_max at the rim, tangential (N)
  double grip_force = 40;        // finger closing force, each finger (N)
  double payload = 3;            // Lift: largest mass one hand lifts (kg)
  double hold_pull = 10;         // Hold/G-Prismatic: pull the grasp must withstand (N)
  double approach_distance = 0.08;  // start of the straight approach before the pose (m)
  double push_distance = 0.02;   // Push: motion that confirms (m)
  double lift_height = 0.05;     // Lift: raise (m)
  double pull_distance = 0.05;   // Pull: pull back (m)
  double turn_angle = 0.5235987755982988;  // Turn: 30° (rad)
  double support_yield = 0.01;   // Support/Lean: largest yield that confirms (m)
  double normal_tolerance = 0.3490658503988659;  // Support/Lean: ε of the contact normal (20°, rad)
};

struct Embodiment {
  std::string name;
  double beta_L = 0;   // hand length (m)
  double beta_B = 0;   // hand breadth (m)
  double beta_A = 0;   // hand aperture (m)
  double beta_F = 0;   // forehand length: depth a hand wraps around (m)
  double beta_sh = 0;  // shoulder length: largest distance between two hands (m)
  ReachModel reach;     // DefaultReach(*this) when the file has no "reach"
  ActionLimits actions; // defaults above when the file has no "actions"
  Status Validate() const;
};

// The human envelope (shoulders at 1.45 m, ±β_sh/2; reach 0.2–0.75 m; any
// height; approach from the front, above, below and the sides within 60°)
// scaled by e.beta_L / 0.1971 (thesis Table A.1's human hand length).
ReachModel DefaultReach(const Embodiment& e);

// Names of the shipped robots: human, armar3, armar4, walkman.
std::vector<std::string> BuiltinRobots();

// `name_or_path` is a shipped robot name or a path to a robot file.
// Errors: "unknown robot 'foo' (expected human, armar3, armar4, walkman or a
// path to a robot file)", or the file's parse/validation error.
Result<Embodiment> LoadEmbodiment(std::string_view name_or_path);
Result<Embodiment> ParseEmbodiment(std::string_view json_text, std::string_view source_name);

// Directory with the shipped data (robots/, hierarchy/, scenes/). Uses
// $AFFORD_DATA_DIR if set, else the source tree's data/ folder.
std::string DataDir();

}  // namespace afford::hierarchy
