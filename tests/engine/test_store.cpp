// The project database: schema version and WAL on a fresh file, idempotent reopen,
// refusal of future / foreign / non-SQLite / corrupt files, ordered migrations, bit-exact
// round trips (pattern JSON, setup, session samples, transitions, agent blobs), foreign
// keys, and all-or-nothing multi-row writes.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "core/json_input.h"
#include "store/store.h"

namespace {

namespace fs = std::filesystem;
using fes::store::Leg;
using fes::store::PatternOrigin;
using fes::store::RowId;
using fes::store::Store;

// A fresh folder per test, removed afterwards.
class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("fes_store_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

Store openOrFail(const std::string& path) {
  fes::Result<Store> store = Store::open(path);
  if (!store) ADD_FAILURE() << store.error();
  return std::move(store).value();
}

// Raw access for what a user might do by hand (sqlite3 shell): an independent view of
// the file, not through the Store.
std::int64_t rawInteger(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  sqlite3_stmt* statement = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &statement, nullptr), SQLITE_OK)
      << sqlite3_errmsg(db);
  std::int64_t value = -1;
  if (sqlite3_step(statement) == SQLITE_ROW) value = sqlite3_column_int64(statement, 0);
  sqlite3_finalize(statement);
  sqlite3_close(db);
  return value;
}

void rawExecute(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr),
            SQLITE_OK);
  char* message = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message), SQLITE_OK)
      << (message ? message : "");
  sqlite3_free(message);
  sqlite3_close(db);
}

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

fes::Pattern wrappingPattern() {
  fes::Pattern pattern;
  pattern.name = "model-based";
  pattern.description = "learned on the user's model";
  pattern.muscles = {{fes::MuscleGroup::quadriceps, 300.25, 40.5, 0.875},
                     {fes::MuscleGroup::hamstrings, 95.0, 210.125, 1.0},
                     {fes::MuscleGroup::gluteus_maximus, 10.0, 120.0, 0.3}};
  return pattern;
}

struct Fixture {
  RowId rider = 0, pattern = 0, run = 0;
};

Fixture basicRows(Store& store) {
  Fixture ids;
  ids.rider = store.insertRider({"virtual cyclist", 42, "default"}).value();
  ids.pattern = store.insertPattern({wrappingPattern(), PatternOrigin::model_based, {}}).value();
  ids.run = store.insertPipelineRun({"headless", 7, std::nullopt, "{}", std::nullopt}).value();
  return ids;
}

// A deterministic recording with values no decimal text would keep exactly.
fes::session::Recording randomRecording(int samples, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, 360.0), cadence(-5.0, 70.0), unit(0.0, 1.0);
  fes::session::Recording recording;
  recording.session = "session 3: rotate +10 deg";
  recording.pattern = wrappingPattern();
  recording.sample_period_s = 0.025;
  for (int i = 0; i < samples; ++i) {
    fes::session::RecordingSample s;
    s.time_s = 0.025 * i;
    s.crank_angle_deg = angle(rng);
    s.cadence_rpm = cadence(rng);
    for (double& v : s.stimulation_right) v = unit(rng);
    for (double& v : s.stimulation_left) v = unit(rng);
    s.assisted = i < 40;
    s.start_up = i < 80;
    recording.samples.push_back(s);
  }
  recording.stopped_by_safety = true;
  recording.stop_reason = "stale crank data (120 ms)";
  return recording;
}

fes::store::SessionRecord sessionRecord(const Fixture& ids, int ordinal) {
  fes::store::SessionRecord record;
  record.pipeline_run_id = ids.run;
  record.ordinal = ordinal;
  record.pattern_id = ids.pattern;
  record.rider_id = ids.rider;
  record.kind = fes::store::SessionKind::adjustment;
  record.planned_s = 10.0;
  record.start_crank_deg = 36.0 * (ordinal - 1);
  record.assisted = true;
  record.mean_rpm = 41.25;
  record.sd_rpm = 3.5;
  return record;
}

// Random transitions over the float range: signs, tiny, huge and subnormal magnitudes.
std::vector<fes::rl::LegTransition> randomTransitions(int count, int state_dim, int action_dim,
                                                      std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> normal(-3.0f, 3.0f), unit(0.0f, 1.0f);
  std::vector<fes::rl::LegTransition> transitions(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    fes::rl::LegTransition& t = transitions[static_cast<std::size_t>(i)];
    for (int k = 0; k < state_dim; ++k) {
      t.state.values[k] = normal(rng);
      t.next_state.values[k] = normal(rng);
    }
    for (int k = 0; k < action_dim; ++k) t.action[k] = unit(rng);
    t.reward = normal(rng) * 10.0f;
  }
  transitions[0].state.values[0] = std::numeric_limits<float>::denorm_min();
  transitions[1].state.values[1] = -std::numeric_limits<float>::max();
  transitions[2].reward = std::numeric_limits<float>::min();
  return transitions;
}

bool sameBits(float a, float b) {
  return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}
bool sameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

