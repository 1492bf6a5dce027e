// Scene: ray casting against a World's visible geoms through a bounding-volume
// hierarchy (surface-area-heuristic splits, at most two geoms per leaf, near
// child first, branch-free slab tests). Infinite planes stay outside the tree
// and are tested by every ray, on their local z alone. Geom intersections are
// analytic in the geom's frame; a camera's eye is moved into every geom's
// frame once (SetEye). Meshes go through MuJoCo's mj_rayMesh (their normal is
// taken as facing the ray).
#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

#include "afford/sim/camera.h"

namespace afford::sim {
namespace {

using Eigen::Vector3d;
constexpr double kNone = std::numeric_limits<double>::infinity();

struct Geom {
  int id = 0, type = 0;
  Vector3d pos, size, lo, hi;
  Eigen::Matrix3d R;  // local → world
  Vector3d eye;       // the scene's eye in the local frame (Scene::SetEye)
};

struct LocalHit {
  double t = kNone;
  Vector3d n{0, 0, 0};  // local normal (not necessarily unit)
};

// Smallest root t > 0 of a·t² + 2·b·t + c = 0, or kNone.
double SmallestRoot(double a, double b, double c) {
  double disc = b * b - a * c;
  if (disc < 0 || a <= 0) return kNone;
  double s = std::sqrt(disc);
  double t0 = (-b - s) / a, t1 = (-b + s) / a;
  if (t0 > 0) return t0;
  return t1 > 0 ? t1 : kNone;
}

LocalHit HitBox(const Vector3d& o, const Vector3d& d, const Vector3d& s) {
  double t_near = -kNone, t_far = kNone;
  int axis = -1;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-300) {
      if (std::abs(o[i]) > s[i]) return {};
      continue;
    }
    double inv = 1 / d[i], t0 = (-s[i] - o[i]) * inv, t1 = (s[i] - o[i]) * inv;
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_near) t_near = t0, axis = i;
    t_far = std::min(t_far, t1);
  }
  if (t_near > t_far || t_near <= 0 || axis < 0) return {};
  LocalHit h{t_near, Vector3d::Zero()};
  h.n[axis] = d[axis] > 0 ? -1 : 1;
  return h;
}

LocalHit HitEllipsoid(const Vector3d& o, const Vector3d& d, const Vector3d& s) {
  Vector3d os = o.cwiseQuotient(s), ds = d.cwiseQuotient(s);
  double t = SmallestRoot(ds.dot(ds), os.dot(ds), os.dot(os) - 1);
  if (t == kNone) return {};
  Vector3d p = o + t * d;
  return {t, p.cwiseQuotient(s.cwiseProduct(s))};
}

// Side of the cylinder of radius r about z, |z| ≤ h.
LocalHit HitTube(const Vector3d& o, const Vector3d& d, double r, double h) {
  double t = SmallestRoot(d.x() * d.x() + d.y() * d.y(), o.x() * d.x() + o.y() * d.y(),
                          o.x() * o.x() + o.y() * o.y() - r * r);
  if (t == kNone || std::abs(o.z() + t * d.z()) > h) return {};
  Vector3d p = o + t * d;
  return {t, Vector3d(p.x(), p.y(), 0)};
}


LocalHit HitCapsule(const Vector3d& o, const Vector3d& d, double r, double h) {
  LocalHit best = HitTube(o, d, r, h);
  for (double zc : {-h, h}) {
    Vector3d oc = o - Vector3d(0, 0, zc);
    double t = SmallestRoot(d.dot(d), oc.dot(d), oc.dot(oc) - r * r);
    if (t < best.t) best = {t, oc + t * d};
  }
  return best;
}

LocalHit HitCylinder(const Vector3d& o, const Vector3d& d, double r, double h) {
  LocalHit best = HitTube(o, d, r, h);
  if (std::abs(d.z()) < 1e-300) return best;
  for (double zc : {-h, h}) {
    double t = (zc - o.z()) / d.z();
    Vector3d p = o + t * d;
    if (t > 0 && p.x() * p.x() + p.y() * p.y() <= r * r && t < best.t)
      best = {t, Vector3d(0, 0, zc > 0 ? 1 : -1)};
  }
  return best;
}

