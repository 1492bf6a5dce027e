// migrations.h — schema versions of the observation memory (internal).
//
// Every release that changes the database layout appends a Migration; Open()
// applies those newer than the file's version, in order, each in its own
// transaction that also records the version in schema_version. A failing
// migration rolls back and leaves the file at its previous version.
#pragma once

#include <span>
#include <string_view>

#include "afford/core/result.h"

struct sqlite3;

namespace afford::memory::internal {

struct Migration {
  int version;                   // the version this migration produces (1, 2, ...)
  std::string_view description;  // one line, stored in schema_version
  std::string_view sql;          // statements, run with sqlite3_exec
};

// The migrations of this program; the last one's version is kSchemaVersion.
std::span<const Migration> Migrations();

// Version recorded in the file: the largest schema_version.version, 0 when
// the table does not exist (a new file).
Result<int> CurrentVersion(sqlite3* db);

// Applies the migrations with version > CurrentVersion(db). Errors: the
// file's version is newer than the last migration ("schema version 3 is
// newer than this program's 1"), or a migration failed (rolled back).
Status Migrate(sqlite3* db, std::span<const Migration> migrations, std::string_view where);

}  // namespace afford::memory::internal
