// Small MJCF worlds and pose helpers shared by the action tests and the
// action benchmark (inline, MuJoCo-style, so they need no data files).
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

#include "afford/sim/world.h"

namespace afford::sim::test_worlds {

// X_WE from a contact point, grasp direction z and palm axis y (x = y × z).
inline RigidPose PoseAt(Eigen::Vector3d t, Eigen::Vector3d z, Eigen::Vector3d y) {
  RigidPose X;
  z.normalize();
  y = (y - y.dot(z) * z).normalized();
  X.R.col(0) = y.cross(z);
  X.R.col(1) = y;
  X.R.col(2) = z;
  X.t = t;
  return X;
}

inline const Eigen::Vector3d X_ = Eigen::Vector3d::UnitX(), Y_ = Eigen::Vector3d::UnitY(), Z_ = Eigen::Vector3d::UnitZ();

inline std::string Wrap(const std::string& bodies) {
  return R"(<mujoco model="test"><compiler autolimits="true"/><option timestep="0.002"/><worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/><site name="robot_base" pos="0 0 0"/>)" +
         bodies + "</worldbody></mujoco>";
}

// A wheel rim of `n` capsules (tube radius r) of radius R in the body's y-z
// plane (axis x), with two spokes. Capsule–box contacts are analytic in
// MuJoCo 2.2 (cylinder–box goes through MPR, whose normals follow the line
// between the centres: docs/ACTIONS.md).
inline std::string Wheel(double R, double r, int n = 16) {
  std::string s;
  for (int k = 0; k < n; ++k) {
    const double a0 = 2 * M_PI * k / n, a1 = 2 * M_PI * (k + 1) / n;
    char buf[200];
    std::snprintf(buf, sizeof buf, "<geom type=\"capsule\" fromto=\"0 %.5f %.5f 0 %.5f %.5f\" size=\"%.4f\" mass=\"0.2\"/>",
                  R * std::cos(a0), R * std::sin(a0), R * std::cos(a1), R * std::sin(a1), r);
    s += buf;
  }
  char spokes[200];
  std::snprintf(spokes, sizeof spokes, "<geom type=\"capsule\" fromto=\"0 %.4f 0 0 %.4f 0\" size=\"0.01\"/>", -R, R);
  return s + spokes;
}


constexpr const char* kBoxes = R"(
  <body name="free_box" pos="0.6 0 0.1"><freejoint/><geom type="box" size="0.1 0.1 0.1" mass="2"/></body>
  <body name="fixed_box" pos="0.6 1 0.1"><geom type="box" size="0.1 0.1 0.1" mass="2"/></body>)";

constexpr const char* kCupboard = R"(
  <body name="door" pos="0.8 0 1">
    <geom name="leaf" type="box" pos="0.01 0 0" size="0.01 0.3 0.5"/>
    <geom name="handle" type="capsule" fromto="-0.06 0.2 -0.1 -0.06 0.2 0.1" size="0.01"/>
    <geom name="post_low" type="box" pos="-0.03 0.2 -0.1" size="0.03 0.008 0.008"/>
    <geom name="post_high" type="box" pos="-0.03 0.2 0.1" size="0.03 0.008 0.008"/></body>
  <body name="cupboard" pos="0 1 0">
    <geom name="bottom" type="box" pos="0.7 0 0.49" size="0.2 0.3 0.01"/>
    <geom name="back" type="box" pos="0.91 0 0.74" size="0.01 0.3 0.26"/></body>)";

constexpr const char* kDoor = R"(
  <body name="left_leaf" pos="0.8 0.8 0.01">
    <joint name="left_hinge" type="hinge" axis="0 0 1" range="-0.001 0.001" damping="2"/>
    <geom type="box" pos="0.02 -0.4 1" size="0.02 0.39 1" mass="20"/></body>
  <body name="right_leaf" pos="0.8 -0.8 0.01">
    <joint name="right_hinge" type="hinge" axis="0 0 1" damping="2"/>
    <geom type="box" pos="0.02 0.4 1" size="0.02 0.39 1" mass="20"/></body>)";

inline std::string Valves() {
  return R"(
  <geom name="wall" type="box" pos="0.85 0 1" size="0.05 2 1"/>
  <body name="valve" pos="0.6 0 1">
    <joint name="valve_hinge" type="hinge" axis="1 0 0" damping="0.5" frictionloss="1"/>)" +
         Wheel(0.18, 0.015) + R"(</body>
  <body name="disc" pos="0.6 1 1">)" + Wheel(0.18, 0.015) + "</body>";
}

constexpr const char* kPipeAndBlock = R"(
  <body name="pipe" pos="0.6 0 0.03"><freejoint/>
    <geom type="capsule" fromto="0 -0.25 0 0 0.25 0" size="0.03" mass="1"/></body>
  <body name="block" pos="0.6 1 0.15"><freejoint/><geom type="box" size="0.04 0.3 0.15" mass="200"/></body>)";

}  // namespace afford::sim::test_worlds
