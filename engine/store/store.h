#pragma once
// The project database: one SQLite file (WAL) holding setups, models, riders, pipeline
// runs, patterns, training runs, sessions with their samples and transitions, and
// evaluations. Schema and versioning rule: engine/store/SCHEMA.md.
//
// Every write is one transaction: a multi-row write (a session with its samples, a batch
// of transitions) is stored completely or not at all. A Store::Transaction groups several
// writes into one (a stage's outputs): they are stored together or not at all. Errors are values
// naming the file, the operation and SQLite's message. A Store is one connection: use it from one
// thread at a time; other threads and processes open their own (WAL lets readers run alongside the
// writer, busy_timeout makes writers wait for each other).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "setup/setup.h"
#include "store/records.h"
#include "store/schema.h"

struct sqlite3;

namespace fes::store {

inline constexpr int kBusyTimeoutMs = 5000;

class Store {
 public:
  // Creates the file or opens it, switches to WAL, enforces foreign keys and upgrades the
  // schema to kSchemaVersion (all pending migrations in one transaction). Refuses a file
  // that is not an SQLite database, belongs to another program, or has a newer schema.
  [[nodiscard]] static Result<Store> open(const std::string& path);
  // The same with an explicit migration list (versions 1..n consecutive); for tests and
  // tools that check upgrades.
  [[nodiscard]] static Result<Store> open(const std::string& path,
                                          const std::vector<Migration>& migrations);

  Store(Store&&) noexcept = default;
  Store& operator=(Store&&) noexcept = default;
  ~Store() = default;

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] Result<int> schemaVersion() const;         // PRAGMA user_version
  [[nodiscard]] Result<std::string> journalMode() const;   // "wal" for a file
  [[nodiscard]] Result<bool> foreignKeysEnforced() const;  // PRAGMA foreign_keys
  // rows of one of tableNames(); any other name is an error
  [[nodiscard]] Result<std::int64_t> countRows(const std::string& table) const;

  [[nodiscard]] Result<RowId> insertSetup(const Setup& setup);
  [[nodiscard]] Result<Setup> loadSetup(RowId id) const;
  [[nodiscard]] Result<RowId> insertModel(const ModelRecord& model);
  [[nodiscard]] Result<RowId> insertRider(const RiderRecord& rider);
  [[nodiscard]] Result<RowId> insertPipelineRun(const PipelineRunRecord& run);
  [[nodiscard]] Result<StoredPipelineRun> loadPipelineRun(RowId id) const;
  [[nodiscard]] Result<std::vector<RowId>> pipelineRunIds() const;  // in id order
  // A run's settings changed before the stages that use them ran
  // (project::RiderProject::updateRunSettings checks which may): its seed column and
  // settings_json. Errors: no such run, or SQLite's.
  [[nodiscard]] Result<bool> updatePipelineRunSettings(RowId id, std::optional<std::int64_t> seed,
                                                       const std::string& settings_json);
  // The rider row of a run whose rig changed before its first session (name, seed, spec).
  [[nodiscard]] Result<bool> updateRider(RowId id, const RiderRecord& rider);

  // The pattern must pass validatePattern; stored as its "fescycle.pattern/1" JSON.
  [[nodiscard]] Result<RowId> insertPattern(const PatternRecord& pattern);
  [[nodiscard]] Result<StoredPattern> loadPattern(RowId id) const;

  [[nodiscard]] Result<RowId> insertTrainingRun(const TrainingRunRecord& run);
  [[nodiscard]] Result<TrainingRunRecord> loadTrainingRun(RowId id) const;
  // ids of one pipeline run's training runs of this kind, in id order
  [[nodiscard]] Result<std::vector<RowId>> trainingRunIds(RowId pipeline_run_id,
                                                          TrainingKind kind) const;

  // The session row and all of recording.samples (index = position), in one transaction.
  // recording.pattern is not stored again: record.pattern_id names it.
  [[nodiscard]] Result<RowId> insertSession(const SessionRecord& record,
                                            const session::Recording& recording);
  [[nodiscard]] Result<StoredSession> loadSession(RowId id) const;
  [[nodiscard]] Result<std::vector<session::RecordingSample>> sessionSamples(RowId id) const;
  // ids of the sessions of one pipeline run (or all), in id order
  [[nodiscard]] Result<std::vector<RowId>> sessionIds(
      std::optional<RowId> pipeline_run_id = std::nullopt) const;

  // A session's transitions in CyclingEnv order (step k: right leg at 2k, left at 2k+1;
  // session::toTransitions gives this order), in one transaction; returns the row count.
  // state_dim in 1..kMaxStateDim, action_dim in 1..kMaxMuscles; only those entries are
  // stored (float32, bit-exact). Cycling has no terminal state, so done = 0 unless
  // last_step_terminal marks the final step's two rows.
  [[nodiscard]] Result<int> insertTransitions(RowId session_id,
                                              const std::vector<rl::LegTransition>& transitions,
                                              int state_dim, int action_dim,
                                              bool last_step_terminal = false);
  // one session's transitions (or all sessions'), ordered by session, step, right first
  [[nodiscard]] Result<std::vector<StoredTransition>> transitions(
      std::optional<RowId> session_id = std::nullopt) const;

