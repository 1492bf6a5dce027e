// afford/sim/world.h — a simulated world: one MJCF file loaded through
// MuJoCo (SPEC §11), with the few conventions afford reads from it.
//
// Conventions (docs/SIM.md): the robot's standing pose is the site named
// `robot_base` (x forward, z up); the robot's head views are the cameras whose
// names start with `head`; bodies keep their MJCF names. Units: metres,
// kilograms, seconds; z up.
//
// A World owns one mjModel and one mjData. It keeps the initial state, so an
// action can be undone (Restore(Initial())) and reports can give each body's
// displacement from where it started. Not thread-safe: use one World per
// thread.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "afford/core/result.h"
#include "afford/perception/cloud.h"

struct mjModel_;
struct mjData_;

namespace afford::sim {

using perception::RigidPose;

struct WorldOptions {
  // MJCF fragment inserted at the end of <worldbody> before compiling (the
  // hands of sim/hands.h). Empty: the file is compiled as it is.
  std::string worldbody_extra;
  // MJCF fragment inserted at the end of the <mujoco> element (actuators,
  // equality constraints, sensors the fragment above needs).
  std::string model_extra;
  // Body-name prefix of bodies afford adds (hands); they get no label and
  // are invisible to the simulated camera.
  // (Fixed: bodies whose top-level body name starts with "afford_".)
};

// One body of the world, in MuJoCo's body order (0 = the world body).
struct BodyInfo {
  int id = 0;
  std::string name;      // "" when the MJCF gives none
  int root = 0;          // id of its top-level ancestor below the world body
  bool free = false;     // has a free joint (loose object)
  bool jointed = false;  // has hinge/slide joints of its own (door, drawer)
  bool own = false;      // added by afford (hand); not part of the scene
  double mass = 0;       // kg
  int label = 0;         // SPEC §11 label of its geoms (0 for the world body)
};

// A world state that can be restored exactly (qpos, qvel, act, mocap, time).
struct Snapshot {
  double time = 0;
  std::vector<double> qpos, qvel, act, mocap_pos, mocap_quat;
};

class World {
 public:
  // Loads and compiles an MJCF file. Errors are one line:
  //   "kitchen.xml: cannot open (No such file or directory)"
  //   "kitchen.xml: MuJoCo: <MuJoCo's own message>"
  //   "kitchen.xml: no site 'robot_base' (the robot's standing pose, SPEC §11)"
  static Result<World> Load(const std::string& path, const WorldOptions& options = {});
  // The same from MJCF text; `name` names it in messages.
  static Result<World> FromXml(std::string_view xml, std::string_view name,
                               const WorldOptions& options = {});

  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  ~World();

  const std::string& name() const { return name_; }
  const mjModel_* model() const { return model_; }
  mjModel_* model() { return model_; }
  mjData_* data() { return data_; }
  const mjData_* data() const { return data_; }

  const std::vector<BodyInfo>& bodies() const { return bodies_; }
  // Body id by MJCF name, or -1.
  int BodyId(std::string_view name) const;
  // SPEC §11 label of geom g: 0 for afford's own bodies, 1–9 for the world
  // body's geoms in file order (9 from the ninth on), 10·(k+1) for the k-th
  // other body in MuJoCo's body order (k = 1, 2, …; all geoms of one body
  // share its label, a child body — a drawer in its carcass — has its own).
  int GeomLabel(int geom) const { return geom_label_[geom]; }
  // Label → "body/geom" names (for labels.json).
  std::vector<std::pair<int, std::string>> LabelNames() const;

  // The site robot_base: X_WB (x forward, z up).
  RigidPose RobotBase() const { return X_WB_; }
  void SetRobotBase(const RigidPose& X_WB) { X_WB_ = X_WB; }
  // Cameras named head*, in file order.
  std::vector<std::string> HeadViews() const;
  // World pose of a named MJCF camera as an optical frame (x right, y down,
  // z forward; MuJoCo cameras look along −z with y up). The pose moves with
  // the robot base when the camera belongs to the world body and the base is
  // moved (SetRobotBase): head views are defined relative to robot_base.
  Result<RigidPose> CameraPose(std::string_view camera) const;

  // Pose of a body in the world now, and its displacement from the initial
  // state (metres; rotation angle in radians).
  RigidPose BodyPose(int body) const;
  double Moved(int body) const;
  double Rotated(int body) const;

  // Exact state save / restore; Initial() is the state after loading.
  Snapshot Save() const;
  void Restore(const Snapshot& s);
  const Snapshot& Initial() const { return initial_; }
  // Recomputes positions after a Restore or a mocap change (mj_forward).
  void Forward();
  // Advances the simulation by n steps of the model's timestep.
  void Step(int n = 1);

 private:
  World() = default;
  Status Index();
  std::string name_;
  mjModel_* model_ = nullptr;
  mjData_* data_ = nullptr;
  std::vector<BodyInfo> bodies_;
  std::vector<int> geom_label_;
  RigidPose X_WB_, X_WB0_;  // robot base now and as loaded
  Snapshot initial_;
  std::vector<RigidPose> initial_pose_;
};

}  // namespace afford::sim
