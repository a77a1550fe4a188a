#pragma once
// A rider project's database read as SQL, as a crash could have left it: the crash-campaign
// tests (tests/app/test_crash_campaign.cpp, tests/ui/test_wizard_crash_campaign.cpp) check
// after every kill that nothing is damaged, lost or stored twice. Framework-free (gtest and
// QtTest callers): problems come back as sentences, empty = none.
#include <sqlite3.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace fes::testing {

class ProjectSql {
 public:
  explicit ProjectSql(const std::filesystem::path& path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
      error_ = sqlite3_errmsg(db_);
      sqlite3_close(db_);
      db_ = nullptr;
    }
  }
  ~ProjectSql() { sqlite3_close(db_); }
  ProjectSql(const ProjectSql&) = delete;
  ProjectSql& operator=(const ProjectSql&) = delete;
  [[nodiscard]] bool ok() const { return db_ != nullptr; }
  [[nodiscard]] const std::string& error() const { return error_; }
  // every row's columns as text (an SQL error is kept in error())
  std::vector<std::vector<std::string>> rows(const std::string& sql) {
    std::vector<std::vector<std::string>> out;
    sqlite3_stmt* s = nullptr;
    if (db_ == nullptr || sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) {
      error_ = sql + ": " + (db_ ? sqlite3_errmsg(db_) : "not open");
      return out;
    }
    while (sqlite3_step(s) == SQLITE_ROW) {
      std::vector<std::string> row;
      for (int c = 0; c < sqlite3_column_count(s); ++c) {
        const unsigned char* text = sqlite3_column_text(s, c);
        row.emplace_back(text ? reinterpret_cast<const char*>(text) : "");
      }
      out.push_back(row);
    }
    sqlite3_finalize(s);
    return out;
  }
  std::string one(const std::string& sql) {
    const auto r = rows(sql);
    return r.empty() || r[0].empty() ? "" : r[0][0];
  }
  // session ordinal -> its transitions, for the adjustment sessions of `run`
  std::map<int, int> transitionsPerSession(long long run) {
    std::map<int, int> n;
    for (const auto& row :
         rows("SELECT s.ordinal, (SELECT count(*) FROM transitions t WHERE t.session_id = s.id) "
              "FROM sessions s WHERE s.pipeline_run_id = " +
              std::to_string(run) + " AND s.kind = 'adjustment'")) {
      n[std::stoi(row[0])] += std::stoi(row[1]);
    }
    return n;
  }

 private:
  sqlite3* db_ = nullptr;
  std::string error_;
};

// What a crash must never do to a project of one run: a damaged file, a second run, a
// session stored twice, a session without its completion row or the reverse, sessions not
// 1..n, a session's transition count other than the uninterrupted run's.
inline std::vector<std::string> projectProblems(const std::filesystem::path& db_path,
                                                const std::map<int, int>& reference_transitions) {
  std::vector<std::string> problems;
  ProjectSql db(db_path);
  if (!db.ok()) return {db_path.string() + ": " + db.error()};
  if (const auto check = db.one("PRAGMA integrity_check"); check != "ok") {
    problems.push_back("integrity_check: " + check);
  }
  if (!db.rows("PRAGMA foreign_key_check").empty()) problems.emplace_back("foreign_key_check");
  if (const auto runs = db.one("SELECT count(*) FROM pipeline_runs"); runs != "1") {
    problems.push_back(runs + " runs, not 1");
  }
  for (const auto& row :
       db.rows("SELECT ordinal FROM sessions WHERE pipeline_run_id = 1 AND kind = 'adjustment' "
               "GROUP BY ordinal HAVING count(*) > 1")) {
    problems.push_back("session " + row[0] + " stored twice");
  }
  const auto completed = db.rows(
      "SELECT session_ordinal FROM stage_completions WHERE pipeline_run_id = 1 AND stage = "
      "'session' ORDER BY session_ordinal");
  const std::map<int, int> stored = db.transitionsPerSession(1);
  if (stored.size() != completed.size()) {
    problems.push_back(std::to_string(stored.size()) + " sessions stored, " +
                       std::to_string(completed.size()) + " completed");
  }
  int k = 0;
  for (const auto& [ordinal, transitions] : stored) {
    if (ordinal != ++k) problems.push_back("session " + std::to_string(ordinal) + " not in 1..n");
    const auto ref = reference_transitions.find(ordinal);
    if (ref == reference_transitions.end() || ref->second != transitions) {
      problems.push_back(
          "session " + std::to_string(ordinal) + ": " + std::to_string(transitions) +
          " transitions, the uninterrupted run " +
          (ref == reference_transitions.end() ? "none" : std::to_string(ref->second)));
    }
  }
  return problems;
}

inline std::string joined(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += (text.empty() ? "" : "; ") + l;
  return text;
}

}  // namespace fes::testing
