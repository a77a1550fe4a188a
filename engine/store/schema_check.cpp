#include "store/schema_check.h"

#include <map>
#include <memory>

#include "store/sqlite_statement.h"

namespace fes::store {
namespace {

using detail::Statement;

struct Column {
  std::string name, type;
  std::int64_t not_null = 0, primary_key = 0;
};

using Tables = std::map<std::string, std::vector<Column>>;

Tables tablesOf(sqlite3* db) {
  Tables tables;
  Statement list(db,
                 "SELECT name FROM sqlite_schema WHERE type = 'table' AND name NOT LIKE "
                 "'sqlite_%' ORDER BY name");
  if (!list.prepared()) return tables;
  while (list.step() == SQLITE_ROW) tables[list.columnText(0)];
  for (auto& [name, columns] : tables) {
    Statement info(db, "SELECT name, type, \"notnull\", pk FROM pragma_table_info(?1)");
    if (!info.prepared()) continue;
    info.bind(1, name);
    while (info.step() == SQLITE_ROW) {
      columns.push_back(
          {info.columnText(0), info.columnText(1), info.columnInt64(2), info.columnInt64(3)});
    }
  }
  return tables;
}

std::string describe(const Column& c) {
  std::string text = c.name + " " + (c.type.empty() ? std::string("(no type)") : c.type);
  if (c.not_null != 0) text += " NOT NULL";
  if (c.primary_key != 0) text += " PRIMARY KEY";
  return text;
}

}  // namespace

std::string schemaMismatch(sqlite3* db, const std::vector<Migration>& migrations, int version) {
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(":memory:", &raw, SQLITE_OPEN_READWRITE, nullptr);
  const std::unique_ptr<sqlite3, int (*)(sqlite3*)> reference(raw, sqlite3_close_v2);
  if (rc != SQLITE_OK) return {};
  for (const Migration& m : migrations) {
    if (m.version > version) break;
    if (sqlite3_exec(raw, std::string(m.sql).c_str(), nullptr, nullptr, nullptr) != SQLITE_OK) {
      return {};
    }
  }
  const Tables expected = tablesOf(raw);
  const Tables found = tablesOf(db);
  const std::string of_version = "schema version " + std::to_string(version);
  for (const auto& [name, columns] : expected) {
    const auto it = found.find(name);
    if (it == found.end()) return "table " + name + " of " + of_version + " is missing";
    const std::vector<Column>& have = it->second;
    for (std::size_t i = 0; i < columns.size() || i < have.size(); ++i) {
      if (i >= have.size()) {
        return "table " + name + " lacks column " + describe(columns[i]) + " of " + of_version;
      }
      if (i >= columns.size()) {
        return "table " + name + " has column " + have[i].name + ", not in " + of_version;
      }
      const Column& want = columns[i];
      const Column& got = have[i];
      if (want.name != got.name || want.type != got.type || want.not_null != got.not_null ||
          want.primary_key != got.primary_key) {
        return "table " + name + ", column " + std::to_string(i + 1) + " is " + describe(got) +
               "; " + of_version + " has " + describe(want);
      }
    }
  }
  for (const auto& [name, columns] : found) {
    if (!expected.contains(name)) return "table " + name + " is not part of " + of_version;
  }
  return {};
}

}  // namespace fes::store
