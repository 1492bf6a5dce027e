// The SQLite observation memory: open/migrate, scenes, actions, the
// observation log, export/import.
#include "afford/memory/memory.h"

#include <sqlite3.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <sys/stat.h>

#include "afford/io/primitives_json.h"
#include "memory/migrations.h"

namespace afford::memory {

using nlohmann::json;

namespace internal {

namespace {
constexpr std::string_view kV1 = R"sql(
CREATE TABLE schema_version(
  version     INTEGER PRIMARY KEY,
  description TEXT NOT NULL,
  applied_at  TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')));
CREATE TABLE scenes(
  id                 INTEGER PRIMARY KEY AUTOINCREMENT,
  name               TEXT NOT NULL DEFAULT '',
  robot              TEXT NOT NULL,
  hierarchy          TEXT NOT NULL DEFAULT '',
  primitives_json    TEXT NOT NULL,
  sampling_step      REAL NOT NULL,
  sampling_rotations INTEGER NOT NULL,
  sampling_faces     INTEGER NOT NULL,
  sampling_edges     INTEGER NOT NULL,
  created            REAL NOT NULL);
CREATE TABLE scene_primitives(
  scene_id     INTEGER NOT NULL REFERENCES scenes(id),
  primitive_id INTEGER NOT NULL,
  samples      INTEGER NOT NULL,
  PRIMARY KEY(scene_id, primitive_id));
CREATE TABLE scene_nodes(
  scene_id INTEGER NOT NULL REFERENCES scenes(id),
  ord      INTEGER NOT NULL,
  name     TEXT NOT NULL,
  level    TEXT NOT NULL CHECK(level IN ('primitive', 'pose', 'pair')),
  PRIMARY KEY(scene_id, name));
CREATE TABLE actions(
  id       INTEGER PRIMARY KEY AUTOINCREMENT,
  scene_id INTEGER NOT NULL REFERENCES scenes(id),
  name     TEXT NOT NULL,
  outcome  TEXT NOT NULL,
  time     REAL NOT NULL,
  details  TEXT NOT NULL DEFAULT '');
CREATE TABLE observations(
  id           INTEGER PRIMARY KEY AUTOINCREMENT,
  scene_id     INTEGER NOT NULL REFERENCES scenes(id),
  affordance   TEXT NOT NULL,
  primitive_id INTEGER NOT NULL,
  kind         TEXT NOT NULL CHECK(kind IN ('selective', 'pair', 'region', 'extensive')),
  source       TEXT NOT NULL,
  time         REAL NOT NULL,
  eta          REAL NOT NULL CHECK(eta >= 0 AND eta <= 1),
  b0 REAL NOT NULL, d0 REAL NOT NULL,
  tx REAL, ty REAL, tz REAL, qw REAL, qx REAL, qy REAL, qz REAL,
  t2x REAL, t2y REAL, t2z REAL, q2w REAL, q2x REAL, q2y REAL, q2z REAL,
  sigma_pos REAL, sigma_rot REAL,
  region TEXT, region_cx REAL, region_cy REAL, region_cz REAL, region_radius REAL,
  region_hx REAL, region_hy REAL, region_hz REAL,
  field        BLOB,
  action       TEXT NOT NULL DEFAULT '',
  action_id    INTEGER REFERENCES actions(id),
  FOREIGN KEY(scene_id, primitive_id) REFERENCES scene_primitives(scene_id, primitive_id));
CREATE INDEX observations_by_scene ON observations(scene_id, id);
CREATE INDEX actions_by_scene ON actions(scene_id, id);
PRAGMA application_id = 1095124557;
)sql";

constexpr Migration kMigrations[] = {
    {1, "initial schema: scenes, catalog, actions, observation log", kV1},
};
static_assert(sizeof(kMigrations) / sizeof(kMigrations[0]) == kSchemaVersion);
static_assert(kApplicationId == 1095124557);

bool TableExists(sqlite3* db, const char* name) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, "SELECT 1 FROM sqlite_master WHERE type='table' AND name=?", -1, &st,
                         nullptr) != SQLITE_OK)
    return false;
  sqlite3_bind_text(st, 1, name, -1, SQLITE_STATIC);
  const bool found = sqlite3_step(st) == SQLITE_ROW;
  sqlite3_finalize(st);
  return found;
}
}  // namespace

std::span<const Migration> Migrations() { return kMigrations; }

Result<int> CurrentVersion(sqlite3* db) {
  if (!TableExists(db, "schema_version")) return 0;
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db, "SELECT COALESCE(MAX(version), 0) FROM schema_version", -1, &st,
                         nullptr) != SQLITE_OK)
    return Fail("cannot read schema_version: ", sqlite3_errmsg(db));
  int v = 0;
  if (sqlite3_step(st) == SQLITE_ROW) v = sqlite3_column_int(st, 0);
  sqlite3_finalize(st);
  return v;
}

Status Migrate(sqlite3* db, std::span<const Migration> migrations, std::string_view where) {
  auto cur = CurrentVersion(db);
  if (!cur) return Fail(where, ": ", cur.message());
  const int last = migrations.empty() ? 0 : migrations.back().version;
  if (*cur > last)
    return Fail(where, ": schema version ", *cur, " is newer than this program's ", last,
                " (upgrade afford)");
  for (const auto& m : migrations) {
    if (m.version <= *cur) continue;
    char* err = nullptr;
    if (sqlite3_exec(db, "BEGIN IMMEDIATE", nullptr, nullptr, &err) != SQLITE_OK) {
      std::string e = err ? err : "?";
      sqlite3_free(err);
      return Fail(where, ": migration to v", m.version, ": ", e);
    }
    std::string sql(m.sql);
    int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
    if (rc == SQLITE_OK) {
      sqlite3_free(err);
      err = nullptr;
      sqlite3_stmt* st = nullptr;
      rc = sqlite3_prepare_v2(db, "INSERT INTO schema_version(version, description) VALUES(?, ?)",
                              -1, &st, nullptr);
      if (rc == SQLITE_OK) {
        sqlite3_bind_int(st, 1, m.version);
        sqlite3_bind_text(st, 2, m.description.data(), static_cast<int>(m.description.size()),
                          SQLITE_TRANSIENT);
        rc = sqlite3_step(st) == SQLITE_DONE ? SQLITE_OK : SQLITE_ERROR;
        sqlite3_finalize(st);
      }
      if (rc == SQLITE_OK) rc = sqlite3_exec(db, "COMMIT", nullptr, nullptr, &err);
    }
    if (rc != SQLITE_OK) {
      std::string e = err ? err : sqlite3_errmsg(db);
      sqlite3_free(err);
      sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
      return Fail(where, ": migration to v", m.version, " failed (rolled back): ", e);
    }
  }
  return {};
}

}  // namespace internal