TEST_F(StoreTest, FreshFileIsWalWithForeignKeysAtTheCodesVersion) {
  const std::string path = file("project.db");
  {
    Store store = openOrFail(path);
    EXPECT_EQ(store.journalMode().value(), "wal");
    EXPECT_TRUE(store.foreignKeysEnforced().value());
    EXPECT_EQ(store.schemaVersion().value(), fes::store::kSchemaVersion);
    EXPECT_EQ(fes::store::migrations().back().version, fes::store::kSchemaVersion);
    EXPECT_EQ(store.countRows("schema_migrations").value(), fes::store::kSchemaVersion);
    for (const std::string_view table : fes::store::tableNames()) {
      EXPECT_TRUE(store.countRows(std::string(table)).ok()) << table;
    }
    ASSERT_TRUE(store.insertRider({"Ann", std::nullopt, ""}).ok());
    EXPECT_TRUE(fs::exists(path + "-wal"));  // the write went to the write-ahead log
  }
  // an independent look at the file's header and the migration record
  EXPECT_EQ(rawInteger(path, "PRAGMA user_version"), fes::store::kSchemaVersion);
  EXPECT_EQ(rawInteger(path, "PRAGMA application_id"), fes::store::kApplicationId);
  EXPECT_EQ(rawInteger(path, "SELECT count(*) FROM sqlite_schema WHERE type = 'table'"),
            static_cast<std::int64_t>(fes::store::tableNames().size()));
  EXPECT_EQ(rawInteger(path,
                       "SELECT count(*) FROM schema_migrations WHERE version = 1 AND "
                       "applied_at GLOB '[0-9][0-9][0-9][0-9]-[0-9][0-9]-[0-9][0-9]T*Z'"),
            1);
}

TEST_F(StoreTest, ReopenIsIdempotent) {
  const std::string path = file("project.db");
  { ASSERT_TRUE(openOrFail(path).insertRider({"Ann", std::nullopt, ""}).ok()); }
  const std::int64_t objects = rawInteger(path, "SELECT count(*) FROM sqlite_schema");
  for (int i = 0; i < 3; ++i) {
    Store store = openOrFail(path);
    EXPECT_EQ(store.schemaVersion().value(), fes::store::kSchemaVersion);
    EXPECT_EQ(store.countRows("schema_migrations").value(), fes::store::kSchemaVersion);
    EXPECT_EQ(store.countRows("riders").value(), 1);
  }
  EXPECT_EQ(rawInteger(path, "SELECT count(*) FROM sqlite_schema"), objects);
}

TEST_F(StoreTest, RefusesADatabaseFromAFutureVersion) {
  const std::string path = file("future.db");
  { openOrFail(path); }
  const int future = fes::store::kSchemaVersion + 5;
  rawExecute(path, "PRAGMA user_version = " + std::to_string(future));
  const fes::Result<Store> store = Store::open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.error().find(path), std::string::npos) << store.error();
  EXPECT_NE(store.error().find("schema version " + std::to_string(future) + " is newer"),
            std::string::npos)
      << store.error();
  EXPECT_NE(store.error().find("schema version " + std::to_string(fes::store::kSchemaVersion)),
            std::string::npos)
      << store.error();
  EXPECT_EQ(rawInteger(path, "PRAGMA user_version"), future);  // left as it was
  EXPECT_EQ(rawInteger(path, "SELECT count(*) FROM schema_migrations"), fes::store::kSchemaVersion);
}

TEST_F(StoreTest, NonSqliteFileGivesAClearError) {
  const std::string text = file("notes.db");
  writeBytes(text, std::string(3000, 'x') + "\nthis is a text file, not a database\n");
  const fes::Result<Store> store = Store::open(text);
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.error().find(text + ": not an SQLite database"), std::string::npos)
      << store.error();
  EXPECT_EQ(fs::file_size(text), 3037u);  // untouched
  EXPECT_FALSE(fs::exists(text + "-wal"));

  const std::string tiny = file("tiny.db");
  writeBytes(tiny, "{}");
  const fes::Result<Store> small = Store::open(tiny);
  ASSERT_FALSE(small.ok());
  EXPECT_NE(small.error().find("not an SQLite database"), std::string::npos) << small.error();

  const fes::Result<Store> missing = Store::open(file("no/such/folder/project.db"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("cannot open the database"), std::string::npos) << missing.error();
}

TEST_F(StoreTest, CorruptDatabaseGivesAClearError) {
  const std::string path = file("corrupt.db");
  {
    Store store = openOrFail(path);
    basicRows(store);
  }  // the last connection checkpoints the WAL into the file
  ASSERT_FALSE(fs::exists(path + "-wal"));
  // scribble over page 1 after the 100-byte header: the schema table's b-tree
  {
    std::fstream io(path, std::ios::binary | std::ios::in | std::ios::out);
    io.seekp(100);
    const std::string garbage(1000, static_cast<char>(0xAB));
    io.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  const fes::Result<Store> store = Store::open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.error().find(path + ": cannot read the database"), std::string::npos)
      << store.error();
  EXPECT_NE(store.error().find("malformed"), std::string::npos) << store.error();
}

