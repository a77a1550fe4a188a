// Schema 3: the therapist's workspace — pattern approvals (kept, revocable) and the
// therapist's edits with their stimulation settings.
#include <sqlite3.h>

#include "store/sqlite_statement.h"
#include "store/store.h"

namespace fes::store {

using detail::Statement;

Result<std::vector<RowId>> Store::patternIds() const {
  Statement select(db_.get(), "SELECT id FROM patterns ORDER BY id");
  if (!select.prepared()) return failure("list patterns");
  std::vector<RowId> ids;
  int rc = SQLITE_OK;
  while ((rc = select.step()) == SQLITE_ROW) ids.push_back(select.columnInt64(0));
  if (rc != SQLITE_DONE) return failure("list patterns");
  return ids;
}

Result<std::string> Store::patternJson(RowId pattern_id) const {
  Statement select(db_.get(), "SELECT pattern_json FROM patterns WHERE id = ?1");
  if (!select.prepared()) return failure("read pattern_json");
  select.bind(1, pattern_id);
  const int rc = select.step();
  if (rc == SQLITE_DONE) {
    return Error{path_ + ": no pattern with id " + std::to_string(pattern_id)};
  }
  if (rc != SQLITE_ROW)
    return failure("read pattern_json of pattern " + std::to_string(pattern_id));
  return select.columnText(0);
}

Result<RowId> Store::insertApproval(const ApprovalRecord& approval) {
  Statement insert(db_.get(),
                   "INSERT INTO pattern_approvals (pattern_id, therapist, note, checksum, "
                   "approved_at) VALUES (?1, ?2, ?3, ?4, "
                   "coalesce(?5, strftime('%Y-%m-%dT%H:%M:%fZ', 'now')))");
  if (!insert.prepared()) return failure("insert approval");
  insert.bind(1, approval.pattern_id);
  insert.bind(2, approval.therapist);
  insert.bind(3, approval.note);
  insert.bind(4, approval.checksum);
  if (approval.approved_at.empty()) {
    insert.bindNull(5);
  } else {
    insert.bind(5, approval.approved_at);
  }
  if (insert.step() != SQLITE_DONE) {
    return failure("insert approval of pattern " + std::to_string(approval.pattern_id) + " by \"" +
                   approval.therapist + "\" (is another approval still active?)");
  }
  return sqlite3_last_insert_rowid(db_.get());
}

Result<bool> Store::revokeApproval(RowId approval_id, const std::string& revoked_by,
                                   const std::string& note) {
  Statement update(db_.get(),
                   "UPDATE pattern_approvals SET revoked_at = strftime('%Y-%m-%dT%H:%M:%fZ', "
                   "'now'), revoked_by = ?2, revoke_note = ?3 WHERE id = ?1 AND revoked_at IS "
                   "NULL");
  if (!update.prepared()) return failure("revoke approval");
  update.bind(1, approval_id);
  update.bind(2, revoked_by);
  update.bind(3, note);
  if (update.step() != SQLITE_DONE) {
    return failure("revoke approval " + std::to_string(approval_id));
  }
  if (sqlite3_changes(db_.get()) != 1) {
    return Error{path_ + ": approval " + std::to_string(approval_id) +
                 " does not exist or is revoked already"};
  }
  return true;
}

namespace {

StoredApproval approvalRow(const Statement& select) {
  StoredApproval row;
  row.id = select.columnInt64(0);
  row.created_at = select.columnText(1);
  row.record.pattern_id = select.columnInt64(2);
  row.record.therapist = select.columnText(3);
  row.record.approved_at = select.columnText(4);
  row.record.note = select.columnText(5);
  row.record.checksum = select.columnText(6);
  if (!select.isNull(7)) row.revoked_at = select.columnText(7);
  if (!select.isNull(8)) row.revoked_by = select.columnText(8);
  row.revoke_note = select.columnText(9);
  return row;
}

constexpr const char* kApprovalColumns =
    "SELECT id, created_at, pattern_id, therapist, approved_at, note, checksum, revoked_at, "
    "revoked_by, revoke_note FROM pattern_approvals ";

}  // namespace

Result<std::vector<StoredApproval>> Store::approvals() const {
  Statement select(db_.get(), std::string(kApprovalColumns) + "ORDER BY id");
  if (!select.prepared()) return failure("load approvals");
  std::vector<StoredApproval> rows;
  int rc = SQLITE_OK;
  while ((rc = select.step()) == SQLITE_ROW) rows.push_back(approvalRow(select));
  if (rc != SQLITE_DONE) return failure("load approvals");
  return rows;
}

Result<std::optional<StoredApproval>> Store::activeApproval() const {
  Statement select(db_.get(),
                   std::string(kApprovalColumns) + "WHERE revoked_at IS NULL ORDER BY id DESC");
  if (!select.prepared()) return failure("load the active approval");
  const int rc = select.step();
  if (rc == SQLITE_DONE) return std::optional<StoredApproval>{};
  if (rc != SQLITE_ROW) return failure("load the active approval");
  return std::optional<StoredApproval>(approvalRow(select));
}

Result<bool> Store::insertPatternEdit(const PatternEditRecord& edit) {
  Statement insert(db_.get(),
                   "INSERT INTO pattern_edits (pattern_id, therapist, stimulation_json) "
                   "VALUES (?1, ?2, ?3)");
  if (!insert.prepared()) return failure("insert pattern edit");
  insert.bind(1, edit.pattern_id);
  insert.bind(2, edit.therapist);
  insert.bind(3, edit.stimulation_json);
  if (insert.step() != SQLITE_DONE) {
    return failure("insert the edit of pattern " + std::to_string(edit.pattern_id));
  }
  return true;
}

Result<std::optional<PatternEditRecord>> Store::patternEdit(RowId pattern_id) const {
  Statement select(db_.get(),
                   "SELECT therapist, stimulation_json FROM pattern_edits WHERE pattern_id = ?1");
  if (!select.prepared()) return failure("load pattern edit");
  select.bind(1, pattern_id);
  const int rc = select.step();
  if (rc == SQLITE_DONE) return std::optional<PatternEditRecord>{};
  if (rc != SQLITE_ROW) return failure("load the edit of pattern " + std::to_string(pattern_id));
  PatternEditRecord edit;
  edit.pattern_id = pattern_id;
  edit.therapist = select.columnText(0);
  edit.stimulation_json = select.columnText(1);
  return std::optional<PatternEditRecord>(edit);
}

}  // namespace fes::store