// ---------------------------------------------------------------------------
// Small SQLite helpers
// ---------------------------------------------------------------------------
namespace {

class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql) : db_(db) {
    rc_ = sqlite3_prepare_v2(db, sql, -1, &st_, nullptr);
  }
  ~Stmt() { sqlite3_finalize(st_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  bool ok() const { return rc_ == SQLITE_OK; }
  sqlite3_stmt* get() { return st_; }
  Stmt& Bind(int i, std::int64_t v) { sqlite3_bind_int64(st_, i, v); return *this; }
  Stmt& Bind(int i, int v) { sqlite3_bind_int64(st_, i, v); return *this; }
  Stmt& Bind(int i, double v) { sqlite3_bind_double(st_, i, v); return *this; }
  Stmt& Bind(int i, float v) { sqlite3_bind_double(st_, i, static_cast<double>(v)); return *this; }
  Stmt& Bind(int i, std::string_view s) {
    sqlite3_bind_text(st_, i, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Stmt& BindNull(int i) { sqlite3_bind_null(st_, i); return *this; }
  Stmt& BindBlob(int i, const void* p, std::size_t n) {
    sqlite3_bind_blob(st_, i, p, static_cast<int>(n), SQLITE_TRANSIENT);
    return *this;
  }
  int Step() { return sqlite3_step(st_); }
  void Reset() { sqlite3_reset(st_); sqlite3_clear_bindings(st_); }
  std::int64_t Int(int c) { return sqlite3_column_int64(st_, c); }
  double Real(int c) { return sqlite3_column_double(st_, c); }
  bool IsNull(int c) { return sqlite3_column_type(st_, c) == SQLITE_NULL; }
  std::string Text(int c) {
    const unsigned char* t = sqlite3_column_text(st_, c);
    return t ? std::string(reinterpret_cast<const char*>(t), static_cast<std::size_t>(sqlite3_column_bytes(st_, c)))
             : std::string();
  }
  std::string Error() const { return sqlite3_errmsg(db_); }

 private:
  sqlite3* db_;
  sqlite3_stmt* st_ = nullptr;
  int rc_;
};

Status Exec(sqlite3* db, const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string e = err ? err : sqlite3_errmsg(db);
    sqlite3_free(err);
    return Fail(e);
  }
  return {};
}

// BEGIN IMMEDIATE … COMMIT, rolled back unless Commit() succeeded.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) { status_ = Exec(db, "BEGIN IMMEDIATE"); }
  ~Transaction() {
    if (status_.ok() && !done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  const Status& begun() const { return status_; }
  Status Commit() {
    Status s = Exec(db_, "COMMIT");
    if (s.ok()) done_ = true;
    return s;
  }

 private:
  sqlite3* db_;
  Status status_;
  bool done_ = false;
};

double Now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string_view LevelName(hierarchy::Level l) {
  switch (l) {
    case hierarchy::Level::kPrimitive: return "primitive";
    case hierarchy::Level::kPose: return "pose";
    case hierarchy::Level::kPair: return "pair";
  }
  return "pose";
}
Result<hierarchy::Level> LevelFromName(std::string_view s) {
  if (s == "primitive") return hierarchy::Level::kPrimitive;
  if (s == "pose") return hierarchy::Level::kPose;
  if (s == "pair") return hierarchy::Level::kPair;
  return Fail("unknown node level '", s, "' (expected primitive, pose or pair)");
}

constexpr const char* kObsColumns =
    "id, scene_id, affordance, primitive_id, kind, source, time, eta, b0, d0, "
    "tx, ty, tz, qw, qx, qy, qz, t2x, t2y, t2z, q2w, q2x, q2y, q2z, sigma_pos, sigma_rot, "
    "region, region_cx, region_cy, region_cz, region_radius, region_hx, region_hy, region_hz, "
    "field, action, action_id";

fusion::Observation ReadObservation(Stmt& st) {
  fusion::Observation o;
  o.id = st.Int(0);
  o.affordance = st.Text(2);
  o.primitive_id = static_cast<int>(st.Int(3));
  o.kind = fusion::ObservationKindFromString(st.Text(4)).value();
  auto src = fusion::SourceFromString(st.Text(5));
  o.source = src ? *src : fusion::Source::kValidation;
  o.time = st.Real(6);
  o.eta = static_cast<float>(st.Real(7));
  o.outcome = {static_cast<float>(st.Real(8)), static_cast<float>(st.Real(9))};
  auto f = [&](int c) { return static_cast<float>(st.Real(c)); };
  if (!st.IsNull(10)) {
    o.pose.t = {f(10), f(11), f(12)};
    o.pose.q = {f(13), f(14), f(15), f(16)};
  }
  if (!st.IsNull(17)) {
    o.pose2.t = {f(17), f(18), f(19)};
    o.pose2.q = {f(20), f(21), f(22), f(23)};
  }
  if (!st.IsNull(24)) o.kernel.sigma_pos = st.Real(24);
  if (!st.IsNull(25)) o.kernel.sigma_rot = st.Real(25);
  if (!st.IsNull(26)) {
    auto shape = fusion::RegionShapeFromString(st.Text(26));
    o.region.shape = shape ? *shape : fusion::RegionShape::kPrimitive;
    o.region.center = {f(27), f(28), f(29)};
    o.region.radius = f(30);
    o.region.half_extents = {f(31), f(32), f(33)};
  }
  if (!st.IsNull(34)) {
    const int bytes = sqlite3_column_bytes(st.get(), 34);
    const void* p = sqlite3_column_blob(st.get(), 34);
    const std::size_t n = static_cast<std::size_t>(bytes) / (2 * sizeof(float));
    o.field_b.resize(n);
    o.field_d.resize(n);
    if (n) {
      std::memcpy(o.field_b.data(), p, n * sizeof(float));
      std::memcpy(o.field_d.data(), static_cast<const char*>(p) + n * sizeof(float), n * sizeof(float));
    }
  }
  o.action = st.Text(35);
  o.action_id = st.IsNull(36) ? 0 : st.Int(36);
  return o;
}

// Binds all columns but id (parameters 1..36 = columns scene_id..action_id).
void BindObservation(Stmt& st, std::int64_t scene, const fusion::Observation& o, double time) {
  int k = 0;
  auto num = [&](auto v) { st.Bind(++k, v); };
  auto null = [&](int n) { for (int i = 0; i < n; ++i) st.BindNull(++k); };
  num(scene);
  st.Bind(++k, std::string_view(o.affordance));
  num(o.primitive_id);
  st.Bind(++k, fusion::ToString(o.kind));
  st.Bind(++k, fusion::ToString(o.source));
  num(time);
  num(o.eta);
  num(o.outcome.b);
  num(o.outcome.d);
  const bool pose = o.kind == fusion::ObservationKind::kSelective ||
                    o.kind == fusion::ObservationKind::kSelectivePair;
  const bool pair = o.kind == fusion::ObservationKind::kSelectivePair;
  if (pose) { for (float v : o.pose.t) num(v); for (float v : o.pose.q) num(v); } else { null(7); }
  if (pair) { for (float v : o.pose2.t) num(v); for (float v : o.pose2.q) num(v); } else { null(7); }
  if (pose) { num(o.kernel.sigma_pos); num(o.kernel.sigma_rot); } else { null(2); }
  if (o.kind == fusion::ObservationKind::kRegion) {
    st.Bind(++k, fusion::ToString(o.region.shape));
    for (float v : o.region.center) num(v);
    num(o.region.radius);
    for (float v : o.region.half_extents) num(v);
  } else {
    null(8);
  }
  if (o.kind == fusion::ObservationKind::kExtensive && !o.field_b.empty()) {
    std::vector<float> blob(o.field_b);
    blob.insert(blob.end(), o.field_d.begin(), o.field_d.end());
    st.BindBlob(++k, blob.data(), blob.size() * sizeof(float));
  } else {
    null(1);
  }
  st.Bind(++k, std::string_view(o.action));
  if (o.action_id) num(o.action_id); else null(1);
}

Result<fusion::SceneCatalog> LoadCatalog(sqlite3* db, std::int64_t scene) {
  fusion::SceneCatalog c;
  Stmt n(db, "SELECT name, level FROM scene_nodes WHERE scene_id = ? ORDER BY ord");
  n.Bind(1, scene);
  while (n.Step() == SQLITE_ROW) {
    auto lvl = LevelFromName(n.Text(1));
    if (!lvl) return lvl.error();
    c.nodes.push_back({n.Text(0), *lvl});
  }
  Stmt p(db, "SELECT primitive_id, samples FROM scene_primitives WHERE scene_id = ? ORDER BY rowid");
  p.Bind(1, scene);
  while (p.Step() == SQLITE_ROW)
    c.primitives.push_back({static_cast<int>(p.Int(0)), static_cast<std::size_t>(p.Int(1))});
  return c;
}

bool SceneExists(sqlite3* db, std::int64_t id) {
  Stmt st(db, "SELECT 1 FROM scenes WHERE id = ?");
  st.Bind(1, id);
  return st.Step() == SQLITE_ROW;
}

// The action must exist and belong to the scene.
Status CheckAction(sqlite3* db, std::int64_t scene, std::int64_t action_id) {
  if (!action_id) return {};
  Stmt st(db, "SELECT scene_id FROM actions WHERE id = ?");
  st.Bind(1, action_id);
  if (st.Step() != SQLITE_ROW) return Fail("observation: action_id ", action_id, " does not exist");
  if (st.Int(0) != scene)
    return Fail("observation: action_id ", action_id, " belongs to scene ", st.Int(0), ", not ", scene);
  return {};
}

Status CheckScene(const SceneRecord& s) {
  if (s.robot.empty()) return Fail("scene: robot: expected a robot name or file, got none");
  if (s.primitives_json.empty()) return Fail("scene: primitives: expected primitives JSON, got none");
  if (Status st = s.sampling.Validate(); !st) return Fail("scene: sampling: ", st.message());
  std::set<int> ids;
  for (const auto& p : s.catalog.primitives)
    if (!ids.insert(p.id).second) return Fail("scene: catalog: primitive id ", p.id, " appears twice");
  std::set<std::string> names;
  for (const auto& n : s.catalog.nodes)
    if (!names.insert(n.name).second) return Fail("scene: catalog: node '", n.name, "' appears twice");
  if (s.catalog.nodes.empty()) return Fail("scene: catalog: no hierarchy nodes");
  if (auto p = io::ParsePrimitives(s.primitives_json, "scene primitives"); !p) return p.error();
  return {};
}

}  // namespace

// ---------------------------------------------------------------------------
// Memory
// ---------------------------------------------------------------------------

Status Memory::Options::Validate() const {
  if (busy_timeout_ms < 0) return Fail("memory options: busy_timeout_ms: expected >= 0, got ", busy_timeout_ms);
  if (read_only && create) return Fail("memory options: read_only and create exclude each other");
  return {};
}

Memory::Memory(Memory&& o) noexcept : db_(o.db_), path_(std::move(o.path_)), read_only_(o.read_only_) {
  o.db_ = nullptr;
}
Memory& Memory::operator=(Memory&& o) noexcept {
  if (this != &o) {
    if (db_) sqlite3_close_v2(db_);
    db_ = o.db_;
    o.db_ = nullptr;
    path_ = std::move(o.path_);
    read_only_ = o.read_only_;
  }
  return *this;
}
Memory::~Memory() {
  if (db_) sqlite3_close_v2(db_);
}

Result<Memory> Memory::Open(const std::string& path, const Options& options) {
  if (Status s = options.Validate(); !s) return s.error();
  struct stat sb{};
  const bool exists = ::stat(path.c_str(), &sb) == 0;
  if (exists && S_ISDIR(sb.st_mode)) return Fail(path, ": is a directory, not a memory database");
  if (!exists && !options.create) return Fail(path, ": does not exist");
  // Foreign files are recognised from the header before SQLite touches them.
  if (exists && sb.st_size > 0) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Fail(path, ": cannot open (", std::strerror(errno), ")");
    char head[16] = {};
    in.read(head, 16);
    if (in.gcount() < 16 || std::memcmp(head, "SQLite format 3\0", 16) != 0)
      return Fail(path, ": not an SQLite database (not an afford memory)");
  }
  Memory m;
  m.path_ = path;
  m.read_only_ = options.read_only;
  const int flags = options.read_only ? SQLITE_OPEN_READONLY
                                      : (SQLITE_OPEN_READWRITE | (options.create ? SQLITE_OPEN_CREATE : 0));
  if (sqlite3_open_v2(path.c_str(), &m.db_, flags | SQLITE_OPEN_NOMUTEX, nullptr) != SQLITE_OK) {
    std::string e = m.db_ ? sqlite3_errmsg(m.db_) : "out of memory";
    return Fail(path, ": cannot open (", e, ")");
  }
  sqlite3_busy_timeout(m.db_, options.busy_timeout_ms);
  sqlite3_extended_result_codes(m.db_, 1);

  // Identify: application_id and the tables present.
  std::int64_t app_id = 0;
  {
    Stmt st(m.db_, "PRAGMA application_id");
    if (!st.ok()) return Fail(path, ": not an afford memory (", st.Error(), ")");
    if (st.Step() == SQLITE_ROW) app_id = st.Int(0);
  }
  std::vector<std::string> tables;
  {
    Stmt st(m.db_, "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' ORDER BY name");
    if (!st.ok()) return Fail(path, ": not an afford memory (", st.Error(), ")");
    while (st.Step() == SQLITE_ROW) tables.push_back(st.Text(0));
  }
  if (app_id != kApplicationId) {
    if (!tables.empty() || app_id != 0) {
      std::string list;
      for (std::size_t i = 0; i < tables.size() && i < 8; ++i) list += (i ? ", " : "") + tables[i];
      if (tables.size() > 8) list += ", ...";
      if (tables.empty()) return Fail(path, ": not an afford memory (SQLite file of another application)");
      return Fail(path, ": not an afford memory (SQLite file with other tables: ", list, ")");
    }
    if (options.read_only) return Fail(path, ": empty database (not an afford memory)");
  }

  if (!options.read_only) {
    // WAL + FULL: a committed transaction is durable when COMMIT returns.
    {
      Stmt st(m.db_, "PRAGMA journal_mode = WAL");
      if (!st.ok() || st.Step() != SQLITE_ROW || st.Text(0) != "wal")
        return Fail(path, ": cannot switch to WAL journal mode (", sqlite3_errmsg(m.db_), ")");
    }
    if (Status s = Exec(m.db_, "PRAGMA synchronous = FULL"); !s) return Fail(path, ": ", s.message());
  }
  if (Status s = Exec(m.db_, "PRAGMA foreign_keys = ON"); !s) return Fail(path, ": ", s.message());

  if (options.read_only) {
    auto v = internal::CurrentVersion(m.db_);
    if (!v) return Fail(path, ": ", v.message());
    if (*v != kSchemaVersion)
      return Fail(path, ": schema version ", *v, " differs from this program's ", kSchemaVersion,
                  " (open it writable to migrate)");
  } else if (Status s = internal::Migrate(m.db_, internal::Migrations(), path); !s) {
    return s.error();
  }
  return m;
}

Result<int> Memory::SchemaVersion() const { return internal::CurrentVersion(db_); }

Result<std::int64_t> Memory::AddScene(const SceneRecord& scene) {
  if (Status s = CheckScene(scene); !s) return s.error();
  Transaction tx(db_);
  if (!tx.begun()) return Fail(path_, ": ", tx.begun().message());
  Stmt st(db_,
          "INSERT INTO scenes(name, robot, hierarchy, primitives_json, sampling_step, "
          "sampling_rotations, sampling_faces, sampling_edges, created) VALUES(?,?,?,?,?,?,?,?,?)");
  st.Bind(1, std::string_view(scene.name)).Bind(2, std::string_view(scene.robot));
  st.Bind(3, std::string_view(scene.hierarchy)).Bind(4, std::string_view(scene.primitives_json));
  st.Bind(5, scene.sampling.step).Bind(6, scene.sampling.rotations);
  st.Bind(7, scene.sampling.faces ? 1 : 0).Bind(8, scene.sampling.edges ? 1 : 0);
  st.Bind(9, scene.created > 0 ? scene.created : Now());
  if (st.Step() != SQLITE_DONE) return Fail(path_, ": add scene: ", st.Error());
  const std::int64_t id = sqlite3_last_insert_rowid(db_);
  Stmt pn(db_, "INSERT INTO scene_primitives(scene_id, primitive_id, samples) VALUES(?,?,?)");
  for (const auto& p : scene.catalog.primitives) {
    pn.Reset();
    pn.Bind(1, id).Bind(2, p.id).Bind(3, static_cast<std::int64_t>(p.samples));
    if (pn.Step() != SQLITE_DONE) return Fail(path_, ": add scene: ", pn.Error());
  }
  Stmt nn(db_, "INSERT INTO scene_nodes(scene_id, ord, name, level) VALUES(?,?,?,?)");
  int ord = 0;
  for (const auto& n : scene.catalog.nodes) {
    nn.Reset();
    nn.Bind(1, id).Bind(2, ord++).Bind(3, std::string_view(n.name)).Bind(4, LevelName(n.level));
    if (nn.Step() != SQLITE_DONE) return Fail(path_, ": add scene: ", nn.Error());
  }
  if (Status s = tx.Commit(); !s) return Fail(path_, ": add scene: ", s.message());
  return id;
}

Result<SceneRecord> Memory::Scene(std::int64_t id) const {
  Stmt st(db_,
          "SELECT id, name, robot, hierarchy, primitives_json, sampling_step, sampling_rotations, "
          "sampling_faces, sampling_edges, created FROM scenes WHERE id = ?");
  st.Bind(1, id);
  if (st.Step() != SQLITE_ROW) return Fail("scene ", id, " does not exist");
  SceneRecord r;
  r.id = st.Int(0);
  r.name = st.Text(1);
  r.robot = st.Text(2);
  r.hierarchy = st.Text(3);
  r.primitives_json = st.Text(4);
  r.sampling.step = st.Real(5);
  r.sampling.rotations = static_cast<int>(st.Int(6));
  r.sampling.faces = st.Int(7) != 0;
  r.sampling.edges = st.Int(8) != 0;
  r.created = st.Real(9);
  auto cat = LoadCatalog(db_, id);
  if (!cat) return cat.error();
  r.catalog = std::move(*cat);
  return r;
}

Result<std::vector<SceneSummary>> Memory::Scenes() const {
  Stmt st(db_,
          "SELECT s.id, s.name, s.robot, s.created, "
          "(SELECT COUNT(*) FROM scene_primitives p WHERE p.scene_id = s.id), "
          "(SELECT COUNT(*) FROM observations o WHERE o.scene_id = s.id), "
          "(SELECT COUNT(*) FROM actions a WHERE a.scene_id = s.id) FROM scenes s ORDER BY s.id");
  if (!st.ok()) return Fail(path_, ": ", st.Error());
  std::vector<SceneSummary> out;
  while (st.Step() == SQLITE_ROW) {
    SceneSummary s;
    s.id = st.Int(0);
    s.name = st.Text(1);
    s.robot = st.Text(2);
    s.created = st.Real(3);
    s.primitives = static_cast<std::size_t>(st.Int(4));
    s.observations = static_cast<std::size_t>(st.Int(5));
    s.actions = static_cast<std::size_t>(st.Int(6));
    out.push_back(std::move(s));
  }
  return out;
}

Result<std::int64_t> Memory::AddAction(const ActionRecord& a) {
  if (a.name.empty()) return Fail("action: name: expected a name, got none");
  if (a.outcome.empty()) return Fail("action: outcome: expected an outcome, got none");
  if (!std::isfinite(a.time)) return Fail("action: time: expected a finite number");
  if (!a.details.empty() && !json::accept(a.details)) return Fail("action: details: expected JSON text");
  if (!SceneExists(db_, a.scene_id)) return Fail("action: scene ", a.scene_id, " does not exist");
  Stmt st(db_, "INSERT INTO actions(scene_id, name, outcome, time, details) VALUES(?,?,?,?,?)");
  st.Bind(1, a.scene_id).Bind(2, std::string_view(a.name)).Bind(3, std::string_view(a.outcome));
  st.Bind(4, a.time > 0 ? a.time : Now()).Bind(5, std::string_view(a.details));
  if (st.Step() != SQLITE_DONE) return Fail(path_, ": add action: ", st.Error());
  return static_cast<std::int64_t>(sqlite3_last_insert_rowid(db_));
}

Result<std::vector<ActionRecord>> Memory::Actions(std::int64_t scene_id) const {
  Stmt st(db_, "SELECT id, scene_id, name, outcome, time, details FROM actions WHERE scene_id = ? ORDER BY id");
  st.Bind(1, scene_id);
  std::vector<ActionRecord> out;
  while (st.Step() == SQLITE_ROW)
    out.push_back({st.Int(0), st.Int(1), st.Text(2), st.Text(3), st.Real(4), st.Text(5)});
  return out;
}

Result<std::int64_t> Memory::AddObservation(std::int64_t scene_id, const fusion::Observation& o) {
  auto ids = AddObservations(scene_id, std::span<const fusion::Observation>(&o, 1));
  if (!ids) {
    // Drop the "observations[0]: " prefix of the batch form.
    std::string msg = ids.message();
    const std::string prefix = "observations[0]: ";
    if (msg.rfind(prefix, 0) == 0) msg = msg.substr(prefix.size());
    return Error{msg};
  }
  return ids->front();
}

Result<std::vector<std::int64_t>> Memory::AddObservations(std::int64_t scene_id,
                                                          std::span<const fusion::Observation> obs) {
  if (read_only_) return Fail(path_, ": opened read-only");
  if (!SceneExists(db_, scene_id)) return Fail("observation: scene ", scene_id, " does not exist");
  auto cat = LoadCatalog(db_, scene_id);
  if (!cat) return cat.error();
  // Validate everything before writing.
  for (std::size_t i = 0; i < obs.size(); ++i) {
    Status s = fusion::CheckObservation(*cat, obs[i]);
    if (s.ok()) s = CheckAction(db_, scene_id, obs[i].action_id);
    if (!s) return Fail("observations[", i, "]: ", s.message());
  }
  Transaction tx(db_);
  if (!tx.begun()) return Fail(path_, ": ", tx.begun().message());
  Stmt st(db_,
          "INSERT INTO observations(scene_id, affordance, primitive_id, kind, source, time, eta, b0, d0, "
          "tx, ty, tz, qw, qx, qy, qz, t2x, t2y, t2z, q2w, q2x, q2y, q2z, sigma_pos, sigma_rot, "
          "region, region_cx, region_cy, region_cz, region_radius, region_hx, region_hy, region_hz, "
          "field, action, action_id) VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
  if (!st.ok()) return Fail(path_, ": ", st.Error());
  std::vector<std::int64_t> ids;
  ids.reserve(obs.size());
  const double now = Now();
  for (const auto& o : obs) {
    st.Reset();
    BindObservation(st, scene_id, o, o.time > 0 ? o.time : now);
    if (st.Step() != SQLITE_DONE) return Fail(path_, ": add observation: ", st.Error());
    ids.push_back(sqlite3_last_insert_rowid(db_));
  }
  if (Status s = tx.Commit(); !s) return Fail(path_, ": add observation: ", s.message());
  return ids;
}

Result<std::vector<fusion::Observation>> Memory::Observations(std::int64_t scene_id) const {
  if (!SceneExists(db_, scene_id)) return Fail("scene ", scene_id, " does not exist");
  const std::string sql = std::string("SELECT ") + kObsColumns + " FROM observations WHERE scene_id = ? ORDER BY id";
  Stmt st(db_, sql.c_str());
  if (!st.ok()) return Fail(path_, ": ", st.Error());
  st.Bind(1, scene_id);
  std::vector<fusion::Observation> out;
  int rc;
  while ((rc = st.Step()) == SQLITE_ROW) out.push_back(ReadObservation(st));
  if (rc != SQLITE_DONE) return Fail(path_, ": read observations: ", st.Error());
  return out;
}

Result<fusion::Observation> Memory::GetObservation(std::int64_t id) const {
  const std::string sql = std::string("SELECT ") + kObsColumns + " FROM observations WHERE id = ?";
  Stmt st(db_, sql.c_str());
  st.Bind(1, id);
  if (st.Step() != SQLITE_ROW) return Fail("observation ", id, " does not exist");
  return ReadObservation(st);
}

Result<std::size_t> Memory::ObservationCount(std::int64_t scene_id) const {
  Stmt st(db_, "SELECT COUNT(*) FROM observations WHERE scene_id = ?");
  st.Bind(1, scene_id);
  if (st.Step() != SQLITE_ROW) return Fail(path_, ": ", st.Error());
  return static_cast<std::size_t>(st.Int(0));
}

// ---------------------------------------------------------------------------
// JSON
// ---------------------------------------------------------------------------
namespace {

json Arr(const float* v, int n) {
  json a = json::array();
  for (int i = 0; i < n; ++i) a.push_back(v[i]);
  return a;
}

json ObsJson(const fusion::Observation& o) {
  json j;
  if (o.id) j["id"] = o.id;
  j["affordance"] = o.affordance;
  j["primitive"] = o.primitive_id;
  j["kind"] = std::string(fusion::ToString(o.kind));
  j["source"] = std::string(fusion::ToString(o.source));
  j["time"] = o.time;
  j["eta"] = o.eta;
  j["outcome"] = json::array({o.outcome.b, o.outcome.d});
  if (o.kind == fusion::ObservationKind::kSelective || o.kind == fusion::ObservationKind::kSelectivePair) {
    j["position"] = Arr(o.pose.t.data(), 3);
    j["rotation"] = Arr(o.pose.q.data(), 4);
    if (o.kind == fusion::ObservationKind::kSelectivePair) {
      j["position2"] = Arr(o.pose2.t.data(), 3);
      j["rotation2"] = Arr(o.pose2.q.data(), 4);
    }
    j["sigma_pos"] = o.kernel.sigma_pos;
    j["sigma_rot"] = o.kernel.sigma_rot;
  }
  if (o.kind == fusion::ObservationKind::kRegion) {
    json r;
    r["shape"] = std::string(fusion::ToString(o.region.shape));
    if (o.region.shape != fusion::RegionShape::kPrimitive) r["center"] = Arr(o.region.center.data(), 3);
    if (o.region.shape == fusion::RegionShape::kSphere) r["radius"] = o.region.radius;
    if (o.region.shape == fusion::RegionShape::kBox) r["half_extents"] = Arr(o.region.half_extents.data(), 3);
    j["region"] = r;
  }
  if (o.kind == fusion::ObservationKind::kExtensive && !o.field_b.empty()) {
    j["field_b"] = o.field_b;
    j["field_d"] = o.field_d;
  }
  if (!o.action.empty()) j["action"] = o.action;
  if (o.action_id) j["action_id"] = o.action_id;
  return j;
}

template <std::size_t N>
Status ReadFloats(const json& j, const char* key, std::array<float, N>* out, const std::string& where) {
  const json& v = j.at(key);
  if (!v.is_array() || v.size() != N) return Fail(where, ".", key, ": expected an array of ", N, " numbers");
  for (std::size_t i = 0; i < N; ++i) {
    if (!v[i].is_number()) return Fail(where, ".", key, "[", i, "]: expected a number");
    (*out)[i] = v[i].get<float>();
  }
  return {};
}

Result<fusion::Observation> ObsFromJson(const json& j, const std::string& where) {
  if (!j.is_object()) return Fail(where, ": expected an object");
  static const std::set<std::string> known = {
      "id", "affordance", "primitive", "kind", "source", "time", "eta", "outcome", "position",
      "rotation", "position2", "rotation2", "sigma_pos", "sigma_rot", "region", "field_b", "field_d",
      "action", "action_id"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key())) return Fail(where, ": unknown field '", it.key(), "'");
  fusion::Observation o;
  try {
    if (!j.contains("affordance") || !j["affordance"].is_string())
      return Fail(where, ".affordance: expected a node name");
    o.affordance = j["affordance"].get<std::string>();
    if (!j.contains("primitive") || !j["primitive"].is_number_integer())
      return Fail(where, ".primitive: expected an integer primitive id");
    o.primitive_id = j["primitive"].get<int>();
    if (j.contains("id")) o.id = j["id"].get<std::int64_t>();
    const bool has_region = j.contains("region"), has_field = j.contains("field_b");
    std::string kind = j.value("kind", std::string(has_region  ? "region"
                                                   : has_field ? "extensive"
                                                   : j.contains("position2") ? "pair"
                                                                              : "selective"));
    auto k = fusion::ObservationKindFromString(kind);
    if (!k) return Fail(where, ".kind: ", k.message());
    o.kind = *k;
    auto src = fusion::SourceFromString(j.value("source", std::string(o.kind == fusion::ObservationKind::kRegion ? "expert" : "validation")));
    if (!src) return Fail(where, ".source: ", src.message());
    o.source = *src;
    if (j.contains("time")) {
      if (!j["time"].is_number()) return Fail(where, ".time: expected seconds since the epoch");
      o.time = j["time"].get<double>();
    }
    o.eta = o.source == fusion::Source::kExpert ? fusion::kEtaExpert : fusion::kEtaValidation;
    if (j.contains("eta")) {
      if (!j["eta"].is_number()) return Fail(where, ".eta: expected a number in [0, 1]");
      o.eta = j["eta"].get<float>();
    }
    if (j.contains("outcome")) {
      const json& oc = j["outcome"];
      if (oc.is_string()) {
        const auto s = oc.get<std::string>();
        if (s == "success") o.outcome = fusion::kSuccess;
        else if (s == "failure") o.outcome = fusion::kFailure;
        else return Fail(where, ".outcome: expected \"success\", \"failure\" or [b0, d0], got \"", s, "\"");
      } else if (oc.is_array() && oc.size() == 2 && oc[0].is_number() && oc[1].is_number()) {
        o.outcome = {oc[0].get<float>(), oc[1].get<float>()};
      } else {
        return Fail(where, ".outcome: expected \"success\", \"failure\" or [b0, d0]");
      }
    }
    if (o.kind == fusion::ObservationKind::kSelective || o.kind == fusion::ObservationKind::kSelectivePair) {
      if (!j.contains("position") || !j.contains("rotation"))
        return Fail(where, ": a ", kind, " observation needs position and rotation");
      if (Status s = ReadFloats(j, "position", &o.pose.t, where); !s) return s.error();
      if (Status s = ReadFloats(j, "rotation", &o.pose.q, where); !s) return s.error();
      if (o.kind == fusion::ObservationKind::kSelectivePair) {
        if (!j.contains("position2") || !j.contains("rotation2"))
          return Fail(where, ": a pair observation needs position2 and rotation2");
        if (Status s = ReadFloats(j, "position2", &o.pose2.t, where); !s) return s.error();
        if (Status s = ReadFloats(j, "rotation2", &o.pose2.q, where); !s) return s.error();
      }
      if (j.contains("sigma_pos")) o.kernel.sigma_pos = j["sigma_pos"].get<double>();
      if (j.contains("sigma_rot")) o.kernel.sigma_rot = j["sigma_rot"].get<double>();
    }
    if (o.kind == fusion::ObservationKind::kRegion) {
      if (!has_region || !j["region"].is_object()) return Fail(where, ".region: expected an object");
      const json& r = j["region"];
      auto shape = fusion::RegionShapeFromString(r.value("shape", std::string("primitive")));
      if (!shape) return Fail(where, ".region.shape: ", shape.message());
      o.region.shape = *shape;
      const std::string rw = where + ".region";
      if (o.region.shape != fusion::RegionShape::kPrimitive) {
        if (!r.contains("center")) return Fail(rw, ".center: missing");
        if (Status s = ReadFloats(r, "center", &o.region.center, rw); !s) return s.error();
      }
      if (o.region.shape == fusion::RegionShape::kSphere) {
        if (!r.contains("radius") || !r["radius"].is_number()) return Fail(rw, ".radius: expected a number");
        o.region.radius = r["radius"].get<float>();
      }
      if (o.region.shape == fusion::RegionShape::kBox) {
        if (!r.contains("half_extents")) return Fail(rw, ".half_extents: missing");
        if (Status s = ReadFloats(r, "half_extents", &o.region.half_extents, rw); !s) return s.error();
      }
    }
    if (o.kind == fusion::ObservationKind::kExtensive && has_field) {
      if (!j.contains("field_d")) return Fail(where, ".field_d: missing (field_b given)");
      o.field_b = j["field_b"].get<std::vector<float>>();
      o.field_d = j["field_d"].get<std::vector<float>>();
    }
    if (j.contains("action")) o.action = j["action"].get<std::string>();
    if (j.contains("action_id")) o.action_id = j["action_id"].get<std::int64_t>();
  } catch (const json::exception& e) {
    return Fail(where, ": ", e.what());
  }
  if (Status s = fusion::ValidateObservation(o); !s) return Fail(where, ": ", s.message());
  return o;
}

}  // namespace

std::string ObservationToJson(const fusion::Observation& o) { return ObsJson(o).dump(); }

Result<fusion::Observation> ObservationFromJson(std::string_view text, std::string_view where) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return Fail(where, ": not valid JSON");
  return ObsFromJson(j, std::string(where));
}

