// Tests of the SQLite observation memory: schema and migrations, the log,
// bad input, foreign files, export/import, and durability under SIGKILL.
#include "afford/memory/memory.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "memory/migrations.h"

namespace afford::memory {
namespace {

namespace fs = std::filesystem;
using fusion::Observation;

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class MemoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("afford_memory_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    path_ = (dir_ / "memory.db").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  static SceneRecord TestScene() {
    SceneRecord s;
    s.name = "test";
    s.robot = "armar3";
    s.primitives_json = R"({"schema": "afford.primitives/1", "primitives": []})";
    s.catalog.nodes = {{"Movable", hierarchy::Level::kPrimitive},
                       {"G-Prismatic", hierarchy::Level::kPose},
                       {"Hold", hierarchy::Level::kPose},
                       {"Bi-Push", hierarchy::Level::kPair}};
    s.catalog.primitives = {{1, 100}, {3, 4}};
    return s;
  }

  static Observation Sel(float x, bool ok = true) {
    fusion::Pose p;
    p.t = {x, 0.5f, 0.25f};
    p.q = {0.7071068f, 0.f, 0.7071068f, 0.f};
    Observation o = fusion::Selective("G-Prismatic", 1, p, ok, 0.7f);
    o.time = 1.7e9 + x;
    o.action = "validate-grasp";
    return o;
  }

  fs::path dir_;
  std::string path_;
};

void ExpectSame(const Observation& a, const Observation& b) {
  EXPECT_EQ(a.affordance, b.affordance);
  EXPECT_EQ(a.primitive_id, b.primitive_id);
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.eta, b.eta);
  EXPECT_EQ(a.outcome.b, b.outcome.b);
  EXPECT_EQ(a.outcome.d, b.outcome.d);
  EXPECT_EQ(a.time, b.time);
  if (a.kind == fusion::ObservationKind::kSelective || a.kind == fusion::ObservationKind::kSelectivePair) {
    EXPECT_EQ(a.pose.t, b.pose.t);
    EXPECT_EQ(a.pose.q, b.pose.q);
    EXPECT_EQ(a.kernel.sigma_pos, b.kernel.sigma_pos);
    EXPECT_EQ(a.kernel.sigma_rot, b.kernel.sigma_rot);
  }
  if (a.kind == fusion::ObservationKind::kSelectivePair) {
    EXPECT_EQ(a.pose2.t, b.pose2.t);
    EXPECT_EQ(a.pose2.q, b.pose2.q);
  }
  if (a.kind == fusion::ObservationKind::kRegion) {
    EXPECT_EQ(a.region.shape, b.region.shape);
    if (a.region.shape != fusion::RegionShape::kPrimitive) {
      EXPECT_EQ(a.region.center, b.region.center);
    }
    if (a.region.shape == fusion::RegionShape::kSphere) {
      EXPECT_EQ(a.region.radius, b.region.radius);
    }
    if (a.region.shape == fusion::RegionShape::kBox) {
      EXPECT_EQ(a.region.half_extents, b.region.half_extents);
    }
  }
  EXPECT_EQ(a.field_b, b.field_b);
  EXPECT_EQ(a.field_d, b.field_d);
  EXPECT_EQ(a.action, b.action);
}

