// The two in-place updates the store allows outside schema 3's revocations: a run's settings
// and its rider row, while no stage that used them has completed (checked by the caller,
// project::RiderProject::updateRunSettings). Nothing a completed stage wrote is ever changed.
#include <sqlite3.h>

#include "store/sqlite_statement.h"
#include "store/store.h"

namespace fes::store {

using detail::Statement;

Result<bool> Store::updatePipelineRunSettings(RowId id, std::optional<std::int64_t> seed,
                                              const std::string& settings_json) {
  Statement update(db_.get(),
                   "UPDATE pipeline_runs SET seed = ?2, settings_json = ?3 WHERE id = ?1");
  if (!update.prepared()) return failure("update pipeline run settings");
  update.bind(1, id);
  update.bind(2, seed);
  update.bind(3, settings_json);
  if (update.step() != SQLITE_DONE) {
    return failure("update pipeline run " + std::to_string(id) + " settings");
  }
  if (sqlite3_changes(db_.get()) != 1) {
    return Error{path_ + ": no pipeline run with id " + std::to_string(id)};
  }
  return true;
}

Result<bool> Store::updateRider(RowId id, const RiderRecord& rider) {
  Statement update(db_.get(),
                   "UPDATE riders SET name = ?2, virtual_seed = ?3, spec = ?4 WHERE id = ?1");
  if (!update.prepared()) return failure("update rider");
  update.bind(1, id);
  update.bind(2, rider.name);
  update.bind(3, rider.virtual_seed);
  update.bind(4, rider.spec);
  if (update.step() != SQLITE_DONE) return failure("update rider " + std::to_string(id));
  if (sqlite3_changes(db_.get()) != 1) {
    return Error{path_ + ": no rider with id " + std::to_string(id)};
  }
  return true;
}

}  // namespace fes::store