TEST_F(StoreTest, RefusesAnotherProgramsDatabase) {
  const std::string path = file("other.db");
  rawExecute(path, "CREATE TABLE contacts (name TEXT); PRAGMA application_id = 1234;");
  const fes::Result<Store> store = Store::open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.error().find("another program (application_id 0x000004d2"), std::string::npos)
      << store.error();
  EXPECT_EQ(rawInteger(path, "SELECT count(*) FROM sqlite_schema"), 1);  // no tables added
}

// Test-only schema versions K + 1 and K + 2 (K = this build's): what a future upgrade of
// the real schema will look like.
constexpr int K = fes::store::kSchemaVersion;
const std::vector<fes::store::Migration>& upgradedSchema() {
  static const std::vector<fes::store::Migration> list = [] {
    std::vector<fes::store::Migration> all = fes::store::migrations();
    all.push_back({K + 1, "riders get remarks", "ALTER TABLE riders ADD COLUMN remarks TEXT;"});
    all.push_back({K + 2, "riders remarks default",
                   "UPDATE riders SET remarks = 'v3' WHERE remarks IS NULL;"});
    return all;
  }();
  return list;
}

TEST_F(StoreTest, MigrationsRunInOrderOnceEach) {
  const std::string path = file("upgrade.db");
  { ASSERT_TRUE(openOrFail(path).insertRider({"Ann", std::nullopt, ""}).ok()); }
  {
    const fes::Result<Store> store = Store::open(path, upgradedSchema());
    ASSERT_TRUE(store.ok()) << store.error();
    EXPECT_EQ(store->schemaVersion().value(), K + 2);
  }
  // version K + 2 ran after K + 1 (it needs the column K + 1 added)
  EXPECT_EQ(rawInteger(path, "SELECT count(*) FROM riders WHERE remarks = 'v3'"), 1);
  std::string versions;  // "12345" for K = 3
  for (int v = 1; v <= K + 2; ++v) versions += std::to_string(v);
  EXPECT_EQ(rawInteger(path,
                       "SELECT group_concat(version, '') FROM "
                       "(SELECT version FROM schema_migrations ORDER BY version)"),
            std::stoll(versions));
  // reopening at version K + 2 runs nothing again
  { ASSERT_TRUE(Store::open(path, upgradedSchema()).ok()); }
  EXPECT_EQ(rawInteger(path, "SELECT count(*) FROM schema_migrations"), K + 2);
  // and this build (version K) now refuses it
  const fes::Result<Store> old = Store::open(path);
  ASSERT_FALSE(old.ok());
  EXPECT_NE(old.error().find("schema version " + std::to_string(K + 2) +
                             " is newer than this program's schema version " + std::to_string(K)),
            std::string::npos)
      << old.error();
}

TEST_F(StoreTest, AFailingMigrationLeavesTheFileAtItsVersion) {
  const std::string path = file("broken_upgrade.db");
  { openOrFail(path); }
  std::vector<fes::store::Migration> list = fes::store::migrations();
  list.push_back({K + 1, "add a table", "CREATE TABLE extra (x INTEGER);"});
  list.push_back({K + 2, "broken", "ALTER TABLE no_such_table ADD COLUMN y INTEGER;"});
  const fes::Result<Store> store = Store::open(path, list);
  ASSERT_FALSE(store.ok());
  EXPECT_NE(store.error().find("schema migration to version " + std::to_string(K + 2) +
                               " (broken) failed"),
            std::string::npos)
      << store.error();
  EXPECT_NE(store.error().find("no_such_table"), std::string::npos) << store.error();
  EXPECT_EQ(rawInteger(path, "PRAGMA user_version"), K);
  EXPECT_EQ(rawInteger(path, "SELECT count(*) FROM sqlite_schema WHERE name = 'extra'"), 0);
  EXPECT_EQ(rawInteger(path, "SELECT count(*) FROM schema_migrations"), K);

  list.erase(list.begin() + K);  // versions 1..K, K + 2: a gap
  const fes::Result<Store> gap = Store::open(path, list);
  ASSERT_FALSE(gap.ok());
  EXPECT_NE(gap.error().find("schema migration " + std::to_string(K + 1) + " has version " +
                             std::to_string(K + 2)),
            std::string::npos)
      << gap.error();
}

