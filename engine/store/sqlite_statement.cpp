#include "store/sqlite_statement.h"

namespace fes::store::detail {

namespace {
// SQLite's message, its generic wording when that adds something, and the code
std::string describe(const char* message, int code) {
  std::string text = message;
  const std::string generic = sqlite3_errstr(code);
  if (generic != text)
    text += " (" + generic + ", code " + std::to_string(code) + ")";
  else
    text += " (code " + std::to_string(code) + ")";
  return text;
}
}  // namespace

std::string lastError(sqlite3* db) {
  return describe(sqlite3_errmsg(db), sqlite3_extended_errcode(db));
}

Statement::Statement(sqlite3* db, std::string_view sql) : db_(db) {
  if (sqlite3_prepare_v2(db, sql.data(), static_cast<int>(sql.size()), &statement_, nullptr) !=
      SQLITE_OK) {
    sqlite3_finalize(statement_);
    statement_ = nullptr;
  }
}

Statement::~Statement() { sqlite3_finalize(statement_); }

namespace {
void keepFirstError(int& kept, int rc) {
  if (kept == SQLITE_OK && rc != SQLITE_OK) kept = rc;
}
}  // namespace

// NaN binds as NULL in SQLite, so a NaN in a NOT NULL column fails that constraint.
void Statement::bind(int index, double value) {
  keepFirstError(bind_rc_, sqlite3_bind_double(statement_, index, value));
}
void Statement::bind(int index, std::int64_t value) {
  keepFirstError(bind_rc_, sqlite3_bind_int64(statement_, index, value));
}
void Statement::bind(int index, const std::string& text) {
  keepFirstError(bind_rc_, sqlite3_bind_text64(statement_, index, text.data(), text.size(),
                                               SQLITE_TRANSIENT, SQLITE_UTF8));
}
void Statement::bind(int index, const char* text) { bind(index, std::string(text)); }
void Statement::bindBlob(int index, const void* data, int bytes) {
  // a zero-length blob, not NULL, for an empty buffer
  keepFirstError(bind_rc_,
                 bytes == 0 ? sqlite3_bind_zeroblob(statement_, index, 0)
                            : sqlite3_bind_blob(statement_, index, data, bytes, SQLITE_TRANSIENT));
}
void Statement::bindNull(int index) {
  keepFirstError(bind_rc_, sqlite3_bind_null(statement_, index));
}

int Statement::step() {
  if (bind_rc_ != SQLITE_OK) return bind_rc_;
  return sqlite3_step(statement_);
}

void Statement::reset() {
  sqlite3_reset(statement_);
  bind_rc_ = SQLITE_OK;
}

bool Statement::isNull(int column) const {
  return sqlite3_column_type(statement_, column) == SQLITE_NULL;
}
double Statement::columnDouble(int column) const {
  return sqlite3_column_double(statement_, column);
}
std::int64_t Statement::columnInt64(int column) const {
  return sqlite3_column_int64(statement_, column);
}
int Statement::columnInt(int column) const { return sqlite3_column_int(statement_, column); }
std::string Statement::columnText(int column) const {
  const unsigned char* text = sqlite3_column_text(statement_, column);
  const int bytes = sqlite3_column_bytes(statement_, column);
  return text ? std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(bytes))
              : std::string();
}
std::optional<std::int64_t> Statement::columnOptionalInt64(int column) const {
  if (isNull(column)) return std::nullopt;
  return columnInt64(column);
}
std::optional<double> Statement::columnOptionalDouble(int column) const {
  if (isNull(column)) return std::nullopt;
  return columnDouble(column);
}
const void* Statement::columnBlob(int column) const {
  return sqlite3_column_blob(statement_, column);
}
int Statement::columnBytes(int column) const { return sqlite3_column_bytes(statement_, column); }

Transaction::Transaction(sqlite3* db) : db_(db) {
  // inside an open transaction (a caller's Store::Transaction): a savepoint, so this
  // write still rolls back alone on failure and commits with the outer transaction
  nested_ = !sqlite3_get_autocommit(db);
  begin_error_ = execute(db, nested_ ? "SAVEPOINT fes_nested" : "BEGIN IMMEDIATE");
  open_ = begin_error_.empty();
}

Transaction::~Transaction() {
  if (!open_) return;
  if (nested_) {
    sqlite3_exec(db_, "ROLLBACK TO fes_nested; RELEASE fes_nested", nullptr, nullptr, nullptr);
  } else {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
}

std::string Transaction::commit() {
  std::string error = execute(db_, nested_ ? "RELEASE fes_nested" : "COMMIT");
  if (error.empty()) {
    open_ = false;
  } else if (sqlite3_get_autocommit(db_)) {
    open_ = false;  // SQLite already rolled back
  }
  return error;
}

std::string execute(sqlite3* db, const std::string& sql) {
  char* message = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message) == SQLITE_OK) return {};
  if (message == nullptr) return lastError(db);
  std::string error = describe(message, sqlite3_extended_errcode(db));
  sqlite3_free(message);
  return error;
}

}  // namespace fes::store::detail
