// afford/hierarchy/embodiment.h — body-scaled parameters of a robot (thesis
// Table A.1; SPEC §7). Shipped robots live in data/robots/<name>.json; a user
// robot is a file of the same schema (docs/FORMATS.md):
//   {"schema": "afford.robot/1", "name": "myrobot",
//    "hand_length": 0.17, "hand_breadth": 0.10, "hand_aperture": 0.13,
//    "forehand_length": 0.095, "shoulder_length": 0.40}
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "afford/core/data_dir.h"
#include "afford/core/result.h"

namespace afford::hierarchy {

struct Embodiment {
  std::string name;
  double beta_L = 0;   // hand length (m)
  double beta_B = 0;   // hand breadth (m)
  double beta_A = 0;   // hand aperture (m)
  double beta_F = 0;   // forehand length: depth a hand wraps around (m)
  double beta_sh = 0;  // shoulder length: largest distance between two hands (m)
  Status Validate() const;
};

// Names of the shipped robots: human, armar3, armar4, walkman.
std::vector<std::string> BuiltinRobots();

// `name_or_path` is a shipped robot name or a path to a robot file.
// Errors: "unknown robot 'foo' (expected human, armar3, armar4, walkman or a
// path to a robot file)", or the file's parse/validation error.
Result<Embodiment> LoadEmbodiment(std::string_view name_or_path);
Result<Embodiment> ParseEmbodiment(std::string_view json_text, std::string_view source_name);

// Directory with the shipped data (robots/, hierarchy/, scenes/): see
// afford/core/data_dir.h for how it is found.
using afford::DataDir;

}  // namespace afford::hierarchy
