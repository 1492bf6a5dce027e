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

inline void Store(const ExtentRefs& out, std::size_t pose, float xp, float xm, float yp, float ym) {
  const std::size_t i = pose - out.first_pose;
  xp = std::min(xp, kCap); xm = std::min(xm, kCap);
  yp = std::min(yp, kCap); ym = std::min(ym, kCap);
  out.vxa[i] = xp + xm;
  out.vxs[i] = 2 * std::min(xp, xm);
  out.vya[i] = yp + ym;
  out.vys[i] = 2 * std::min(yp, ym);
}

// Largest half-chord sqrt(r² − (r − w)²) over the depth slices (w ≤ 2r).
float RoundHalfChord(const double* w, int nw, double r) {
  double best = 0;
  for (int k = 0; k < nw; ++k) {
    if (w[k] > 2 * r) continue;
    best = std::max(best, std::sqrt(std::max(0.0, r * r - (r - w[k]) * (r - w[k]))));
  }
  return float(best);
}

}  // namespace

ExtentsKernel::ExtentsKernel(const geometry::Primitive& p, const Sampling& s, double beta_F)
    : p_(&p), s_(&s), rotations_(s.rotations), cos_(std::size_t(s.rotations)), sin_(std::size_t(s.rotations)) {
  for (int k = 0; k < rotations_; ++k) {
    const double th = 2 * std::numbers::pi * k / rotations_;
    cos_[std::size_t(k)] = float(std::cos(th));
    sin_[std::size_t(k)] = float(std::sin(th));
  }
  double w[geometry::internal::kMaxSlices];
  const int nw = geometry::internal::DepthSlices(p, beta_F, w);
  slices_.assign(w, w + nw);
  if (const auto* cyl = p.cylinder()) h_ = RoundHalfChord(w, nw, cyl->radius);
  if (const auto* sp = p.sphere()) h_ = RoundHalfChord(w, nw, sp->radius);
  if (!p.plane()) return;
  h_ = float(0.5 * p.plane()->thickness);
  const auto& poly = p.frame.polygon;
  const int n = int(poly.size());
  px_.resize(std::size_t(n) + 1);
  py_.resize(std::size_t(n) + 1);
  for (int i = 0; i <= n; ++i) {
    px_[std::size_t(i)] = float(poly[std::size_t(i % n)].x());
    py_[std::size_t(i)] = float(poly[std::size_t(i % n)].y());
  }
  // Face directions, front (sg = −1) then back (sg = +1): angle θ_k is
  // (cos θ, sg·sin θ) in frame coordinates, and its y axis (−sin θ, sg·cos θ).
  // With R % 4 == 0 the x chords of k < R/2 give every chord; else all
  // 2R directions are indexed.
  const int R = rotations_;
  face_dirs_ = R % 4 == 0 ? R / 2 : 2 * R;
  for (float sg : {-1.f, 1.f})
    for (int j = 0; j < face_dirs_; ++j) {
      const int k = R % 4 == 0 ? j : j / 2;
      const bool y = R % 4 != 0 && j % 2 == 1;
      const float c = cos_[std::size_t(k)], sn = sin_[std::size_t(k)];
      chords_.emplace_back(px_.data(), py_.data(), n, y ? -sn : c, y ? sg * c : sg * sn);
    }
}

void ExtentsKernel::Compute(std::size_t c_begin, std::size_t c_end, const ExtentRefs& out) const {
  switch (p_->type()) {
    case geometry::PrimitiveType::kPlane: Plane(c_begin, c_end, out); break;
    case geometry::PrimitiveType::kCylinder: Cylinder(c_begin, c_end, out); break;
    case geometry::PrimitiveType::kSphere: Sphere(c_begin, c_end, out); break;
  }
}

