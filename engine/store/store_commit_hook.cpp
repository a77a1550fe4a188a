#include <sqlite3.h>

#include "store/store.h"

namespace fes::store {

void Store::setCommitHook(const std::function<void()>* hook) {
  if (hook == nullptr) {
    sqlite3_commit_hook(db_.get(), nullptr, nullptr);
    return;
  }
  sqlite3_commit_hook(
      db_.get(),
      [](void* arg) -> int {
        (*static_cast<const std::function<void()>*>(arg))();
        return 0;  // 0: the commit goes on
      },
      const_cast<std::function<void()>*>(hook));  // NOLINT: SQLite's void* argument
}

}  // namespace fes::store