TEST_F(MemoryTest, CreatesSchemaV1InWalModeWithFullSync) {
  auto m = Memory::Open(path_);
  ASSERT_TRUE(m.ok()) << m.message();
  EXPECT_EQ(*m->SchemaVersion(), kSchemaVersion);
  sqlite3* db = m->handle();
  auto one = [&](const char* sql) {
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql, -1, &st, nullptr), SQLITE_OK);
    EXPECT_EQ(sqlite3_step(st), SQLITE_ROW);
    std::string v = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    sqlite3_finalize(st);
    return v;
  };
  EXPECT_EQ(one("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(one("PRAGMA synchronous"), "2");  // FULL
  EXPECT_EQ(one("PRAGMA application_id"), std::to_string(kApplicationId));
  EXPECT_EQ(one("PRAGMA foreign_keys"), "1");
  // Re-opening keeps the version and applies nothing.
  m = Memory::Open(path_);
  ASSERT_TRUE(m.ok()) << m.message();
  EXPECT_EQ(*m->SchemaVersion(), kSchemaVersion);
}

TEST_F(MemoryTest, ScenesActionsAndObservationsRoundTripExactly) {
  auto m = Memory::Open(path_);
  ASSERT_TRUE(m.ok()) << m.message();
  auto sid = m->AddScene(TestScene());
  ASSERT_TRUE(sid.ok()) << sid.message();
  auto sc = m->Scene(*sid);
  ASSERT_TRUE(sc.ok());
  EXPECT_EQ(sc->robot, "armar3");
  ASSERT_EQ(sc->catalog.nodes.size(), 4u);
  EXPECT_EQ(sc->catalog.nodes[3].level, hierarchy::Level::kPair);
  EXPECT_EQ(sc->catalog.primitives[1].samples, 4u);

  auto aid = m->AddAction({0, *sid, "validate-grasp", "success", 1.7e9, R"({"arm": "left"})"});
  ASSERT_TRUE(aid.ok()) << aid.message();

  std::vector<Observation> all;
  all.push_back(Sel(0.1f));
  all.back().action_id = *aid;
  Observation pair;
  pair.affordance = "Bi-Push";
  pair.primitive_id = 1;
  pair.kind = fusion::ObservationKind::kSelectivePair;
  pair.pose.t = {0.1f, 0.2f, 0.3f};
  pair.pose2.t = {0.4f, 0.2f, 0.3f};
  pair.outcome = fusion::kFailure;
  pair.kernel.sigma_pos = 0.1;
  pair.time = 1.7e9;
  all.push_back(pair);
  Observation sphere = fusion::ExpertOnPrimitive("Hold", 3, true, 0.9f);
  sphere.region.shape = fusion::RegionShape::kSphere;
  sphere.region.center = {1, 2, 3};
  sphere.region.radius = 0.2f;
  sphere.time = 1.7e9;
  all.push_back(sphere);
  Observation box = fusion::ExpertOnPrimitive("Hold", 3, false, 0.5f);
  box.region.shape = fusion::RegionShape::kBox;
  box.region.center = {1, 2, 3};
  box.region.half_extents = {0.1f, 0.2f, 0.3f};
  box.time = 1.7e9;
  all.push_back(box);
  Observation movable = fusion::ExpertOnPrimitive("Movable", 1, false, 0.8f);
  movable.time = 1.7e9;
  all.push_back(movable);
  Observation ext;
  ext.affordance = "G-Prismatic";
  ext.primitive_id = 3;
  ext.kind = fusion::ObservationKind::kExtensive;
  ext.source = fusion::Source::kVisual;
  ext.field_b = {0.1f, 0.2f, 0.3f, 0.4f};
  ext.field_d = {0.5f, 0.4f, 0.3f, 0.2f};
  ext.eta = 0.6f;
  ext.time = 1.7e9;
  all.push_back(ext);

  auto ids = m->AddObservations(*sid, all);
  ASSERT_TRUE(ids.ok()) << ids.message();
  ASSERT_EQ(ids->size(), all.size());
  auto back = m->Observations(*sid);
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->size(), all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ((*back)[i].id, (*ids)[i]);
    ExpectSame(all[i], (*back)[i]);
  }
  EXPECT_EQ((*back)[0].action_id, *aid);
  auto scenes = m->Scenes();
  ASSERT_TRUE(scenes.ok());
  ASSERT_EQ(scenes->size(), 1u);
  EXPECT_EQ((*scenes)[0].observations, all.size());
  EXPECT_EQ((*scenes)[0].actions, 1u);
}