void ExtentsKernel::Plane(std::size_t c0, std::size_t c1, const ExtentRefs& out) const {
  const Sampling& smp = *s_;
  const auto& poly = p_->frame.polygon;
  const int n = int(poly.size());
  const int R = rotations_;
  std::vector<float> cp(static_cast<std::size_t>(R)), cm(cp.size());  // chords along rotation k's x direction
  for (std::size_t c = c0; c < c1; ++c) {
    const std::size_t base = c * std::size_t(R);
    const ContactKind kind = smp.kind[c];
    if (kind == ContactKind::kFace || kind == ContactKind::kBackFace) {
      const geometry::polygon::ChordIndex* dir = chords_.data() + (kind == ContactKind::kFace ? 0 : face_dirs_);
      const float qx = smp.u[c], qy = smp.v[c];
      if (R % 4 == 0) {
        const int H = R / 2;
        for (int k = 0; k < H; ++k) dir[k].Chord(qx, qy, &cp[k], &cm[k]);
        for (int k = H; k < R; ++k) { cp[k] = cm[k - H]; cm[k] = cp[k - H]; }
        for (int k = 0; k < R; ++k) {
          const int ky = (k + R / 4) % R;
          Store(out, base + std::size_t(k), cp[k], cm[k], cp[ky], cm[ky]);
        }
      } else {
        for (int k = 0; k < R; ++k) {
          float xp, xm, yp, ym;
          dir[2 * k].Chord(qx, qy, &xp, &xm);
          dir[2 * k + 1].Chord(qx, qy, &yp, &ym);
          Store(out, base + std::size_t(k), xp, xm, yp, ym);
        }
      }
      continue;
    }
    // Edge contact: tangent e (x0), inward normal m (z), y0 = −n.
    const int seg = smp.segment[c];
    const geometry::Vec2 a = poly[std::size_t(seg)], b = poly[std::size_t((seg + 1) % n)];
    const geometry::Vec2 e = (b - a).normalized();
    const geometry::Vec2 m(-e.y(), e.x());
    const geometry::Vec2 q(smp.u[c], smp.v[c]);
    float sp = 0, sm = 0;
    for (double wk : slices_) {
      const geometry::Vec2 pw = q + wk * m;
      if (!geometry::polygon::Contains(poly, pw)) continue;
      float cpk, cmk;
      geometry::polygon::ChordSoA(px_.data(), py_.data(), n, float(pw.x()), float(pw.y()),
                                  float(e.x()), float(e.y()), &cpk, &cmk);
      sp = std::max(sp, cpk);
      sm = std::max(sm, cmk);
    }
    for (int k = 0; k < R; ++k) {
      float xp, xm, yp, ym;
      Combine(cos_[std::size_t(k)], sin_[std::size_t(k)], h_, sp, sm, &xp, &xm);
      Combine(-sin_[std::size_t(k)], cos_[std::size_t(k)], h_, sp, sm, &yp, &ym);  // y at θ + π/2
      Store(out, base + std::size_t(k), xp, xm, yp, ym);
    }
  }
}

void ExtentsKernel::Cylinder(std::size_t c0, std::size_t c1, const ExtentRefs& out) const {
  const Sampling& smp = *s_;
  const float half = float(0.5 * p_->cylinder()->length);
  const int R = rotations_;
  for (std::size_t c = c0; c < c1; ++c) {
    const float ap = half - smp.axial[c], am = half + smp.axial[c];
    const std::size_t base = c * std::size_t(R);
    for (int k = 0; k < R; ++k) {
      float xp, xm, yp, ym;
      Combine(cos_[std::size_t(k)], sin_[std::size_t(k)], h_, ap, am, &xp, &xm);
      Combine(-sin_[std::size_t(k)], cos_[std::size_t(k)], h_, ap, am, &yp, &ym);
      Store(out, base + std::size_t(k), xp, xm, yp, ym);
    }
  }
}

void ExtentsKernel::Sphere(std::size_t c0, std::size_t c1, const ExtentRefs& out) const {
  const std::size_t R = std::size_t(rotations_);
  for (std::size_t i = c0 * R; i < c1 * R; ++i) Store(out, i, h_, h_, h_, h_);
}

void ComputeExtents(const geometry::Primitive& p, const Sampling& s, double beta_F,
                    ExtentFields* out) {
  const std::size_t n = s.size();
  out->vxs.resize(n); out->vxa.resize(n); out->vys.resize(n); out->vya.resize(n);
  ExtentsKernel(p, s, beta_F).Compute(0, s.contacts(), {out->vxs.data(), out->vxa.data(), out->vys.data(),
                                                        out->vya.data(), 0});
}

}  // namespace afford::sampling