  [[nodiscard]] Result<RowId> insertEvaluation(const EvaluationRecord& evaluation);
  // one pipeline run's evaluations (or all), in id order
  [[nodiscard]] Result<std::vector<StoredEvaluation>> evaluations(
      std::optional<RowId> pipeline_run_id = std::nullopt) const;

  // --- schema 2: the rider project (store_project.cpp) ---
  // The identity row; nothing when the file has none (a database written before schema 2
  // or by the store alone).
  [[nodiscard]] Result<RowId> insertProjectInfo(const std::string& rider_name);
  [[nodiscard]] Result<std::optional<StoredProjectInfo>> projectInfo() const;
  // One per stage, session ordinal and run: a second completion of the same is refused.
  [[nodiscard]] Result<RowId> insertStageCompletion(const StageCompletionRecord& completion);
  [[nodiscard]] Result<std::vector<StoredStageCompletion>> stageCompletions(
      RowId pipeline_run_id) const;  // in id order
  // The newest created_at of any run, stage completion or note; empty when none.
  [[nodiscard]] Result<std::string> lastActivityAt() const;
  // The rig after a session (SessionRig::describe, saveState), to resume from.
  [[nodiscard]] Result<bool> insertRigSnapshot(RowId session_id, const RigSnapshot& snapshot);
  [[nodiscard]] Result<std::optional<RigSnapshot>> rigSnapshot(RowId session_id) const;
  [[nodiscard]] Result<RowId> insertNote(const NoteRecord& note);
  [[nodiscard]] Result<std::vector<StoredNote>> notes() const;  // in id order

  // --- schema 3: the therapist's workspace (store_approval.cpp) ---
  // Every pattern id, in id order.
  [[nodiscard]] Result<std::vector<RowId>> patternIds() const;
  // The pattern_json exactly as stored (the approval checksum is taken over these bytes).
  [[nodiscard]] Result<std::string> patternJson(RowId pattern_id) const;
  // A new approval; refused while another approval is active (revoke it first, in the same
  // transaction to replace it).
  [[nodiscard]] Result<RowId> insertApproval(const ApprovalRecord& approval);
  // Revokes an active approval (the row stays); refused when it is revoked already.
  [[nodiscard]] Result<bool> revokeApproval(RowId approval_id, const std::string& revoked_by,
                                            const std::string& note);
  [[nodiscard]] Result<std::vector<StoredApproval>> approvals() const;  // in id order
  [[nodiscard]] Result<std::optional<StoredApproval>> activeApproval() const;
  [[nodiscard]] Result<bool> insertPatternEdit(const PatternEditRecord& edit);
  [[nodiscard]] Result<std::optional<PatternEditRecord>> patternEdit(RowId pattern_id) const;

  // Several writes as one transaction (BEGIN IMMEDIATE): commit() stores all of them;
  // destroying it uncommitted rolls every one of them back. One at a time per Store; the
  // typed writes inside it keep their own all-or-nothing as savepoints.
  class Transaction {
   public:
    Transaction(Transaction&& other) noexcept;
    Transaction& operator=(Transaction&&) = delete;
    Transaction(const Transaction&) = delete;
    ~Transaction();
    [[nodiscard]] Result<bool> commit();

   private:
    friend class Store;
    Transaction(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
    sqlite3* db_ = nullptr;  // null once committed, rolled back or moved from
    std::string path_;
  };
  // Errors: a transaction already open on this connection, or SQLite's (busy, I/O).
  [[nodiscard]] Result<Transaction> beginTransaction();
  // A read transaction: every read on this connection until the transaction ends (it is
  // destroyed; commit() ends it too) sees one snapshot of the file, however another
  // connection writes meanwhile; in WAL mode it never blocks that writer. What a reader
  // that combines several queries (the therapist's workspace) reads through.
  [[nodiscard]] Result<Transaction> beginReadTransaction() const;

  // A TEST HOOK (project/test_kill_hook.h): `hook` is called inside every commit of a write
  // on this connection, before SQLite makes it durable (sqlite3_commit_hook), so a test can
  // kill the process in the middle of a commit. Not owned: it must outlive its use; null
  // removes it.
  void setCommitHook(const std::function<void()>* hook);

 private:
  struct Close {
    void operator()(sqlite3* db) const;
  };
  Store(std::string path, std::unique_ptr<sqlite3, Close> db);
  [[nodiscard]] Error failure(const std::string& what) const;  // "<path>: <what>: <sqlite>"

  std::string path_;
  std::unique_ptr<sqlite3, Close> db_;
};

}  // namespace fes::store