// One-sided like MuJoCo's: only rays coming from the +z side; size ≤ 0 is
// unbounded in that direction.
LocalHit HitPlane(const Vector3d& o, const Vector3d& d, const Vector3d& s) {
  if (d.z() > -1e-12) return {};
  double t = -o.z() / d.z();
  if (t <= 0) return {};
  Vector3d p = o + t * d;
  if ((s.x() > 0 && std::abs(p.x()) > s.x()) || (s.y() > 0 && std::abs(p.y()) > s.y())) return {};
  return {t, Vector3d(0, 0, 1)};
}

LocalHit HitLocal(const Geom& g, const Vector3d& o, const Vector3d& d) {
  switch (g.type) {
    case mjGEOM_PLANE: return HitPlane(o, d, g.size);
    case mjGEOM_SPHERE: return HitEllipsoid(o, d, Vector3d::Constant(g.size.x()));
    case mjGEOM_ELLIPSOID: return HitEllipsoid(o, d, g.size);
    case mjGEOM_CAPSULE: return HitCapsule(o, d, g.size.x(), g.size.y());
    case mjGEOM_CYLINDER: return HitCylinder(o, d, g.size.x(), g.size.y());
    case mjGEOM_BOX: return HitBox(o, d, g.size);
    default: return {};
  }
}

// Half extents of a geom in its own frame (for its world AABB).
Vector3d LocalExtent(const mjModel* m, int g, const Vector3d& s) {
  switch (m->geom_type[g]) {
    case mjGEOM_PLANE: return Vector3d(s.x(), s.y(), 1e-6);
    case mjGEOM_SPHERE: return Vector3d::Constant(s.x());
    case mjGEOM_CAPSULE: return Vector3d(s.x(), s.x(), s.y() + s.x());
    case mjGEOM_CYLINDER: return Vector3d(s.x(), s.x(), s.y());
    case mjGEOM_BOX:
    case mjGEOM_ELLIPSOID: return s;
    default: return Vector3d::Constant(m->geom_rbound[g]);
  }
}

bool Visible(const World& w, int g) {
  const mjModel* m = w.model();
  if (w.bodies()[m->geom_bodyid[g]].own) return false;
  int mat = m->geom_matid[g];
  float alpha = mat >= 0 ? m->mat_rgba[4 * mat + 3] : m->geom_rgba[4 * g + 3];
  return alpha > 0;
}

struct Node {
  Eigen::Vector3d lo, hi;
  int first = 0, count = 0;  // leaf: geoms [first, first+count); inner: children first and −count
};

// Entry distance of the ray into [lo, hi], or kNone (slabs without early
// exits: the branches they would take are not predictable ray to ray).
inline double EnterBox(const Vector3d& lo, const Vector3d& hi, const Vector3d& o, const Vector3d& inv,
                       double t_max) {
  Vector3d a = (lo - o).cwiseProduct(inv), b = (hi - o).cwiseProduct(inv);
  Vector3d near = a.cwiseMin(b), far = a.cwiseMax(b);
  double t0 = std::max(0.0, near.maxCoeff()), t1 = std::min(t_max, far.minCoeff());
  return t0 > t1 ? kNone : t0;
}

double HalfArea(const Vector3d& lo, const Vector3d& hi) {
  Vector3d e = (hi - lo).cwiseMax(0);
  return e.x() * e.y() + e.y() * e.z() + e.z() * e.x();
}

// Surface-area heuristic: the split (axis, sorted by centroid, after k geoms)
// that minimises area(L)·|L| + area(R)·|R|. Returns false when no split beats
// keeping all geoms in one leaf.
bool SahSplit(std::vector<Geom>& geoms, int first, int count, int* at) {
  double best = kNone;
  int best_axis = -1, best_k = 0;
  std::vector<double> left(count);
  for (int axis = 0; axis < 3; ++axis) {
    std::sort(geoms.begin() + first, geoms.begin() + first + count, [axis](const Geom& a, const Geom& b) {
      return a.lo[axis] + a.hi[axis] < b.lo[axis] + b.hi[axis];
    });
    Vector3d lo = Vector3d::Constant(kNone), hi = -lo;
    for (int k = 0; k < count; ++k) {
      lo = lo.cwiseMin(geoms[first + k].lo), hi = hi.cwiseMax(geoms[first + k].hi);
      left[k] = HalfArea(lo, hi) * (k + 1);
    }
    lo = Vector3d::Constant(kNone), hi = -lo;
    for (int k = count - 1; k > 0; --k) {
      lo = lo.cwiseMin(geoms[first + k].lo), hi = hi.cwiseMax(geoms[first + k].hi);
      double cost = left[k - 1] + HalfArea(lo, hi) * (count - k);
      if (cost < best) best = cost, best_axis = axis, best_k = k;
    }
  }
  std::sort(geoms.begin() + first, geoms.begin() + first + count, [best_axis](const Geom& a, const Geom& b) {
    return a.lo[best_axis] + a.hi[best_axis] < b.lo[best_axis] + b.hi[best_axis];
  });
  *at = best_k;
  return best_axis >= 0;
}

}  // namespace

