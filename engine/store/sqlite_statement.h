#pragma once
// Internal to engine/store: RAII over sqlite3_stmt and over a transaction, so every
// early return finalises its statement and rolls back an unfinished write.
#include <sqlite3.h>

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace fes::store::detail {

// "<message> (<result code name>)" for the connection's last error.
std::string lastError(sqlite3* db);

class Statement {
 public:
  Statement(sqlite3* db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // false when preparing failed; error() says why
  [[nodiscard]] bool prepared() const { return statement_ != nullptr; }
  [[nodiscard]] std::string error() const { return lastError(db_); }

  // Parameters count from 1. A failed bind is kept and returned by the next step().
  void bind(int index, double value);
  void bind(int index, std::int64_t value);
  void bind(int index, int value) { bind(index, static_cast<std::int64_t>(value)); }
  void bind(int index, bool value) { bind(index, static_cast<std::int64_t>(value ? 1 : 0)); }
  void bind(int index, const std::string& text);
  void bind(int index, const char* text);
  void bindBlob(int index, const void* data, int bytes);
  void bindNull(int index);
  template <class T>
  void bind(int index, const std::optional<T>& value) {
    if (value) {
      bind(index, *value);
    } else {
      bindNull(index);
    }
  }

  // SQLITE_ROW, SQLITE_DONE or an error code.
  int step();
  // Makes the statement ready to run again with new parameters.
  void reset();

  [[nodiscard]] bool isNull(int column) const;
  [[nodiscard]] double columnDouble(int column) const;
  [[nodiscard]] std::int64_t columnInt64(int column) const;
  [[nodiscard]] int columnInt(int column) const;
  [[nodiscard]] std::string columnText(int column) const;
  [[nodiscard]] std::optional<std::int64_t> columnOptionalInt64(int column) const;
  [[nodiscard]] std::optional<double> columnOptionalDouble(int column) const;
  // pointer valid until the next step/reset; bytes via columnBytes
  [[nodiscard]] const void* columnBlob(int column) const;
  [[nodiscard]] int columnBytes(int column) const;

 private:
  sqlite3* db_;
  sqlite3_stmt* statement_ = nullptr;
  int bind_rc_ = SQLITE_OK;
};

// BEGIN IMMEDIATE on construction (takes the write lock up front, so a busy database
// waits in busy_timeout instead of failing half-way); ROLLBACK on destruction unless
// commit() succeeded. Inside an already open transaction (Store::Transaction) it is a
// SAVEPOINT instead: commit() releases it into the outer transaction, destruction rolls
// back to it, so a failed multi-row write still leaves nothing of itself.
class Transaction {
 public:
  explicit Transaction(sqlite3* db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  // empty when the transaction began; else the reason
  [[nodiscard]] const std::string& beginError() const { return begin_error_; }
  // empty on success; else the reason (and the transaction is rolled back)
  std::string commit();

 private:
  sqlite3* db_;
  bool open_ = false;
  bool nested_ = false;
  std::string begin_error_;
};

// Runs statements that return no rows; empty on success, else the reason.
std::string execute(sqlite3* db, const std::string& sql);

}  // namespace fes::store::detail
