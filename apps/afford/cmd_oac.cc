// afford oac list | propose | run | pddl | stats — the OAC library, proposals
// from a memory scene's fused belief, execution in a simulated world, PDDL
// export and M's statistics (afford::oac; docs/OAC.md).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include "afford/core/file.h"
#include "afford/io/primitives_json.h"
#include "afford/oac/execute.h"
#include "afford/oac/pddl.h"
#include "cli.h"
#include "commands.h"

namespace afford::cmd {
namespace {

Result<memory::Memory> OpenMemory(const std::string& db, bool write) {
  memory::Memory::Options mo;
  mo.create = false;
  mo.read_only = !write;
  return memory::Memory::Open(db, mo);
}

Result<oac::Library> LoadLibrary(const std::vector<std::string>& extra) {
  auto h = hierarchy::Hierarchy::LoadDefault();
  if (!h) return h.error();
  return oac::Library::Load(*h, extra);
}

// "--base X,Y,YAW" (metres, degrees) on the floor: the robot's base pose.
Result<sim::RigidPose> ParseBase(const std::string& s, const sim::RigidPose& like) {
  std::istringstream in(s);
  double x, y, yaw;
  char c1, c2;
  if (!(in >> x >> c1 >> y >> c2 >> yaw) || c1 != ',' || c2 != ',' || !std::isfinite(x + y + yaw))
    return Fail("--base: expected X,Y,YAW (metres, degrees), got '", s, "'");
  sim::RigidPose X = like;
  X.t.x() = x;
  X.t.y() = y;
  X.R = Eigen::AngleAxisd(yaw * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

// "--param NAME=VALUE" options.
Result<std::map<std::string, double>> ParseParams(const std::vector<std::string>& items) {
  std::map<std::string, double> out;
  for (const auto& it : items) {
    const auto eq = it.find('=');
    char* end = nullptr;
    const double v = eq == std::string::npos ? NAN : std::strtod(it.c_str() + eq + 1, &end);
    if (eq == std::string::npos || eq == 0 || !end || *end != '\0' || !std::isfinite(v))
      return Fail("--param: expected NAME=NUMBER, got '", it, "'");
    out[it.substr(0, eq)] = v;
  }
  return out;
}

}  // namespace

int OacList(int argc, char** argv) {
  std::vector<std::string> extra;
  cli::Parser p("afford oac list", "Lists the OAC library: the bundled OACs (data/oacs) and those added with --oacs.");
  p.Repeated("--oacs", "PATH", "more OAC files or folders of *.json (afford.oac/1)", &extra);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  auto lib = LoadLibrary(extra);
  if (!lib) return cli::Fail("oac list: " + lib.message());
  for (const auto& o : lib->oacs()) {
    std::string pre, eff;
    for (const auto& k : o.preconditions) pre += (pre.empty() ? "" : " and ") + k.ToString();
    for (const auto& e : o.effects) eff += (eff.empty() ? "" : ", ") + e;
    std::printf("%-16s %-10s %-9s %s hand%s; pre %s; effects %s; M: %s\n", o.name.c_str(),
                std::string(oac::ToString(o.kind)).c_str(), o.affordance.c_str(), o.bimanual ? "two" : "one",
                o.bimanual ? "s" : "", pre.empty() ? "none" : pre.c_str(), eff.empty() ? "none" : eff.c_str(),
                o.success.ToString().c_str());
  }
  return 0;
}

int OacPropose(int argc, char** argv) {
  std::string db, world, base, out;
  std::vector<std::string> extra, names;
  long scene = 0, primitive = 0, top = 5;
  cli::Parser p("afford oac propose",
                "The applicable OACs per primitive of a memory scene with their best parameterisations:\n"
                "the top-k poses (pairs) by fused E, after the type, precondition, free-space and reach\n"
                "filters, with b, d, u, E at each pose and what each filter removed.");
  p.Option("--db", "FILE", "memory database", &db, true);
  p.Integer("--scene", "ID", "scene id", &scene);
  p.Integer("--primitive", "ID", "only this primitive", &primitive);
  p.Repeated("--oac", "NAME", "only these OACs (repeat)", &names);
  p.Integer("--top", "K", "proposals per OAC and primitive (default 5)", &top);
  p.Option("--world", "W", "world whose robot_base gives reachability (without: reach is not checked)", &world);
  p.Option("--base", "X,Y,YAW", "robot base on the floor instead of robot_base (m, m, degrees)", &base);
  p.Repeated("--oacs", "PATH", "more OAC files or folders", &extra);
  p.Option("--out", "FILE", "also write the proposals as afford.proposals/1 JSON", &out);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  if (scene <= 0) return cli::Fail("oac propose: --scene: expected a scene id (see afford memory list)");
  if (!base.empty() && world.empty()) return cli::Fail("oac propose: --base needs --world");
  auto lib = LoadLibrary(extra);
  if (!lib) return cli::Fail("oac propose: " + lib.message());
  auto mem = OpenMemory(db, false);
  if (!mem) return cli::Fail("oac propose: " + mem.message());
  oac::ProposalOptions po;
  po.top_k = static_cast<int>(top);
  po.primitive_id = static_cast<int>(primitive);
  po.oacs = names;
  Result<std::vector<oac::ProposalGroup>> groups = Fail("no proposals");
  if (world.empty()) {
    fusion::FusedScene::Options fo;
    fo.evaluation.best = sim::ValidationOptions{}.best;
    auto loaded = memory::LoadScene(*mem, scene, fo);
    if (!loaded) return cli::Fail("oac propose: " + loaded.message());
    groups = oac::Propose(loaded->fused, loaded->log, *lib, nullptr, po);
    std::printf("scene %ld (reach not checked: no --world)\n", scene);
  } else {
    auto s = oac::Session::Open(&*mem, scene, world, &*lib);
    if (!s) return cli::Fail("oac propose: " + s.message());
    if (!base.empty()) {
      auto X = ParseBase(base, s->base());
      if (!X) return cli::Fail("oac propose: " + X.message());
      s->SetBase(*X);
    }
    groups = s->Propose(po);
    std::printf("scene %ld, reach from the base at %.2f, %.2f\n", scene, s->base().t.x(), s->base().t.y());
  }
  if (!groups) return cli::Fail("oac propose: " + groups.message());
  std::fputs(oac::ProposalsTable(*groups).c_str(), stdout);
  if (!out.empty()) {
    if (auto w = io::WriteTextFile(out, oac::ProposalsJson(scene, *groups)); !w) return cli::Fail(w.message());
    std::printf("wrote %s\n", out.c_str());
  }
  return 0;
}

int OacRun(int argc, char** argv) {
  std::string world, db, name, pose_file, base;
  std::vector<std::string> extra, params;
  long scene = 0, primitive = 0, proposal = 0;
  bool force = false;
  cli::Parser p("afford oac run",
                "Executes an OAC in a simulated world (from the world file's initial state) on a primitive\n"
                "of a memory scene, at a proposal (default the best) or at poses from a file; prints each\n"
                "phase, then the outcome. The outcome is stored as an action and as evidence.");
  p.Option("--world", "W", "MJCF world file or bundled world name", &world, true);
  p.Option("--db", "FILE", "memory database", &db, true);
  p.Integer("--scene", "ID", "scene id", &scene);
  p.Option("--oac", "NAME", "the OAC (see afford oac list)", &name, true);
  p.Integer("--primitive", "ID", "primitive id", &primitive);
  p.Integer("--proposal", "K", "proposal index of afford oac propose (default 0)", &proposal);
  p.Option("--pose-file", "FILE", "end-effector poses {\"poses\": [{\"position\", \"rotation\"}]}", &pose_file);
  p.Repeated("--param", "NAME=VALUE", "task parameter override, within its range (repeat)", &params);
  p.Option("--base", "X,Y,YAW", "robot base on the floor instead of robot_base (m, m, degrees)", &base);
  p.Flag("--force", "run even when a precondition fails", &force);
  p.Repeated("--oacs", "PATH", "more OAC files or folders", &extra);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  if (scene <= 0 || primitive <= 0) return cli::Fail("oac run: --scene and --primitive: expected ids");
  oac::RunRequest q;
  q.oac = name;
  q.primitive_id = static_cast<int>(primitive);
  q.proposal = proposal;
  q.force = force;
  auto pv = ParseParams(params);
  if (!pv) return cli::Fail("oac run: " + pv.message());
  q.parameters = *pv;
  if (!pose_file.empty()) {
    auto poses = oac::ReadPoseFile(pose_file);
    if (!poses) return cli::Fail("oac run: " + poses.message());
    q.poses = *poses;
  }
  auto lib = LoadLibrary(extra);
  if (!lib) return cli::Fail("oac run: " + lib.message());
  auto mem = OpenMemory(db, true);
  if (!mem) return cli::Fail("oac run: " + mem.message());
  oac::SessionOptions so;
  so.progress = [](const std::string& line) { std::printf("  %s\n", line.c_str()); };
  auto s = oac::Session::Open(&*mem, scene, world, &*lib, so);
  if (!s) return cli::Fail("oac run: " + s.message());
  if (!base.empty()) {
    auto X = ParseBase(base, s->base());
    if (!X) return cli::Fail("oac run: " + X.message());
    s->SetBase(*X);
  }
  auto r = s->Run(q);
  if (!r) return cli::Fail("oac run: " + r.message());
  std::printf("%s on primitive %d: %s — %s\n", r->oac.c_str(), r->primitive_id, r->outcome.c_str(), r->reason.c_str());
  std::printf("  E(%s) at the pose %.3f -> %.3f; touched:", r->affordance.c_str(), r->e_before, r->e_after);
  for (const auto& b : r->touched) std::printf(" %s", b.c_str());
  std::printf("; moved:");
  for (const auto& b : r->moved) std::printf(" %s", b.c_str());
  std::printf("\n  action %lld, observation %s; %.0f ms of physics\n", static_cast<long long>(r->action_id),
              r->observation_id ? std::to_string(r->observation_id).c_str() : "none", r->ms);
  return r->outcome == "inconclusive" ? 3 : 0;
}

int OacPddl(int argc, char** argv) {
  std::string db, goal, out;
  std::vector<std::string> extra;
  long scene = 0;
  cli::Parser p("afford oac pddl",
                "Writes the OAC library as a PDDL domain and a memory scene as a PDDL problem\n"
                "(DIR/domain.pddl, DIR/problem.pddl) with the goal given, e.g. \"removed(p3) and turned(p5)\".");
  p.Option("--db", "FILE", "memory database", &db, true);
  p.Integer("--scene", "ID", "scene id", &scene);
  p.Option("--goal", "FACTS", "goal: NAME(pID) [and [not] NAME(pID) ...]", &goal, true);
  p.Option("--out", "DIR", "output folder", &out, true);
  p.Repeated("--oacs", "PATH", "more OAC files or folders", &extra);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  if (scene <= 0) return cli::Fail("oac pddl: --scene: expected a scene id");
  auto lib = LoadLibrary(extra);
  if (!lib) return cli::Fail("oac pddl: " + lib.message());
  auto mem = OpenMemory(db, false);
  if (!mem) return cli::Fail("oac pddl: " + mem.message());
  fusion::FusedScene::Options fo;
  fo.evaluation.best = sim::ValidationOptions{}.best;
  auto loaded = memory::LoadScene(*mem, scene, fo);
  if (!loaded) return cli::Fail("oac pddl: " + loaded.message());
  auto pd = oac::ExportPddl(loaded->fused, *lib, scene, goal);
  if (!pd) return cli::Fail("oac pddl: " + pd.message());
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) return cli::Fail("oac pddl: " + out + ": cannot create (" + ec.message() + ")");
  for (const auto& [file, text] : {std::pair{"domain.pddl", &pd->domain}, std::pair{"problem.pddl", &pd->problem}})
    if (auto w = io::WriteTextFile(out + "/" + file, *text); !w) return cli::Fail(w.message());
  std::printf("wrote %s/domain.pddl (%zu OACs) and %s/problem.pddl (%zu primitives)\n", out.c_str(),
              lib->oacs().size(), out.c_str(), loaded->fused.primitive_count());
  return 0;
}

int OacStats(int argc, char** argv) {
  std::string db;
  long scene = 0;
  cli::Parser p("afford oac stats", "M's statistics from the memory: attempts and successes per OAC and primitive.");
  p.Option("--db", "FILE", "memory database", &db, true);
  p.Integer("--scene", "ID", "only this scene (default all)", &scene);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  auto mem = OpenMemory(db, false);
  if (!mem) return cli::Fail("oac stats: " + mem.message());
  auto st = oac::Statistics(*mem, scene);
  if (!st) return cli::Fail("oac stats: " + st.message());
  std::printf("%-16s %-9s %8s %9s %12s %7s\n", "oac", "primitive", "attempts", "successes", "inconclusive", "rate");
  for (const auto& s : *st) {
    const std::size_t tried = s.attempts - s.inconclusive;
    std::printf("%-16s %-9s %8zu %9zu %12zu %7s\n", s.oac.c_str(),
                s.primitive_id ? std::to_string(s.primitive_id).c_str() : "all", s.attempts, s.successes,
                s.inconclusive, tried ? std::to_string(static_cast<int>(100.0 * s.successes / tried + 0.5)).append("%").c_str() : "-");
  }
  return 0;
}

}  // namespace afford::cmd
