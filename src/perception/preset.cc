// preset.cc — JSON parameter presets (schema afford.preset/1).
#include "afford/perception/preset.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "afford/core/data_dir.h"
#include "afford/core/file.h"

namespace afford::perception {
namespace {

using nlohmann::json;

struct Reader {
  std::string src, section;
  const json* obj = nullptr;
  std::vector<std::string> used;
  std::optional<Error> err;

  bool Has(const char* k) { used.push_back(k); return obj->contains(k); }
  std::string Where(const char* k) const { return src + ": " + section + "." + k; }
  void Num(const char* k, double* v) {
    if (err || !Has(k)) return;
    const auto& j = (*obj)[k];
    if (!j.is_number()) { err = Fail(Where(k), ": expected a number"); return; }
    *v = j.get<double>();
  }
  void Int(const char* k, int* v) {
    if (err || !Has(k)) return;
    const auto& j = (*obj)[k];
    if (!j.is_number_integer()) { err = Fail(Where(k), ": expected an integer"); return; }
    *v = j.get<int>();
  }
  void Uns(const char* k, unsigned* v) { int x = static_cast<int>(*v); Int(k, &x); *v = static_cast<unsigned>(x); }
  void Bool(const char* k, bool* v) {
    if (err || !Has(k)) return;
    const auto& j = (*obj)[k];
    if (!j.is_boolean()) { err = Fail(Where(k), ": expected true or false"); return; }
    *v = j.get<bool>();
  }
  template <class E, class F>
  void Enum(const char* k, E* v, F from) {
    if (err || !Has(k)) return;
    const auto& j = (*obj)[k];
    if (!j.is_string()) { err = Fail(Where(k), ": expected a string"); return; }
    auto r = from(j.get<std::string>());
    if (!r.ok()) { err = Fail(Where(k), ": ", r.message()); return; }
    *v = *r;
  }
  void Done() {
    if (err) return;
    for (auto it = obj->begin(); it != obj->end(); ++it)
      if (std::find(used.begin(), used.end(), it.key()) == used.end()) {
        err = Fail(src, ": ", section, ": unknown key '", it.key(), "'");
        return;
      }
  }
};

}  // namespace

Result<PipelineOptions> ParsePreset(std::string_view text, std::string_view source) {
  const std::string src(source);
  json j;
  try {
    j = json::parse(text);
  } catch (const std::exception& e) {
    return Fail(src, ": not valid JSON (", e.what(), ")");
  }
  if (!j.is_object()) return Fail(src, ": expected a JSON object");
  if (!j.contains("schema") || !j["schema"].is_string())
    return Fail(src, ": missing \"schema\" (expected \"afford.preset/1\")");
  const std::string schema = j["schema"];
  if (schema.rfind("afford.preset/", 0) != 0 || schema.substr(14, 1) != "1")
    return Fail(src, ": schema '", schema, "' not supported (expected afford.preset/1)");
  PipelineOptions o = DefaultOptions();
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    if (k == "schema" || k == "description") continue;
    if (k == "name") {
      if (!it->is_string()) return Fail(src, ": name: expected a string");
      o.name = it->get<std::string>();
    } else if (k == "threads") {
      if (!it->is_number_integer()) return Fail(src, ": threads: expected an integer");
      o.threads = it->get<int>();
    } else if (k == "open_extents") {
      if (!it->is_boolean()) return Fail(src, ": open_extents: expected true or false");
      o.open_extents = it->get<bool>();
    } else if (k == "up") {
      if (it->is_string() && *it == "auto") o.up.reset();
      else if (it->is_array() && it->size() == 3 && (*it)[0].is_number() && (*it)[1].is_number() && (*it)[2].is_number())
        o.up = Eigen::Vector3d((*it)[0].get<double>(), (*it)[1].get<double>(), (*it)[2].get<double>());
      else return Fail(src, ": up: expected \"auto\" or [x, y, z]");
    } else if (k == "preprocess" || k == "segmentation" || k == "primitives") {
      if (!it->is_object()) return Fail(src, ": ", k, ": expected an object");
      Reader r{src, k, &*it, {}, {}};
      if (k == "preprocess") {
        auto& p = o.preprocess;
        r.Num("voxel_leaf", &p.voxel_leaf);
        r.Num("unorganized_leaf", &p.unorganized_leaf);
        r.Int("grid_step", &p.grid_step);
        r.Enum("normals", &p.normals, NormalMethodFromString);
        r.Int("normal_window", &p.normal_window);
        r.Int("knn", &p.knn);
        r.Enum("knn_search", &p.knn_search, KnnSearchFromString);
        r.Num("max_depth_change", &p.max_depth_change);
        r.Num("noise_factor", &p.noise_factor);
        r.Num("min_tolerance", &p.min_tolerance);
        if (!r.err && r.Has("crop")) {
          const auto& c = (*it)["crop"];
          if (c.is_null()) p.crop.reset();
          else if (c.is_array() && c.size() == 6) {
            Eigen::Vector3f lo, hi;
            for (int a = 0; a < 3; ++a) {
              if (!c[a].is_number() || !c[a + 3].is_number()) return Fail(src, ": preprocess.crop: expected numbers");
              lo[a] = c[a].get<float>();
              hi[a] = c[a + 3].get<float>();
            }
            p.crop = Eigen::AlignedBox3f(lo, hi);
          } else return Fail(src, ": preprocess.crop: expected [xmin,ymin,zmin,xmax,ymax,zmax] or null");
        }
      } else if (k == "segmentation") {
        auto& s = o.segmentation;
        r.Enum("method", &s.method, SegmentationMethodFromString);
        r.Num("neighbor_distance", &s.neighbor_distance);
        r.Num("neighbor_angle", &s.neighbor_angle);
        r.Int("min_patch_cells", &s.min_patch_cells);
        r.Num("convex_tolerance", &s.convex_tolerance);
        r.Num("step_tolerance", &s.step_tolerance);
        r.Num("graph_angle", &s.graph_angle);
        r.Num("graph_curvature", &s.graph_curvature);
        r.Num("graph_plane_distance", &s.graph_plane_distance);
        r.Num("voxel_resolution", &s.voxel_resolution);
        r.Num("seed_resolution", &s.seed_resolution);
        r.Num("color_importance", &s.color_importance);
        r.Num("spatial_importance", &s.spatial_importance);
        r.Num("normal_importance", &s.normal_importance);
        r.Num("concavity_tolerance_deg", &s.concavity_tolerance_deg);
        r.Bool("sanity_criterion", &s.sanity_criterion);
        r.Int("min_segment_size", &s.min_segment_size);
        r.Num("smoothness", &s.smoothness);
        r.Num("curvature", &s.curvature);
        r.Int("region_neighbors", &s.region_neighbors);
        r.Num("cluster_tolerance", &s.cluster_tolerance);
      } else {
        auto& p = o.primitives;
        r.Enum("method", &p.method, PrimitiveMethodFromString);
        r.Num("distance_threshold", &p.distance_threshold);
        r.Num("normal_weight", &p.normal_weight);
        r.Int("max_iterations", &p.max_iterations);
        r.Int("tau_min", &p.tau_min);
        r.Int("tau_max", &p.tau_max);
        r.Int("min_inliers", &p.min_inliers);
        r.Num("cluster_tolerance", &p.cluster_tolerance);
        r.Num("plane_preference", &p.plane_preference);
        r.Num("min_radius", &p.min_radius);
        r.Num("max_radius", &p.max_radius);
        r.Num("max_cylinder_length", &p.max_cylinder_length);
        r.Bool("fit_cylinders", &p.fit_cylinders);
        r.Bool("fit_spheres", &p.fit_spheres);
        r.Num("assign_distance", &p.assign_distance);
        r.Num("curved_segment_share", &p.curved_segment_share);
        r.Bool("thin_cylinders", &p.thin_cylinders);
        r.Num("thin_min_radius", &p.thin_min_radius);
        r.Num("thin_max_radius", &p.thin_max_radius);
        r.Num("thin_band", &p.thin_band);
        r.Num("thin_elongation", &p.thin_elongation);
        r.Num("thin_noise_factor", &p.thin_noise_factor);
        r.Num("thin_plane_ratio", &p.thin_plane_ratio);
        r.Num("thin_wrap", &p.thin_wrap);
        r.Bool("thin_planes", &p.thin_planes);
        r.Int("thin_plane_parts", &p.thin_plane_parts);
        r.Num("thin_plane_rim", &p.thin_plane_rim);
        r.Bool("concave_boundary", &p.concave_boundary);
        r.Num("hull_alpha", &p.hull_alpha);
        r.Enum("boundary", &p.boundary, BoundaryFromString);
        r.Uns("seed", &p.seed);
      }
      r.Done();
      if (r.err) return *r.err;
    } else {
      return Fail(src, ": unknown key '", k, "'");
    }
  }
  if (Status s = o.Validate(); !s) return Fail(src, ": ", s.message());
  return o;
}

