// afford/memory/memory.h — the persistent observation memory (SPEC §8):
// an SQLite database holding scenes (their primitives JSON, robot and
// sampling parameters), the observation log with provenance, and the
// outcomes of the actions that produced observations.
//
// The log is the source of truth: fused belief fields are derived data,
// rebuilt from it (fusion::FusedScene::Rebuild on Observations()) and never
// stored. The database file format is documented in docs/MEMORY.md.
//
// Durability: journal_mode = WAL, synchronous = FULL — every call that
// returns success has committed its transaction and the WAL is fsync'ed, so
// an acknowledged observation survives the process being killed (and a power
// loss). Each Add*() is one transaction; AddObservations() and Import() are
// all-or-nothing.
//
// Validation happens before anything is written: an observation naming an
// unknown affordance or primitive, η outside [0, 1], a non-unit quaternion
// (| |q| − 1 | > 1e-3) … is rejected with a one-line error and the database
// is unchanged. Opening a file that is not an afford memory (a text file, an
// SQLite file with other tables, a newer schema) fails without touching it.
//
// Schema versions: table schema_version records every migration applied
// (version, applied_at). Open() applies the missing migrations of
// internal::Migrations() in order, each in its own transaction; a database
// newer than this program is rejected. v1 is the first release.
//
// Threads: a Memory is one SQLite connection; use one per thread (SQLite
// serialises writers; readers proceed concurrently under WAL).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "afford/core/result.h"
#include "afford/fusion/fusion.h"
#include "afford/io/primitives_json.h"
#include "afford/sampling/sampling.h"

struct sqlite3;

namespace afford::memory {

inline constexpr int kSchemaVersion = 1;
// PRAGMA application_id of afford memories ("AFFM").
inline constexpr std::int32_t kApplicationId = 0x4146464D;

// A scene: the primitives it was built from and how they are sampled and
// evaluated. The catalog (node names and levels, primitive ids and sample
// counts) is what observations are validated against; build it with
// fusion::FusedScene::Catalog() (cmd_memory.cc does).
struct SceneRecord {
  std::int64_t id = 0;          // assigned by AddScene
  std::string name;             // free text ("" allowed)
  std::string robot;            // robot name or robot file path (hierarchy::LoadEmbodiment)
  std::string hierarchy;        // hierarchy file path, "" = the shipped default
  std::string primitives_json;  // afford.primitives/1 text (SPEC §9)
  sampling::Options sampling;   // sampling parameters of every primitive
  fusion::SceneCatalog catalog;
  double created = 0;           // s since the Unix epoch (UTC); 0: now
};

// An executed action and its outcome; observations may refer to it.
struct ActionRecord {
  std::int64_t id = 0;       // assigned by AddAction
  std::int64_t scene_id = 0;
  std::string name;          // e.g. "validate-grasp", "push"
  std::string outcome;       // e.g. "success", "failure", "aborted"
  double time = 0;           // s since the Unix epoch (UTC); 0: now
  std::string details;       // free JSON text ("" none)
};

struct SceneSummary {
  std::int64_t id = 0;
  std::string name, robot;
  double created = 0;
  std::size_t primitives = 0, observations = 0, actions = 0;
};

class Memory {
 public:
  struct Options {
    bool create = true;          // create the file / schema if missing
    bool read_only = false;      // open read-only (no migration, no writes)
    int busy_timeout_ms = 5000;  // wait for other writers
    Status Validate() const;     // busy_timeout_ms ≥ 0; not (read_only and create)
  };

  // Opens (and, with create, initialises or migrates) the memory at `path`.
  // Errors (file untouched): "PATH: not an SQLite database", "PATH: not an
  // afford memory (SQLite file with other tables: ...)", "PATH: schema
  // version 3 is newer than this program's 1", "PATH: does not exist".
  static Result<Memory> Open(const std::string& path, const Options& options);
  static Result<Memory> Open(const std::string& path) { return Open(path, Options{}); }

  Memory(Memory&&) noexcept;
  Memory& operator=(Memory&&) noexcept;
  ~Memory();

  const std::string& path() const { return path_; }
  Result<int> SchemaVersion() const;

  // Scenes.
  Result<std::int64_t> AddScene(const SceneRecord& scene);
  Result<SceneRecord> Scene(std::int64_t id) const;  // "scene 7 does not exist"
  Result<std::vector<SceneSummary>> Scenes() const;

