// The motion toolkit of the simulated hands, shared by the validation actions
// (actions.cc) and the phase interpreter (program.cc): guarded stepping with
// the filtered wrist force and the stability checks, the straight approach,
// guarded motion along a path, closing the fingers and checking the grasp,
// and material-point tracking. Internal header (not installed).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "afford/hierarchy/embodiment.h"
#include "afford/sim/actions.h"
#include "afford/sim/hands.h"
#include "afford/sim/world.h"

namespace afford::sim::internal {

// Rotation angle of R (rad, in [0, π]).
double Angle(const Eigen::Matrix3d& R);

// A material point of a body: where it was when tracking began, where it is.
struct Tracker {
  const World* w = nullptr;
  int body = 0;
  Eigen::Vector3d local, start;
  Eigen::Matrix3d R0;
  void Begin(const World* world, int b, const Eigen::Vector3d& p_W);
  Eigen::Vector3d Now() const;
  Eigen::Vector3d Delta() const { return Now() - start; }
  double Rotation() const;
};

// Pose of every body now (index = body id), and the names of the scene
// bodies (not the world body, not afford's own) that moved more than 1 mm or
// 0.01 rad from `before`.
std::vector<RigidPose> BodyPoses(const World& w);
std::vector<std::string> MovedBodies(const World& w, const std::vector<RigidPose>& before);

// One guarded run of the hands: every Step() goes through here. Borrowed
// world, hands, limits and options must outlive it.
class Motion {
 public:
  enum class Approach { kTouched, kBlocked, kNothing, kAborted };

  // max_time: simulated seconds from now after which Step() aborts ("timed out").
  Motion(World* w, Hands* h, const hierarchy::ActionLimits& l, const ActionOptions& o, double max_time);

  // Called once with the reason when a step aborts (unstable, timed out).
  std::function<void(const std::string&)> on_abort;
  // Called after every successful step (after the bookkeeping).
  std::function<void()> on_step;

  // One simulation step with the bookkeeping (touched bodies, filtered wrist
  // forces, max force); false: unstable or out of time (aborted()).
  bool Step();
  bool aborted() const { return aborted_; }
  bool stopped() const { return stopped_; }  // aborted by ActionOptions::stop
  double max_force() const { return max_force_; }
  double elapsed() const;  // simulated seconds since construction
  // Filtered wrist force of the world on hand i (W).
  Eigen::Vector3d Force(int i) const { return force_[static_cast<std::size_t>(i)]; }
  void ResetForce(int i) { force_[static_cast<std::size_t>(i)].setZero(); }
  std::string BodyName(int b) const;
  int Steps(double seconds) const;
  // Copies the bookkeeping into an ActionResult or ProgramResult: touched
  // (names), max_force, steps, sim_time.
  template <class R>
  void Report(R* r) const {
    for (int b : touched_) r->touched.push_back(BodyName(b));
    r->max_force = max_force_;
    r->steps = steps_;
    r->sim_time = elapsed();
  }

  // Body met along the grasp direction at X (ray from 5 cm before it), −1 none.
  int TargetAt(const RigidPose& X) const;

  // Straight approach of hand i to X from `distance` before it, up to
  // `overshoot` beyond. *first: the first contact (kTouched, kBlocked).
  Approach ApproachTo(int i, const RigidPose& X, double distance, bool fingers, double overshoot,
                      HandContact* first);
  void HoldHere(int i);
  // "<body> 1.2 cm before the pose".
  std::string Blocked(const HandContact& c, const RigidPose& X) const;

  // Moves the targets of `hands` along path(i, s), s from 0 to 1 over
  // `seconds`, then holds settle_time. stop() is checked every step; returns
  // false when it fired or the run aborted.
  bool Move(const std::vector<int>& hands, const std::function<RigidPose(int, double)>& path, double seconds,
            const std::function<bool()>& stop);

  // Approach with open fingers and close them at X. False: aborted, or the
  // open hand does not fit (*why says what it meets).
  bool Grasp(int i, const RigidPose& X, std::string* why);
  // Backs each hand 2 mm off its press (against z[k], its grasp direction)
  // and closes the fingers of all of them over close_time. False: aborted.
  bool Close(const std::vector<int>& hands, const std::vector<Eigen::Vector3d>& z);
  // Both fingers of hand i touch `target` from opposed sides (along ∓y);
  // false with *why ("no opposed surfaces: finger 2 closes on nothing",
  // "closing the fingers meets X, not Y").
  bool CheckFingers(int i, int target, std::string* why);
  // Both fingers of hand i touch `target` now.
  bool Holding(int i, int target);

 private:
  bool Abort(const std::string& why);

  World* w_;
  Hands* h_;
  const hierarchy::ActionLimits& lim_;
  const ActionOptions& opt_;
  double dt_, t0_, max_time_;
  bool aborted_ = false, stopped_ = false;
  int steps_ = 0;
  double max_force_ = 0;
  std::vector<HandContact> cs_;
  std::set<int> touched_;
  Eigen::Vector3d force_[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

}  // namespace afford::sim::internal
