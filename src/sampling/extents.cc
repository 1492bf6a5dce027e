// Grasp-volume extents for whole samplings (the fast path of
// geometry::ExtentsAt; see sampling.h and geometry/properties.h).
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "afford/sampling/sampling.h"
#include "afford/geometry/grasp_volume.h"
#include "afford/geometry/polygon.h"

namespace afford::sampling {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kCap = 1000.f;  // m: cap for open directions

// Distances d± along a = cos φ·x0 + sin φ·y0 when motion along x0 is limited
// by ap (towards +x0) / am (towards −x0) and motion along y0 by ±h.
inline void Combine(float c, float s, float h, float ap, float am, float* dp, float* dm) {
  const float ac = std::fabs(c), as = std::fabs(s);
  const float lim_s = as > 1e-6f ? h / as : kInf;
  const float pa = c >= 0 ? ap : am, ma = c >= 0 ? am : ap;
  *dp = std::min(lim_s, ac > 1e-6f ? pa / ac : kInf);
  *dm = std::min(lim_s, ac > 1e-6f ? ma / ac : kInf);
}

inline void Store(ExtentFields* out, std::size_t i, float xp, float xm, float yp, float ym) {
  xp = std::min(xp, kCap); xm = std::min(xm, kCap);
  yp = std::min(yp, kCap); ym = std::min(ym, kCap);
  out->vxa[i] = xp + xm;
  out->vxs[i] = 2 * std::min(xp, xm);
  out->vya[i] = yp + ym;
  out->vys[i] = 2 * std::min(yp, ym);
}

struct RotationTable {
  std::vector<float> c, s;  // cos, sin of 2πk/R, k < R
  explicit RotationTable(int R) : c(R), s(R) {
    for (int k = 0; k < R; ++k) {
      const double th = 2 * std::numbers::pi * k / R;
      c[k] = float(std::cos(th));
      s[k] = float(std::sin(th));
    }
  }
};

void PlaneExtents(const geometry::Primitive& p, const Sampling& smp, double beta_F, std::size_t c0,
                  std::size_t c1, ExtentFields* out) {
  const auto& poly = p.frame.polygon;
  const int n = int(poly.size());
  std::vector<float> px(n + 1), py(n + 1);
  for (int i = 0; i <= n; ++i) {
    px[i] = float(poly[i % n].x());
    py[i] = float(poly[i % n].y());
  }
  const int R = smp.rotations;
  const RotationTable rot(R);
  const float h = float(0.5 * p.plane()->thickness);
  double w[geometry::internal::kMaxSlices];
  const int nw = geometry::internal::DepthSlices(p, beta_F, w);
  const bool quarter = R % 4 == 0;
  std::vector<float> cp(R), cm(R);  // chords along rotation k's x direction
  for (std::size_t c = c0; c < c1; ++c) {
    const std::size_t base = c * std::size_t(R);
    const ContactKind kind = smp.kind[c];
    if (kind == ContactKind::kFace || kind == ContactKind::kBackFace) {
      // Direction of angle θ in frame coordinates: (cos θ, ∓ sin θ).
      const float sg = kind == ContactKind::kFace ? -1.f : 1.f;
      const float qx = smp.u[c], qy = smp.v[c];
      if (quarter) {
        const int H = R / 2;
        for (int k = 0; k < H; ++k)
          geometry::polygon::ChordSoA(px.data(), py.data(), n, qx, qy, rot.c[k], sg * rot.s[k],
                                      &cp[k], &cm[k]);
        for (int k = H; k < R; ++k) { cp[k] = cm[k - H]; cm[k] = cp[k - H]; }
        for (int k = 0; k < R; ++k) {
          const int ky = (k + R / 4) % R;
          Store(out, base + k, cp[k], cm[k], cp[ky], cm[ky]);
        }
      } else {
        for (int k = 0; k < R; ++k) {
          float xp, xm, yp, ym;
          geometry::polygon::ChordSoA(px.data(), py.data(), n, qx, qy, rot.c[k], sg * rot.s[k], &xp, &xm);
          // y direction: θ + π/2 → (−sin θ, ∓ cos θ)
          geometry::polygon::ChordSoA(px.data(), py.data(), n, qx, qy, -rot.s[k], sg * rot.c[k], &yp, &ym);
          Store(out, base + k, xp, xm, yp, ym);
        }
      }
      continue;
    }
    // Edge contact: tangent e (x0), inward normal m (z), y0 = −n.
    const int seg = smp.segment[c];
    const geometry::Vec2 a = poly[seg], b = poly[(seg + 1) % n];
    const geometry::Vec2 e = (b - a).normalized();
    const geometry::Vec2 m(-e.y(), e.x());
    const geometry::Vec2 q(smp.u[c], smp.v[c]);
    float sp = 0, sm = 0;
    for (int k = 0; k < nw; ++k) {
      const geometry::Vec2 pw = q + w[k] * m;
      if (!geometry::polygon::Contains(poly, pw)) continue;
      float cpk, cmk;
      geometry::polygon::ChordSoA(px.data(), py.data(), n, float(pw.x()), float(pw.y()),
                                  float(e.x()), float(e.y()), &cpk, &cmk);
      sp = std::max(sp, cpk);
      sm = std::max(sm, cmk);
    }
    for (int k = 0; k < R; ++k) {
      float xp, xm, yp, ym;
      Combine(rot.c[k], rot.s[k], h, sp, sm, &xp, &xm);
      Combine(-rot.s[k], rot.c[k], h, sp, sm, &yp, &ym);  // y at θ + π/2
      Store(out, base + k, xp, xm, yp, ym);
    }
  }
}

// Largest half-chord sqrt(r² − (r − w)²) over the depth slices (w ≤ 2r).
float RoundHalfChord(const geometry::Primitive& p, double r, double beta_F) {
  double w[geometry::internal::kMaxSlices];
  const int nw = geometry::internal::DepthSlices(p, beta_F, w);
  double best = 0;
  for (int k = 0; k < nw; ++k) {
    if (w[k] > 2 * r) continue;
    best = std::max(best, std::sqrt(std::max(0.0, r * r - (r - w[k]) * (r - w[k]))));
  }
  return float(best);
}

void CylinderExtents(const geometry::Primitive& p, const Sampling& smp, double beta_F,
                     std::size_t c0, std::size_t c1, ExtentFields* out) {
  const auto& cyl = *p.cylinder();
  const int R = smp.rotations;
  const RotationTable rot(R);
  const float h = RoundHalfChord(p, cyl.radius, beta_F);
  const float half = float(0.5 * cyl.length);
  for (std::size_t c = c0; c < c1; ++c) {
    const float ap = half - smp.axial[c], am = half + smp.axial[c];
    const std::size_t base = c * std::size_t(R);
    for (int k = 0; k < R; ++k) {
      float xp, xm, yp, ym;
      Combine(rot.c[k], rot.s[k], h, ap, am, &xp, &xm);
      Combine(-rot.s[k], rot.c[k], h, ap, am, &yp, &ym);
      Store(out, base + k, xp, xm, yp, ym);
    }
  }
}

void SphereExtents(const geometry::Primitive& p, const Sampling& smp, double beta_F, std::size_t c0,
                   std::size_t c1, ExtentFields* out) {
  const float h = RoundHalfChord(p, p.sphere()->radius, beta_F);
  const std::size_t R = std::size_t(smp.rotations);
  for (std::size_t i = c0 * R; i < c1 * R; ++i) Store(out, i, h, h, h, h);
}

}  // namespace

void ComputeExtentsRange(const geometry::Primitive& p, const Sampling& s, double beta_F,
                         std::size_t c_begin, std::size_t c_end, ExtentFields* out) {
  switch (p.type()) {
    case geometry::PrimitiveType::kPlane: PlaneExtents(p, s, beta_F, c_begin, c_end, out); break;
    case geometry::PrimitiveType::kCylinder: CylinderExtents(p, s, beta_F, c_begin, c_end, out); break;
    case geometry::PrimitiveType::kSphere: SphereExtents(p, s, beta_F, c_begin, c_end, out); break;
  }
}

void ComputeExtents(const geometry::Primitive& p, const Sampling& s, double beta_F,
                    ExtentFields* out) {
  const std::size_t n = s.size();
  out->vxs.resize(n); out->vxa.resize(n); out->vys.resize(n); out->vya.resize(n);
  ComputeExtentsRange(p, s, beta_F, 0, s.contacts(), out);
}

}  // namespace afford::sampling