Result<PipelineOptions> LoadPreset(const std::string& path) {
  auto text = ReadFile(path, "preset file");
  if (!text) return text.error();
  return ParsePreset(*text, path);
}

Result<PipelineOptions> LoadPresetByName(const std::string& name) {
  namespace fs = std::filesystem;
  if (name.find('/') == std::string::npos && name.find(".json") == std::string::npos) {
    const std::string dir = DataDir();
    const std::string path = dir + "/presets/" + name + ".json";
    if (fs::exists(path)) return LoadPreset(path);
    if (name == "default") return DefaultOptions();
    if (name == "thesis") return ThesisOptions();
    if (name == "organized") return OrganizedOptions();
    return Fail("unknown preset '", name, "' (expected a file in ", dir, "/presets/ or a path)");
  }
  return LoadPreset(name);
}

std::string PresetToJson(const PipelineOptions& o) {
  json j;
  j["schema"] = "afford.preset/1";
  j["name"] = o.name;
  j["threads"] = o.threads;
  j["open_extents"] = o.open_extents;
  if (o.up) j["up"] = {o.up->x(), o.up->y(), o.up->z()};
  else j["up"] = "auto";
  const auto& p = o.preprocess;
  j["preprocess"] = {{"voxel_leaf", p.voxel_leaf}, {"unorganized_leaf", p.unorganized_leaf}, {"grid_step", p.grid_step},
                     {"normals", std::string(ToString(p.normals))}, {"normal_window", p.normal_window},
                     {"knn", p.knn}, {"knn_search", std::string(ToString(p.knn_search))},
                     {"max_depth_change", p.max_depth_change},
                     {"noise_factor", p.noise_factor}, {"min_tolerance", p.min_tolerance}};
  if (p.crop) {
    const auto& lo = p.crop->min();
    const auto& hi = p.crop->max();
    j["preprocess"]["crop"] = {lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z()};
  }
  const auto& s = o.segmentation;
  j["segmentation"] = {{"method", std::string(ToString(s.method))},
                       {"neighbor_distance", s.neighbor_distance}, {"neighbor_angle", s.neighbor_angle},
                       {"min_patch_cells", s.min_patch_cells}, {"convex_tolerance", s.convex_tolerance},
                       {"step_tolerance", s.step_tolerance}, {"graph_angle", s.graph_angle},
                       {"graph_curvature", s.graph_curvature},
                       {"graph_plane_distance", s.graph_plane_distance},
                       {"voxel_resolution", s.voxel_resolution}, {"seed_resolution", s.seed_resolution},
                       {"color_importance", s.color_importance}, {"spatial_importance", s.spatial_importance},
                       {"normal_importance", s.normal_importance},
                       {"concavity_tolerance_deg", s.concavity_tolerance_deg},
                       {"sanity_criterion", s.sanity_criterion}, {"min_segment_size", s.min_segment_size},
                       {"smoothness", s.smoothness}, {"curvature", s.curvature},
                       {"region_neighbors", s.region_neighbors}, {"cluster_tolerance", s.cluster_tolerance}};
  const auto& q = o.primitives;
  j["primitives"] = {{"method", std::string(ToString(q.method))},
                     {"distance_threshold", q.distance_threshold}, {"normal_weight", q.normal_weight},
                     {"max_iterations", q.max_iterations}, {"tau_min", q.tau_min}, {"tau_max", q.tau_max},
                     {"min_inliers", q.min_inliers}, {"cluster_tolerance", q.cluster_tolerance},
                     {"plane_preference", q.plane_preference}, {"min_radius", q.min_radius},
                     {"max_radius", q.max_radius}, {"max_cylinder_length", q.max_cylinder_length},
                     {"fit_cylinders", q.fit_cylinders}, {"fit_spheres", q.fit_spheres},
                     {"assign_distance", q.assign_distance}, {"curved_segment_share", q.curved_segment_share},
                     {"thin_cylinders", q.thin_cylinders}, {"thin_min_radius", q.thin_min_radius},
                     {"thin_max_radius", q.thin_max_radius}, {"thin_band", q.thin_band},
                     {"thin_elongation", q.thin_elongation}, {"thin_noise_factor", q.thin_noise_factor},
                     {"thin_plane_ratio", q.thin_plane_ratio}, {"thin_wrap", q.thin_wrap},
                     {"thin_planes", q.thin_planes}, {"thin_plane_parts", q.thin_plane_parts},
                     {"thin_plane_rim", q.thin_plane_rim}, {"concave_boundary", q.concave_boundary},
                     {"hull_alpha", q.hull_alpha}, {"boundary", std::string(ToString(q.boundary))},
                     {"seed", q.seed}};
  return j.dump(2) + "\n";
}

}  // namespace afford::perception
