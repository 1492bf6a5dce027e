// afford/io/ply.h — binary little-endian PLY export of coloured points, for
// viewers (MeshLab, CloudCompare, Open3D, RViz via conversion).
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "afford/belief/belief.h"
#include "afford/core/result.h"
#include "afford/sampling/sampling.h"

namespace afford::io {

struct ColouredPoint {
  float x, y, z;
  std::uint8_t r, g, b;
};

Status WritePly(const std::string& path, std::span<const ColouredPoint> points);

// Colour of a belief value (thesis Fig. 4.4, SPEC §4): hue from red (v = 0) to
// green (v = 1) by decision value v, fixed saturation 0.9, lightness from
// 0.35 (certain) to 0.85 (u = 1).
void BeliefColour(belief::Mass m, std::uint8_t* r, std::uint8_t* g, std::uint8_t* b);

// Points of a belief field over a sampling: one point per contact, coloured by
// the pose of that contact with the highest E(a+), offset 5 mm against the
// grasp direction so faces and edges stay visible.
void AppendFieldPoints(const sampling::Sampling& s, belief::ConstFieldRef field,
                       std::vector<ColouredPoint>* out);

}  // namespace afford::io