TEST_F(StoreTest, PatternJsonRoundTrip) {
  Store store = openOrFail(file("patterns.db"));
  const RowId parent =
      store.insertPattern({wrappingPattern(), PatternOrigin::model_based, std::nullopt}).value();
  fes::Pattern variant = wrappingPattern();
  variant.name = "model-based rotate +10 deg";
  variant.muscles[0].on_deg = 310.25;
  variant.muscles[0].off_deg = 50.5;
  variant.muscles[1].intensity = 0.1;  // not exact in binary: must survive the JSON text
  const RowId child =
      store.insertPattern({variant, PatternOrigin::session_variant, parent}).value();

  const fes::store::StoredPattern loaded_parent = store.loadPattern(parent).value();
  EXPECT_EQ(loaded_parent.record.pattern, wrappingPattern());
  EXPECT_EQ(loaded_parent.record.origin, PatternOrigin::model_based);
  EXPECT_FALSE(loaded_parent.record.parent_pattern_id.has_value());
  EXPECT_TRUE(std::regex_match(loaded_parent.created_at,
                               std::regex(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)")))
      << loaded_parent.created_at;
  const fes::store::StoredPattern loaded_child = store.loadPattern(child).value();
  EXPECT_EQ(loaded_child.record.pattern, variant);
  EXPECT_TRUE(sameBits(loaded_child.record.pattern.muscles[1].intensity, 0.1));
  EXPECT_EQ(loaded_child.record.parent_pattern_id, parent);

  for (const PatternOrigin origin :
       {PatternOrigin::default_pattern, PatternOrigin::model_based, PatternOrigin::session_variant,
        PatternOrigin::fine_tuned, PatternOrigin::emg, PatternOrigin::manual}) {
    const RowId id = store.insertPattern({wrappingPattern(), origin, std::nullopt}).value();
    EXPECT_EQ(store.loadPattern(id).value().record.origin, origin);
  }
  EXPECT_EQ(
      rawInteger(file("patterns.db"), "SELECT count(*) FROM patterns WHERE origin = 'default'"), 1);

  fes::Pattern invalid = wrappingPattern();
  invalid.muscles[0].off_deg = invalid.muscles[0].on_deg;
  const fes::Result<RowId> rejected = store.insertPattern({invalid, PatternOrigin::manual, {}});
  ASSERT_FALSE(rejected.ok());
  EXPECT_NE(rejected.error().find("ambiguous"), std::string::npos) << rejected.error();
  EXPECT_EQ(store.countRows("patterns").value(), 8);

  const fes::Result<fes::store::StoredPattern> missing = store.loadPattern(999);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("no pattern with id 999"), std::string::npos);
}

TEST_F(StoreTest, SetupModelAndTrainingRunRoundTrip) {
  Store store = openOrFail(file("runs.db"));
  fes::Setup setup;
  setup.name = "rider-a";
  setup.thigh_m = 0.41234567891;
  setup.trainer.inertia_kgm2 = 0.61;
  const RowId setup_id = store.insertSetup(setup).value();
  EXPECT_EQ(store.loadSetup(setup_id).value(), setup);
  const RowId model_id =
      store.insertModel({setup_id, R"({"tendon": "rigid"})", "18 muscles"}).value();

  fes::store::TrainingRunRecord run;
  run.kind = fes::store::TrainingKind::cql;
  run.setup_id = setup_id;
  run.model_id = model_id;
  run.from_pattern_id =
      store.insertPattern({wrappingPattern(), PatternOrigin::model_based, {}}).value();
  run.produced_pattern_id =
      store.insertPattern({wrappingPattern(), PatternOrigin::fine_tuned, run.from_pattern_id})
          .value();
  run.settings_json = R"({"alpha_cql": 1.0, "updates": 5000})";
  run.summary_json = R"({"final_critic_loss": 0.25})";
  for (int i = 0; i < 1000; ++i) run.agent.push_back(static_cast<std::uint8_t>(i * 37));
  run.wall_s = 12.5;
  const RowId run_id = store.insertTrainingRun(run).value();
  const fes::store::TrainingRunRecord loaded = store.loadTrainingRun(run_id).value();
  EXPECT_EQ(loaded.kind, fes::store::TrainingKind::cql);
  EXPECT_EQ(loaded.agent, run.agent);
  EXPECT_EQ(loaded.settings_json, run.settings_json);
  EXPECT_EQ(loaded.summary_json, run.summary_json);
  EXPECT_EQ(loaded.model_id, model_id);
  EXPECT_EQ(loaded.produced_pattern_id, run.produced_pattern_id);
  EXPECT_FALSE(loaded.pipeline_run_id.has_value());
  EXPECT_EQ(loaded.wall_s, 12.5);

  // JSON columns are checked by the schema
  fes::store::TrainingRunRecord bad = run;
  bad.settings_json = "{alpha: 1";
  const fes::Result<RowId> rejected = store.insertTrainingRun(bad);
  ASSERT_FALSE(rejected.ok());
  EXPECT_NE(rejected.error().find("CHECK constraint failed"), std::string::npos)
      << rejected.error();
  EXPECT_EQ(store.countRows("training_runs").value(), 1);
}

TEST_F(StoreTest, SessionSamplesRoundTripBitExact) {
  Store store = openOrFail(file("sessions.db"));
  const Fixture ids = basicRows(store);
  const fes::session::Recording recording = randomRecording(401, 11);
  const RowId id = store.insertSession(sessionRecord(ids, 3), recording).value();
  EXPECT_EQ(store.countRows("session_samples").value(), 401);

  const std::vector<fes::session::RecordingSample> samples = store.sessionSamples(id).value();
  ASSERT_EQ(samples.size(), recording.samples.size());
  int mismatches = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& a = samples[i];
    const auto& b = recording.samples[i];
    mismatches += !sameBits(a.time_s, b.time_s) + !sameBits(a.crank_angle_deg, b.crank_angle_deg) +
                  !sameBits(a.cadence_rpm, b.cadence_rpm) + (a.assisted != b.assisted) +
                  (a.start_up != b.start_up);
    for (std::size_t g = 0; g < 3; ++g) {
      mismatches += !sameBits(a.stimulation_right[g], b.stimulation_right[g]) +
                    !sameBits(a.stimulation_left[g], b.stimulation_left[g]);
    }
  }
  EXPECT_EQ(mismatches, 0);

  const fes::store::StoredSession session = store.loadSession(id).value();
  EXPECT_EQ(session.recording.session, recording.session);
  EXPECT_EQ(session.recording.pattern, recording.pattern);
  EXPECT_EQ(session.recording.sample_period_s, 0.025);
  EXPECT_TRUE(session.recording.stopped_by_safety);
  EXPECT_EQ(session.recording.stop_reason, recording.stop_reason);
  EXPECT_EQ(session.recording.samples.size(), 401u);
  EXPECT_EQ(session.record.ordinal, 3);
  EXPECT_EQ(session.record.start_crank_deg, 72.0);
  EXPECT_EQ(session.record.mean_rpm, 41.25);
  EXPECT_EQ(session.record.pipeline_run_id, ids.run);
  EXPECT_EQ(session.record.kind, fes::store::SessionKind::adjustment);
  EXPECT_EQ(store.sessionIds(ids.run).value(), std::vector<RowId>{id});
  EXPECT_TRUE(store.sessionIds(ids.run + 1).value().empty());
  // the right leg's hamstrings column holds stimulation_right[1] (column order)
  EXPECT_EQ(
      rawInteger(file("sessions.db"),
                 "SELECT count(*) FROM session_samples WHERE sample_index = 5 AND "
                 "stim_hamstrings_right = " +
                     fes::json_input::formatNumber(recording.samples[5].stimulation_right[1])),
      1);
}