struct Scene::Impl {
  const World* world = nullptr;
  std::vector<Geom> geoms;   // BVH order
  std::vector<Geom> planes;  // unbounded planes
  std::vector<Node> nodes;
  bool has_eye = false;
  Vector3d eye;

  int Build(int first, int count);
  void Visit(const Geom& g, const Vector3d& o, const Vector3d& d, bool from_eye, RayHit& best) const;
  void VisitPlane(const Geom& g, const Vector3d& o, const Vector3d& d, bool from_eye, RayHit& best) const;
};

int Scene::Impl::Build(int first, int count) {
  int id = int(nodes.size());
  nodes.push_back({});
  Node n;
  n.lo = Vector3d::Constant(kNone);
  n.hi = Vector3d::Constant(-kNone);
  for (int i = first; i < first + count; ++i) n.lo = n.lo.cwiseMin(geoms[i].lo), n.hi = n.hi.cwiseMax(geoms[i].hi);
  int k = 0;
  if (count <= 2 || !SahSplit(geoms, first, count, &k)) {
    n.first = first, n.count = count;
    nodes[id] = n;
    return id;
  }
  int left = Build(first, k);
  int right = Build(first + k, count - k);
  n.first = left;
  n.count = -right;  // inner node: −(index of the right child); never 0, the root is 0
  nodes[id] = n;
  return id;
}

void Scene::Impl::Visit(const Geom& g, const Vector3d& o, const Vector3d& d, bool from_eye, RayHit& best) const {
  Vector3d ol = from_eye ? g.eye : Vector3d(g.R.transpose() * (o - g.pos)), dl = g.R.transpose() * d;
  double t;
  Vector3d n;
  if (g.type == mjGEOM_MESH) {
    t = mj_rayMesh(world->model(), world->data(), g.id, o.data(), d.data());
    if (t < 0) return;
    n = -d;
  } else {
    LocalHit h = HitLocal(g, ol, dl);
    if (h.t == kNone) return;
    t = h.t;
    n = (g.R * h.n).normalized();
  }
  if (t >= best.t) return;
  best.t = t;
  best.geom = g.id;
  best.normal = n.dot(d) > 0 ? Vector3d(-n) : n;
}

// An unbounded plane is tested by every ray, so it gets its own test: only
// the local z of the ray decides its t (both sides infinite; a plane bounded
// along one side goes through Visit).
void Scene::Impl::VisitPlane(const Geom& g, const Vector3d& o, const Vector3d& d, bool from_eye,
                             RayHit& best) const {
  if (g.size.x() > 0 || g.size.y() > 0) return Visit(g, o, d, from_eye, best);
  Vector3d up = g.R.col(2);
  double dz = up.dot(d);
  if (dz > -1e-12) return;
  double t = -(from_eye ? g.eye.z() : up.dot(o - g.pos)) / dz;
  if (t <= 0 || t >= best.t) return;
  best.t = t;
  best.geom = g.id;
  best.normal = up.normalized();
}

