// Encoding of scenes, fields, clouds, images and explanations as the JSON
// messages of afford.pilot/1 (docs/PILOT.md). Internal to src/pilot.
#pragma once

#include <cstddef>
#include <string>

#include <nlohmann/json.hpp>

#include "afford/fusion/fusion.h"
#include "afford/perception/cloud.h"
#include "afford/sampling/sampling.h"

namespace afford::pilot::internal {

using Json = nlohmann::json;

std::string Base64(const void* data, std::size_t bytes);
Json Vec(const Eigen::Vector3d& v);

// {"id", "type", "box", "shape", "affordances"} of a scene message.
Json PrimitiveJson(const geometry::Primitive& p, const hierarchy::PrimitiveEvaluation& ev,
                   const hierarchy::Hierarchy& h);
// Positions of the contacts quantised to uint16 over their bounding box
// (p = origin + scale · q), values the max E over the rotations at each
// contact as uint8 (E · 255). Fills contacts, origin, scale, positions, values.
Json FieldJson(const sampling::Sampling& s, const belief::Field& f);
// Finite points quantised to int16 about their bounding box's centre
// (p = origin + scale · q); labels (int16, −1 none) when given (size = points).
Json CloudJson(const perception::Cloud& c, const std::vector<int>& labels);
// An organized cloud's depth along the optical axis, colour-mapped (near red,
// far blue, no return black) between min and max range, every `step`-th
// pixel, as a PNG: width, height, png (base64).
Json DepthImageJson(const perception::Cloud& organized, double min_range, double max_range, int step);
// The hierarchy's chain from `node` down to the property functions at pose
// `sample` of primitive index pi: [{"node", "depth", "rule", "b", "d", "e",
// "threshold", "measured", "unit"}].
Json ExplainChain(const fusion::FusedScene& f, std::size_t pi, int node, std::size_t sample);

}  // namespace afford::pilot::internal
