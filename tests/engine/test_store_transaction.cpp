// Store::Transaction (schema 2's stages commit through it): several writes stored together
// or not at all; a failure midway, or a transaction dropped uncommitted, leaves nothing;
// and a schema-1 file upgrades to schema 2 with its rows intact.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "../support/shipped_resources.h"
#include "store/store.h"

namespace {

namespace fs = std::filesystem;
using fes::store::RowId;
using fes::store::Store;

std::string freshPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("fes_store_tx_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path path = dir / name;
  fs::remove(path);
  return path.string();
}

Store openOrFail(const std::string& path) {
  auto store = Store::open(path);
  EXPECT_TRUE(store) << store.error();
  return std::move(store).value();
}

fes::session::Recording tenSamples() {
  fes::session::Recording r;
  r.session = "session 1: as learned";
  for (int i = 0; i < 10; ++i) {
    fes::session::RecordingSample s;
    s.time_s = 0.025 * i;
    s.crank_angle_deg = 10.0 * i;
    s.cadence_rpm = 30.0;
    r.samples.push_back(s);
  }
  return r;
}

// A setup, a rider, a run, a pattern and a session with its samples, in `store`.
struct Rows {
  RowId run = 0, pattern = 0, rider = 0;
};
fes::Result<Rows> writeRun(Store& store, const fes::session::Recording& recording) {
  Rows rows;
  auto setup = store.insertSetup(fes::testing::shippedDefaultSetup());
  if (!setup) return fes::Error{setup.error()};
  auto rider = store.insertRider({"Ann", std::nullopt, "typical"});
  if (!rider) return fes::Error{rider.error()};
  rows.rider = rider.value();
  auto run = store.insertPipelineRun({"test", 1, setup.value(), "{}", rider.value()});
  if (!run) return fes::Error{run.error()};
  rows.run = run.value();
  auto pattern = store.insertPattern(
      {fes::testing::shippedDefaultPattern(), fes::store::PatternOrigin::model_based, {}});
  if (!pattern) return fes::Error{pattern.error()};
  rows.pattern = pattern.value();
  fes::store::SessionRecord session;
  session.pipeline_run_id = rows.run;
  session.pattern_id = rows.pattern;
  session.rider_id = rows.rider;
  auto id = store.insertSession(session, recording);
  if (!id) return fes::Error{id.error()};
  return rows;
}

std::int64_t rowsIn(const Store& store) {
  std::int64_t n = 0;
  for (const char* table :
       {"setups", "riders", "pipeline_runs", "patterns", "sessions", "session_samples"}) {
    n += store.countRows(table).value();
  }
  return n;
}

TEST(StoreTransaction, CommitStoresEveryWriteTogether) {
  Store store = openOrFail(freshPath("commit.db"));
  {
    auto begun = store.beginTransaction();
    ASSERT_TRUE(begun) << begun.error();
    Store::Transaction transaction = std::move(begun).value();
    ASSERT_TRUE(writeRun(store, tenSamples()));
    // a second connection sees nothing until the commit
    Store reader = openOrFail(store.path());
    EXPECT_EQ(rowsIn(reader), 0);
    ASSERT_TRUE(transaction.commit());
    EXPECT_EQ(rowsIn(reader), 1 + 1 + 1 + 1 + 1 + 10);
  }
  EXPECT_EQ(store.countRows("session_samples").value(), 10);
}

TEST(StoreTransaction, AFailureMidwayLeavesNothing) {
  Store store = openOrFail(freshPath("failure.db"));
  fes::session::Recording bad = tenSamples();
  bad.samples[7].crank_angle_deg = 400.0;  // outside [0, 360): the 8th sample fails its CHECK
  {
    auto begun = store.beginTransaction();
    ASSERT_TRUE(begun) << begun.error();
    Store::Transaction transaction = std::move(begun).value();
    const auto written = writeRun(store, bad);
    ASSERT_FALSE(written);
    EXPECT_NE(written.error().find("sample"), std::string::npos) << written.error();
    // the session's own savepoint rolled back its samples; the rows before it are still
    // pending in the transaction, which is now dropped without a commit
  }
  EXPECT_EQ(rowsIn(store), 0);
  // the connection is usable again, and a fresh write commits on its own
  ASSERT_TRUE(writeRun(store, tenSamples()));
  EXPECT_EQ(store.countRows("session_samples").value(), 10);
}

TEST(StoreTransaction, OneAtATimePerConnection) {
  Store store = openOrFail(freshPath("nested.db"));
  auto first = store.beginTransaction();
  ASSERT_TRUE(first) << first.error();
  const auto second = store.beginTransaction();
  ASSERT_FALSE(second);
  EXPECT_NE(second.error().find("already open"), std::string::npos) << second.error();
}

// A read transaction sees one snapshot while another connection commits, without
// blocking it; the reader sees the new rows once its transaction ends.
TEST(StoreTransaction, AReadTransactionSeesOneSnapshot) {
  const std::string path = freshPath("read.db");
  Store writer = openOrFail(path);
  Store reader = openOrFail(path);
  ASSERT_TRUE(writeRun(writer, tenSamples()));
  const auto before = reader.countRows("session_samples");
  ASSERT_TRUE(before) << before.error();
  {
    auto read = reader.beginReadTransaction();
    ASSERT_TRUE(read) << read.error();
    ASSERT_TRUE(writeRun(writer, tenSamples()));  // commits while the reader reads
    EXPECT_EQ(reader.countRows("session_samples").value(), before.value());
    EXPECT_FALSE(reader.beginReadTransaction());  // one at a time per connection
  }
  EXPECT_EQ(reader.countRows("session_samples").value(), 2 * before.value());
}

TEST(StoreTransaction, ASchemaOneFileUpgradesWithItsRows) {
  const std::string path = freshPath("v1.db");
  {
    const std::vector<fes::store::Migration> v1 = {fes::store::migrations().front()};
    auto old = Store::open(path, v1);
    ASSERT_TRUE(old) << old.error();
    Store store = std::move(old).value();
    // a version-1 pipeline_runs row (no rider_id column yet)
    ASSERT_TRUE(store.insertSetup(fes::testing::shippedDefaultSetup()));
  }
  Store store = openOrFail(path);
  EXPECT_EQ(store.schemaVersion().value(), fes::store::kSchemaVersion);
  EXPECT_EQ(store.countRows("setups").value(), 1);
  EXPECT_EQ(store.countRows("stage_completions").value(), 0);
  EXPECT_TRUE(store.projectInfo().value() == std::nullopt);
  ASSERT_TRUE(writeRun(store, tenSamples()));
  EXPECT_EQ(store.loadPipelineRun(1).value().record.rider_id, std::optional<RowId>(1));
}

}  // namespace
