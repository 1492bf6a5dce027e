// afford/perception/preset.h — segmentation/primitive parameter presets as
// JSON files (data/presets/*.json), the thesis's "predefined set of
// segmentation parameters" that a pilot picks. Schema "afford.preset/1":
//   {"schema": "afford.preset/1", "name": "default",
//    "preprocess": {"voxel_leaf": 0, "grid_step": 2, "normals": "integral", ...},
//    "segmentation": {"method": "organized", "neighbor_angle": 0.14, ...},
//    "primitives": {"method": "fit", "distance_threshold": 0.01, ...},
//    "up": [0,0,1] | "auto"}
// Every key is optional (missing: the DefaultOptions() value); unknown keys
// are errors, so typos do not pass silently.
#pragma once

#include <string>
#include <string_view>

#include "afford/core/result.h"
#include "afford/perception/pipeline.h"

namespace afford::perception {

Result<PipelineOptions> ParsePreset(std::string_view json_text, std::string_view source_name);
Result<PipelineOptions> LoadPreset(const std::string& path);
// A shipped preset name ("default", "organized", "graph", "thesis", "lccp", "region", "euclidean", "none")
// from data/presets/, or a path.
Result<PipelineOptions> LoadPresetByName(const std::string& name_or_path);
std::string PresetToJson(const PipelineOptions& o);

}  // namespace afford::perception
