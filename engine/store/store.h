#pragma once
// The project database: one SQLite file (WAL) holding setups, models, riders, pipeline
// runs, patterns, training runs, sessions with their samples and transitions, and
// evaluations. Schema and versioning rule: engine/store/SCHEMA.md.
//
// Every write is one transaction: a multi-row write (a session with its samples, a batch
// of transitions) is stored completely or not at all. Errors are values naming the file,
// the operation and SQLite's message. A Store is one connection: use it from one thread
// at a time; other threads and processes open their own (WAL lets readers run alongside
// the writer, busy_timeout makes writers wait for each other).
#include <cstdint>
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

  // The pattern must pass validatePattern; stored as its "fescycle.pattern/1" JSON.
  [[nodiscard]] Result<RowId> insertPattern(const PatternRecord& pattern);
  [[nodiscard]] Result<StoredPattern> loadPattern(RowId id) const;

  [[nodiscard]] Result<RowId> insertTrainingRun(const TrainingRunRecord& run);
  [[nodiscard]] Result<TrainingRunRecord> loadTrainingRun(RowId id) const;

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