Result<std::vector<fusion::Observation>> ParseObservationsFile(std::string_view text,
                                                               std::string_view source) {
  json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return Fail(source, ": not valid JSON");
  if (!j.is_object() || !j.contains("schema") || !j["schema"].is_string())
    return Fail(source, ": schema: expected \"afford.observations/1\"");
  const auto schema = j["schema"].get<std::string>();
  if (schema.rfind("afford.observations/", 0) != 0)
    return Fail(source, ": schema: expected \"afford.observations/1\", got \"", schema, "\"");
  if (schema != "afford.observations/1")
    return Fail(source, ": schema \"", schema, "\" is not supported (this program reads afford.observations/1)");
  if (!j.contains("observations") || !j["observations"].is_array())
    return Fail(source, ": observations: expected an array");
  std::vector<fusion::Observation> out;
  for (std::size_t i = 0; i < j["observations"].size(); ++i) {
    auto o = ObsFromJson(j["observations"][i], std::string(source) + ": observations[" + std::to_string(i) + "]");
    if (!o) return o.error();
    out.push_back(std::move(*o));
  }
  return out;
}

Result<std::string> Memory::ExportScene(std::int64_t scene_id) const {
  auto sc = Scene(scene_id);
  if (!sc) return sc.error();
  json s;
  s["id"] = sc->id;
  s["name"] = sc->name;
  s["robot"] = sc->robot;
  s["hierarchy"] = sc->hierarchy;
  s["created"] = sc->created;
  s["sampling"] = {{"step", sc->sampling.step}, {"rotations", sc->sampling.rotations},
                   {"faces", sc->sampling.faces}, {"edges", sc->sampling.edges}};
  json nodes = json::array(), prims = json::array();
  for (const auto& n : sc->catalog.nodes)
    nodes.push_back({{"name", n.name}, {"level", std::string(LevelName(n.level))}});
  for (const auto& p : sc->catalog.primitives) prims.push_back({{"id", p.id}, {"samples", p.samples}});
  s["catalog"] = {{"nodes", nodes}, {"primitives", prims}};
  json pj = json::parse(sc->primitives_json, nullptr, false);
  if (pj.is_discarded()) s["primitives_json"] = sc->primitives_json; else s["primitives"] = pj;
  json acts = json::array();
  auto actions = Actions(scene_id);
  if (!actions) return actions.error();
  for (const auto& a : *actions) {
    json aj = {{"id", a.id}, {"name", a.name}, {"outcome", a.outcome}, {"time", a.time}};
    if (!a.details.empty()) aj["details"] = json::parse(a.details, nullptr, false);
    acts.push_back(aj);
  }
  s["actions"] = acts;
  auto obs = Observations(scene_id);
  if (!obs) return obs.error();
  json oj = json::array();
  for (const auto& o : *obs) oj.push_back(ObsJson(o));
  s["observations"] = oj;
  // Text columns are stored as given; a damaged file can hold invalid UTF-8,
  // which JSON cannot carry: a one-line error instead of nlohmann's throw.
  try {
    return s.dump();
  } catch (const json::exception& e) {
    return Fail(path_, ": scene ", scene_id, ": stored text is not valid UTF-8, cannot export (", e.what(), ")");
  }
}

