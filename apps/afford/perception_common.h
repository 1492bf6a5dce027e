// perception_common.h — what `afford detect`, `afford eval segmentation` and
// `afford bench perception` share: perception options on the command line,
// loading (and registering) input clouds, and the coloured-cloud PLY.
#pragma once

#include <chrono>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "afford/io/ply.h"
#include "afford/perception/cloud.h"
#include "afford/perception/pipeline.h"
#include "afford/perception/preset.h"
#include "afford/perception/registration.h"
#include "cli.h"

namespace afford::cmd {

// The eight affordances timed in thesis §7.4 (S4 of the benchmark).
inline const std::vector<std::string>& ThesisAffordances() {
  static const std::vector<std::string> k = {"G-Prismatic", "G-Platform", "Grasp", "Support",
                                             "Lean",        "Push",       "Pull",  "Turn"};
  return k;
}

struct PerceptionArgs {
  std::string preset = "default";
  std::string segmentation, primitives, up, pose, poses;
  bool icp = false, verbose = false;
  long threads = -1;

  void Register(cli::Parser& p, bool inputs) {
    p.Option("--preset", "NAME|FILE",
             "parameter preset: default, organized, graph, thesis, lccp, region, euclidean, none, or a preset file", &preset);
    p.Option("--segmentation", "M", "override the preset: graph, organized, lccp, region, euclidean, none", &segmentation);
    p.Option("--primitives-method", "M", "override the preset: fit (fast) or ransac (thesis Algorithm 1)", &primitives);
    p.Option("--up", "auto|X,Y,Z", "world up vector (default auto: from the largest near-horizontal plane)", &up);
    p.Flag("--verbose", "show PCL's (and qhull's) diagnostics on stderr", &verbose);
    if (inputs) {
      p.Option("--pose", "T", "sensor-to-world pose 'tx ty tz qw qx qy qz' (or 16 numbers) for every cloud", &pose);
      p.Option("--poses", "FILE", "JSON list of clouds with poses (afford.poses/1), registered into one scene", &poses);
      p.Flag("--icp", "refine registered clouds with ICP (PCL)", &icp);
    }
  }

  Result<perception::PipelineOptions> Resolve() const {
    perception::SetLibraryDiagnostics(verbose);
    auto o = perception::LoadPresetByName(preset);
    if (!o) return o.error();
    if (!segmentation.empty()) {
      auto m = perception::SegmentationMethodFromString(segmentation);
      if (!m) return Fail("--segmentation: ", m.message());
      o->segmentation.method = *m;
      if (*m != perception::SegmentationMethod::kOrganized && o->preprocess.voxel_leaf == 0 &&
          *m != perception::SegmentationMethod::kNone)
        o->preprocess.voxel_leaf = 0.02;  // PCL methods work on the 2 cm voxel grid
    }
    if (!primitives.empty()) {
      auto m = perception::PrimitiveMethodFromString(primitives);
      if (!m) return Fail("--primitives-method: ", m.message());
      o->primitives.method = *m;
    }
    if (!up.empty() && up != "auto") {
      std::string t = up;
      for (char& c : t) if (c == ',') c = ' ';
      std::istringstream in(t);
      double x, y, z;
      if (!(in >> x >> y >> z)) return Fail("--up: expected auto or X,Y,Z, got '", up, "'");
      o->up = Eigen::Vector3d(x, y, z);
    }
    if (threads >= 0) o->threads = static_cast<int>(threads);
    if (auto st = o->Validate(); !st) return st.error();
    return o;
  }

  // Loads the positional files (and the --poses list), registering several
  // clouds into one; progress on stderr when there is more than one.
  Result<perception::Cloud> Load(const std::vector<std::string>& files, double* load_ms) const {
    std::vector<perception::PosedFile> inputs;
    perception::LoadOptions lo;
    if (!pose.empty()) {
      auto p = perception::ParsePose(pose);
      if (!p) return Fail("--pose: ", p.message());
      lo.pose = *p;
    }
    for (const auto& f : files) inputs.push_back({f, lo.pose});
    if (!poses.empty()) {
      auto list = perception::LoadPoseList(poses);
      if (!list) return list.error();
      for (auto& pf : *list) inputs.push_back(pf);
    }
    if (inputs.empty()) return Fail("no input clouds (give CLOUD files or --poses FILE)");
    std::vector<perception::Cloud> clouds;
    const auto t0 = std::chrono::steady_clock::now();
    for (std::size_t k = 0; k < inputs.size(); ++k) {
      perception::LoadOptions o;
      o.pose = inputs[k].pose;
      auto c = perception::LoadCloud(inputs[k].file, o);
      if (!c) return c.error();
      if (inputs.size() > 1)
        std::fprintf(stderr, "[%zu/%zu] %s: %zu points (%zu non-finite dropped)\n", k + 1, inputs.size(),
                     inputs[k].file.c_str(), c->size(), c->dropped);
      clouds.push_back(std::move(*c));
    }
    perception::RegistrationOptions ro;
    ro.icp = icp;
    auto merged = perception::Register(std::move(clouds), ro);
    if (load_ms) *load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!merged) return merged.error();
    if (inputs.size() > 1)
      std::fprintf(stderr, "registered %zu clouds: %zu points\n", inputs.size(), merged->size());
    return merged;
  }
};

// Colour of primitive k (stable hash); unlabelled points grey.
inline void PrimitiveColour(int k, std::uint8_t* r, std::uint8_t* g, std::uint8_t* b) {
  if (k < 0) { *r = *g = *b = 110; return; }
  const std::uint32_t x = static_cast<std::uint32_t>(k + 1) * 2654435761u;
  *r = static_cast<std::uint8_t>(64 + (x >> 24) % 192);
  *g = static_cast<std::uint8_t>(64 + (x >> 16) % 192);
  *b = static_cast<std::uint8_t>(64 + (x >> 8) % 192);
}

inline Status WriteLabelledPly(const perception::Cloud& c, const std::vector<int>& primitive_of_point,
                               const std::string& path) {
  std::vector<io::ColouredPoint> pts;
  pts.reserve(c.finite());
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (!c.valid(i)) continue;
    io::ColouredPoint q{c.points[i].x(), c.points[i].y(), c.points[i].z(), 0, 0, 0};
    PrimitiveColour(primitive_of_point[i], &q.r, &q.g, &q.b);
    pts.push_back(q);
  }
  return io::WritePly(path, pts);
}

}  // namespace afford::cmd