TEST_F(MemoryTest, BadObservationsAreRejectedAndNothingIsWritten) {
  auto m = Memory::Open(path_);
  ASSERT_TRUE(m.ok());
  const auto sid = *m->AddScene(TestScene());
  ASSERT_TRUE(m->AddObservation(sid, Sel(0.0f)).ok());

  struct Case {
    const char* what;
    Observation o;
    const char* expect;  // substring of the message
  };
  std::vector<Case> cases;
  {
    Observation o = Sel(0.1f);
    o.affordance = "Hodl";
    cases.push_back({"unknown affordance", o, "affordance 'Hodl' is not a node"});
  }
  {
    Observation o = Sel(0.1f);
    o.primitive_id = 9;
    cases.push_back({"unknown primitive", o, "primitive 9 is not in the scene (ids: 1, 3)"});
  }
  for (float eta : {-0.1f, 1.5f, std::nanf("")}) {
    Observation o = Sel(0.1f);
    o.eta = eta;
    cases.push_back({"eta", o, "eta: expected a number in [0, 1]"});
  }
  {
    Observation o = Sel(0.1f);
    o.pose.q = {1.0f, 0.0f, 0.05f, 0.0f};  // |q| = 1.00125
    cases.push_back({"non-unit quaternion", o, "pose.rotation: expected a unit quaternion"});
  }
  {
    Observation o = Sel(0.1f);
    o.outcome = {0.7f, 0.6f};
    cases.push_back({"outcome", o, "outcome: expected b0, d0 >= 0"});
  }
  {
    Observation o = Sel(0.1f);
    o.affordance = "Bi-Push";
    cases.push_back({"single pose on a pair node", o, "is pair-level"});
  }
  {
    Observation o = Sel(0.1f);
    o.action_id = 42;
    cases.push_back({"unknown action", o, "action_id 42 does not exist"});
  }
  {
    Observation o;
    o.affordance = "G-Prismatic";
    o.primitive_id = 3;
    o.kind = fusion::ObservationKind::kExtensive;
    o.field_b = {0.1f, 0.2f};
    o.field_d = {0.1f, 0.2f};
    cases.push_back({"field size", o, "primitive 3 has 4 samples, the field has 2"});
  }
  const std::string before = ReadAll(path_);
  for (const auto& c : cases) {
    SCOPED_TRACE(c.what);
    auto r = m->AddObservation(sid, c.o);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find(c.expect), std::string::npos) << r.message();
    EXPECT_EQ(r.message().find('\n'), std::string::npos);
    EXPECT_EQ(*m->ObservationCount(sid), 1u);
  }
  // A batch with one bad observation writes nothing.
  std::vector<Observation> batch = {Sel(0.2f), Sel(0.3f), cases[0].o, Sel(0.4f)};
  auto r = m->AddObservations(sid, batch);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message().rfind("observations[2]: ", 0), 0u) << r.message();
  EXPECT_EQ(*m->ObservationCount(sid), 1u);
  // Unknown scene.
  EXPECT_FALSE(m->AddObservation(sid + 5, Sel(0.1f)).ok());
  EXPECT_EQ(before, ReadAll(path_));  // no write reached the main file
}

TEST_F(MemoryTest, ForeignFilesAreRejectedAndLeftUntouched) {
  // A text file.
  const std::string text = (dir_ / "notes.txt").string();
  { std::ofstream(text) << "this is not a database\n"; }
  auto r = Memory::Open(text);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("not an SQLite database"), std::string::npos) << r.message();
  EXPECT_EQ(ReadAll(text), "this is not a database\n");
  // A short binary file.
  const std::string tiny = (dir_ / "tiny.bin").string();
  { std::ofstream(tiny) << "SQL"; }
  EXPECT_FALSE(Memory::Open(tiny).ok());
  // An SQLite file of another application.
  const std::string other = (dir_ / "other.db").string();
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(other.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE customers(id INTEGER, name TEXT); INSERT INTO customers VALUES(1, 'x');",
                           nullptr, nullptr, nullptr), SQLITE_OK);
    sqlite3_close(db);
  }
  const std::string other_bytes = ReadAll(other);
  r = Memory::Open(other);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("not an afford memory (SQLite file with other tables: customers)"),
            std::string::npos) << r.message();
  EXPECT_EQ(ReadAll(other), other_bytes);
  EXPECT_FALSE(fs::exists(other + "-wal"));
  // A corrupt database: a real SQLite header followed by garbage.
  const std::string corrupt = (dir_ / "corrupt.db").string();
  {
    std::string bytes("SQLite format 3\0", 16);
    std::mt19937 rng(3);
    for (int i = 0; i < 8192; ++i) bytes.push_back(static_cast<char>(rng() & 0xff));
    std::ofstream(corrupt, std::ios::binary) << bytes;
  }
  const std::string corrupt_bytes = ReadAll(corrupt);
  r = Memory::Open(corrupt);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message().rfind(corrupt + ": ", 0), 0u) << r.message();
  EXPECT_EQ(r.message().find('\n'), std::string::npos);
  EXPECT_EQ(ReadAll(corrupt), corrupt_bytes);
  // A directory, and a missing file without create.
  EXPECT_FALSE(Memory::Open(dir_.string()).ok());
  Memory::Options no_create;
  no_create.create = false;
  r = Memory::Open((dir_ / "missing.db").string(), no_create);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("does not exist"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "missing.db"));
}

