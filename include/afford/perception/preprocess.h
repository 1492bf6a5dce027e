// afford/perception/preprocess.h — pre-processing (crop box, voxel grid or
// image-grid subsampling, normals): Cloud -> Frame, the processed points that
// segmentation and primitive fitting work on.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <optional>
#include <string_view>
#include <vector>

#include "afford/core/result.h"
#include "afford/perception/cloud.h"

namespace afford::perception {

// Processed points of one scene, all finite, world frame W.
struct Frame {
  std::vector<Eigen::Vector3f> points;   // (M) metres
  std::vector<Eigen::Vector3f> normals;  // (M) unit, oriented towards the sensor; NaN if unknown
  std::vector<int> of_input;             // (N input) processed point standing for each input
                                         // point (its voxel / nearest grid cell), −1: dropped
  // Image grid of the processed points (organized path only; 0 otherwise):
  int grid_width = 0, grid_height = 0, grid_step = 0;
  std::vector<int> grid;                 // (grid_width·grid_height) processed index or −1
  Eigen::Vector3f sensor_origin = Eigen::Vector3f::Zero();  // W
  // k-NN graph (k-NN normals only; empty otherwise): the processed indices of
  // each point's neighbor_k nearest other points, nearest first, −1 padded.
  int neighbor_k = 0;
  std::vector<int> neighbors;            // (M·neighbor_k)
  std::vector<float> curvature;          // (M) k-NN normals: surface variation λ0/(λ0+λ1+λ2); else empty
  // Depth noise of this frame (m, standard deviation at 1 m range; grows with
  // range², the Kinect model): the median RMS of plane fits to 5×5-cell
  // windows, measured on grid frames (a noise-free simulated frame gives ~0,
  // a Kinect frame ~1.5 mm). < 0: not measured (voxel or unorganized input).
  float noise = -1;
  // Every distance tolerance used on this frame (fit inliers, depth steps; m
  // at 1 m range, scaled by max(1, range²)) is at most this:
  // max(min_tolerance, noise_factor · noise); ∞ when the noise is not measured.
  float max_tolerance = std::numeric_limits<float>::infinity();
  std::size_t size() const { return points.size(); }
  bool on_grid() const { return grid_width > 0; }
};

enum class NormalMethod { kAuto, kIntegralImage, kKnn };
std::string_view ToString(NormalMethod m);
Result<NormalMethod> NormalMethodFromString(std::string_view s);

// The k-d tree of k-NN normals on clouds without an image grid: nanoflann
// (batch, the default) or PCL's KdTreeFLANN queried point by point as PCL's
// NormalEstimation does (the PCL reference of the thesis preset). Both are
// exact: the same neighbours (DECISIONS 39).
enum class KnnSearch { kNanoflann, kPcl };
std::string_view ToString(KnnSearch m);  // "nanoflann", "pcl"
Result<KnnSearch> KnnSearchFromString(std::string_view s);

struct PreprocessOptions {
  // Crop box in W (metres); points outside are dropped. Unset: no crop.
  std::optional<Eigen::AlignedBox3f> crop;
  // Voxel grid leaf (m). 0 disables it. Default 2 cm as in thesis §7.4; the
  // organized preset sets 0 and uses `grid_step` instead.
  double voxel_leaf = 0.02;
  // An unorganized cloud with voxel_leaf 0 (the organized default preset read
  // a laser scan or a registered scene) gets a voxel grid of this leaf (m)
  // instead: it merges the repeated points of laser scans, which would
  // otherwise fill the k-NN neighbourhoods. 0: keep every point.
  double unorganized_leaf = 0.005;
  // Organized clouds without a voxel grid: keep every grid_step-th row and
  // column (1 = full resolution). Each dropped pixel maps to the nearest kept one.
  int grid_step = 2;
  // kAuto: integral images on the grid when the frame is on a grid, else k-NN.
  NormalMethod normals = NormalMethod::kAuto;
  int normal_window = 3;        // integral-image half window, in grid cells (≥ 1)
  int knn = 16;                 // k-NN normals: neighbours (≥ 3)
  KnnSearch knn_search = KnnSearch::kNanoflann;
  double max_depth_change = 0.02;  // integral images: relative depth jump that ends a window
  // Frame::max_tolerance = max(min_tolerance, noise_factor · Frame::noise):
  // tolerances tuned on Kinect frames (1 cm at 1 m = 15 × the 0.65–0.72 mm
  // measured on the mOSD learn frames) shrink on cleaner data, down to 2 mm on
  // noise-free simulated frames.
  double noise_factor = 20;
  double min_tolerance = 0.002;    // m at 1 m
  int threads = 0;              // 0: all hardware threads, 1: serial (same results)
  Status Validate() const;
};

// Errors: an invalid option, or "no points left after cropping".
Result<Frame> Preprocess(const Cloud& cloud, const PreprocessOptions& options);

}  // namespace afford::perception