TEST_F(StoreTest, FailingSampleLeavesNoSessionAndNoSamples) {
  Store store = openOrFail(file("atomic.db"));
  const Fixture ids = basicRows(store);
  ASSERT_TRUE(store.insertSession(sessionRecord(ids, 1), randomRecording(401, 1)).ok());

  fes::session::Recording bad = randomRecording(401, 2);
  bad.samples[200].cadence_rpm = std::nan("");  // SQLite stores NaN as NULL: NOT NULL fails
  const fes::Result<RowId> rejected = store.insertSession(sessionRecord(ids, 2), bad);
  ASSERT_FALSE(rejected.ok());
  EXPECT_NE(rejected.error().find("sample 200 of 401"), std::string::npos) << rejected.error();
  EXPECT_NE(rejected.error().find("NOT NULL constraint failed: session_samples.cadence_rpm"),
            std::string::npos)
      << rejected.error();

  bad = randomRecording(401, 3);
  bad.samples[399].crank_angle_deg = 360.0;  // outside [0, 360): a CHECK constraint
  ASSERT_FALSE(store.insertSession(sessionRecord(ids, 2), bad).ok());

  EXPECT_EQ(store.countRows("sessions").value(), 1);
  EXPECT_EQ(store.countRows("session_samples").value(), 401);
  // the connection is usable afterwards
  EXPECT_TRUE(store.insertSession(sessionRecord(ids, 2), randomRecording(401, 4)).ok());
  EXPECT_EQ(store.countRows("session_samples").value(), 802);
}