  // Actions.
  Result<std::int64_t> AddAction(const ActionRecord& action);
  Result<std::vector<ActionRecord>> Actions(std::int64_t scene_id) const;

  // Observations: validated against the scene's catalog (fusion::
  // CheckObservation) and its actions (action_id must exist in the scene),
  // then appended with a new id (o.id is ignored). time = 0 means now.
  Result<std::int64_t> AddObservation(std::int64_t scene_id, const fusion::Observation& o);
  // All or nothing: one transaction; the first invalid one fails the call
  // ("observations[3]: ...") and nothing is written.
  Result<std::vector<std::int64_t>> AddObservations(std::int64_t scene_id,
                                                    std::span<const fusion::Observation> obs);
  // The log of a scene in id order (= acknowledgement order).
  Result<std::vector<fusion::Observation>> Observations(std::int64_t scene_id) const;
  Result<fusion::Observation> GetObservation(std::int64_t id) const;
  Result<std::size_t> ObservationCount(std::int64_t scene_id) const;

  // The whole memory as JSON ("afford.memory/1", docs/MEMORY.md). Ids are
  // kept in the file; Import() gives scenes, actions and observations new
  // ids (remapping references) so imports never collide. All or nothing.
  Result<std::string> Export() const;
  Result<std::string> ExportScene(std::int64_t scene_id) const;
  // Returns the new scene ids.
  Result<std::vector<std::int64_t>> Import(std::string_view json_text, std::string_view source_name);

  // The raw connection (tests, maintenance). Owned by this object.
  sqlite3* handle() const { return db_; }

 private:
  Memory() = default;
  sqlite3* db_ = nullptr;
  std::string path_;
  bool read_only_ = false;
};

// JSON forms shared by export/import and `afford memory observe --file`.
// An observation object: {"affordance": "G-Prismatic", "primitive": 3,
//  "kind": "selective", "position": [x,y,z], "rotation": [w,x,y,z],
//  "outcome": "success" | "failure" | [b0, d0], "eta": 0.7, ...}; see
// docs/MEMORY.md for every field and its default.
Result<fusion::Observation> ObservationFromJson(std::string_view json_object_text,
                                                std::string_view where);
std::string ObservationToJson(const fusion::Observation& o);
// {"schema": "afford.observations/1", "observations": [...]}
Result<std::vector<fusion::Observation>> ParseObservationsFile(std::string_view json_text,
                                                               std::string_view source_name);

// ---------------------------------------------------------------------------
// Scenes <-> fused belief
// ---------------------------------------------------------------------------

// A scene record from a primitives JSON text (SPEC §9): parses it, loads the
// robot and the hierarchy (hierarchy_path "" = shipped default) to validate
// them, and fills the catalog (node levels, sample counts under `sampling`).
Result<SceneRecord> MakeSceneRecord(std::string_view primitives_json, std::string_view source_name,
                                    const std::string& robot, const std::string& hierarchy_path,
                                    const sampling::Options& sampling, std::string name = "");

// A scene loaded from the memory with its fused belief rebuilt from the log.
struct LoadedScene {
  SceneRecord record;
  io::PrimitiveScene primitives;
  fusion::FusedScene fused;
  std::vector<fusion::Observation> log;  // id order
  double read_ms = 0;     // reading scene and log from the database
  double fuse_ms = 0;     // sampling, evidence from the log, one evaluation per primitive
  std::vector<std::string> warnings;  // stored catalog vs today's (one line each)
};

// Loads scene `scene_id`, creates its FusedScene (options.evaluation.sampling
// is replaced by the scene's stored sampling parameters) and rebuilds the
// fused belief from the log, so that it equals the live incremental one.
// Errors: unknown scene, the stored primitives/robot/hierarchy no longer
// load, or an observation no longer fits (e.g. its node was removed from the
// hierarchy file, or an extensive field has the old sample count). A changed
// sample count or hierarchy alone is not an error — observations are poses
// and regions in the world frame and are re-spread onto today's sampling —
// but it is reported in `warnings`, e.g.
// "scene 3: primitive 2 has 1200 samples now, 1184 when stored (...)".
Result<LoadedScene> LoadScene(const Memory& memory, std::int64_t scene_id,
                              const fusion::FusedScene::Options& options = {});

}  // namespace afford::memory
