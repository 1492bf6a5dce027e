// World: MJCF loading through MuJoCo and the conventions of SPEC §11.
#include "afford/sim/world.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>

namespace afford::sim {
namespace {

std::string Basename(std::string_view path) {
  auto slash = path.find_last_of('/');
  return std::string(slash == std::string_view::npos ? path : path.substr(slash + 1));
}

// Inserts `fragment` before the last occurrence of `closing_tag`.
Result<std::string> InsertBefore(std::string xml, std::string_view closing_tag,
                                 const std::string& fragment, std::string_view name) {
  if (fragment.empty()) return xml;
  auto at = xml.rfind(closing_tag);
  if (at == std::string::npos) return Fail(name, ": no ", closing_tag, " element");
  xml.insert(at, fragment);
  return xml;
}

RigidPose PoseFrom(const mjtNum* pos, const mjtNum* mat) {
  RigidPose X;
  X.t = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) X.R(r, c) = mat[3 * r + c];
  return X;
}

double RotationAngle(const Eigen::Matrix3d& R) {
  double c = std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c);
}

}  // namespace

Result<World> World::Load(const std::string& path, const WorldOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Fail(path, ": cannot open (", std::strerror(errno), ")");
  std::stringstream text;
  text << in.rdbuf();
  return FromXml(text.str(), path, options);
}

Result<World> World::FromXml(std::string_view xml_in, std::string_view name,
                             const WorldOptions& options) {
  // MuJoCo exits the process (mju_error) on an empty in-memory file.
  if (xml_in.find_first_not_of(" \t\r\n") == std::string_view::npos)
    return Fail(name, ": empty MJCF text (expected a <mujoco> model)");
  auto xml = InsertBefore(std::string(xml_in), "</worldbody>", options.worldbody_extra, name);
  if (!xml) return xml.error();
  xml = InsertBefore(std::move(*xml), "</mujoco>", options.model_extra, name);
  if (!xml) return xml.error();

  // Compile from an in-memory file; the name keeps the file's directory so
  // that relative asset paths (meshes, textures) still resolve on disk.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  std::string vfs_name = name.empty() ? std::string("world.xml") : std::string(name);
  if (mj_makeEmptyFileVFS(vfs.get(), Basename(vfs_name).c_str(), int(xml->size())) != 0) {
    mj_deleteVFS(vfs.get());
    return Fail(name, ": cannot stage the MJCF text for MuJoCo");
  }
  int slot = mj_findFileVFS(vfs.get(), Basename(vfs_name).c_str());
  std::memcpy(vfs->filedata[slot], xml->data(), xml->size());
  char err[1024] = {0};
  mjModel* m = mj_loadXML(vfs_name.c_str(), vfs.get(), err, sizeof err);
  mj_deleteVFS(vfs.get());
  if (!m) {
    std::string msg(err);
    for (char& c : msg)
      if (c == '\n' || c == '\r') c = ' ';
    while (!msg.empty() && msg.back() == ' ') msg.pop_back();
    return Fail(name, ": MuJoCo: ", msg.empty() ? "cannot compile the model" : msg);
  }
  World w;
  w.name_ = std::string(name);
  w.model_ = m;
  w.data_ = mj_makeData(m);
  if (auto s = w.Index(); !s) return s.error();
  return w;
}

Status World::Index() {
  mj_forward(model_, data_);
  int site = mj_name2id(model_, mjOBJ_SITE, "robot_base");
  if (site < 0) return Fail(name_, ": no site 'robot_base' (the robot's standing pose, SPEC §11)");
  X_WB_ = X_WB0_ = PoseFrom(data_->site_xpos + 3 * site, data_->site_xmat + 9 * site);

  const std::string prefix = "afford_";
  bodies_.assign(model_->nbody, {});
  int k = 0;
  for (int b = 0; b < model_->nbody; ++b) {
    BodyInfo& info = bodies_[b];
    info.id = b;
    const char* nm = mj_id2name(model_, mjOBJ_BODY, b);
    info.name = nm ? nm : "";
    info.root = model_->body_rootid[b];
    info.mass = model_->body_mass[b];
    for (int j = 0; j < model_->body_jntnum[b]; ++j) {
      int type = model_->jnt_type[model_->body_jntadr[b] + j];
      if (type == mjJNT_FREE) info.free = true;
      if (type == mjJNT_HINGE || type == mjJNT_SLIDE) info.jointed = true;
    }
    int root = info.root;
    const char* root_name = mj_id2name(model_, mjOBJ_BODY, root);
    info.own = b > 0 && root_name && std::string_view(root_name).starts_with(prefix);
    if (b > 0 && !info.own) info.label = 10 * (++k + 1);
  }
  geom_label_.assign(model_->ngeom, 0);
  int world_geoms = 0;
  for (int g = 0; g < model_->ngeom; ++g) {
    int b = model_->geom_bodyid[g];
    geom_label_[g] = b == 0 ? std::min(++world_geoms, 9) : bodies_[b].label;
  }
  initial_ = Save();
  initial_pose_.clear();
  for (int b = 0; b < model_->nbody; ++b) initial_pose_.push_back(BodyPose(b));
  return Status::Ok();
}