TEST_F(StoreTest, TransitionsRoundTripBitExact) {
  Store store = openOrFail(file("transitions.db"));
  const Fixture ids = basicRows(store);
  const RowId first = store.insertSession(sessionRecord(ids, 1), randomRecording(3, 1)).value();
  const RowId second = store.insertSession(sessionRecord(ids, 2), randomRecording(3, 2)).value();
  const auto three = randomTransitions(4000, 6, 3, 5);
  const auto two = randomTransitions(400, 5, 2, 6);
  EXPECT_EQ(store.insertTransitions(first, three, 6, 3).value(), 4000);
  EXPECT_EQ(store.insertTransitions(second, two, 5, 2, true).value(), 400);
  EXPECT_EQ(store.countRows("transitions").value(), 4400);

  const std::vector<fes::store::StoredTransition> rows = store.transitions(first).value();
  ASSERT_EQ(rows.size(), 4000u);
  int mismatches = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const fes::store::StoredTransition& row = rows[i];
    const fes::rl::LegTransition& expected = three[i];
    mismatches += (row.step != static_cast<int>(i / 2)) +
                  (row.leg != (i % 2 == 0 ? Leg::right : Leg::left)) + row.done +
                  !sameBits(row.transition.reward, expected.reward);
    for (int k = 0; k < 6; ++k) {
      mismatches += !sameBits(row.transition.state.values[k], expected.state.values[k]) +
                    !sameBits(row.transition.next_state.values[k], expected.next_state.values[k]);
    }
    for (int k = 0; k < 3; ++k)
      mismatches += !sameBits(row.transition.action[k], expected.action[k]);
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(rows[0].transition.state.values[0], std::numeric_limits<float>::denorm_min());

  // only the used dimensions are stored; the rest reads back as zero
  const std::vector<fes::store::StoredTransition> all = store.transitions().value();
  ASSERT_EQ(all.size(), 4400u);
  const fes::store::StoredTransition& last = all.back();
  EXPECT_EQ(last.session_id, second);
  EXPECT_EQ(last.step, 199);
  EXPECT_EQ(last.leg, Leg::left);
  EXPECT_EQ(last.state_dim, 5);
  EXPECT_EQ(last.action_dim, 2);
  EXPECT_TRUE(last.done);
  EXPECT_TRUE(all[all.size() - 2].done);   // the final step's right leg
  EXPECT_FALSE(all[all.size() - 3].done);  // the step before
  EXPECT_EQ(last.transition.state.values[5], 0.0f);
  EXPECT_EQ(last.transition.action[2], 0.0f);
  EXPECT_TRUE(sameBits(last.transition.state.values[4], two.back().state.values[4]));
  EXPECT_EQ(rawInteger(file("transitions.db"),
                       "SELECT sum(length(state) + length(action) + length(next_state)) "
                       "FROM transitions"),
            4000 * 4 * (6 + 3 + 6) + 400 * 4 * (5 + 2 + 5));
}

TEST_F(StoreTest, ConstraintViolationMidBatchLeavesNoTransitions) {
  Store store = openOrFail(file("batch.db"));
  const Fixture ids = basicRows(store);
  const RowId kept = store.insertSession(sessionRecord(ids, 1), randomRecording(3, 1)).value();
  const RowId target = store.insertSession(sessionRecord(ids, 2), randomRecording(3, 2)).value();
  ASSERT_TRUE(store.insertTransitions(kept, randomTransitions(400, 5, 2, 1), 5, 2).ok());

  auto batch = randomTransitions(4000, 5, 2, 2);
  batch[2001].reward = std::numeric_limits<float>::quiet_NaN();  // NULL: NOT NULL fails
  const fes::Result<int> rejected = store.insertTransitions(target, batch, 5, 2);
  ASSERT_FALSE(rejected.ok());
  EXPECT_NE(rejected.error().find("transition 2001 of 4000 (step 1000, left leg)"),
            std::string::npos)
      << rejected.error();
  EXPECT_NE(rejected.error().find("NOT NULL constraint failed: transitions.reward"),
            std::string::npos)
      << rejected.error();
  EXPECT_EQ(rawInteger(file("batch.db"), "SELECT count(*) FROM transitions WHERE session_id = " +
                                             std::to_string(target)),
            0);

  // the same steps again for a session that has them: the primary key fails at once
  const fes::Result<int> duplicate =
      store.insertTransitions(kept, randomTransitions(400, 5, 2, 3), 5, 2);
  ASSERT_FALSE(duplicate.ok());
  EXPECT_NE(duplicate.error().find("UNIQUE constraint failed"), std::string::npos)
      << duplicate.error();
  EXPECT_EQ(store.countRows("transitions").value(), 400);

  // dimensions and pairing are checked before anything is written
  EXPECT_NE(
      store.insertTransitions(target, batch, 7, 2).error().find("state_dim = 7 is outside [1, 6]"),
      std::string::npos);
  EXPECT_NE(store.insertTransitions(target, batch, 5, 0).error().find("action_dim = 0"),
            std::string::npos);
  batch.pop_back();
  EXPECT_NE(store.insertTransitions(target, batch, 5, 2).error().find("3999 transitions is odd"),
            std::string::npos);
}

TEST_F(StoreTest, ForeignKeysAreEnforced) {
  Store store = openOrFail(file("fk.db"));
  const Fixture ids = basicRows(store);
  fes::store::SessionRecord record = sessionRecord(ids, 1);
  record.rider_id = 999;
  const fes::Result<RowId> session = store.insertSession(record, randomRecording(10, 1));
  ASSERT_FALSE(session.ok());
  EXPECT_NE(session.error().find("FOREIGN KEY constraint failed"), std::string::npos)
      << session.error();
  EXPECT_EQ(store.countRows("session_samples").value(), 0);

  const fes::Result<int> transitions =
      store.insertTransitions(12345, randomTransitions(10, 5, 2, 1), 5, 2);
  ASSERT_FALSE(transitions.ok());
  EXPECT_NE(transitions.error().find("FOREIGN KEY constraint failed"), std::string::npos);
  EXPECT_FALSE(store.insertModel({77, "{}", ""}).ok());
  EXPECT_FALSE(store.insertPattern({wrappingPattern(), PatternOrigin::fine_tuned, 4242}).ok());
  fes::store::EvaluationRecord evaluation;
  evaluation.pattern_id = ids.pattern;
  evaluation.session_id = 31;
  EXPECT_FALSE(store.insertEvaluation(evaluation).ok());
  EXPECT_EQ(store.countRows("transitions").value(), 0);
  EXPECT_EQ(store.countRows("models").value(), 0);
  EXPECT_EQ(store.countRows("patterns").value(), 1);
  EXPECT_EQ(store.countRows("evaluations").value(), 0);
}

