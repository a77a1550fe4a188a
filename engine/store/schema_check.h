#pragma once
// Does a database file hold the tables its schema version says? Store::open compares the
// file with the schema its migrations 1..version build (in memory) before writing
// anything, so a file with a table of other columns or types (edited by hand, another
// program's file with our id) is refused instead of being read as zeros or altered.
#include <sqlite3.h>

#include <string>
#include <vector>

#include "store/schema.h"

namespace fes::store {

// The first difference between the tables of `db` and those `migrations` 1..`version`
// create: a missing or extra table, a column of another name, type, NOT NULL or primary
// key. "" when they match (or the reference cannot be built: then nothing is claimed).
std::string schemaMismatch(sqlite3* db, const std::vector<Migration>& migrations, int version);

}  // namespace fes::store
