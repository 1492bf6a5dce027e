// afford/sampling/sampling.h — sampling the definition space Σ_p of
// affordance belief functions on a primitive (thesis §4.7, SPEC §6).
//
// Belief is non-zero only for end-effector poses in contact with a primitive's
// surface whose grasp direction z points into it, so only those are sampled:
//   planes:    face poses on a grid over the polygon (z = −n; also z = +n from
//              the back when the plane is two-sided) and edge poses along the
//              boundary (z in the plane, pointing inwards, perpendicular to
//              the boundary);
//   cylinders: poses on the surface with z towards the axis;
//   spheres:   poses on the surface with z towards the centre.
// Each contact point carries R poses rotated about z in steps of 2π/R
// (default 16, i.e. π/8). Pose i belongs to contact i / R, rotation i % R.
//
// Rotation convention: each contact has a reference axis x0 ⟂ z and
// y0 = z × x0; rotation k has x = cos(2πk/R)·x0 + sin(2πk/R)·y0, y = z × x.
// Reference axes: faces: the plane frame's e1 (projected ⟂ z); edges: the
// boundary tangent; cylinders: the axis; spheres: a fixed perpendicular.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "afford/core/result.h"
#include "afford/geometry/polygon.h"
#include "afford/geometry/primitive.h"

namespace afford::sampling {

struct Options {
  double step = 0.025;  // spatial step between contact points (m)
  int rotations = 16;   // poses per contact, rotated about z (2π/rotations apart)
  bool faces = true;    // planes: face poses
  bool edges = true;    // planes: edge poses
  // Planes: face poses from both sides (z = −n and z = +n) for every plane,
  // not only for planes marked Plane::two_sided. One-sided: 1,600 contacts ×
  // 16 rotations = 25,600 poses per m² at the defaults; two-sided 51,200.
  bool two_sided = false;
  Status Validate() const;
};

enum class ContactKind : std::uint8_t { kFace = 0, kBackFace = 1, kEdge = 2, kSurface = 3 };
// "face", "back face", "edge", "surface" (reports, Python).
std::string_view ToString(ContactKind k);

// Σ_p as structure of arrays. C contacts, N = C·R poses.
struct Sampling {
  int primitive_id = 0;
  int rotations = 16;  // R

  // Per contact (C):
  std::vector<float> cx, cy, cz;  // contact point in W (m)
  std::vector<float> zx, zy, zz;  // grasp direction z in W (unit)
  std::vector<float> rx, ry, rz;  // reference axis x0 in W (unit, ⟂ z)
  std::vector<ContactKind> kind;
  // Planes: contact in the plane frame (m); edges: index of the boundary
  // segment (−1 for faces). Unused for other primitives.
  std::vector<float> u, v;
  std::vector<std::int32_t> segment;
  // Cylinders: axial coordinate of the contact relative to Cylinder::point.
  std::vector<float> axial;

  // Per contact (C): its frame [x0 y0 z], an index into the frame table.
  std::vector<std::uint32_t> frame;
  // Frame table (F ≤ C; a plane's face contacts share one frame): unit
  // quaternions (w, x, y, z), in double so that pose orientations round once.
  std::vector<double> fw, fx, fy, fz;
  // Per rotation (R): cos and sin of θ_k / 2 = πk / R.
  std::vector<double> half_cos, half_sin;

  std::size_t contacts() const { return cx.size(); }
  std::size_t size() const { return cx.size() * static_cast<std::size_t>(rotations); }
  std::size_t contact_of(std::size_t pose) const { return pose / static_cast<std::size_t>(rotations); }
  int rotation_of(std::size_t pose) const { return static_cast<int>(pose % static_cast<std::size_t>(rotations)); }

  // Orientation R_WE of pose i as a unit quaternion (w, x, y, z) with w ≥ 0:
  // the contact frame turned by θ_k about its z, q = q_frame ⊗ qz(θ_k).
  // Computed on demand (a dozen flops), so a sampling holds no (N) arrays;
  // the position of pose i is the contact point of contact i / R.
  std::array<float, 4> Quaternion(std::size_t i) const;
  // Bytes held by the arrays (for memory figures in benchmarks).
  std::size_t MemoryBytes() const;
  // X_WE of pose i (for output and tests; not for hot loops).
  Eigen::Isometry3d Pose(std::size_t i) const;
  Eigen::Vector3d Position(std::size_t i) const;
  // y axis of pose i in W.
  Eigen::Vector3d AxisY(std::size_t i) const;
};

// Samples primitive p. Never fails on a valid primitive (MakePrimitive
// validated it); returns an error only for invalid options.
Result<Sampling> Sample(const geometry::Primitive& p, const Options& options = {});

// Grasp-volume extents (geometry/properties.h) for every pose of a sampling,
// for forehand length β_F; outputs are (N) arrays. Equivalent to calling
// geometry::ExtentsAt on each pose, but computed per contact: planes need 8
// chords per face contact (directions repeat every π) and one chord per depth
// slice per edge contact; cylinders and spheres are closed form.
struct ExtentFields {
  std::vector<float> vxs, vxa, vys, vya;  // (N) each, metres
};
void ComputeExtents(const geometry::Primitive& p, const Sampling& s, double beta_F,
                    ExtentFields* out);
// Caller-owned extents buffers whose element 0 is pose `first_pose`: for
// block-sized scratch memory instead of (N) arrays (ExtentsKernel).
struct ExtentRefs {
  float *vxs, *vxa, *vys, *vya;
  std::size_t first_pose = 0;
};

// The extents of one primitive's sampling, prepared once (polygon edges,
// rotations, depth slices, a polygon::ChordIndex per face direction) and
// then computed for any range of contacts, from any number of threads. The
// primitive and the sampling must outlive it.
class ExtentsKernel {
 public:
  ExtentsKernel(const geometry::Primitive& p, const Sampling& s, double beta_F);
  // Poses [c_begin·R, c_end·R) into `out`.
  void Compute(std::size_t c_begin, std::size_t c_end, const ExtentRefs& out) const;

 private:
  void Plane(std::size_t c0, std::size_t c1, const ExtentRefs& out) const;
  void Cylinder(std::size_t c0, std::size_t c1, const ExtentRefs& out) const;
  void Sphere(std::size_t c0, std::size_t c1, const ExtentRefs& out) const;
  const geometry::Primitive* p_;
  const Sampling* s_;
  int rotations_;
  std::vector<float> cos_, sin_;  // of θ_k = 2πk/R
  float h_ = 0;                   // planes: half thickness; cylinders, spheres: half chord
  std::vector<double> slices_;    // depth slices w (geometry::internal::DepthSlices)
  std::vector<float> px_, py_;    // planes: the closed polygon
  int face_dirs_ = 0;             // chord indexes per face side
  std::vector<geometry::polygon::ChordIndex> chords_;  // (2 sides × face_dirs_)
};

}  // namespace afford::sampling
