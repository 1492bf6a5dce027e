// afford/io/primitives_json.h — the primitives file (SPEC §9, contract):
//   {"schema": "afford.primitives/1", "up": [0,0,1],
//    "primitives": [
//      {"id": 1, "type": "plane", "normal": [..], "polygon": [[x,y,z],..], "thickness": 0.01},
//      {"id": 2, "type": "cylinder", "point": [..], "axis": [..], "radius": r, "length": l},
//      {"id": 3, "type": "sphere", "center": [..], "radius": r}]}
// Optional per primitive: "offset" (planes), "two_sided" (planes), "name",
// and, written by `afford detect`, "inliers" (count), "residual_rms",
// "segment". Readers reject other major versions of the schema.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "afford/core/result.h"
#include "afford/geometry/primitive.h"

namespace afford::io {

struct PrimitiveScene {
  geometry::Vec3 up = geometry::Vec3::UnitZ();
  std::vector<geometry::Primitive> primitives;
  std::vector<std::string> names;  // (primitives), "" when unnamed
};

// Parses and validates; every error is one line naming the source and field,
// e.g. "scene.json: primitives[3].radius: expected a positive number, got 0".
Result<PrimitiveScene> ParsePrimitives(std::string_view json_text, std::string_view source_name);
Result<PrimitiveScene> ReadPrimitivesFile(const std::string& path);

std::string WritePrimitives(const PrimitiveScene& scene);
Status WritePrimitivesFile(const PrimitiveScene& scene, const std::string& path);

// Reads a whole file; error "path: cannot open (reason)".
Result<std::string> ReadTextFile(const std::string& path);
Status WriteTextFile(const std::string& path, std::string_view text);

}  // namespace afford::io