World::World(World&& o) noexcept { *this = std::move(o); }
World& World::operator=(World&& o) noexcept {
  if (this == &o) return *this;
  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
  name_ = std::move(o.name_);
  model_ = std::exchange(o.model_, nullptr);
  data_ = std::exchange(o.data_, nullptr);
  bodies_ = std::move(o.bodies_);
  geom_label_ = std::move(o.geom_label_);
  X_WB_ = o.X_WB_;
  X_WB0_ = o.X_WB0_;
  initial_ = std::move(o.initial_);
  initial_pose_ = std::move(o.initial_pose_);
  return *this;
}
World::~World() {
  if (data_) mj_deleteData(data_);
  if (model_) mj_deleteModel(model_);
}

int World::BodyId(std::string_view name) const {
  for (const BodyInfo& b : bodies_)
    if (b.name == name) return b.id;
  return -1;
}

std::vector<std::pair<int, std::string>> World::LabelNames() const {
  std::vector<std::pair<int, std::string>> out;
  for (int g = 0; g < model_->ngeom; ++g) {
    if (geom_label_[g] == 0) continue;
    const char* gn = mj_id2name(model_, mjOBJ_GEOM, g);
    const std::string& bn = bodies_[model_->geom_bodyid[g]].name;
    out.emplace_back(geom_label_[g], (bn.empty() ? std::string("world") : bn) + "/" +
                                         (gn ? gn : "geom" + std::to_string(g)));
  }
  return out;
}

std::vector<std::string> World::HeadViews() const {
  std::vector<std::string> out;
  for (int c = 0; c < model_->ncam; ++c) {
    const char* nm = mj_id2name(model_, mjOBJ_CAMERA, c);
    if (nm && std::string_view(nm).starts_with("head")) out.emplace_back(nm);
  }
  return out;
}

Result<RigidPose> World::CameraPose(std::string_view camera) const {
  int c = mj_name2id(model_, mjOBJ_CAMERA, std::string(camera).c_str());
  if (c < 0) return Fail(name_, ": no camera '", camera, "'");
  RigidPose X_WC = PoseFrom(data_->cam_xpos + 3 * c, data_->cam_xmat + 9 * c);
  // MuJoCo camera (x right, y up, looking along −z) → optical (y down, z forward).
  X_WC.R = X_WC.R * Eigen::Vector3d(1, -1, -1).asDiagonal();
  if (model_->cam_bodyid[c] == 0) X_WC = X_WB_ * X_WB0_.inverse() * X_WC;
  return X_WC;
}

RigidPose World::BodyPose(int body) const {
  return PoseFrom(data_->xpos + 3 * body, data_->xmat + 9 * body);
}
double World::Moved(int body) const {
  return (BodyPose(body).t - initial_pose_[body].t).norm();
}
double World::Rotated(int body) const {
  return RotationAngle(initial_pose_[body].R.transpose() * BodyPose(body).R);
}

Snapshot World::Save() const {
  Snapshot s;
  s.time = data_->time;
  s.qpos.assign(data_->qpos, data_->qpos + model_->nq);
  s.qvel.assign(data_->qvel, data_->qvel + model_->nv);
  s.act.assign(data_->act, data_->act + model_->na);
  s.mocap_pos.assign(data_->mocap_pos, data_->mocap_pos + 3 * model_->nmocap);
  s.mocap_quat.assign(data_->mocap_quat, data_->mocap_quat + 4 * model_->nmocap);
  return s;
}

void World::Restore(const Snapshot& s) {
  mj_resetData(model_, data_);
  data_->time = s.time;
  std::copy(s.qpos.begin(), s.qpos.end(), data_->qpos);
  std::copy(s.qvel.begin(), s.qvel.end(), data_->qvel);
  std::copy(s.act.begin(), s.act.end(), data_->act);
  std::copy(s.mocap_pos.begin(), s.mocap_pos.end(), data_->mocap_pos);
  std::copy(s.mocap_quat.begin(), s.mocap_quat.end(), data_->mocap_quat);
  mj_forward(model_, data_);
}

void World::Forward() { mj_forward(model_, data_); }
void World::Step(int n) {
  for (int i = 0; i < n; ++i) mj_step(model_, data_);
}

}  // namespace afford::sim