Result<std::string> Memory::Export() const {
  auto scenes = Scenes();
  if (!scenes) return scenes.error();
  json root;
  root["schema"] = "afford.memory/1";
  root["schema_version"] = kSchemaVersion;
  json arr = json::array();
  for (const auto& s : *scenes) {
    auto t = ExportScene(s.id);
    if (!t) return t.error();
    arr.push_back(json::parse(*t));
  }
  root["scenes"] = arr;
  try {
    return root.dump(1);
  } catch (const json::exception& e) {
    return Fail(path_, ": cannot export (", e.what(), ")");
  }
}

Result<std::vector<std::int64_t>> Memory::Import(std::string_view text, std::string_view source) {
  if (read_only_) return Fail(path_, ": opened read-only");
  json root = json::parse(text, nullptr, false);
  if (root.is_discarded()) return Fail(source, ": not valid JSON");
  if (!root.is_object() || !root.contains("schema") || !root["schema"].is_string())
    return Fail(source, ": schema: expected \"afford.memory/1\"");
  const auto schema = root["schema"].get<std::string>();
  if (schema != "afford.memory/1")
    return Fail(source, ": schema \"", schema, "\" is not supported (this program reads afford.memory/1)");
  if (!root.contains("scenes") || !root["scenes"].is_array()) return Fail(source, ": scenes: expected an array");

  struct Pending {
    SceneRecord scene;
    std::vector<ActionRecord> actions;  // ids: the file's
    std::vector<fusion::Observation> obs;
  };
  std::vector<Pending> todo;
  // Parse and validate everything first.
  for (std::size_t si = 0; si < root["scenes"].size(); ++si) {
    const json& s = root["scenes"][si];
    const std::string w = std::string(source) + ": scenes[" + std::to_string(si) + "]";
    Pending p;
    try {
      if (!s.is_object()) return Fail(w, ": expected an object");
      p.scene.name = s.value("name", std::string());
      p.scene.robot = s.value("robot", std::string());
      p.scene.hierarchy = s.value("hierarchy", std::string());
      p.scene.created = s.value("created", 0.0);
      if (s.contains("primitives")) p.scene.primitives_json = s["primitives"].dump();
      else p.scene.primitives_json = s.value("primitives_json", std::string());
      if (s.contains("sampling")) {
        const json& sm = s["sampling"];
        p.scene.sampling.step = sm.value("step", p.scene.sampling.step);
        p.scene.sampling.rotations = sm.value("rotations", p.scene.sampling.rotations);
        p.scene.sampling.faces = sm.value("faces", p.scene.sampling.faces);
        p.scene.sampling.edges = sm.value("edges", p.scene.sampling.edges);
      }
      if (!s.contains("catalog")) return Fail(w, ".catalog: missing");
      for (const json& n : s["catalog"].at("nodes")) {
        auto lvl = LevelFromName(n.at("level").get<std::string>());
        if (!lvl) return Fail(w, ".catalog: ", lvl.message());
        p.scene.catalog.nodes.push_back({n.at("name").get<std::string>(), *lvl});
      }
      for (const json& n : s["catalog"].at("primitives"))
        p.scene.catalog.primitives.push_back({n.at("id").get<int>(), n.at("samples").get<std::size_t>()});
      if (Status st = CheckScene(p.scene); !st) return Fail(w, ": ", st.message());
      std::set<std::int64_t> action_ids;
      for (const json& a : s.value("actions", json::array())) {
        ActionRecord r;
        r.id = a.at("id").get<std::int64_t>();
        r.name = a.at("name").get<std::string>();
        r.outcome = a.at("outcome").get<std::string>();
        r.time = a.value("time", 0.0);
        if (a.contains("details")) r.details = a["details"].dump();
        if (r.name.empty() || r.outcome.empty()) return Fail(w, ".actions: name and outcome must be non-empty");
        if (!action_ids.insert(r.id).second) return Fail(w, ".actions: id ", r.id, " appears twice");
        p.actions.push_back(std::move(r));
      }
      const json obs = s.value("observations", json::array());
      for (std::size_t oi = 0; oi < obs.size(); ++oi) {
        const std::string ow = w + ".observations[" + std::to_string(oi) + "]";
        auto o = ObsFromJson(obs[oi], ow);
        if (!o) return o.error();
        if (Status st = fusion::CheckObservation(p.scene.catalog, *o); !st) return Fail(ow, ": ", st.message());
        if (o->action_id && !action_ids.count(o->action_id))
          return Fail(ow, ": action_id ", o->action_id, " is not an action of this scene");
        p.obs.push_back(std::move(*o));
      }
    } catch (const json::exception& e) {
      return Fail(w, ": ", e.what());
    }
    todo.push_back(std::move(p));
  }

  // Write all in one transaction (nested calls must not open their own).
  Transaction tx(db_);
  if (!tx.begun()) return Fail(path_, ": ", tx.begun().message());
  std::vector<std::int64_t> new_ids;
  for (auto& p : todo) {
    Stmt st(db_,
            "INSERT INTO scenes(name, robot, hierarchy, primitives_json, sampling_step, "
            "sampling_rotations, sampling_faces, sampling_edges, created) VALUES(?,?,?,?,?,?,?,?,?)");
    st.Bind(1, std::string_view(p.scene.name)).Bind(2, std::string_view(p.scene.robot));
    st.Bind(3, std::string_view(p.scene.hierarchy)).Bind(4, std::string_view(p.scene.primitives_json));
    st.Bind(5, p.scene.sampling.step).Bind(6, p.scene.sampling.rotations);
    st.Bind(7, p.scene.sampling.faces ? 1 : 0).Bind(8, p.scene.sampling.edges ? 1 : 0);
    st.Bind(9, p.scene.created > 0 ? p.scene.created : Now());
    if (st.Step() != SQLITE_DONE) return Fail(path_, ": import: ", st.Error());
    const std::int64_t sid = sqlite3_last_insert_rowid(db_);
    new_ids.push_back(sid);
    Stmt pn(db_, "INSERT INTO scene_primitives(scene_id, primitive_id, samples) VALUES(?,?,?)");
    for (const auto& pr : p.scene.catalog.primitives) {
      pn.Reset();
      pn.Bind(1, sid).Bind(2, pr.id).Bind(3, static_cast<std::int64_t>(pr.samples));
      if (pn.Step() != SQLITE_DONE) return Fail(path_, ": import: ", pn.Error());
    }
    Stmt nn(db_, "INSERT INTO scene_nodes(scene_id, ord, name, level) VALUES(?,?,?,?)");
    int ord = 0;
    for (const auto& n : p.scene.catalog.nodes) {
      nn.Reset();
      nn.Bind(1, sid).Bind(2, ord++).Bind(3, std::string_view(n.name)).Bind(4, LevelName(n.level));
      if (nn.Step() != SQLITE_DONE) return Fail(path_, ": import: ", nn.Error());
    }
    std::map<std::int64_t, std::int64_t> remap;
    Stmt an(db_, "INSERT INTO actions(scene_id, name, outcome, time, details) VALUES(?,?,?,?,?)");
    for (const auto& a : p.actions) {
      an.Reset();
      an.Bind(1, sid).Bind(2, std::string_view(a.name)).Bind(3, std::string_view(a.outcome));
      an.Bind(4, a.time > 0 ? a.time : Now()).Bind(5, std::string_view(a.details));
      if (an.Step() != SQLITE_DONE) return Fail(path_, ": import: ", an.Error());
      remap[a.id] = sqlite3_last_insert_rowid(db_);
    }
    Stmt on(db_,
            "INSERT INTO observations(scene_id, affordance, primitive_id, kind, source, time, eta, b0, d0, "
            "tx, ty, tz, qw, qx, qy, qz, t2x, t2y, t2z, q2w, q2x, q2y, q2z, sigma_pos, sigma_rot, "
            "region, region_cx, region_cy, region_cz, region_radius, region_hx, region_hy, region_hz, "
            "field, action, action_id) VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)");
    const double now = Now();
    for (auto& o : p.obs) {
      if (o.action_id) o.action_id = remap[o.action_id];
      on.Reset();
      BindObservation(on, sid, o, o.time > 0 ? o.time : now);
      if (on.Step() != SQLITE_DONE) return Fail(path_, ": import: ", on.Error());
    }
  }
  if (Status s = tx.Commit(); !s) return Fail(path_, ": import: ", s.message());
  return new_ids;
}

}  // namespace afford::memory