TEST_F(MemoryTest, MigrationsRunForwardAndRollBackOnFailure) {
  // A database at v1 (this program's first release) with some data.
  std::int64_t sid = 0;
  {
    auto m = Memory::Open(path_);
    ASSERT_TRUE(m.ok());
    sid = *m->AddScene(TestScene());
    ASSERT_TRUE(m->AddObservation(sid, Sel(0.1f)).ok());
  }
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
  // A later release's migration list: v1 plus a v2 that adds a column.
  std::vector<internal::Migration> later(internal::Migrations().begin(), internal::Migrations().end());
  later.push_back({2, "add observations.note", "ALTER TABLE observations ADD COLUMN note TEXT NOT NULL DEFAULT '';"});
  // A broken v3 is rolled back: the file stays at v2.
  std::vector<internal::Migration> broken = later;
  broken.push_back({3, "broken", "CREATE TABLE t3(x); INSERT INTO no_such_table VALUES(1);"});
  Status s = internal::Migrate(db, later, "test");
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(*internal::CurrentVersion(db), 2);
  s = internal::Migrate(db, broken, "test");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("migration to v3 failed (rolled back)"), std::string::npos) << s.message();
  EXPECT_EQ(*internal::CurrentVersion(db), 2);
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT COUNT(*) FROM sqlite_master WHERE name = 't3'", -1, &st, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(st, 0), 0);
  sqlite3_finalize(st);
  ASSERT_EQ(sqlite3_prepare_v2(db, "SELECT COUNT(*), MIN(note) FROM observations", -1, &st, nullptr), SQLITE_OK);
  ASSERT_EQ(sqlite3_step(st), SQLITE_ROW);
  EXPECT_EQ(sqlite3_column_int(st, 0), 1);  // data kept across the migration
  sqlite3_finalize(st);
  sqlite3_close(db);
  // This program (v1) refuses the newer file without changing it.
  auto m = Memory::Open(path_);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.message().find("schema version 2 is newer than this program's 1"), std::string::npos) << m.message();
}

TEST_F(MemoryTest, MigratesAnOlderFileForward) {
  // A file that only has the version table at v0 semantics (as a pre-v1 tool
  // would have left it): Open() applies v1 on top.
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path_.c_str(), &db), SQLITE_OK);
    std::vector<internal::Migration> none;
    ASSERT_TRUE(internal::Migrate(db, none, "test").ok());  // nothing to do on an empty file
    EXPECT_EQ(*internal::CurrentVersion(db), 0);
    sqlite3_close(db);
  }
  auto m = Memory::Open(path_);
  ASSERT_TRUE(m.ok()) << m.message();
  EXPECT_EQ(*m->SchemaVersion(), 1);
}

TEST_F(MemoryTest, ExportImportRoundTrip) {
  auto m = Memory::Open(path_);
  ASSERT_TRUE(m.ok());
  const auto sid = *m->AddScene(TestScene());
  auto aid = *m->AddAction({0, sid, "push", "failure", 1.7e9, ""});
  std::vector<Observation> obs;
  for (int i = 0; i < 20; ++i) obs.push_back(Sel(0.01f * static_cast<float>(i), i % 3 != 0));
  obs[5].action_id = aid;
  Observation movable = fusion::ExpertOnPrimitive("Movable", 1, false, 0.8f);
  movable.time = 1.7e9;
  obs.push_back(movable);
  ASSERT_TRUE(m->AddObservations(sid, obs).ok());
  auto text = m->Export();
  ASSERT_TRUE(text.ok()) << text.message();

  auto m2 = Memory::Open((dir_ / "copy.db").string());
  ASSERT_TRUE(m2.ok());
  ASSERT_TRUE(m2->AddScene(TestScene()).ok());  // ids shift: import remaps
  auto ids = m2->Import(*text, "export.json");
  ASSERT_TRUE(ids.ok()) << ids.message();
  ASSERT_EQ(ids->size(), 1u);
  auto a = m->Observations(sid);
  auto b = m2->Observations((*ids)[0]);
  ASSERT_EQ(a->size(), b->size());
  for (std::size_t i = 0; i < a->size(); ++i) ExpectSame((*a)[i], (*b)[i]);
  auto acts = m2->Actions((*ids)[0]);
  ASSERT_EQ(acts->size(), 1u);
  EXPECT_EQ((*b)[5].action_id, (*acts)[0].id);

  // A broken import writes nothing.
  std::string bad = *text;
  const auto pos = bad.find("\"G-Prismatic\"", bad.find("\"observations\""));
  ASSERT_NE(pos, std::string::npos);
  bad.replace(pos, 13, "\"G-Prismatix\"");
  auto before = m2->Scenes()->size();
  auto r = m2->Import(bad, "bad.json");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("affordance 'G-Prismatix'"), std::string::npos) << r.message();
  EXPECT_EQ(m2->Scenes()->size(), before);
  EXPECT_FALSE(m2->Import("{\"schema\": \"afford.memory/2\", \"scenes\": []}", "v2.json").ok());
  EXPECT_FALSE(m2->Import("not json", "x.json").ok());
}

