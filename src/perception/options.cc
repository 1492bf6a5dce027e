// options.cc — one home for the perception stage's option structs: their
// validation, the names of their methods and the bundled presets' defaults
// (DefaultOptions, ThesisOptions, RegisteredSceneOptions). Free of PCL, so
// that the preset reader (preset.cc) builds and is fuzzed on its own.
#include <cmath>

#include "afford/perception/pipeline.h"
#include "afford/perception/registration.h"

namespace afford::perception {

std::string_view ToString(NormalMethod m) {
  switch (m) {
    case NormalMethod::kAuto: return "auto";
    case NormalMethod::kIntegralImage: return "integral";
    case NormalMethod::kKnn: return "knn";
  }
  return "?";
}

std::string_view ToString(KnnSearch m) { return m == KnnSearch::kPcl ? "pcl" : "nanoflann"; }

Result<KnnSearch> KnnSearchFromString(std::string_view s) {
  if (s == "nanoflann") return KnnSearch::kNanoflann;
  if (s == "pcl") return KnnSearch::kPcl;
  return Fail("knn_search '", s, "': expected nanoflann or pcl");
}

Result<NormalMethod> NormalMethodFromString(std::string_view s) {
  if (s == "auto") return NormalMethod::kAuto;
  if (s == "integral") return NormalMethod::kIntegralImage;
  if (s == "knn") return NormalMethod::kKnn;
  return Fail("normals '", s, "': expected auto, integral or knn");
}

Status PreprocessOptions::Validate() const {
  if (!(voxel_leaf >= 0) || !std::isfinite(voxel_leaf))
    return Fail("preprocess.voxel_leaf: expected a number >= 0, got ", voxel_leaf);
  if (grid_step < 1 || grid_step > 16) return Fail("preprocess.grid_step: expected 1..16, got ", grid_step);
  if (normal_window < 1 || normal_window > 32)
    return Fail("preprocess.normal_window: expected 1..32, got ", normal_window);
  if (knn < 3) return Fail("preprocess.knn: expected >= 3, got ", knn);
  if (!(unorganized_leaf >= 0) || !std::isfinite(unorganized_leaf))
    return Fail("preprocess.unorganized_leaf: expected a number >= 0, got ", unorganized_leaf);
  if (!(max_depth_change > 0)) return Fail("preprocess.max_depth_change: expected > 0");
  if (!(noise_factor >= 0) || !std::isfinite(noise_factor)) return Fail("preprocess.noise_factor: expected >= 0");
  if (!(min_tolerance > 0) || !std::isfinite(min_tolerance)) return Fail("preprocess.min_tolerance: expected > 0 (m)");
  if (crop && crop->isEmpty()) return Fail("preprocess.crop: empty box (min > max)");
  return {};
}

std::string_view ToString(SegmentationMethod m) {
  switch (m) {
    case SegmentationMethod::kOrganized: return "organized";
    case SegmentationMethod::kGraph: return "graph";
    case SegmentationMethod::kLccp: return "lccp";
    case SegmentationMethod::kRegion: return "region";
    case SegmentationMethod::kEuclidean: return "euclidean";
    case SegmentationMethod::kNone: return "none";
  }
  return "?";
}

Result<SegmentationMethod> SegmentationMethodFromString(std::string_view s) {
  if (s == "organized") return SegmentationMethod::kOrganized;
  if (s == "graph") return SegmentationMethod::kGraph;
  if (s == "lccp") return SegmentationMethod::kLccp;
  if (s == "region") return SegmentationMethod::kRegion;
  if (s == "euclidean") return SegmentationMethod::kEuclidean;
  if (s == "none") return SegmentationMethod::kNone;
  return Fail("segmentation '", s, "': expected organized, graph, lccp, region, euclidean or none");
}

Status SegmentationOptions::Validate() const {
  auto pos = [](double v) { return std::isfinite(v) && v > 0; };
  if (!pos(neighbor_distance)) return Fail("segmentation.neighbor_distance: expected > 0");
  if (!pos(neighbor_angle) || neighbor_angle > M_PI) return Fail("segmentation.neighbor_angle: expected (0, pi]");
  if (min_patch_cells < 1) return Fail("segmentation.min_patch_cells: expected >= 1");
  if (!pos(step_tolerance)) return Fail("segmentation.step_tolerance: expected > 0 (m)");
  if (!pos(graph_angle) || graph_angle >= M_PI / 2) return Fail("segmentation.graph_angle: expected (0, pi/2)");
  if (!(graph_curvature >= 0) || graph_curvature > 1) return Fail("segmentation.graph_curvature: expected [0, 1]");
  if (!(graph_plane_distance >= 0) || !std::isfinite(graph_plane_distance))
    return Fail("segmentation.graph_plane_distance: expected >= 0 (m; 0: no coplanar joining)");
  if (!(convex_tolerance >= 0)) return Fail("segmentation.convex_tolerance: expected >= 0");
  if (!pos(voxel_resolution) || !pos(seed_resolution) || seed_resolution < voxel_resolution)
    return Fail("segmentation.voxel_resolution/seed_resolution: expected 0 < voxel <= seed");
  if (!pos(smoothness)) return Fail("segmentation.smoothness: expected > 0");
  if (!pos(cluster_tolerance)) return Fail("segmentation.cluster_tolerance: expected > 0");
  if (region_neighbors < 3) return Fail("segmentation.region_neighbors: expected >= 3");
  if (min_segment_size < 1) return Fail("segmentation.min_segment_size: expected >= 1");
  return {};
}

std::string_view ToString(PrimitiveMethod m) { return m == PrimitiveMethod::kFit ? "fit" : "ransac"; }

Result<PrimitiveMethod> PrimitiveMethodFromString(std::string_view s) {
  if (s == "fit") return PrimitiveMethod::kFit;
  if (s == "ransac" || s == "algorithm1") return PrimitiveMethod::kRansac;
  return Fail("primitives '", s, "': expected fit or ransac");
}

std::string_view ToString(Boundary b) { return b == Boundary::kRaster ? "raster" : "alpha_shape"; }

Result<Boundary> BoundaryFromString(std::string_view s) {
  if (s == "raster") return Boundary::kRaster;
  if (s == "alpha_shape") return Boundary::kAlphaShape;
  return Fail("boundary '", s, "': expected raster or alpha_shape");
}

Status PrimitiveOptions::Validate() const {
  auto pos = [](double v) { return std::isfinite(v) && v > 0; };
  if (!pos(distance_threshold)) return Fail("primitives.distance_threshold: expected > 0");
  if (!(normal_weight >= 0 && normal_weight <= 1)) return Fail("primitives.normal_weight: expected [0, 1]");
  if (max_iterations < 1) return Fail("primitives.max_iterations: expected >= 1");
  if (tau_min < 3 || tau_max <= tau_min) return Fail("primitives.tau_min/tau_max: expected 3 <= tau_min < tau_max");
  if (min_inliers < 3) return Fail("primitives.min_inliers: expected >= 3");
  if (!pos(cluster_tolerance)) return Fail("primitives.cluster_tolerance: expected > 0");
  if (!(plane_preference >= 1)) return Fail("primitives.plane_preference: expected >= 1");
  if (!(hull_alpha > 0) || !std::isfinite(hull_alpha)) return Fail("primitives.hull_alpha: expected > 0 (m)");
  if (!pos(min_radius) || max_radius <= min_radius) return Fail("primitives.min_radius/max_radius: expected 0 < min < max");
  if (!(curved_segment_share > 0 && curved_segment_share <= 1)) return Fail("primitives.curved_segment_share: expected (0, 1]");
  if (!pos(max_cylinder_length)) return Fail("primitives.max_cylinder_length: expected > 0");
  if (!pos(thin_min_radius) || thin_max_radius <= thin_min_radius)
    return Fail("primitives.thin_min_radius/thin_max_radius: expected 0 < min < max (m)");
  if (!pos(thin_band)) return Fail("primitives.thin_band: expected > 0 (m)");
  if (!pos(thin_noise_factor)) return Fail("primitives.thin_noise_factor: expected > 0");
  if (!(thin_plane_ratio >= 1) || !std::isfinite(thin_plane_ratio)) return Fail("primitives.thin_plane_ratio: expected >= 1");
  if (!(thin_wrap > 0 && thin_wrap <= 2 * M_PI)) return Fail("primitives.thin_wrap: expected an angle in (0, 2π] (rad)");
  if (!(thin_plane_rim >= 0 && thin_plane_rim <= 1)) return Fail("primitives.thin_plane_rim: expected [0, 1]");
  if (thin_plane_parts < 1) return Fail("primitives.thin_plane_parts: expected >= 1, got ", thin_plane_parts);
  if (!(thin_elongation >= 0) || !std::isfinite(thin_elongation)) return Fail("primitives.thin_elongation: expected >= 0");
  return {};
}

Status RegistrationOptions::Validate() const {
  if (!(icp_max_distance > 0)) return Fail("registration.icp_max_distance: expected > 0");
  if (icp_iterations < 1) return Fail("registration.icp_iterations: expected >= 1");
  if (!(dedup_leaf >= 0)) return Fail("registration.dedup_leaf: expected >= 0");
  return {};
}

Status PipelineOptions::Validate() const {
  if (Status s = preprocess.Validate(); !s) return s;
  if (Status s = segmentation.Validate(); !s) return s;
  if (Status s = primitives.Validate(); !s) return s;
  if (up && (!up->allFinite() || up->norm() < 1e-9)) return Fail("up: expected a non-zero vector");
  if (threads < 0) return Fail("threads: expected >= 0");
  return {};
}

PipelineOptions DefaultOptions() {
  PipelineOptions o;
  o.name = "default";
  o.preprocess.voxel_leaf = 0;
  o.preprocess.grid_step = 3;
  o.preprocess.normals = NormalMethod::kKnn;
  o.segmentation.method = SegmentationMethod::kGraph;
  o.primitives.method = PrimitiveMethod::kFit;
  return o;
}

PipelineOptions OrganizedOptions() {
  PipelineOptions o = DefaultOptions();
  o.name = "organized";
  o.preprocess.grid_step = 2;
  o.preprocess.normals = NormalMethod::kAuto;
  o.segmentation.method = SegmentationMethod::kOrganized;
  o.primitives.boundary = Boundary::kAlphaShape;
  return o;
}

PipelineOptions ThesisOptions() {
  PipelineOptions o;
  o.name = "thesis";
  o.preprocess.voxel_leaf = 0.02;
  o.preprocess.normals = NormalMethod::kKnn;
  o.segmentation.method = SegmentationMethod::kLccp;  // supervoxels + LCCP (§3.1)
  o.segmentation.min_segment_size = 3;                // supervoxels
  o.primitives.method = PrimitiveMethod::kRansac;
  o.primitives.distance_threshold = 0.01;
  o.primitives.min_inliers = 10;
  o.primitives.tau_min = 10;
  o.primitives.boundary = Boundary::kAlphaShape;  // PCL's ConcaveHull: the PCL reference
  o.preprocess.knn_search = KnnSearch::kPcl;       // PCL's KdTreeFLANN: the same
  o.open_extents = false;  // the thesis decides Movable/Fixed from the visible box
  o.threads = 1;
  return o;
}

PipelineOptions RegisteredSceneOptions(int threads) {
  PipelineOptions o = DefaultOptions();
  o.preprocess.voxel_leaf = 0.02;  // a registered cloud is unorganized: PCL's 2 cm grid
  o.segmentation.method = SegmentationMethod::kRegion;
  o.primitives.boundary = Boundary::kAlphaShape;  // the scenarios were tuned on its polygons (DECISIONS 38)
  o.up = Eigen::Vector3d::UnitZ();
  o.threads = threads;
  return o;
}

}  // namespace afford::perception
