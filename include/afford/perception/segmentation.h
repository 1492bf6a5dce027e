// afford/perception/segmentation.h — S2: processed points -> disjoint segments.
//
// Methods (selectable by name on the command line and in presets):
//   "organized"  grid region growing into smooth patches (depth continuity +
//                normal similarity on the image grid), patches merged into
//                segments across convex boundaries (LCCP's criterion at patch
//                level). Needs an organized cloud (Frame::on_grid()); the fast default.
//   "graph"      the same on the k-NN graph, for clouds without an image grid
//                (laser scans, registered scenes, unorganized frames): smooth
//                patches, coplanar neighbours joined, convex merging. The
//                default preset's choice when the cloud is not organized.
//   "lccp"       PCL supervoxels + LCCP with the sanity criterion, the thesis's
//                reference (Stein et al. 2014).
//   "region"     PCL region growing on normals and curvature.
//   "euclidean"  PCL Euclidean cluster extraction.
//   "none"       every point in one segment.
#pragma once

#include <string_view>
#include <vector>

#include "afford/core/result.h"
#include "afford/perception/preprocess.h"

namespace afford::perception {

enum class SegmentationMethod { kOrganized, kGraph, kLccp, kRegion, kEuclidean, kNone };
std::string_view ToString(SegmentationMethod m);
Result<SegmentationMethod> SegmentationMethodFromString(std::string_view s);

struct SegmentationOptions {
  SegmentationMethod method = SegmentationMethod::kOrganized;
  // organized: neighbouring cells join a patch when their distance is below
  // neighbor_distance · depth · grid_step (m per m of depth per cell) and their
  // normals differ by less than neighbor_angle (rad).
  double neighbor_distance = 0.012;
  double neighbor_angle = 0.155;      // ≈ 8.9° (tuned on mOSD, see docs/RESULTS.md (section 2))
  int min_patch_cells = 20;           // smaller patches dissolve and are refilled
  double convex_tolerance = 0.05;     // ≈ 3°: concave boundaries up to this count as convex
  // organized: neighbours also part when either lies farther than this (m at
  // 1 m, · max(1, range²), at most Frame::max_tolerance) from the other's
  // tangent plane: a depth step between parallel surfaces (drawer fronts).
  double step_tolerance = 0.01;
  // graph: k-NN neighbours join a patch when their normals differ by less
  // than graph_angle (rad) and their chord lies within it of their mean
  // tangent plane (a depth step fails, curvature does not). Adjacent flat
  // patches (plane RMS ≤ ½ graph_plane_distance, or normals that agree)
  // whose normals agree within graph_angle and whose centroids lie within
  // max(graph_plane_distance, 2 · their RMS) (m) of each other's plane become
  // one patch. Patches under min_patch_cells points
  // dissolve and are refilled from their neighbours. Segments join patches
  // whose boundary is convex or flat in most of its graph edges: points four
  // steps inside either patch lie at most ½ step_tolerance (m) in front of
  // the other side's tangent plane (a planar patch uses its plane normal).
  double graph_angle = 0.15;          // ≈ 8.6° (chosen on the mOSD learn frames stored unorganized, RESULTS §10)
  // graph: points whose k-NN surface variation (Frame::curvature) exceeds
  // this join no patch (edges and corners, where the normal blends two
  // surfaces); they are refilled from their neighbours.
  double graph_curvature = 0.05;
  double graph_plane_distance = 0.02;
  // lccp (PCL): supervoxel voxel/seed resolution (m) and weights.
  double voxel_resolution = 0.02;     // ≥ the voxel-grid leaf (else points are lost)
  double seed_resolution = 0.05;
  double color_importance = 0.0, spatial_importance = 1.0, normal_importance = 4.0;
  double concavity_tolerance_deg = 10.0;
  bool sanity_criterion = true;
  int min_segment_size = 3;           // supervoxels (lccp) or points (others)
  // region (PCL): smoothness (rad), curvature threshold, neighbours.
  double smoothness = 0.14;
  double curvature = 0.05;
  int region_neighbors = 16;
  // euclidean (PCL): cluster tolerance (m).
  double cluster_tolerance = 0.03;
  int threads = 0;
  Status Validate() const;
};

struct Segmentation {
  std::vector<int> segment;  // (M) segment id ≥ 0 or −1 (unassigned)
  std::vector<int> patch;    // (M) smooth patch id or −1; empty when the method has none
  int segments = 0;          // number of segment ids
  int patches = 0;
};

// Errors: "organized" on a frame without a grid; invalid options.
Result<Segmentation> Segment(const Frame& frame, const SegmentationOptions& options);

}  // namespace afford::perception
