// afford memory — the persistent observation memory (docs/MEMORY.md):
//   afford memory add-scene --db F --primitives FILE --robot NAME [--name N]
//   afford memory list      --db F
//   afford memory show      --db F --scene ID [--last N]
//   afford memory observe   --db F --scene ID (--affordance A --primitive P ... | --file OBS.json)
//   afford memory action    --db F --scene ID --name N --outcome O
//   afford memory export    --db F [--scene ID] [--out FILE]
//   afford memory import    --db F FILE
//   afford memory rebuild   --db F [--scene ID] [--out DIR]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "afford/fusion/fusion.h"
#include "afford/io/affordances_json.h"
#include "afford/io/primitives_json.h"
#include "afford/memory/memory.h"
#include "cli.h"
#include "commands.h"

namespace afford::cmd {

namespace {

Result<std::vector<float>> ParseFloats(const std::string& text, std::size_t n, const std::string& what) {
  std::vector<float> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v))
      return Fail(what, ": expected ", n, " comma-separated numbers, got '", text, "'");
    out.push_back(static_cast<float>(v));
  }
  if (out.size() != n) return Fail(what, ": expected ", n, " comma-separated numbers, got '", text, "'");
  return out;
}

std::string TimeString(double t) {
  const std::time_t s = static_cast<std::time_t>(t);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Result<memory::Memory> OpenDb(const std::string& path, bool create) {
  memory::Memory::Options o;
  o.create = create;
  return memory::Memory::Open(path, o);
}

// Commands that only read (list, show, export, rebuild) never change the file,
// not even a 0-byte or empty SQLite file (docs/ROBUSTNESS.md).
Result<memory::Memory> OpenDbReadOnly(const std::string& path) {
  memory::Memory::Options o;
  o.create = false;
  o.read_only = true;
  return memory::Memory::Open(path, o);
}

// ---------------------------------------------------------------------------

int AddScene(int argc, char** argv) {
  std::string db, prims, robot = "armar3", name, hier;
  double step = 0.025;
  long rotations = 16;
  cli::Parser p("afford memory add-scene",
                "Stores a scene (a primitives JSON, afford.primitives/1) with the robot and sampling\n"
                "it is evaluated with; prints the new scene id. Observations refer to its primitive ids.");
  p.Option("--db", "FILE", "memory database (created if missing)", &db, true);
  p.Option("--primitives", "FILE", "primitives JSON (afford.primitives/1)", &prims, true);
  p.Option("--robot", "NAME|FILE", "human, armar3 (default), armar4, walkman, or a robot file", &robot);
  p.Option("--hierarchy", "FILE", "affordance hierarchy (default: the shipped whole_body.json)", &hier);
  p.Option("--name", "TEXT", "a name for the scene", &name);
  p.Number("--step", "M", "sampling step between contacts in metres (default 0.025)", &step);
  p.Integer("--rotations", "N", "poses per contact (default 16)", &rotations);
  if (int rc = p.Parse(argc, argv, 2)) return cli::Done(rc);
  auto text = io::ReadTextFile(prims);
  if (!text) return cli::Fail(text.message());
  sampling::Options so;
  so.step = step;
  so.rotations = static_cast<int>(rotations);
  auto rec = memory::MakeSceneRecord(*text, prims, robot, hier, so, name.empty() ? prims : name);
  if (!rec) return cli::Fail(rec.message());
  auto m = OpenDb(db, true);
  if (!m) return cli::Fail(m.message());
  auto id = m->AddScene(*rec);
  if (!id) return cli::Fail(id.message());
  std::size_t samples = 0;
  for (const auto& pr : rec->catalog.primitives) samples += pr.samples;
  std::printf("scene %lld: %zu primitives, %zu samples, robot %s\n", static_cast<long long>(*id),
              rec->catalog.primitives.size(), samples, robot.c_str());
  return 0;
}

int List(int argc, char** argv) {
  std::string db;
  cli::Parser p("afford memory list", "Lists the scenes of a memory with their observation and action counts.");
  p.Option("--db", "FILE", "memory database", &db, true);
  if (int rc = p.Parse(argc, argv, 2)) return cli::Done(rc);
  auto m = OpenDbReadOnly(db);
  if (!m) return cli::Fail(m.message());
  auto scenes = m->Scenes();
  if (!scenes) return cli::Fail(scenes.message());
  std::printf("%s: schema v%d, %zu scenes\n", db.c_str(), m->SchemaVersion().ok() ? *m->SchemaVersion() : 0,
              scenes->size());
  std::printf("%6s  %-20s  %-10s  %10s  %12s  %7s  %s\n", "scene", "created", "robot", "primitives",
              "observations", "actions", "name");
  for (const auto& s : *scenes)
    std::printf("%6lld  %-20s  %-10s  %10zu  %12zu  %7zu  %s\n", static_cast<long long>(s.id),
                TimeString(s.created).c_str(), s.robot.c_str(), s.primitives, s.observations, s.actions,
                s.name.c_str());
  return 0;
}

void PrintObservation(const fusion::Observation& o) {
  std::printf("  %6lld  %s  %-10s %-9s %-14s prim %-4d outcome (%.2f, %.2f) eta %.2f", static_cast<long long>(o.id),
              TimeString(o.time).c_str(), std::string(fusion::ToString(o.source)).c_str(),
              std::string(fusion::ToString(o.kind)).c_str(), o.affordance.c_str(), o.primitive_id, o.outcome.b,
              o.outcome.d, o.eta);
  if (o.kind == fusion::ObservationKind::kSelective || o.kind == fusion::ObservationKind::kSelectivePair)
    std::printf("  at [%.3f, %.3f, %.3f]", o.pose.t[0], o.pose.t[1], o.pose.t[2]);
  if (o.kind == fusion::ObservationKind::kSelectivePair)
    std::printf(" & [%.3f, %.3f, %.3f]", o.pose2.t[0], o.pose2.t[1], o.pose2.t[2]);
  if (o.kind == fusion::ObservationKind::kRegion)
    std::printf("  region %s", std::string(fusion::ToString(o.region.shape)).c_str());
  if (!o.action.empty()) std::printf("  action %s", o.action.c_str());
  if (o.action_id) std::printf(" #%lld", static_cast<long long>(o.action_id));
  std::printf("\n");
}

int Show(int argc, char** argv) {
  std::string db;
  long scene = 0, last = 20;
  cli::Parser p("afford memory show", "Shows one scene: primitives, actions and the latest observations.");
  p.Option("--db", "FILE", "memory database", &db, true);
  p.Integer("--scene", "ID", "scene id (see afford memory list)", &scene);
  p.Integer("--last", "N", "show the last N observations (default 20, 0 = all)", &last);
  if (int rc = p.Parse(argc, argv, 2)) return cli::Done(rc);
  if (scene <= 0) return cli::Fail("memory show: --scene: expected a scene id (see afford memory list)");
  auto m = OpenDbReadOnly(db);
  if (!m) return cli::Fail(m.message());
  auto s = m->Scene(scene);
  if (!s) return cli::Fail(s.message());
  std::printf("scene %ld: %s\n  robot %s, hierarchy %s, created %s\n  sampling step %.4f m, %d rotations%s%s\n",
              scene, s->name.c_str(), s->robot.c_str(), s->hierarchy.empty() ? "(default)" : s->hierarchy.c_str(),
              TimeString(s->created).c_str(), s->sampling.step, s->sampling.rotations,
              s->sampling.faces ? ", faces" : "", s->sampling.edges ? ", edges" : "");
  std::printf("  primitives:");
  for (const auto& pr : s->catalog.primitives) std::printf(" %d (%zu samples)", pr.id, pr.samples);
  std::printf("\n  %zu hierarchy nodes\n", s->catalog.nodes.size());
  auto actions = m->Actions(scene);
  if (!actions) return cli::Fail(actions.message());
  std::printf("actions: %zu\n", actions->size());
  for (const auto& a : *actions)
    std::printf("  %6lld  %s  %-16s %s %s\n", static_cast<long long>(a.id), TimeString(a.time).c_str(),
                a.name.c_str(), a.outcome.c_str(), a.details.c_str());
  auto log = m->Observations(scene);
  if (!log) return cli::Fail(log.message());
  const std::size_t first = last > 0 && log->size() > std::size_t(last) ? log->size() - std::size_t(last) : 0;
  std::printf("observations: %zu%s\n", log->size(), first ? " (latest shown)" : "");
  for (std::size_t i = first; i < log->size(); ++i) PrintObservation((*log)[i]);
  return 0;
}

int Observe(int argc, char** argv) {
  std::string db, affordance, position, rotation, position2, rotation2, outcome = "success", source, file,
      region, action;
  long scene = 0, primitive = 0, action_id = 0;
  constexpr double kUnset = -1e300;
  double eta = kUnset, sigma_pos = 0.05, sigma_rot = 0.39269908169872414, time = 0;
  cli::Parser p("afford memory observe",
                "Appends observations to a scene's log, validated before anything is written:\n"
                "a selective one (--position/--rotation), a pair (also --position2/--rotation2),\n"
                "an expert region (--region primitive | sphere:cx,cy,cz,r | box:cx,cy,cz,hx,hy,hz),\n"
                "or every observation of an afford.observations/1 file (--file). Prints the new ids.");
  p.Option("--db", "FILE", "memory database", &db, true);
  p.Integer("--scene", "ID", "scene id", &scene);
  p.Option("--file", "FILE", "observations JSON (afford.observations/1); all or nothing", &file);
  p.Option("--affordance", "NAME", "hierarchy node, e.g. G-Prismatic, Push, Movable, Bi-Push", &affordance);
  p.Integer("--primitive", "ID", "primitive id in the scene", &primitive);
  p.Option("--position", "X,Y,Z", "pose position in metres (world)", &position);
  p.Option("--rotation", "W,X,Y,Z", "pose rotation, unit quaternion (default 1,0,0,0)", &rotation);
  p.Option("--position2", "X,Y,Z", "second pose of a pair observation", &position2);
  p.Option("--rotation2", "W,X,Y,Z", "second pose rotation (default 1,0,0,0)", &rotation2);
  p.Option("--region", "SPEC", "expert region: primitive, sphere:cx,cy,cz,r or box:cx,cy,cz,hx,hy,hz", &region);
  p.Option("--outcome", "success|failure|B0,D0", "outcome (default success)", &outcome);
  p.Number("--eta", "E", "certainty in [0, 1] (default 0.7; 0.9 for expert)", &eta);
  p.Number("--sigma-pos", "M", "kernel width in position (default 0.05 m)", &sigma_pos);
  p.Number("--sigma-rot", "RAD", "kernel width in rotation (default pi/8)", &sigma_rot);
  p.Option("--source", "NAME", "visual, validation, expert, simulation (default validation; expert with --region)", &source);
  p.Option("--action", "NAME", "name of the action that produced it", &action);
  p.Integer("--action-id", "ID", "action row it came from (afford memory action)", &action_id);
  p.Number("--time", "S", "seconds since the epoch (default now)", &time);
  if (int rc = p.Parse(argc, argv, 2)) return cli::Done(rc);
  if (scene <= 0) return cli::Fail("memory observe: --scene: expected a scene id (see afford memory list)");

  std::vector<fusion::Observation> obs;
  if (!file.empty()) {
    if (!affordance.empty()) return cli::Fail("memory observe: give either --file or --affordance, not both");
    auto text = io::ReadTextFile(file);
    if (!text) return cli::Fail(text.message());
    auto parsed = memory::ParseObservationsFile(*text, file);
    if (!parsed) return cli::Fail(parsed.message());
    obs = std::move(*parsed);
  } else {
    if (affordance.empty()) return cli::Fail("memory observe: --affordance: expected a node name (or --file)");
    fusion::Observation o;
    o.affordance = affordance;
    o.primitive_id = static_cast<int>(primitive);
    if (outcome == "success") o.outcome = fusion::kSuccess;
    else if (outcome == "failure") o.outcome = fusion::kFailure;
    else {
      auto v = ParseFloats(outcome, 2, "--outcome");
      if (!v) return cli::Fail("memory observe: --outcome: expected success, failure or B0,D0, got '" + outcome + "'");
      o.outcome = {(*v)[0], (*v)[1]};
    }
    if (!region.empty()) {
      o.kind = fusion::ObservationKind::kRegion;
      o.source = fusion::Source::kExpert;
      const auto colon = region.find(':');
      auto shape = fusion::RegionShapeFromString(region.substr(0, colon));
      if (!shape) return cli::Fail("memory observe: --region: " + shape.message());
      o.region.shape = *shape;
      if (*shape != fusion::RegionShape::kPrimitive) {
        if (colon == std::string::npos) return cli::Fail("memory observe: --region: missing ':' and numbers");
        const std::size_t n = *shape == fusion::RegionShape::kSphere ? 4 : 6;
        auto v = ParseFloats(region.substr(colon + 1), n, "--region");
        if (!v) return cli::Fail("memory observe: " + v.message());
        o.region.center = {(*v)[0], (*v)[1], (*v)[2]};
        if (n == 4) o.region.radius = (*v)[3];
        else o.region.half_extents = {(*v)[3], (*v)[4], (*v)[5]};
      }
    } else {
      if (position.empty()) return cli::Fail("memory observe: --position: expected X,Y,Z (or --region)");
      o.kind = position2.empty() ? fusion::ObservationKind::kSelective : fusion::ObservationKind::kSelectivePair;
      auto pos = ParseFloats(position, 3, "--position");
      if (!pos) return cli::Fail("memory observe: " + pos.message());
      o.pose.t = {(*pos)[0], (*pos)[1], (*pos)[2]};
      if (!rotation.empty()) {
        auto q = ParseFloats(rotation, 4, "--rotation");
        if (!q) return cli::Fail("memory observe: " + q.message());
        o.pose.q = {(*q)[0], (*q)[1], (*q)[2], (*q)[3]};
      }
      if (!position2.empty()) {
        auto p2 = ParseFloats(position2, 3, "--position2");
        if (!p2) return cli::Fail("memory observe: " + p2.message());
        o.pose2.t = {(*p2)[0], (*p2)[1], (*p2)[2]};
        if (!rotation2.empty()) {
          auto q = ParseFloats(rotation2, 4, "--rotation2");
          if (!q) return cli::Fail("memory observe: " + q.message());
          o.pose2.q = {(*q)[0], (*q)[1], (*q)[2], (*q)[3]};
        }
      }
      o.kernel.sigma_pos = sigma_pos;
      o.kernel.sigma_rot = sigma_rot;
    }
    if (!source.empty()) {
      auto s = fusion::SourceFromString(source);
      if (!s) return cli::Fail("memory observe: --source: " + s.message());
      o.source = *s;
    }
    o.eta = eta != kUnset ? static_cast<float>(eta)
            : o.source == fusion::Source::kExpert ? fusion::kEtaExpert
                                                   : fusion::kEtaValidation;
    o.action = action;
    o.action_id = action_id;
    o.time = time;
    obs.push_back(std::move(o));
  }
  auto m = OpenDb(db, false);
  if (!m) return cli::Fail(m.message());
  auto ids = m->AddObservations(scene, obs);
  if (!ids) {
    std::string msg = ids.message();
    if (obs.size() == 1 && msg.rfind("observations[0]: ", 0) == 0) msg = msg.substr(17);
    return cli::Fail(msg);
  }
  for (auto id : *ids) std::printf("observation %lld\n", static_cast<long long>(id));
  return 0;
}

int Action(int argc, char** argv) {
  std::string db, name, outcome, details;
  long scene = 0;
  double time = 0;
  cli::Parser p("afford memory action", "Records an executed action and its outcome; prints its id\n"
                                        "(give it to observations with --action-id).");
  p.Option("--db", "FILE", "memory database", &db, true);
  p.Integer("--scene", "ID", "scene id", &scene);
  p.Option("--name", "NAME", "action name, e.g. validate-grasp, push", &name, true);
  p.Option("--outcome", "TEXT", "outcome, e.g. success, failure, aborted", &outcome, true);
  p.Option("--details", "JSON", "free JSON details", &details);
  p.Number("--time", "S", "seconds since the epoch (default now)", &time);
  if (int rc = p.Parse(argc, argv, 2)) return cli::Done(rc);
  auto m = OpenDb(db, false);
  if (!m) return cli::Fail(m.message());
  auto id = m->AddAction({0, scene, name, outcome, time, details});
  if (!id) return cli::Fail(id.message());
  std::printf("action %lld\n", static_cast<long long>(*id));
  return 0;
}

int Export(int argc, char** argv) {
  std::string db, out;
  long scene = 0;
  cli::Parser p("afford memory export", "Writes the memory (or one scene) as JSON, schema afford.memory/1 (docs/MEMORY.md).");
  p.Option("--db", "FILE", "memory database", &db, true);
  p.Integer("--scene", "ID", "export only this scene", &scene);
  p.Option("--out", "FILE", "write here instead of stdout", &out);
  if (int rc = p.Parse(argc, argv, 2)) return cli::Done(rc);
  auto m = OpenDbReadOnly(db);
  if (!m) return cli::Fail(m.message());
  Result<std::string> text = std::string();
  if (scene > 0) {
    auto s = m->ExportScene(scene);
    if (!s) return cli::Fail(s.message());
    text = "{\"schema\": \"afford.memory/1\", \"schema_version\": " + std::to_string(memory::kSchemaVersion) +
           ", \"scenes\": [" + *s + "]}";
  } else {
    text = m->Export();
  }
  if (!text) return cli::Fail(text.message());
  if (out.empty()) {
    std::fputs(text->c_str(), stdout);
    std::fputs("\n", stdout);
  } else if (auto st = io::WriteTextFile(out, *text + "\n"); !st) {
    return cli::Fail(st.message());
  } else {
    std::fprintf(stderr, "wrote %s\n", out.c_str());
  }
  return 0;
}

int Import(int argc, char** argv) {
  std::string db;
  std::vector<std::string> files;
  cli::Parser p("afford memory import", "Imports an afford.memory/1 export (all or nothing); scenes, actions and\n"
                                        "observations get new ids. Prints the new scene ids.");
  p.Option("--db", "FILE", "memory database (created if missing)", &db, true);
  p.Positional("FILE", "export file(s)", &files, 1);
  if (int rc = p.Parse(argc, argv, 2)) return cli::Done(rc);
  auto m = OpenDb(db, true);
  if (!m) return cli::Fail(m.message());
  for (const auto& f : files) {
    auto text = io::ReadTextFile(f);
    if (!text) return cli::Fail(text.message());
    auto ids = m->Import(*text, f);
    if (!ids) return cli::Fail(ids.message());
    for (auto id : *ids) std::printf("scene %lld (from %s)\n", static_cast<long long>(id), f.c_str());
  }
  return 0;
}

int Rebuild(int argc, char** argv) {
  std::string db, out, columns;
  long scene = 0, threads = 0;
  bool no_bimanual = false;
  cli::Parser p("afford memory rebuild",
                "Rebuilds the fused belief of scenes from their observation logs and prints the\n"
                "primitive x affordance table of the fused belief (max E / count E > 0.5).");
  p.Option("--db", "FILE", "memory database", &db, true);
  p.Integer("--scene", "ID", "only this scene (default: all)", &scene);
  p.Option("--out", "DIR", "write DIR/scene-ID/affordances.json of the fused belief", &out);
  p.Option("--columns", "A,B,...", "affordances in the table (default: all)", &columns);
  p.Integer("--threads", "N", "worker threads, 0 = all cores (default 0)", &threads);
  p.Flag("--no-bimanual", "skip the bimanual layers", &no_bimanual);
  if (int rc = p.Parse(argc, argv, 2)) return cli::Done(rc);
  auto m = OpenDbReadOnly(db);
  if (!m) return cli::Fail(m.message());
  std::vector<std::int64_t> ids;
  if (scene > 0) {
    ids.push_back(scene);
  } else {
    auto scenes = m->Scenes();
    if (!scenes) return cli::Fail(scenes.message());
    for (const auto& s : *scenes) ids.push_back(s.id);
  }
  std::vector<std::string> cols;
  {
    std::stringstream ss(columns);
    std::string c;
    while (std::getline(ss, c, ',')) if (!c.empty()) cols.push_back(c);
  }
  fusion::FusedScene::Options fo;
  fo.evaluation.threads = static_cast<int>(threads);
  fo.evaluation.bimanual = !no_bimanual;
  for (auto id : ids) {
    auto loaded = memory::LoadScene(*m, id, fo);
    if (!loaded) return cli::Fail(loaded.message());
    for (const auto& w : loaded->warnings) std::fprintf(stderr, "afford: warning: %s\n", w.c_str());
    const auto& f = loaded->fused;
    hierarchy::SceneEvaluation eval;
    eval.robot = f.evaluator().robot().name;
    std::size_t poses = 0;
    for (std::size_t i = 0; i < f.primitive_count(); ++i) {
      eval.samplings.push_back(f.sampling(i));
      eval.results.push_back(f.evaluation(i));
      poses += f.sampling(i).size();
    }
    std::printf("scene %lld: %zu observations, %zu primitives, %zu poses; read %.1f ms, sample + fuse + "
                "evaluate %.1f ms; %zu total-conflict events\n",
                static_cast<long long>(id), loaded->log.size(), f.primitive_count(), poses, loaded->read_ms,
                loaded->fuse_ms, f.total_conflicts());
    std::fputs(io::FormatAffordanceTable(f.hierarchy(), loaded->primitives, eval, cols).c_str(), stdout);
    if (!out.empty()) {
      const std::string dir = out + "/scene-" + std::to_string(id);
      std::error_code ec;
      std::filesystem::create_directories(dir, ec);
      if (ec) return cli::Fail(dir + ": cannot create output folder (" + ec.message() + ")");
      if (auto st = io::WriteTextFile(dir + "/affordances.json",
                                      io::AffordanceSummaryJson(f.hierarchy(), loaded->primitives, eval));
          !st)
        return cli::Fail(st.message());
      std::printf("wrote %s/affordances.json\n", dir.c_str());
    }
  }
  return 0;
}

void Help() {
  std::puts("usage: afford memory SUBCOMMAND --db FILE [ARGS...]   (afford memory SUBCOMMAND --help)\n");
  std::puts("The observation memory: scenes, the observation log (the source of truth) and\n"
            "action outcomes, in an SQLite file (docs/MEMORY.md).\n");
  std::puts("subcommands:");
  std::puts("  add-scene   store a scene from a primitives JSON");
  std::puts("  list        list the scenes");
  std::puts("  show        show a scene, its actions and latest observations");
  std::puts("  observe     add observations (command line or afford.observations/1 file)");
  std::puts("  action      record an executed action and its outcome");
  std::puts("  export      write the memory as JSON (afford.memory/1)");
  std::puts("  import      read an export (all or nothing)");
  std::puts("  rebuild     rebuild the fused belief from the log and print it");
}

}  // namespace

int Memory(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    Help();
    return argc < 2 ? 2 : 0;
  }
  const std::string sub = argv[1];
  if (sub == "add-scene") return AddScene(argc, argv);
  if (sub == "list") return List(argc, argv);
  if (sub == "show") return Show(argc, argv);
  if (sub == "observe") return Observe(argc, argv);
  if (sub == "action") return Action(argc, argv);
  if (sub == "export") return Export(argc, argv);
  if (sub == "import") return Import(argc, argv);
  if (sub == "rebuild") return Rebuild(argc, argv);
  return cli::Fail("memory: unknown subcommand '" + sub +
                   "' (expected add-scene, list, show, observe, action, export, import or rebuild)");
}

}  // namespace afford::cmd
