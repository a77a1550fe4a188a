#pragma once
// The versioned schema of the project database (engine/store/SCHEMA.md). The schema
// version is PRAGMA user_version; migration N takes a database from version N-1 to N and
// is recorded in schema_migrations. Migrations are only ever appended, never edited.
#include <cstdint>
#include <string_view>
#include <vector>

namespace fes::store {

struct Migration {
  int version = 0;               // 1, 2, ... consecutive
  std::string_view description;  // stored in schema_migrations.description
  std::string_view sql;          // DDL/DML statements, run inside the upgrade transaction
};

// Every migration of this build, in order; the last one's version is kSchemaVersion.
const std::vector<Migration>& migrations();
inline constexpr int kSchemaVersion = 6;

// PRAGMA application_id of an FES Cycle database: "FESC" in ASCII. A database that
// carries another program's id is refused rather than altered.
inline constexpr std::int32_t kApplicationId = 0x46455343;

// The tables of the current schema (for countRows and checks), schema_migrations last.
const std::vector<std::string_view>& tableNames();

}  // namespace fes::store