TEST_F(StoreTest, EvaluationsByPipelineRun) {
  Store store = openOrFail(file("evaluations.db"));
  const Fixture ids = basicRows(store);
  const RowId other_run =
      store.insertPipelineRun({"second", 8, std::nullopt, "{}", std::nullopt}).value();
  const RowId session = store.insertSession(sessionRecord(ids, 1), randomRecording(5, 1)).value();
  fes::store::EvaluationRecord measured{ids.run, ids.pattern, ids.rider, session, 30.0, 49.83, 2.5};
  fes::store::EvaluationRecord simulated{other_run, ids.pattern, std::nullopt, std::nullopt,
                                         30.0,      52.37,       1.25};
  const RowId first = store.insertEvaluation(measured).value();
  ASSERT_TRUE(store.insertEvaluation(simulated).ok());
  const std::vector<fes::store::StoredEvaluation> run = store.evaluations(ids.run).value();
  ASSERT_EQ(run.size(), 1u);
  EXPECT_EQ(run[0].id, first);
  EXPECT_EQ(run[0].record.mean_rpm, 49.83);
  EXPECT_EQ(run[0].record.session_id, session);
  const std::vector<fes::store::StoredEvaluation> all = store.evaluations().value();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[1].record.mean_rpm, 52.37);
  EXPECT_FALSE(all[1].record.rider_id.has_value());

  fes::store::EvaluationRecord negative = measured;
  negative.sd_rpm = -1.0;
  EXPECT_FALSE(store.insertEvaluation(negative).ok());
  const fes::Result<std::int64_t> unknown = store.countRows("evaluations; DROP TABLE riders");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().find("unknown table"), std::string::npos);
}

TEST_F(StoreTest, ASecondConnectionSeesCommittedRows) {
  const std::string path = file("shared.db");
  Store writer = openOrFail(path);
  Store reader = openOrFail(path);
  const Fixture ids = basicRows(writer);
  const RowId id = writer.insertSession(sessionRecord(ids, 1), randomRecording(401, 9)).value();
  EXPECT_EQ(reader.countRows("session_samples").value(), 401);
  EXPECT_EQ(reader.sessionSamples(id).value().size(), 401u);
  // moving a Store moves the connection
  Store moved = std::move(reader);
  EXPECT_EQ(moved.countRows("sessions").value(), 1);
}

}  // namespace

// Schema 5 widens the CHECK of sessions.stopped_early in place ('safety stop', a ride the
// safety layer stopped for a fault the rig cleared): a version-4 file with a kept row
// upgrades with that row intact, the new cause is then accepted on the connection that
// upgraded and on one opened before the upgrade, and any other cause is still refused.
TEST_F(StoreTest, SchemaFiveAcceptsSafetyStopsAndKeepsVersionFourRows) {
  const std::string path = file("upgrade_to_5.db");
  const std::vector<fes::store::Migration> four(fes::store::migrations().begin(),
                                                fes::store::migrations().begin() + 4);
  Fixture ids;
  {
    fes::Result<Store> opened = Store::open(path, four);
    ASSERT_TRUE(opened.ok()) << opened.error();
    Store v4 = std::move(opened).value();
    EXPECT_EQ(v4.schemaVersion().value(), 4);
    ids = basicRows(v4);
    fes::store::SessionRecord record = sessionRecord(ids, 1);
    record.stopped_early = "SIGINT";
    ASSERT_TRUE(v4.insertSession(record, randomRecording(3, 1)).ok());
    record.stopped_early = "safety stop";
    const fes::Result<RowId> refused = v4.insertSession(record, randomRecording(3, 2));
    ASSERT_FALSE(refused.ok()) << "version 4 has no 'safety stop'";
    EXPECT_NE(refused.error().find("CHECK constraint failed"), std::string::npos)
        << refused.error();
  }
  // a connection of version 4's schema, open while another one upgrades the file
  fes::Result<Store> opened_before = Store::open(path, four);
  ASSERT_TRUE(opened_before.ok()) << opened_before.error();
  Store before = std::move(opened_before).value();
  EXPECT_EQ(before.countRows("sessions").value(), 1);  // its schema is loaded
  const std::vector<fes::store::Migration> five(fes::store::migrations().begin(),
                                                fes::store::migrations().begin() + 5);
  fes::Result<Store> upgraded = Store::open(path, five);
  ASSERT_TRUE(upgraded.ok()) << upgraded.error();
  Store store = std::move(upgraded).value();
  EXPECT_EQ(store.schemaVersion().value(), 5);
  EXPECT_EQ(rawInteger(path,
                       "SELECT count(*) FROM pragma_integrity_check WHERE "
                       "integrity_check = 'ok'"),
            1);
  EXPECT_EQ(rawInteger(path, "SELECT count(*) FROM sessions WHERE stopped_early = 'SIGINT'"), 1);
  EXPECT_EQ(rawInteger(path,
                       "SELECT count(*) FROM sqlite_schema WHERE type = 'index' AND "
                       "name = 'sessions_stopped_early'"),
            1);
  fes::store::SessionRecord record = sessionRecord(ids, 2);
  record.stopped_early = "safety stop";
  const fes::Result<RowId> kept = store.insertSession(record, randomRecording(3, 3));
  ASSERT_TRUE(kept.ok()) << kept.error();
  EXPECT_EQ(store.loadSession(kept.value()).value().record.stopped_early, "safety stop");
  record.ordinal = 3;
  EXPECT_TRUE(before.insertSession(record, randomRecording(3, 4)).ok())
      << "the connection opened before the upgrade reloads the widened CHECK";
  record.stopped_early = "tired";
  const fes::Result<RowId> refused = store.insertSession(record, randomRecording(3, 5));
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().find("CHECK constraint failed"), std::string::npos) << refused.error();
  EXPECT_EQ(store.countRows("sessions").value(), 3);
}

