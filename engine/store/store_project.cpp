// Schema 2: the rider project's rows (identity, stage completions, rig snapshots, notes),
// pipeline runs read back, and Store::Transaction, which groups a stage's writes.
#include <sqlite3.h>

#include "store/sqlite_statement.h"
#include "store/store.h"

namespace fes::store {

using detail::Statement;

namespace {

std::string idText(const std::optional<RowId>& id) {
  return id ? std::to_string(*id) : std::string("none");
}

}  // namespace

// --- Store::Transaction ---

Result<Store::Transaction> Store::beginTransaction() {
  if (!sqlite3_get_autocommit(db_.get())) {
    return Error{path_ + ": begin transaction: one is already open on this connection"};
  }
  if (std::string error = detail::execute(db_.get(), "BEGIN IMMEDIATE"); !error.empty()) {
    return Error{path_ + ": begin transaction: " + error};
  }
  return Transaction(db_.get(), path_);
}

Result<Store::Transaction> Store::beginReadTransaction() const {
  if (!sqlite3_get_autocommit(db_.get())) {
    return Error{path_ + ": begin read transaction: one is already open on this connection"};
  }
  if (std::string error = detail::execute(db_.get(), "BEGIN DEFERRED"); !error.empty()) {
    return Error{path_ + ": begin read transaction: " + error};
  }
  // a deferred transaction takes its snapshot at the first read: take it now
  if (std::string error = detail::execute(db_.get(), "SELECT count(*) FROM sqlite_schema");
      !error.empty()) {
    sqlite3_exec(db_.get(), "ROLLBACK", nullptr, nullptr, nullptr);
    return Error{path_ + ": begin read transaction: " + error};
  }
  return Transaction(db_.get(), path_);
}

Store::Transaction::Transaction(Transaction&& other) noexcept
    : db_(other.db_), path_(std::move(other.path_)) {
  other.db_ = nullptr;
}

Store::Transaction::~Transaction() {
  if (db_ != nullptr && !sqlite3_get_autocommit(db_)) {
    sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
}

Result<bool> Store::Transaction::commit() {
  if (db_ == nullptr) return Error{path_ + ": commit: the transaction is not open"};
  sqlite3* db = db_;
  std::string error = detail::execute(db, "COMMIT");
  if (!error.empty()) {
    // leave nothing half-done: roll back what COMMIT did not store
    if (!sqlite3_get_autocommit(db)) sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
    db_ = nullptr;
    return Error{path_ + ": commit: " + error + "; nothing of the transaction was stored"};
  }
  db_ = nullptr;
  return true;
}

// --- pipeline runs ---

Result<StoredPipelineRun> Store::loadPipelineRun(RowId id) const {
  Statement select(db_.get(),
                   "SELECT created_at, label, seed, setup_id, settings_json, rider_id "
                   "FROM pipeline_runs WHERE id = ?1");
  if (!select.prepared()) return failure("load pipeline run");
  select.bind(1, id);
  const int rc = select.step();
  if (rc == SQLITE_DONE) return Error{path_ + ": no pipeline run with id " + std::to_string(id)};
  if (rc != SQLITE_ROW) return failure("load pipeline run " + std::to_string(id));
  StoredPipelineRun run;
  run.id = id;
  run.created_at = select.columnText(0);
  run.record.label = select.columnText(1);
  run.record.seed = select.columnOptionalInt64(2);
  run.record.setup_id = select.columnOptionalInt64(3);
  run.record.settings_json = select.columnText(4);
  run.record.rider_id = select.columnOptionalInt64(5);
  return run;
}

namespace {

Result<std::vector<RowId>> ids(sqlite3* db, Statement& select, const std::string& what,
                               const std::string& path) {
  std::vector<RowId> out;
  int rc = SQLITE_OK;
  while ((rc = select.step()) == SQLITE_ROW) out.push_back(select.columnInt64(0));
  if (rc != SQLITE_DONE) return Error{path + ": " + what + ": " + detail::lastError(db)};
  return out;
}

}  // namespace

Result<std::vector<RowId>> Store::pipelineRunIds() const {
  Statement select(db_.get(), "SELECT id FROM pipeline_runs ORDER BY id");
  if (!select.prepared()) return failure("list pipeline runs");
  return ids(db_.get(), select, "list pipeline runs", path_);
}

Result<std::vector<RowId>> Store::trainingRunIds(RowId pipeline_run_id, TrainingKind kind) const {
  Statement select(db_.get(),
                   "SELECT id FROM training_runs WHERE pipeline_run_id = ?1 AND kind = ?2 "
                   "ORDER BY id");
  if (!select.prepared()) return failure("list training runs");
  select.bind(1, pipeline_run_id);
  select.bind(2, toString(kind));
  return ids(db_.get(), select, "list training runs", path_);
}

// --- the project's identity ---

Result<RowId> Store::insertProjectInfo(const std::string& rider_name) {
  Statement insert(db_.get(), "INSERT INTO projects (rider_name) VALUES (?1)");
  if (!insert.prepared()) return failure("insert project");
  insert.bind(1, rider_name);
  if (insert.step() != SQLITE_DONE) return failure("insert project of \"" + rider_name + "\"");
  return sqlite3_last_insert_rowid(db_.get());
}

Result<std::optional<StoredProjectInfo>> Store::projectInfo() const {
  Statement select(db_.get(),
                   "SELECT id, created_at, rider_name FROM projects ORDER BY id LIMIT 1");
  if (!select.prepared()) return failure("load project");
  const int rc = select.step();
  if (rc == SQLITE_DONE) return std::optional<StoredProjectInfo>{};
  if (rc != SQLITE_ROW) return failure("load project");
  return std::optional<StoredProjectInfo>(
      StoredProjectInfo{select.columnInt64(0), select.columnText(1), select.columnText(2)});
}

// --- stage completions ---

Result<RowId> Store::insertStageCompletion(const StageCompletionRecord& c) {
  Statement insert(db_.get(),
                   "INSERT INTO stage_completions (pipeline_run_id, stage, session_ordinal, "
                   "wall_s, summary, output_id) VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  if (!insert.prepared()) return failure("insert stage completion");
  insert.bind(1, c.pipeline_run_id);
  insert.bind(2, c.stage);
  insert.bind(3, c.session_ordinal);
  insert.bind(4, c.wall_s);
  insert.bind(5, c.summary);
  insert.bind(6, c.output_id);
  if (insert.step() != SQLITE_DONE) {
    std::string what = "insert completion of stage " + c.stage;
    if (c.session_ordinal > 0) what.append(" ").append(std::to_string(c.session_ordinal));
    return failure(what + " of pipeline run " + std::to_string(c.pipeline_run_id));
  }
  return sqlite3_last_insert_rowid(db_.get());
}

Result<std::vector<StoredStageCompletion>> Store::stageCompletions(RowId pipeline_run_id) const {
  Statement select(db_.get(),
                   "SELECT id, created_at, stage, session_ordinal, wall_s, summary, output_id "
                   "FROM stage_completions WHERE pipeline_run_id = ?1 ORDER BY id");
  if (!select.prepared()) return failure("load stage completions");
  select.bind(1, pipeline_run_id);
  std::vector<StoredStageCompletion> rows;
  int rc = SQLITE_OK;
  while ((rc = select.step()) == SQLITE_ROW) {
    StoredStageCompletion row;
    row.id = select.columnInt64(0);
    row.created_at = select.columnText(1);
    row.record.pipeline_run_id = pipeline_run_id;
    row.record.stage = select.columnText(2);
    row.record.session_ordinal = select.columnInt(3);
    row.record.wall_s = select.columnDouble(4);
    row.record.summary = select.columnText(5);
    row.record.output_id = select.columnOptionalInt64(6);
    rows.push_back(std::move(row));
  }
  if (rc != SQLITE_DONE) return failure("load stage completions");
  return rows;
}

Result<std::string> Store::lastActivityAt() const {
  Statement select(db_.get(),
                   "SELECT max(t) FROM (SELECT max(created_at) AS t FROM pipeline_runs "
                   "UNION ALL SELECT max(created_at) FROM stage_completions "
                   "UNION ALL SELECT max(created_at) FROM notes)");
  if (!select.prepared()) return failure("read last activity");
  if (select.step() != SQLITE_ROW) return failure("read last activity");
  return select.isNull(0) ? std::string() : select.columnText(0);
}

// --- rig snapshots ---

Result<bool> Store::insertRigSnapshot(RowId session_id, const RigSnapshot& snapshot) {
  Statement insert(db_.get(),
                   "INSERT INTO rig_snapshots (session_id, rig, state) VALUES (?1, ?2, ?3)");
  if (!insert.prepared()) return failure("insert rig snapshot");
  insert.bind(1, session_id);
  insert.bind(2, snapshot.rig);
  insert.bind(3, snapshot.state);
  if (insert.step() != SQLITE_DONE) {
    return failure("insert rig snapshot of session " + std::to_string(session_id));
  }
  return true;
}

Result<std::optional<RigSnapshot>> Store::rigSnapshot(RowId session_id) const {
  Statement select(db_.get(), "SELECT rig, state FROM rig_snapshots WHERE session_id = ?1");
  if (!select.prepared()) return failure("load rig snapshot");
  select.bind(1, session_id);
  const int rc = select.step();
  if (rc == SQLITE_DONE) return std::optional<RigSnapshot>{};
  if (rc != SQLITE_ROW)
    return failure("load rig snapshot of session " + std::to_string(session_id));
  RigSnapshot snapshot;
  snapshot.rig = select.columnText(0);
  if (!select.isNull(1)) snapshot.state = select.columnText(1);
  return std::optional<RigSnapshot>(std::move(snapshot));
}

// --- notes ---

Result<RowId> Store::insertNote(const NoteRecord& note) {
  Statement insert(db_.get(),
                   "INSERT INTO notes (author, text, pattern_id, pipeline_run_id, session_id) "
                   "VALUES (?1, ?2, ?3, ?4, ?5)");
  if (!insert.prepared()) return failure("insert note");
  insert.bind(1, note.author);
  insert.bind(2, note.text);
  insert.bind(3, note.pattern_id);
  insert.bind(4, note.pipeline_run_id);
  insert.bind(5, note.session_id);
  if (insert.step() != SQLITE_DONE) {
    return failure("insert note by \"" + note.author + "\" (pattern " + idText(note.pattern_id) +
                   ", pipeline run " + idText(note.pipeline_run_id) + ")");
  }
  return sqlite3_last_insert_rowid(db_.get());
}

Result<std::vector<StoredNote>> Store::notes() const {
  Statement select(db_.get(),
                   "SELECT id, created_at, author, text, pattern_id, pipeline_run_id, session_id "
                   "FROM notes ORDER BY id");
  if (!select.prepared()) return failure("load notes");
  std::vector<StoredNote> rows;
  int rc = SQLITE_OK;
  while ((rc = select.step()) == SQLITE_ROW) {
    StoredNote row;
    row.id = select.columnInt64(0);
    row.created_at = select.columnText(1);
    row.record.author = select.columnText(2);
    row.record.text = select.columnText(3);
    row.record.pattern_id = select.columnOptionalInt64(4);
    row.record.pipeline_run_id = select.columnOptionalInt64(5);
    row.record.session_id = select.columnOptionalInt64(6);
    rows.push_back(std::move(row));
  }
  if (rc != SQLITE_DONE) return failure("load notes");
  return rows;
}

}  // namespace fes::store
