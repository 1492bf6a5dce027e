// afford/sim/camera.h — a simulated structured-light depth camera
// (Kinect/Xtion-like, SPEC §11) that ray casts a World's geometry.
//
// A frame is an organized width × height perception::Cloud: points p_W in the
// world frame W (metres), X_WS = the optical-frame pose of the camera (x right,
// y down, z forward), NaN and label 0 where there is no return, every other
// point labelled with the SPEC §11 label of the geom it hit (World::GeomLabel)
// and coloured with that geom's rgba. The bodies afford adds (hands, names
// starting with "afford_") and geoms with alpha 0 are invisible.
//
// Sensor model (docs/SIM.md): pinhole intrinsics; depth z measured along the
// optical axis; a return only for min_range ≤ z ≤ max_range and an incidence
// angle (between the ray and the surface normal) ≤ max_incidence_deg; depth
// noise z' = z + N(0, σ_z), σ_z = sigma_coeff·z², then quantisation to the
// disparity step: d = fx·baseline/z' rounded to a multiple of disparity_step
// pixels, z'' = fx·baseline/d. x and y follow from z'' and the pixel. The noise
// of pixel (u, v) comes from a counter-based generator keyed by (seed, v, u),
// so a frame is the same for every thread count.
//
// Not thread-safe on one World (reads its mjData); Capture itself may use
// several threads.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "afford/core/result.h"
#include "afford/perception/cloud.h"
#include "afford/sim/world.h"

namespace afford::sim {

enum class RayCaster {
  kBvh,     // afford's bounding-volume hierarchy over the geoms (default)
  kMujoco,  // MuJoCo's mj_ray per pixel (tests every geom; the baseline)
};

struct CameraOptions {
  int width = 640, height = 480;                        // pixels
  double fx = 525, fy = 525, cx = 319.5, cy = 239.5;    // pixels
  double min_range = 0.5, max_range = 4.0;              // depth z, metres
  double max_incidence_deg = 80;                        // no return beyond this
  bool noise = true;            // false: exact depth (`--noise off`)
  double sigma_coeff = 1.425e-3;  // σ_z = sigma_coeff·z² (m⁻¹); 0 disables
  double baseline = 0.075;        // projector–camera baseline, metres
  double disparity_step = 0.125;  // pixels; 0 disables quantisation
  std::uint64_t seed = 1;
  int threads = 1;                // rows in parallel when > 1 (0 = all cores)
  RayCaster caster = RayCaster::kBvh;
  Status Validate() const;
};

// What one ray hit (for images and tests). geom = -1: nothing.
struct RayHit {
  double t = 0;                  // distance along the unit ray, metres
  int geom = -1;
  Eigen::Vector3d normal{0, 0, 0};  // unit, world frame, facing the ray
};

// Ray caster over the visible geoms of a world in its current state (build
// once per state; the world must not move while it is used).
class Scene {
 public:
  explicit Scene(const World& world);
  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  // Rays from this point (a camera's centre) are cast faster: their origin
  // is moved into each geom's frame once here, not once per ray.
  void SetEye(const Eigen::Vector3d& eye);
  // Closest hit of the ray o + t·d (d unit), t in (0, t_max].
  RayHit Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max = 1e9) const;
  // The same with mj_ray (the baseline; normals from afford's geometry).
  RayHit CastMujoco(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const;
  // The first visible geom whose solid contains p, or -1 (meshes: their
  // bounding sphere is not tested, they are skipped).
  int Inside(const Eigen::Vector3d& p) const;
  int size() const;  // visible geoms

 private:
  struct Impl;
  Impl* impl_;
};

// One simulated frame from the camera's optical-frame pose X_WC. Errors (one
// line): invalid options; "W: camera at (x, y, z) is inside geom 'g' of body
// 'b'".
Result<perception::Cloud> Capture(const World& world, const RigidPose& X_WC,
                                  const CameraOptions& options = {});

// A shaded colour image of the same view (geom colour × (0.25 + 0.75·|cos|)
// of the incidence angle, background black), row-major 0xRRGGBB; for docs.
std::vector<std::uint32_t> Render(const World& world, const RigidPose& X_WC,
                                  const CameraOptions& options = {});

// An RGB image (row-major 0xRRGGBB) as PNG bytes (uncompressed deflate; no
// library needed); "" when the size does not match the pixels.
std::string EncodePng(int width, int height, const std::vector<std::uint32_t>& rgb);
// Writes an RGB image as PNG (EncodePng).
Status WritePng(const std::string& path, int width, int height,
                const std::vector<std::uint32_t>& rgb);

// One captured view of a multi-view capture.
struct View {
  std::string name;         // camera name, or "camera" for an explicit pose
  perception::Cloud cloud;  // X_WS = the view's optical-frame pose
};

struct CaptureRequest {
  std::string view;                  // a camera name; "" = every head view
  std::optional<RigidPose> camera;   // explicit pose instead of a view
  CameraOptions camera_options;
};

// Captures the requested views. Each head view gets its own seed
// (options.seed + its index), so views differ but the capture is
// reproducible. Errors: "W: no camera 'x' (head views: a, b)",
// "W: no head views (cameras named head*)", and Capture's.
Result<std::vector<View>> CaptureViews(const World& world, const CaptureRequest& request);

// Captures the requested views and registers them into one cloud in W
// (perception::Register, default options; one view stays organized).
// `views` (optional) receives the number of views. Errors: CaptureViews'.
Result<perception::Cloud> CaptureRegistered(const World& world, const CaptureRequest& request,
                                            std::size_t* views = nullptr);

// Writes views as DIR/<name>.pcd (binary, SPEC §11 frame), DIR/<name>.png
// when `images`, DIR/labels.json (label → body/geom names, per view the
// pose and file) and DIR/views.json. DIR is created.
Status WriteCapture(const World& world, const std::vector<View>& views, const std::string& dir,
                    bool images, const CameraOptions& options);

// Resolves a world argument: an existing path, else a bundled world name
// under data_dir/worlds (name or name.xml). Error lists the bundled worlds.
Result<std::string> ResolveWorldPath(const std::string& name_or_path, const std::string& data_dir);

}  // namespace afford::sim
