// Opening the database: pragmas, identity checks and schema migrations.
#include "store/store.h"

#include <sqlite3.h>

#include <cstdio>

#include "store/schema_check.h"
#include "store/sqlite_statement.h"

namespace fes::store {

using detail::execute;
using detail::lastError;
using detail::Statement;

namespace {

constexpr int kOpenFlags = SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE;

std::string hex(std::int64_t value) {
  char text[32];
  std::snprintf(text, sizeof text, "0x%08llx", static_cast<unsigned long long>(value));
  return text;
}

// A single integer from `sql` (a pragma or a count); the SQLite error otherwise.
Result<std::int64_t> queryInteger(sqlite3* db, const std::string& sql) {
  Statement statement(db, sql);
  if (!statement.prepared()) return Error{statement.error()};
  if (statement.step() != SQLITE_ROW) return Error{statement.error()};
  return statement.columnInt64(0);
}

Result<std::string> queryText(sqlite3* db, const std::string& sql) {
  Statement statement(db, sql);
  if (!statement.prepared()) return Error{statement.error()};
  if (statement.step() != SQLITE_ROW) return Error{statement.error()};
  return statement.columnText(0);
}

std::string newerSchemaMessage(const std::string& path, std::int64_t file_version,
                               int code_version) {
  return path + ": database schema version " + std::to_string(file_version) +
         " is newer than this program's schema version " + std::to_string(code_version) +
         "; open it with a newer FES Cycle (the file was not changed)";
}

// Applies every migration above the file's version, in order, in one transaction: the
// file ends at `code_version` or unchanged.
std::string migrate(sqlite3* db, const std::string& path, const std::vector<Migration>& list,
                    int code_version) {
  detail::Transaction transaction(db);
  if (!transaction.beginError().empty()) {
    return path + ": cannot start the schema upgrade: " + transaction.beginError();
  }
  // re-read under the write lock: another process may have upgraded meanwhile
  const Result<std::int64_t> current = queryInteger(db, "PRAGMA user_version");
  if (!current) return path + ": cannot read the schema version: " + current.error();
  if (current.value() > code_version) {
    return newerSchemaMessage(path, current.value(), code_version);
  }
  for (const Migration& migration : list) {
    if (migration.version <= current.value()) continue;
    const std::string what = path + ": schema migration to version " +
                             std::to_string(migration.version) + " (" +
                             std::string(migration.description) + ") failed: ";
    if (std::string error = execute(db, std::string(migration.sql)); !error.empty()) {
      return what + error;
    }
    Statement record(db, "INSERT INTO schema_migrations (version, description) VALUES (?1, ?2)");
    if (!record.prepared()) return what + record.error();
    record.bind(1, migration.version);
    record.bind(2, std::string(migration.description));
    if (record.step() != SQLITE_DONE) return what + record.error();
  }
  if (std::string error = execute(db, "PRAGMA user_version = " + std::to_string(code_version));
      !error.empty()) {
    return path + ": cannot set the schema version: " + error;
  }
  if (std::string error = transaction.commit(); !error.empty()) {
    return path + ": cannot commit the schema upgrade: " + error;
  }
  return {};
}

}  // namespace

void Store::Close::operator()(sqlite3* db) const { sqlite3_close_v2(db); }

Store::Store(std::string path, std::unique_ptr<sqlite3, Close> db)
    : path_(std::move(path)), db_(std::move(db)) {}

Error Store::failure(const std::string& what) const {
  return Error{path_ + ": " + what + ": " + lastError(db_.get())};
}

Result<Store> Store::open(const std::string& path) { return open(path, migrations()); }

Result<Store> Store::open(const std::string& path, const std::vector<Migration>& list) {
  for (std::size_t i = 0; i < list.size(); ++i) {
    if (list[i].version != static_cast<int>(i) + 1) {
      return Error{path + ": schema migration " + std::to_string(i + 1) + " has version " +
                   std::to_string(list[i].version) + "; versions must run 1, 2, ... in order"};
    }
  }
  const int code_version = static_cast<int>(list.size());

  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, kOpenFlags, nullptr);
  std::unique_ptr<sqlite3, Close> db(raw);
  if (rc != SQLITE_OK) {
    return Error{path + ": cannot open the database: " +
                 (raw ? lastError(raw) : std::string(sqlite3_errstr(rc)))};
  }
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, kBusyTimeoutMs);

  // the first read of the file: a file that is not SQLite fails here, before any write
  const Result<std::int64_t> tables =
      queryInteger(raw, "SELECT count(*) FROM sqlite_schema WHERE type = 'table'");
  if (!tables) {
    if ((sqlite3_extended_errcode(raw) & 0xff) == SQLITE_NOTADB) {
      return Error{path + ": not an SQLite database (" + tables.error() + ")"};
    }
    return Error{path + ": cannot read the database: " + tables.error()};
  }
  const Result<std::int64_t> application_id = queryInteger(raw, "PRAGMA application_id");
  const Result<std::int64_t> file_version = queryInteger(raw, "PRAGMA user_version");
  if (!application_id || !file_version) {
    return Error{path + ": cannot read the database header: " + lastError(raw)};
  }
  if (tables.value() > 0 && application_id.value() != kApplicationId) {
    return Error{path + ": an SQLite database of another program (application_id " +
                 hex(application_id.value()) + ", " + std::to_string(tables.value()) +
                 (tables.value() == 1 ? " table" : " tables") +
                 "; FES Cycle databases have application_id " + hex(kApplicationId) +
                 "); refusing to change it"};
  }
  if (file_version.value() > code_version) {
    return Error{newerSchemaMessage(path, file_version.value(), code_version)};
  }
  // a damaged file (truncated, overwritten pages) is refused before anything is written
  if (tables.value() > 0) {
    const Result<std::string> check = queryText(raw, "PRAGMA quick_check(1)");
    if (!check) return Error{path + ": cannot read the database: " + check.error()};
    if (check.value() != "ok") {
      std::string found = check.value();  // SQLite's report has several lines: made one
      for (char& ch : found) ch = ch == '\n' ? ' ' : ch;
      return Error{path + ": the database is damaged (integrity check: " + found +
                   "); the file was not changed"};
    }
    if (file_version.value() >= 1) {
      const std::string mismatch =
          schemaMismatch(raw, list, static_cast<int>(file_version.value()));
      if (!mismatch.empty()) {
        return Error{path + ": not a FES Cycle database of its schema version (" + mismatch +
                     "); the file was not changed"};
      }
    }
  }

  // per-connection settings (foreign keys are off by default in SQLite)
  if (std::string error = execute(raw, "PRAGMA foreign_keys = ON"); !error.empty()) {
    return Error{path + ": cannot enable foreign keys: " + error};
  }
  const Result<std::string> journal = queryText(raw, "PRAGMA journal_mode = WAL");
  if (!journal) return Error{path + ": cannot switch to WAL: " + journal.error()};
  // an in-memory database reports "memory"; any file must be in WAL
  if (journal.value() != "wal" && journal.value() != "memory") {
    return Error{path + ": journal_mode is \"" + journal.value() +
                 "\" after requesting WAL (is the file on a network file system?)"};
  }
  // FULL: a committed session survives a power cut; one fsync per commit is cheap here
  if (std::string error = execute(raw, "PRAGMA synchronous = FULL"); !error.empty()) {
    return Error{path + ": cannot set synchronous = FULL: " + error};
  }

  if (file_version.value() < code_version) {
    if (std::string error = migrate(raw, path, list, code_version); !error.empty()) {
      return Error{error};
    }
  }
  return Store(path, std::move(db));
}

Result<int> Store::schemaVersion() const {
  const Result<std::int64_t> version = queryInteger(db_.get(), "PRAGMA user_version");
  if (!version) return failure("read schema version");
  return static_cast<int>(version.value());
}

Result<std::string> Store::journalMode() const {
  const Result<std::string> mode = queryText(db_.get(), "PRAGMA journal_mode");
  if (!mode) return failure("read journal mode");
  return mode.value();
}

Result<bool> Store::foreignKeysEnforced() const {
  const Result<std::int64_t> enabled = queryInteger(db_.get(), "PRAGMA foreign_keys");
  if (!enabled) return failure("read foreign_keys");
  return enabled.value() != 0;
}

Result<std::int64_t> Store::countRows(const std::string& table) const {
  bool known = false;
  std::string allowed;
  for (const std::string_view name : tableNames()) {
    known = known || name == table;
    allowed += (allowed.empty() ? "" : ", ") + std::string(name);
  }
  if (!known) {
    return Error{path_ + ": countRows: unknown table \"" + table + "\"; tables: " + allowed};
  }
  const Result<std::int64_t> count = queryInteger(db_.get(), "SELECT count(*) FROM " + table);
  if (!count) return failure("count rows of " + table);
  return count.value();
}

}  // namespace fes::store
