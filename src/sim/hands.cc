// Hands: MJCF generation sized from the embodiment, and handles into mjData.
#include "afford/sim/hands.h"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <string>

namespace afford::sim {
namespace {

constexpr double kParkHeight = 50.0;  // m above the world origin

Eigen::Vector3d ParkPosition(int i) { return {3.0 * i, 0, kParkHeight}; }

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string HandBody(int i, const HandGeometry& g, const HandOptions& o) {
  const std::string h = "afford_hand" + std::to_string(i);
  const Eigen::Vector3d p = ParkPosition(i);
  const std::string pos = Num(p.x()) + " " + Num(p.y()) + " " + Num(p.z());
  const std::string fr = Num(o.friction) + " 0.01 0.001";
  const double fy = g.aperture / 2 + g.finger_thickness / 2;  // finger centre, open
  auto finger = [&](const char* n, double sign) {
    return "    <body name=\"" + h + "_" + n + "\" pos=\"0 " + Num(sign * fy) + " " + Num(g.finger_depth / 2) +
           "\">\n      <joint name=\"" + h + "_" + n + "\" type=\"slide\" axis=\"0 " + Num(-sign) +
           " 0\" limited=\"true\" range=\"0 " + Num(g.aperture / 2) + "\" damping=\"" +
           Num(g.grip_force / o.finger_speed) + "\"/>\n      <geom name=\"" + h + "_" + n +
           "\" type=\"box\" size=\"" + Num(g.palm_x / 2) + " " + Num(g.finger_thickness / 2) + " " +
           Num(g.finger_depth / 2) + "\" mass=\"" + Num(o.finger_mass) + "\" friction=\"" + fr +
           "\" condim=\"4\" rgba=\"0.3 0.3 0.8 1\"/>\n    </body>\n";
  };
  return "  <body name=\"afford_mocap" + std::to_string(i) + "\" mocap=\"true\" pos=\"" + pos + "\"/>\n" +
         "  <body name=\"" + h + "\" pos=\"" + pos + "\">\n    <freejoint name=\"" + h + "_free\"/>\n" +
         "    <geom name=\"" + h + "_palm\" type=\"box\" pos=\"0 0 " + Num(-g.palm_z / 2) + "\" size=\"" +
         Num(g.palm_x / 2) + " " + Num(g.palm_y / 2) + " " + Num(g.palm_z / 2) + "\" mass=\"" +
         Num(o.palm_mass) + "\" friction=\"" + fr + "\" condim=\"4\" rgba=\"0.8 0.6 0.4 1\"/>\n" +
         "    <site name=\"" + h + "_wrist\" pos=\"0 0 " + Num(-g.palm_z) + "\"/>\n" + finger("f1", 1) +
         finger("f2", -1) + "  </body>\n";
}

std::string HandExtra(int i, const HandGeometry& g, const HandOptions& o) {
  const std::string h = "afford_hand" + std::to_string(i);
  std::string s;
  s += "  <equality><weld name=\"" + h + "_weld\" body1=\"afford_mocap" + std::to_string(i) + "\" body2=\"" + h +
       "\" solref=\"" + Num(o.weld_timeconst) + " 1\"/></equality>\n";
  s += "  <contact><exclude body1=\"" + h + "_f1\" body2=\"" + h + "_f2\"/></contact>\n";
  s += "  <actuator>\n";
  for (const char* f : {"f1", "f2"})
    s += "    <position name=\"" + h + "_" + f + "\" joint=\"" + h + "_" + f + "\" kp=\"" + Num(o.finger_kp) +
         "\" ctrllimited=\"true\" ctrlrange=\"0 " + Num(g.aperture / 2) + "\" forcelimited=\"true\" forcerange=\"" +
         Num(-g.grip_force) + " " + Num(g.grip_force) + "\"/>\n";
  s += "  </actuator>\n";
  s += "  <sensor><force name=\"" + h + "_force\" site=\"" + h + "_wrist\"/><torque name=\"" + h +
       "_torque\" site=\"" + h + "_wrist\"/></sensor>\n";
  return s;
}

}  // namespace

Status HandOptions::Validate() const {
  if (hands != 1 && hands != 2) return Fail("hands: expected 1 or 2, got ", hands);
  const double pos[] = {palm_thickness, finger_thickness, finger_depth_fraction, palm_mass, finger_mass,
                        friction,       weld_timeconst,   finger_kp,             finger_speed};
  const char* names[] = {"palm_thickness", "finger_thickness", "finger_depth_fraction", "palm_mass", "finger_mass",
                         "friction",       "weld_timeconst",   "finger_kp",             "finger_speed"};
  for (int k = 0; k < 9; ++k)
    if (!std::isfinite(pos[k]) || pos[k] <= 0) return Fail(names[k], ": expected a positive number, got ", pos[k]);
  if (finger_depth_fraction > 1) return Fail("finger_depth_fraction: expected at most 1, got ", finger_depth_fraction);
  return {};
}

HandGeometry MakeHandGeometry(const hierarchy::Embodiment& r, const HandOptions& o) {
  HandGeometry g;
  g.palm_x = r.beta_B;
  g.palm_y = r.beta_L;
  g.palm_z = o.palm_thickness;
  g.finger_depth = o.finger_depth_fraction * r.beta_F;
  g.finger_thickness = o.finger_thickness;
  g.aperture = r.beta_A;
  g.grip_force = r.actions.grip_force;
  return g;
}

WorldOptions HandsMjcf(const hierarchy::Embodiment& robot, const HandOptions& options) {
  const HandGeometry g = MakeHandGeometry(robot, options);
  WorldOptions w;
  for (int i = 0; i < options.hands; ++i) {
    w.worldbody_extra += HandBody(i, g, options);
    w.model_extra += HandExtra(i, g, options);
  }
  return w;
}

Result<Hands> Hands::Attach(World* world, const hierarchy::Embodiment& robot, const HandOptions& options) {
  if (auto s = options.Validate(); !s) return s.error();
  const mjModel* m = world->model();
  Hands h;
  h.world_ = world;
  h.geo_ = MakeHandGeometry(robot, options);
  h.hand_of_body_.assign(m->nbody, -1);
  for (int i = 0; i < options.hands; ++i) {
    const std::string n = "afford_hand" + std::to_string(i);
    Ids d;
    d.body = mj_name2id(m, mjOBJ_BODY, n.c_str());
    d.mocap_body = mj_name2id(m, mjOBJ_BODY, ("afford_mocap" + std::to_string(i)).c_str());
    if (d.body < 0 || d.mocap_body < 0)
      return Fail(world->name(), ": no hand '", n, "' (compile the world with sim::HandsMjcf)");
    d.mocap = m->body_mocapid[d.mocap_body];
    const int free = m->body_jntadr[d.body];
    d.qpos = m->jnt_qposadr[free];
    d.qvel = m->jnt_dofadr[free];
    const int j1 = mj_name2id(m, mjOBJ_JOINT, (n + "_f1").c_str());
    const int j2 = mj_name2id(m, mjOBJ_JOINT, (n + "_f2").c_str());
    d.f1_joint_q = m->jnt_qposadr[j1];
    d.f2_joint_q = m->jnt_qposadr[j2];
    d.f1_dof = m->jnt_dofadr[j1];
    d.f2_dof = m->jnt_dofadr[j2];
    d.f1_act = mj_name2id(m, mjOBJ_ACTUATOR, (n + "_f1").c_str());
    d.f2_act = mj_name2id(m, mjOBJ_ACTUATOR, (n + "_f2").c_str());
    d.site = mj_name2id(m, mjOBJ_SITE, (n + "_wrist").c_str());
    d.force_adr = m->sensor_adr[mj_name2id(m, mjOBJ_SENSOR, (n + "_force").c_str())];
    d.torque_adr = m->sensor_adr[mj_name2id(m, mjOBJ_SENSOR, (n + "_torque").c_str())];
    d.geoms.push_back(mj_name2id(m, mjOBJ_GEOM, (n + "_palm").c_str()));
    for (const char* f : {"_f1", "_f2"}) {
      const int g = mj_name2id(m, mjOBJ_GEOM, (n + f).c_str());
      d.geoms.push_back(g);
      d.finger_geoms.push_back(g);
      h.hand_of_body_[m->geom_bodyid[g]] = i;
    }
    h.hand_of_body_[d.body] = i;
    h.hand_.push_back(d);
  }
  return h;
}

void Hands::Place(int i, const RigidPose& X) {
  mjData* d = world_->data();
  const Ids& h = hand_[i];
  const Eigen::Quaterniond q(X.R);
  const double qa[4] = {q.w(), q.x(), q.y(), q.z()};
  for (int k = 0; k < 3; ++k) d->mocap_pos[3 * h.mocap + k] = d->qpos[h.qpos + k] = X.t[k];
  for (int k = 0; k < 4; ++k) d->mocap_quat[4 * h.mocap + k] = d->qpos[h.qpos + 3 + k] = qa[k];
  for (int k = 0; k < 6; ++k) d->qvel[h.qvel + k] = 0;
  d->qpos[h.f1_joint_q] = d->qpos[h.f2_joint_q] = 0;
  d->qvel[h.f1_dof] = d->qvel[h.f2_dof] = 0;
  d->ctrl[h.f1_act] = d->ctrl[h.f2_act] = 0;
  world_->Forward();
}

void Hands::SetTarget(int i, const RigidPose& X) {
  mjData* d = world_->data();
  const Ids& h = hand_[i];
  const Eigen::Quaterniond q(X.R);
  for (int k = 0; k < 3; ++k) d->mocap_pos[3 * h.mocap + k] = X.t[k];
  d->mocap_quat[4 * h.mocap + 0] = q.w();
  d->mocap_quat[4 * h.mocap + 1] = q.x();
  d->mocap_quat[4 * h.mocap + 2] = q.y();
  d->mocap_quat[4 * h.mocap + 3] = q.z();
}

RigidPose Hands::Target(int i) const {
  const mjData* d = world_->data();
  const Ids& h = hand_[i];
  const mjtNum* p = d->mocap_pos + 3 * h.mocap;
  const mjtNum* q = d->mocap_quat + 4 * h.mocap;  // w, x, y, z
  RigidPose X;
  X.t = Eigen::Vector3d(p[0], p[1], p[2]);
  X.R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  return X;
}

RigidPose Hands::Pose(int i) const { return world_->BodyPose(hand_[i].body); }

void Hands::Park(int i) {
  RigidPose X;
  X.t = ParkPosition(i);
  Place(i, X);
}

bool Hands::Parked(int i) const { return Pose(i).t.z() > kParkHeight - 5; }

void Hands::SetFingersActive(int i, bool active) {
  mjModel* m = world_->model();
  for (int g : hand_[i].finger_geoms) m->geom_contype[g] = m->geom_conaffinity[g] = active ? 1 : 0;
}

void Hands::CloseFingers(int i, bool close) {
  mjData* d = world_->data();
  d->ctrl[hand_[i].f1_act] = d->ctrl[hand_[i].f2_act] = close ? geo_.aperture / 2 : 0;
}

double Hands::FingerGap(int i) const {
  const mjData* d = world_->data();
  return geo_.aperture - d->qpos[hand_[i].f1_joint_q] - d->qpos[hand_[i].f2_joint_q];
}

bool Hands::IsHandGeom(int geom) const { return PartOf(geom) >= 0; }

// −1: not a hand geom; else 10·hand + part (0 palm, 1 f1, 2 f2).
int Hands::PartOf(int geom) const {
  const int b = world_->model()->geom_bodyid[geom];
  const int i = hand_of_body_[b];
  if (i < 0) return -1;
  for (int k = 0; k < 3; ++k)
    if (hand_[i].geoms[k] == geom) return 10 * i + k;
  return -1;
}

void Hands::Contacts(int i, std::vector<HandContact>* out) const {
  out->clear();
  const mjModel* m = world_->model();
  mjData* d = const_cast<mjData*>(world_->data());
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& con = d->contact[c];
    const int p1 = PartOf(con.geom1), p2 = PartOf(con.geom2);
    const bool mine1 = p1 >= 0 && p1 / 10 == i, mine2 = p2 >= 0 && p2 / 10 == i;
    if (mine1 == mine2 || (mine1 && p2 >= 0) || (mine2 && p1 >= 0)) continue;  // not hand–world
    mjtNum f6[6];
    mj_contactForce(m, d, c, f6);
    // Contact frame rows: normal (from geom1 to geom2), two tangents.
    Eigen::Vector3d fw = Eigen::Vector3d::Zero(), n(con.frame[0], con.frame[1], con.frame[2]);
    for (int k = 0; k < 3; ++k)
      fw += f6[k] * Eigen::Vector3d(con.frame[3 * k], con.frame[3 * k + 1], con.frame[3 * k + 2]);
    // f6 is the force geom1 exerts on geom2 along the frame.
    HandContact hc;
    hc.geom = mine1 ? con.geom2 : con.geom1;
    hc.body = m->geom_bodyid[hc.geom];
    hc.part = (mine1 ? p1 : p2) % 10;
    hc.point = Eigen::Vector3d(con.pos[0], con.pos[1], con.pos[2]);
    hc.normal = mine2 ? n : -n;    // from the world geom towards the hand
    hc.force = mine2 ? fw : -fw;   // on the hand
    out->push_back(hc);
  }
}

void Hands::WristWrench(int i, Eigen::Vector3d* force, Eigen::Vector3d* torque) const {
  std::vector<HandContact> cs;
  Contacts(i, &cs);
  const mjData* d = world_->data();
  const Eigen::Vector3d w(d->site_xpos[3 * hand_[i].site], d->site_xpos[3 * hand_[i].site + 1],
                          d->site_xpos[3 * hand_[i].site + 2]);
  force->setZero();
  torque->setZero();
  for (const auto& c : cs) {
    *force += c.force;
    *torque += (c.point - w).cross(c.force);
  }
}

void Hands::SensorWrench(int i, Eigen::Vector3d* force, Eigen::Vector3d* torque) const {
  const mjData* d = world_->data();
  *force = Eigen::Map<const Eigen::Vector3d>(d->sensordata + hand_[i].force_adr);
  *torque = Eigen::Map<const Eigen::Vector3d>(d->sensordata + hand_[i].torque_adr);
}

}  // namespace afford::sim
