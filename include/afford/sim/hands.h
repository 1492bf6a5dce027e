// afford/sim/hands.h — the robot's hands in a simulated world (SPEC §11,
// docs/ACTIONS.md).
//
// What is simulated: one or two free-floating hands, each a palm box and two
// fingers on prismatic (slide) joints, sized from the robot's embodiment
// (thesis Table A.1):
//   palm     β_B (along x) × β_L (along y) × palm_thickness (along z), its
//            contact face in the plane z = 0 of the hand frame;
//   fingers  β_B wide (x), finger_thickness (y), finger_depth_fraction·β_F
//            deep (z ≥ 0, in front of the palm), at y = ±β_A/2 when open,
//            closing along ∓y with at most grip_force each (a position servo
//            with a force limit);
//   wrist    a site at the back of the palm with a 6-axis force–torque sensor
//            (MuJoCo force + torque sensors; WristWrench gives the contact
//            wrench the environment exerts on the hand, tared by design).
// The hand frame E is the end-effector frame of SPEC §3: z the grasp
// direction (from the hand into the primitive), y along the palm length,
// origin at the centre of the palm's contact face. A hand is moved in 6-D by
// a mocap body and a soft weld constraint (DECISIONS: the weld makes the hand
// comply when blocked, so force limits are enforced by the action's
// controller from the measured wrench, as on a robot with a wrist sensor).
// Platform contacts (Support, Lean, Push on faces) disable the fingers'
// collisions: the palm is then a flat plate.
//
// What is not simulated: no arm, no torso, no legs — the hands float, and the
// robot's kinematics enter only through sim/reach.h; the base is set
// (World::SetRobotBase), not driven.
//
// Bodies: afford_mocap<i> (mocap target), afford_hand<i> (palm, free joint),
// afford_hand<i>_f1 / _f2 (fingers). Parked hands wait far above the world.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "afford/core/result.h"
#include "afford/hierarchy/embodiment.h"
#include "afford/sim/world.h"

namespace afford::sim {

struct HandOptions {
  int hands = 2;                       // 1 or 2 (bimanual actions need 2)
  double palm_thickness = 0.03;        // m
  double finger_thickness = 0.015;     // m
  double finger_depth_fraction = 0.5;  // finger reach in front of the palm / β_F
  double palm_mass = 0.5;              // kg
  double finger_mass = 0.05;           // kg each
  double friction = 1.0;               // sliding friction of hand geoms
  double weld_timeconst = 0.005;       // s, solref of the mocap weld (stiffness)
  double finger_kp = 3000;             // N/m, finger position servo
  double finger_speed = 0.3;           // m/s closing speed (damping = grip force / speed)
  Status Validate() const;             // ranges; "hands: expected 1 or 2, got 3"
};

// Sizes of one hand (m), from the embodiment and the options.
struct HandGeometry {
  double palm_x = 0, palm_y = 0, palm_z = 0;  // full edge lengths
  double finger_depth = 0, finger_thickness = 0;
  double aperture = 0;                        // β_A: finger gap when open
  double grip_force = 0;                      // N
};
HandGeometry MakeHandGeometry(const hierarchy::Embodiment& robot, const HandOptions& options);

// The MJCF fragments to compile a world with the hands (World::Load's options).
WorldOptions HandsMjcf(const hierarchy::Embodiment& robot, const HandOptions& options = {});

// One contact of a hand with the world (not with the other hand).
struct HandContact {
  int geom = -1;             // world geom touched
  int body = -1;             // its body
  int part = 0;              // 0 palm, 1 finger f1 (+y), 2 finger f2 (−y)
  Eigen::Vector3d point;     // W
  Eigen::Vector3d normal;    // W, unit, from the world geom towards the hand
  Eigen::Vector3d force;     // W, force of the world on the hand (N)
};

// Handles into a World compiled with HandsMjcf. Cheap to copy; the World
// must outlive it.
class Hands {
 public:
  // Errors: "world.xml: no hand 'afford_hand0' (compile it with HandsMjcf)".
  static Result<Hands> Attach(World* world, const hierarchy::Embodiment& robot,
                              const HandOptions& options = {});
  int count() const { return static_cast<int>(hand_.size()); }
  const HandGeometry& geometry() const { return geo_; }
  World& world() { return *world_; }

  // Teleports hand i (target and body) to X_WE, zero velocity, fingers open.
  void Place(int i, const RigidPose& X_WE);
  // Moves only the target; the hand follows through the weld on Step().
  void SetTarget(int i, const RigidPose& X_WE);
  RigidPose Target(int i) const;
  RigidPose Pose(int i) const;  // the palm frame now
  void Park(int i);
  bool Parked(int i) const;
  // Fingers: collide (prismatic grasp) or not (flat palm); closing target.
  void SetFingersActive(int i, bool active);
  void CloseFingers(int i, bool close);
  double FingerGap(int i) const;  // distance between the fingers' inner faces (m)

  // Contacts of hand i with world geoms (needs a forward/step first).
  void Contacts(int i, std::vector<HandContact>* out) const;
  // Sum of the contact forces and torques (about the wrist site) of the
  // world on hand i, in W: the 6-axis wrist sensor without the hand's weight.
  void WristWrench(int i, Eigen::Vector3d* force, Eigen::Vector3d* torque) const;
  // MuJoCo's force/torque sensor readings at the wrist site (sensor frame).
  void SensorWrench(int i, Eigen::Vector3d* force, Eigen::Vector3d* torque) const;
  bool IsHandGeom(int geom) const;

 private:
  struct Ids {
    int mocap_body = -1, mocap = -1, body = -1, qpos = -1, qvel = -1;
    int f1_joint_q = -1, f2_joint_q = -1, f1_dof = -1, f2_dof = -1;
    int f1_act = -1, f2_act = -1, site = -1, force_adr = -1, torque_adr = -1;
    std::vector<int> finger_geoms, geoms;  // geoms: palm first, then fingers
  };
  World* world_ = nullptr;
  HandGeometry geo_;
  std::vector<Ids> hand_;
  std::vector<int> hand_of_body_;  // body → hand index or −1
  int PartOf(int geom) const;
};

}  // namespace afford::sim