// Schema 6 widens the CHECK of sessions.kind in place ('start_check', the start check's
// rides): a version-5 file with an evaluation upgrades with it intact, the new kind is then
// accepted and read back, a version-5 connection refuses it, and any other kind is refused.
TEST_F(StoreTest, SchemaSixKeepsStartCheckRidesAndVersionFiveRows) {
  const std::string path = file("upgrade_to_6.db");
  const std::vector<fes::store::Migration> five(fes::store::migrations().begin(),
                                                fes::store::migrations().begin() + 5);
  Fixture ids;
  {
    fes::Result<Store> opened = Store::open(path, five);
    ASSERT_TRUE(opened.ok()) << opened.error();
    Store v5 = std::move(opened).value();
    EXPECT_EQ(v5.schemaVersion().value(), 5);
    ids = basicRows(v5);
    fes::store::SessionRecord record = sessionRecord(ids, 1);
    record.kind = fes::store::SessionKind::evaluation;
    ASSERT_TRUE(v5.insertSession(record, randomRecording(3, 1)).ok());
    record.ordinal = 2;
    record.kind = fes::store::SessionKind::start_check;
    const fes::Result<RowId> refused = v5.insertSession(record, randomRecording(3, 2));
    ASSERT_FALSE(refused.ok()) << "version 5 has no 'start_check'";
    EXPECT_NE(refused.error().find("CHECK constraint failed"), std::string::npos)
        << refused.error();
  }
  Store store = openOrFail(path);
  EXPECT_EQ(store.schemaVersion().value(), 6);
  EXPECT_EQ(rawInteger(path,
                       "SELECT count(*) FROM pragma_integrity_check WHERE "
                       "integrity_check = 'ok'"),
            1);
  EXPECT_EQ(rawInteger(path, "SELECT count(*) FROM sessions WHERE kind = 'evaluation'"), 1);
  EXPECT_EQ(rawInteger(path,
                       "SELECT count(*) FROM sqlite_schema WHERE type = 'index' AND "
                       "name = 'sessions_kind'"),
            1);
  fes::store::SessionRecord record = sessionRecord(ids, 2);
  record.kind = fes::store::SessionKind::start_check;
  record.start_crank_deg = 180.0;
  const fes::Result<RowId> kept = store.insertSession(record, randomRecording(3, 3));
  ASSERT_TRUE(kept.ok()) << kept.error();
  const auto loaded = store.loadSession(kept.value()).value().record;
  EXPECT_EQ(loaded.kind, fes::store::SessionKind::start_check);
  EXPECT_DOUBLE_EQ(loaded.start_crank_deg, 180.0);
  EXPECT_STREQ(fes::store::toString(fes::store::SessionKind::start_check), "start_check");
  EXPECT_EQ(fes::store::sessionKindFromString("start_check"), fes::store::SessionKind::start_check);
  // any other kind is still refused, whoever writes it
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READWRITE, nullptr), SQLITE_OK);
  const std::string insert =
      "INSERT INTO sessions (pipeline_run_id, ordinal, pattern_id, rider_id, kind, planned_s, "
      "start_crank_deg, sample_period_s, assisted, stopped_by_safety) VALUES (" +
      std::to_string(ids.run) + ", 3, " + std::to_string(ids.pattern) + ", " +
      std::to_string(ids.rider) + ", 'warm-up', 10, 0, 0.025, 0, 0)";
  EXPECT_EQ(sqlite3_exec(raw, insert.c_str(), nullptr, nullptr, nullptr), SQLITE_CONSTRAINT);
  sqlite3_close(raw);
  EXPECT_EQ(store.countRows("sessions").value(), 2);
}
