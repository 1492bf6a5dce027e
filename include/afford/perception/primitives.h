// afford/perception/primitives.h — S3: segments -> geometric primitives.
//
// Methods:
//   "fit"     (fast default) per smooth patch (or per segment without patches):
//             least-squares plane, cylinder (axis from the normals' covariance,
//             circle fit in the orthogonal plane) and sphere fits, the model with
//             the best inlier count wins (planes preferred by `plane_preference`);
//             a patch that no single model explains is split by RANSAC planes.
//   "ransac"  thesis Algorithm 1: per segment, PCL SACSegmentation for plane,
//             cylinder and sphere on the remaining points, keep the model with
//             most inliers, split its inliers by Euclidean clustering, repeat
//             while the remainder is within (tau_min, tau_max). Segments are
//             processed in parallel, each with its own seed (deterministic).
// Every primitive is built with geometry::MakePrimitive (descriptors: box,
// circularity, orientation) and carries inliers (indices into Frame::points),
// fit residual and its segment.
#pragma once

#include <string_view>
#include <vector>

#include "afford/core/result.h"
#include "afford/geometry/primitive.h"
#include "afford/perception/preprocess.h"
#include "afford/perception/segmentation.h"

namespace afford::perception {

enum class PrimitiveMethod { kFit, kRansac };
std::string_view ToString(PrimitiveMethod m);
Result<PrimitiveMethod> PrimitiveMethodFromString(std::string_view s);

// How a plane's concave boundary is found (PERCEPTION.md "S3"): kRaster,
// the points' raster closed by alpha and traced (ours, the default);
// kAlphaShape, PCL's ConcaveHull (qhull) on the raster's boundary cells (the
// organized preset and the strategies' scenes, DECISIONS 38).
enum class Boundary { kRaster, kAlphaShape };
std::string_view ToString(Boundary b);
Result<Boundary> BoundaryFromString(std::string_view s);

struct PrimitiveOptions {
  PrimitiveMethod method = PrimitiveMethod::kFit;
  // Inlier distance (m) at 1 m depth; grows with depth² (Kinect noise model):
  // tol(z) = distance_threshold · max(1, z²).
  double distance_threshold = 0.01;
  double normal_weight = 0.02;     // ransac: SACSegmentationFromNormals normal distance weight
  int max_iterations = 200;        // ransac iterations per model
  int tau_min = 30;                // Algorithm 1: stop when |O| ≤ tau_min (points)
  int tau_max = 1000000;           // Algorithm 1: process a segment only if |O| < tau_max
  int min_inliers = 60;            // smallest primitive (points); 60 measured best on mOSD
  double cluster_tolerance = 0.03; // Euclidean clustering of a model's inliers (m)
  double plane_preference = 1.2;   // a plane wins unless another model has this × more inliers
  double min_radius = 0.01, max_radius = 0.6;   // cylinders and spheres (m)
  double max_cylinder_length = 3.0;             // m
  bool fit_cylinders = true, fit_spheres = true;
  // fit: points of a patch that are no model's inliers join the nearest of
  // the patch's primitives when within assign_distance (m); 0 disables.
  double assign_distance = 0.03;
  // fit: a segment of several smooth patches (a thin pipe whose normals turn
  // faster than the patch threshold) becomes one cylinder or sphere when that
  // model explains this share of its points (and no fewer than the patches'
  // primitives did).
  double curved_segment_share = 0.9;
  // fit: thin cylinders (pipes, bars, handles) that break into narrow strips
  // or small segments: a RANSAC search (oriented point pairs) over the points
  // no primitive explains and the inliers of planes at most 2 · thin_max_radius
  // wide. A cylinder of radius thin_min_radius..thin_max_radius is kept when its
  // connected inliers (within min(tolerance, thin_band), normals
  // pointing away from the axis) span ≥ thin_elongation · radius along it; it
  // replaces the narrow planes it covers by half or more.
  bool thin_cylinders = true;
  double thin_min_radius = 0.015, thin_max_radius = 0.07;  // m
  double thin_band = 0.008;  // m (the band must not grow with the radius: it would favour larger ones)
  double thin_elongation = 6;
  // ... and when the RMS of its residuals (m at 1 m, as the tolerances) is at
  // most thin_noise_factor × Frame::noise (at least 1 mm; thin_band / 2 when
  // the noise is not measured): two planes meeting at a box edge are no pipe.
  double thin_noise_factor = 3;
  // ... and when one plane through its inliers has ≥ thin_plane_ratio × its
  // residual RMS (the curvature is seen, not a flat stretch fitted by a large radius).
  double thin_plane_ratio = 1.4;
  // ... or when its inliers wrap around the axis by this angle or more (rad;
  // 120°: a third of the circle).
  double thin_wrap = 2 * M_PI / 3;
  // fit: thin parts in one plane (a hand wheel's rim and spokes, a grille)
  // that the segmentation breaks into segments too small for a primitive: a
  // RANSAC plane over a connected cluster of the points no primitive explains
  // is kept when its connected inliers (≥ min_inliers) come from ≥
  // thin_plane_parts segments at most 2 · thin_max_radius wide in the plane
  // (holding half of the inliers or more), and at most half of them lie in or
  // next to a cluster_tolerance cell of an explained point (boundary slivers
  // between primitives do), and ≥ thin_plane_rim of its boundary (the outer
  // ring of its concave hull, which covers the assembly: a wheel's disc) lies
  // within cluster_tolerance of them (the parts run all round: no hull
  // bridging an open side, such as a chair's two front legs).
  bool thin_planes = true;
  int thin_plane_parts = 3;
  double thin_plane_rim = 0.9;
  // Plane boundary polygon: the concave hull (radius `hull_alpha`) of the
  // projected inliers (SPEC §5), found by `boundary`; false: the convex hull.
  bool concave_boundary = true;
  double hull_alpha = 0.05;        // m
  Boundary boundary = Boundary::kRaster;
  unsigned seed = 1;
  int threads = 0;
  Status Validate() const;
};

struct PrimitiveSet {
  std::vector<geometry::Primitive> primitives;  // ids 1..n in order
  std::vector<int> label;                       // (M) index into primitives or −1 (inliers,
                                                // plus assigned patch points for `fit`)
  std::vector<int> group;                       // (primitives) patch (or segment) fitted from
};

// `up` is the world up vector used for the descriptors (orientation).
Result<PrimitiveSet> ExtractPrimitives(const Frame& frame, const Segmentation& seg,
                                       const PrimitiveOptions& options,
                                       const Eigen::Vector3d& up);

// Plane polygon helpers (exposed for tests). Boundary of 2-D points: the
// convex hull when the points' raster (cell alpha/4) nearly fills it, else
// the concave hull of radius `alpha` (m) by `method`, the outer ring; falls
// back to the convex hull when that ring is degenerate, not simple or loses
// over half the area. Counter-clockwise, ≥ 3 vertices if the input spans an area.
std::vector<Eigen::Vector2d> ConvexHull2D(std::vector<Eigen::Vector2d> pts);
std::vector<Eigen::Vector2d> ConcaveHull2D(const std::vector<Eigen::Vector2d>& pts, double alpha,
                                           Boundary method = Boundary::kRaster);

}  // namespace afford::perception