TEST_F(MemoryTest, ObservationsFileParsing) {
  auto r = ParseObservationsFile(R"({"schema": "afford.observations/1", "observations": [
      {"affordance": "G-Prismatic", "primitive": 3, "position": [0, 0, 1], "rotation": [1, 0, 0, 0],
       "outcome": "success"},
      {"affordance": "Movable", "primitive": 1, "region": {"shape": "primitive"}, "outcome": "failure"},
      {"affordance": "Hold", "primitive": 1, "region": {"shape": "sphere", "center": [0, 0, 1], "radius": 0.1},
       "outcome": [0.5, 0.1], "eta": 0.4}]})", "obs.json");
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(r->size(), 3u);
  EXPECT_EQ((*r)[0].kind, fusion::ObservationKind::kSelective);
  EXPECT_EQ((*r)[0].eta, fusion::kEtaValidation);
  EXPECT_EQ((*r)[1].kind, fusion::ObservationKind::kRegion);
  EXPECT_EQ((*r)[1].source, fusion::Source::kExpert);
  EXPECT_EQ((*r)[1].eta, fusion::kEtaExpert);
  EXPECT_EQ((*r)[2].region.shape, fusion::RegionShape::kSphere);
  EXPECT_FLOAT_EQ((*r)[2].outcome.b, 0.5f);

  auto bad = ParseObservationsFile(R"({"schema": "afford.observations/1", "observations": [
      {"affordance": "G-Prismatic", "primitive": 3, "position": [0, 0, 1], "rotation": [1, 0, 0, 0.2]}]})",
                                   "obs.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.message().rfind("obs.json: observations[0]: observation: pose.rotation: expected a unit quaternion", 0), 0u)
      << bad.message();
  bad = ParseObservationsFile(R"({"schema": "afford.observations/1", "observations": [
      {"affordance": "G-Prismatic", "primitive": 3, "positon": [0, 0, 1]}]})", "obs.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("unknown field 'positon'"), std::string::npos);
  EXPECT_FALSE(ParseObservationsFile(R"({"schema": "afford.observations/9", "observations": []})", "o").ok());
}

