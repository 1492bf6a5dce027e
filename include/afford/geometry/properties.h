// afford/geometry/properties.h — the property functions of SPEC §5 / thesis
// §5.1: dimensions, orientation, circularity, grasp-volume extents and the
// end-effector pair functions d, α, up(x1, x2).
//
// End-effector frame E (thesis Fig. 4.11): z is the grasp direction, pointing
// from the hand into the primitive; y runs along the palm length (the longest
// extent of the end effector); x = y × z. A pose X_WE maps E to the world.
#pragma once

#include <array>

#include "afford/geometry/primitive.h"

namespace afford::geometry {

// Edge lengths of the object-aligned box (m): planes: minimum-area rectangle of
// the boundary polygon plus thickness; cylinders: length, 2r, 2r; spheres: 2r ×3.
double Width(const Primitive& p);
double Height(const Primitive& p);
double Depth(const Primitive& p);

// up(p) ∈ [0, π/2]: the angle between the world up vector u and the line of
// the primitive's surface normal, taking for curved primitives the normal most
// aligned with u. Planes: angle(line(n), u); cylinders: π/2 − angle(line(axis), u);
// spheres: NaN — no orientation, so the hierarchy's Vertical and Horizontal
// are vacuous on a sphere (DECISIONS 17). Meaning (SPEC §5, corrected from the thesis): up ≈ 0 is
// Horizontal (a floor, a horizontal pipe), up ≈ π/2 is Vertical (a wall, a
// vertical pipe).
double UpAngle(const Primitive& p, const Vec3& up = Vec3::UnitZ());

// Surface area (m²): planes one side of the polygon; cylinders the lateral
// surface 2πrl; spheres 4πr².
double Area(const Primitive& p);

// circular(p) ∈ [0, 1]. Planes: isoperimetric quotient 4πA/P² of the boundary
// polygon (1 for a disc, π/4 for a square). Spheres: 1. Cylinders: how
// disc-like the cylinder is, min(1, 2r/length): a knob or a wheel hub that is
// no longer than its diameter is round (turnable about its axis), a long pipe
// is not.
double Circularity(const Primitive& p);

// Grasp-volume extents (thesis Table 5.1) for a pose X_WE on primitive p and
// forehand length β_F. The grasp volume is the part of p within depth
// [0, β_F] of the contact point t(X_WE) along the grasp direction z. Along a
// pose axis a ∈ {x, y}, consider the slice {t + s·a + w·z : w ∈ [0, β_F]} ∩ p
// and the connected interval of s around 0 it covers: d+ (towards +a) and
// d− (towards −a). Then
//   absolute extent  v^a = d+ + d−          (chord through the contact point)
//   symmetric extent v^s = 2·min(d+, d−)    (the hand must be centred)
// Depth w is evaluated on the slices kDepthSlices·β_F (see grasp_volume.cc).
struct GraspExtents {
  double vxs = 0, vxa = 0, vys = 0, vya = 0;  // m
};
GraspExtents ExtentsAt(const Primitive& p, const Eigen::Isometry3d& X_WE, double beta_F);

// The depth slices (fractions of β_F) on which grasp volumes are evaluated,
// plus a 1 mm slice at the contact itself.
inline constexpr std::array<double, 4> kDepthFractions = {0.25, 0.5, 0.75, 1.0};
inline constexpr double kContactSlice = 0.001;  // m

// Pair functions (thesis eq. 5.4–5.6).
// d(x1, x2) = |t1 − t2|
double PairDistance(const Eigen::Isometry3d& x1, const Eigen::Isometry3d& x2);
// α(x1, x2) = angle between the two y axes ∈ [0, π]; Aligned ≈ 0, Opposed ≈ π.
double PairAngle(const Eigen::Isometry3d& x1, const Eigen::Isometry3d& x2);
// up(x1, x2) ∈ [0, π/2]: angle between the line through t1, t2 and u, folded
// so that 0 means a vertical arrangement and π/2 a horizontal one.
double PairUpAngle(const Eigen::Isometry3d& x1, const Eigen::Isometry3d& x2,
                   const Vec3& up = Vec3::UnitZ());

// Distance (m) from point q to the primitive taken as a solid, 0 inside:
// planes: the slab |n·p − offset| ≤ thickness/2 (unbounded in the plane);
// cylinders: the finite solid cylinder (radius, length); spheres: the ball.
double SolidDistance(const Primitive& p, const Vec3& q);

}  // namespace afford::geometry