Scene::Scene(const World& world) : impl_(new Impl) {
  impl_->world = &world;
  const mjModel* m = world.model();
  const mjData* d = world.data();
  for (int g = 0; g < m->ngeom; ++g) {
    if (!Visible(world, g)) continue;
    Geom x;
    x.id = g;
    x.type = m->geom_type[g];
    x.pos = Vector3d(d->geom_xpos + 3 * g);
    x.size = Vector3d(m->geom_size + 3 * g);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) x.R(r, c) = d->geom_xmat[9 * g + 3 * r + c];
    bool unbounded = x.type == mjGEOM_PLANE && (x.size.x() <= 0 || x.size.y() <= 0);
    if (unbounded) {
      impl_->planes.push_back(x);
      continue;
    }
    Vector3d e = x.type == mjGEOM_MESH ? LocalExtent(m, g, x.size)
                                        : x.R.cwiseAbs() * LocalExtent(m, g, x.size);
    x.lo = x.pos - e;
    x.hi = x.pos + e;
    impl_->geoms.push_back(x);
  }
  if (!impl_->geoms.empty()) impl_->Build(0, int(impl_->geoms.size()));
}

Scene::~Scene() { delete impl_; }
Scene::Scene(Scene&& o) noexcept : impl_(std::exchange(o.impl_, nullptr)) {}
Scene& Scene::operator=(Scene&& o) noexcept {
  std::swap(impl_, o.impl_);
  return *this;
}
void Scene::SetEye(const Vector3d& eye) {
  impl_->has_eye = true;
  impl_->eye = eye;
  for (auto* list : {&impl_->geoms, &impl_->planes})
    for (Geom& g : *list) g.eye = g.R.transpose() * (eye - g.pos);
}

int Scene::size() const { return int(impl_->geoms.size() + impl_->planes.size()); }

RayHit Scene::Cast(const Vector3d& o, const Vector3d& d, double t_max) const {
  RayHit best;
  best.t = t_max;
  bool from_eye = impl_->has_eye && o == impl_->eye;
  for (const Geom& p : impl_->planes) impl_->VisitPlane(p, o, d, from_eye, best);
  if (impl_->nodes.empty()) return best.geom < 0 ? RayHit{} : best;
  Vector3d inv(1 / d.x(), 1 / d.y(), 1 / d.z());
  std::array<int, 64> stack;
  int top = 0;
  stack[top++] = 0;
  const auto& nodes = impl_->nodes;
  while (top > 0) {
    const Node& n = nodes[stack[--top]];
    if (n.count > 0) {
      for (int i = n.first; i < n.first + n.count; ++i) impl_->Visit(impl_->geoms[i], o, d, from_eye, best);
      continue;
    }
    int a = n.first, b = -n.count;
    double ta = EnterBox(nodes[a].lo, nodes[a].hi, o, inv, best.t);
    double tb = EnterBox(nodes[b].lo, nodes[b].hi, o, inv, best.t);
    if (ta > tb) std::swap(a, b), std::swap(ta, tb);
    if (tb != kNone) stack[top++] = b;  // far child below the near one
    if (ta != kNone) stack[top++] = a;
  }
  return best.geom < 0 ? RayHit{} : best;
}

RayHit Scene::CastMujoco(const Vector3d& o, const Vector3d& d) const {
  int geom = -1;
  double t = mj_ray(impl_->world->model(), impl_->world->data(), o.data(), d.data(), nullptr, 1, -1, &geom);
  if (t < 0 || geom < 0) return {};
  RayHit h;
  h.t = t;
  h.geom = geom;
  for (const auto* list : {&impl_->geoms, &impl_->planes})
    for (const Geom& g : *list)
      if (g.id == geom) {
        RayHit local;
        local.t = kNone;
        impl_->Visit(g, o, d, false, local);
        h.normal = local.geom >= 0 ? local.normal : Vector3d(-d);
      }
  return h;
}

int Scene::Inside(const Vector3d& p) const {
  for (const Geom& g : impl_->geoms) {
    Vector3d l = g.R.transpose() * (p - g.pos);
    const Vector3d& s = g.size;
    bool in = false;
    switch (g.type) {
      case mjGEOM_BOX: in = (l.cwiseAbs() - s).maxCoeff() < 0; break;
      case mjGEOM_SPHERE: in = l.norm() < s.x(); break;
      case mjGEOM_ELLIPSOID: in = l.cwiseQuotient(s).norm() < 1; break;
      case mjGEOM_CAPSULE:
        in = (l - Vector3d(0, 0, std::clamp(l.z(), -s.y(), s.y()))).norm() < s.x();
        break;
      case mjGEOM_CYLINDER: in = l.head<2>().norm() < s.x() && std::abs(l.z()) < s.y(); break;
      default: break;
    }
    if (in) return g.id;
  }
  return -1;
}

}  // namespace afford::sim