// A child process writes a burst of observations, one transaction each, and
// reports every acknowledged id through a pipe; the parent SIGKILLs it
// mid-burst. Every acknowledged observation must be there after reopening.
TEST_F(MemoryTest, AcknowledgedObservationsSurviveSigkill) {
  std::int64_t sid = 0;
  {
    auto m = Memory::Open(path_);
    ASSERT_TRUE(m.ok());
    sid = *m->AddScene(TestScene());
  }
  std::set<std::int64_t> all_acked;
  for (int round = 0; round < 3; ++round) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(fds[0]);
      auto m = Memory::Open(path_);
      if (!m.ok()) ::_exit(3);
      for (int i = 0; i < 100000; ++i) {
        auto id = m->AddObservation(sid, Sel(0.001f * static_cast<float>(i % 500), i % 2 == 0));
        if (!id.ok()) ::_exit(4);
        const std::int64_t v = *id;
        if (::write(fds[1], &v, sizeof v) != static_cast<ssize_t>(sizeof v)) ::_exit(5);
      }
      ::_exit(0);
    }
    ::close(fds[1]);
    std::vector<std::int64_t> acked;
    std::int64_t v;
    const std::size_t kill_after = 40 + 30 * static_cast<std::size_t>(round);
    while (acked.size() < kill_after && ::read(fds[0], &v, sizeof v) == static_cast<ssize_t>(sizeof v))
      acked.push_back(v);
    ::kill(pid, SIGKILL);
    // Drain what the child acknowledged before it died.
    while (::read(fds[0], &v, sizeof v) == static_cast<ssize_t>(sizeof v)) acked.push_back(v);
    ::close(fds[0]);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "child finished before it was killed";
    ASSERT_GE(acked.size(), kill_after);

    auto m = Memory::Open(path_);
    ASSERT_TRUE(m.ok()) << m.message();
    auto log = m->Observations(sid);
    ASSERT_TRUE(log.ok()) << log.message();
    std::set<std::int64_t> present;
    for (const auto& o : *log) present.insert(o.id);
    for (std::int64_t id : acked) ASSERT_TRUE(present.count(id)) << "acknowledged id " << id << " lost";
    all_acked.insert(acked.begin(), acked.end());
    // At most the one observation in flight per kill is there unacknowledged.
    EXPECT_LE(present.size(), all_acked.size() + static_cast<std::size_t>(round) + 1);
  }
}

TEST_F(MemoryTest, ReadOnlyOpen) {
  {
    auto m = Memory::Open(path_);
    ASSERT_TRUE(m.ok());
    ASSERT_TRUE(m->AddScene(TestScene()).ok());
  }
  Memory::Options ro;
  ro.read_only = true;
  ro.create = false;
  auto m = Memory::Open(path_, ro);
  ASSERT_TRUE(m.ok()) << m.message();
  EXPECT_EQ(m->Scenes()->size(), 1u);
  EXPECT_FALSE(m->AddObservation(1, Sel(0.1f)).ok());
}

// The malformed databases of fuzz/regressions/memory (0 bytes, an empty SQLite
// file, afford's table names with wrong columns, a scene whose stored JSON has
// flipped bytes): a read-only open and every read leave the file
// byte-identical, and each failure is one line.
TEST_F(MemoryTest, ReadOnlyReadsLeaveMalformedFilesByteIdentical) {
  const fs::path corpus = fs::path(AFFORD_DATA_DIR).parent_path() / "fuzz" / "regressions" / "memory";
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(corpus)) {
    if (e.path().extension() != ".sqlite") continue;
    SCOPED_TRACE(e.path().filename().string());
    const fs::path copy = dir_ / e.path().filename();
    fs::copy_file(e.path(), copy);
    const std::string before = ReadAll(copy.string());
    Memory::Options ro;
    ro.read_only = true;
    ro.create = false;
    auto one_line = [](const std::string& m) { return !m.empty() && m.find('\n') == std::string::npos; };
    {
      auto m = Memory::Open(copy.string(), ro);
      if (!m.ok()) {
        EXPECT_TRUE(one_line(m.message())) << m.message();
      } else if (auto scenes = m->Scenes(); !scenes.ok()) {
        EXPECT_TRUE(one_line(scenes.message())) << scenes.message();
      } else {
        auto text = m->Export();
        if (!text.ok()) {
          EXPECT_TRUE(one_line(text.message())) << text.message();
        }
        for (const auto& s : *scenes) (void)m->Observations(s.id);
      }
    }
    EXPECT_EQ(ReadAll(copy.string()), before);
    ++n;
  }
  EXPECT_GE(n, 4u);
}

TEST_F(MemoryTest, ExportOfInvalidUtf8IsAnErrorNotAnAbort) {
  const fs::path src = fs::path(AFFORD_DATA_DIR).parent_path() / "fuzz" / "regressions" / "memory" /
                       "corrupt_scene_json.sqlite";
  fs::copy_file(src, path_, fs::copy_options::overwrite_existing);
  Memory::Options ro;
  ro.read_only = true;
  ro.create = false;
  auto m = Memory::Open(path_, ro);
  ASSERT_TRUE(m.ok()) << m.message();
  auto text = m->Export();
  ASSERT_FALSE(text.ok());
  EXPECT_NE(text.message().find("not valid UTF-8"), std::string::npos) << text.message();
  EXPECT_EQ(text.message().find('\n'), std::string::npos);
}

}  // namespace
}  // namespace afford::memory
