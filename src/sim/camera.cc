// The simulated depth camera: pixels → rays → Scene hits → sensor model
// (range, incidence cut, depth noise, disparity quantisation) → organized
// cloud with SPEC §11 labels.
#include "afford/sim/camera.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace afford::sim {
namespace {

using Eigen::Vector3d;

// Counter-based generator: one standard normal per (seed, pixel), whatever
// the thread that computes it.
std::uint64_t SplitMix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Marsaglia's polar method on the pixel's own stream of uniforms.
double Normal(std::uint64_t seed, std::uint64_t pixel) {
  std::uint64_t x = SplitMix(seed * 0xD1B54A32D192ED03ull + pixel);
  for (;;) {
    std::uint64_t a = SplitMix(x), b = SplitMix(a);
    x = b;
    double u = double(a >> 11) * 0x1.0p-52 - 1, v = double(b >> 11) * 0x1.0p-52 - 1;
    double r = u * u + v * v;
    if (r > 0 && r < 1) return u * std::sqrt(-2 * std::log(r) / r);
  }
}

// Unit ray through pixel (u, v) in the optical frame.
Vector3d PixelRay(const CameraOptions& o, int u, int v) {
  return Vector3d((u - o.cx) / o.fx, (v - o.cy) / o.fy, 1).normalized();
}

// Measured depth for true depth z at pixel index i.
double MeasuredDepth(const CameraOptions& o, double z, std::uint64_t i) {
  if (!o.noise) return z;
  if (o.sigma_coeff > 0) z += o.sigma_coeff * z * z * Normal(o.seed, i);
  if (o.disparity_step > 0 && z > 0) {  // disparity fx·b/z, in steps, rounded
    double k = o.fx * o.baseline / o.disparity_step;
    double steps = std::floor(k / z + 0.5);
    z = steps > 0 ? k / steps : z;
  }
  return z;
}

std::uint32_t GeomColour(const mjModel* m, int g) {
  int mat = m->geom_matid[g];
  const float* c = mat >= 0 ? m->mat_rgba + 4 * mat : m->geom_rgba + 4 * g;
  auto byte = [](float x) { return std::uint32_t(std::lround(std::clamp(x, 0.f, 1.f) * 255)); };
  return byte(c[0]) << 16 | byte(c[1]) << 8 | byte(c[2]);
}

template <class PerPixel>
void ForEachPixel(const CameraOptions& o, PerPixel&& f) {
  int threads = o.threads;
#ifdef _OPENMP
  if (threads == 0) threads = omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads) if (threads > 1)
#endif
  for (int v = 0; v < o.height; ++v)
    for (int u = 0; u < o.width; ++u) f(u, v, std::size_t(v) * o.width + u);
}

RayHit CastWith(const Scene& scene, const CameraOptions& o, const Vector3d& origin, const Vector3d& d) {
  return o.caster == RayCaster::kMujoco ? scene.CastMujoco(origin, d) : scene.Cast(origin, d);
}

}  // namespace

Status CameraOptions::Validate() const {
  if (width <= 0 || height <= 0) return Fail("camera: width and height must be positive");
  if (!(fx > 0) || !(fy > 0)) return Fail("camera: fx and fy must be positive");
  if (!(min_range >= 0) || !(max_range > min_range)) return Fail("camera: expected 0 <= min_range < max_range");
  if (!(max_incidence_deg > 0 && max_incidence_deg <= 90)) return Fail("camera: max_incidence_deg must be in (0, 90]");
  if (!(sigma_coeff >= 0) || !(disparity_step >= 0) || !(baseline > 0))
    return Fail("camera: sigma_coeff and disparity_step must be >= 0, baseline > 0");
  if (threads < 0) return Fail("camera: threads must be >= 0");
  return {};
}

Result<perception::Cloud> Capture(const World& world, const RigidPose& X_WC, const CameraOptions& o) {
  if (auto s = o.Validate(); !s) return s.error();
  Scene scene(world);
  scene.SetEye(X_WC.t);
  if (int g = scene.Inside(X_WC.t); g >= 0) {
    const char* gn = mj_id2name(world.model(), mjOBJ_GEOM, g);
    std::string geom = gn ? std::string(gn) : std::to_string(g);  // unnamed: its id
    std::string body = world.bodies()[world.model()->geom_bodyid[g]].name;
    char at[96];
    std::snprintf(at, sizeof at, "(%.3f, %.3f, %.3f)", X_WC.t.x(), X_WC.t.y(), X_WC.t.z());
    return Fail(world.name(), ": camera at ", at, " is inside geom '", geom, "' of body '",
                body.empty() ? "world" : body, "'");
  }
  perception::Cloud c;
  c.source = world.name();
  c.width = o.width;
  c.height = o.height;
  c.X_WS = X_WC;
  const std::size_t n = std::size_t(o.width) * o.height;
  c.points.resize(n);  // not initialised: every pixel is written below
  c.labels.resize(n);
  c.rgb.resize(n);
  const double cos_max = std::cos(o.max_incidence_deg * std::numbers::pi / 180);
  const Eigen::Vector3f none = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::vector<std::uint32_t> colour(world.model()->ngeom);
  for (int g = 0; g < world.model()->ngeom; ++g) colour[g] = GeomColour(world.model(), g);
  ForEachPixel(o, [&](int u, int v, std::size_t i) {
    Vector3d dc = PixelRay(o, u, v), d = X_WC.R * dc;
    RayHit h = CastWith(scene, o, X_WC.t, d);
    double z = h.t * dc.z();
    if (h.geom < 0 || z < o.min_range || z > o.max_range || -h.normal.dot(d) < cos_max) {
      c.points[i] = none;
      return;
    }
    double zm = MeasuredDepth(o, z, i);
    Vector3d pc = o.noise ? Vector3d((u - o.cx) / o.fx * zm, (v - o.cy) / o.fy * zm, zm) : Vector3d(h.t * dc);
    c.points[i] = (X_WC * pc).cast<float>();
    c.labels[i] = world.GeomLabel(h.geom);
    c.rgb[i] = colour[h.geom];
  });
  for (std::size_t i = 0; i < n; ++i) c.dropped += !c.valid(i);
  return c;
}

std::vector<std::uint32_t> Render(const World& world, const RigidPose& X_WC, const CameraOptions& o) {
  Scene scene(world);
  scene.SetEye(X_WC.t);
  std::vector<std::uint32_t> img(std::size_t(o.width) * o.height, 0);
  ForEachPixel(o, [&](int u, int v, std::size_t i) {
    Vector3d d = X_WC.R * PixelRay(o, u, v);
    RayHit h = CastWith(scene, o, X_WC.t, d);
    if (h.geom < 0) return;
    double shade = 0.25 + 0.75 * std::abs(h.normal.dot(d));
    std::uint32_t c = GeomColour(world.model(), h.geom), out = 0;
    for (int k = 0; k < 3; ++k) out |= std::uint32_t(((c >> (8 * k)) & 255) * shade) << (8 * k);
    img[i] = out;
  });
  return img;
}

}  // namespace afford::sim
