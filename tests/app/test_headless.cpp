// `fescycle --headless` end to end on a reduced budget (issue: acceptance 4): the report's
// structure, every number finite and plausible, the files and the database, determinism,
// and invalid input (exit 2, nothing written).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../support/cli_run.h"
#include "store/store.h"

namespace {

namespace fs = std::filesystem;

using fes::testing::CliRun;

fs::path scratch(const std::string& name) {
  return fes::testing::scratchPath("fescycle_headless", name);
}

CliRun run(const std::string& args) {
  return fes::testing::runFescycle(args, scratch("").parent_path());
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// Every number anywhere in the document is finite (JSON cannot hold NaN; the report
// writes null for a non-finite value, which is a bug here).
void expectAllNumbersFinite(const nlohmann::json& j, const std::string& where) {
  if (j.is_null()) ADD_FAILURE() << "null (non-finite number?) at " << where;
  if (j.is_number_float()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << where;
  }
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      expectAllNumbersFinite(it.value(), where + "." + it.key());
  }
  if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i)
      expectAllNumbersFinite(j[i], where + "[" + std::to_string(i) + "]");
  }
}

// a reduced budget, and the shipped example EMG recording so its pattern is evaluated too
const std::string kReduced =
    " --max-episodes 80 --finetune-steps 200 --evaluation-seconds 10 --no-png --emg " +
    std::string(FES_RESOURCES_DIR) + "/emg/example_recording.csv";

// The report's structure and numbers of a finished run in `out`.
void expectDocumentedReport(const CliRun& run, const fs::path& out) {
  EXPECT_NE(run.err.find("training"), std::string::npos) << "progress on stderr";
  EXPECT_NE(run.out.find("recommended: "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("start check (10-s rides from 60, 180 and 300 deg): "), std::string::npos)
      << run.out;
  const auto j = readJson(out / "report.json");
  EXPECT_EQ(j["format"], "fescycle.report/1");
  ASSERT_TRUE(j.contains("recommended"));
  // the start check: both patterns from 60, 180 and 300 deg; a fine-tuned pattern it rules
  // out is not recommended, however fast its 30-s evaluation
  ASSERT_TRUE(j.contains("start_check"));
  const auto& check = j["start_check"];
  ASSERT_EQ(check["rides"].size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(check["rides"][k]["start_crank_deg"].get<double>(), 60.0 + 120.0 * k);
  }
  const bool fine_tuned_allowed = check["fine_tuned_may_be_recommended"].get<bool>();
  const double fastest =
      std::max({j["model_based"]["mean_rpm"].get<double>(),
                fine_tuned_allowed ? j["fine_tuned"]["mean_rpm"].get<double>() : -1.0,
                j["emg"]["mean_rpm"].get<double>()});
  EXPECT_DOUBLE_EQ(j["recommended"]["mean_rpm"].get<double>(), fastest);
  expectAllNumbersFinite(j, "report");
  for (const char* key : {"model_based", "fine_tuned", "emg"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j[key]["pattern"]["format"], "fescycle.pattern/1") << key;
    const double rpm = j[key]["mean_rpm"].get<double>();
    EXPECT_GE(rpm, 0.0) << key;
    EXPECT_LT(rpm, 150.0) << key;  // a trike pedalled by FES: far below 150 RPM
    EXPECT_GE(j[key]["sd_rpm"].get<double>(), 0.0) << key;
  }
  // the EMG pattern is the example recording's (resources/emg/README.md: Q 298.5-80.5)
  EXPECT_NEAR(j["emg"]["pattern"]["muscles"][0]["on_deg"].get<double>(), 298.5, 1.0);
  EXPECT_NEAR(j["emg"]["pattern"]["muscles"][0]["off_deg"].get<double>(), 80.5, 1.0);
  // the model-based pattern does pedal the typical rider
  EXPECT_GT(j["model_based"]["mean_rpm"].get<double>(), 10.0);
  ASSERT_EQ(j["sessions"].size(), 10u);
  int transitions = 0, all_samples = 0, stopped = 0;
  for (const auto& s : j["sessions"]) {
    EXPECT_EQ(s["pattern"]["format"], "fescycle.pattern/1");
    EXPECT_GE(s["mean_rpm"].get<double>(), -5.0);
    EXPECT_LT(s["mean_rpm"].get<double>(), 150.0);
    // 401 samples for 10 s, fewer when the safety layer stopped the session (a variant
    // that stalls the rider); two transitions per 50-ms step either way
    const int samples = s["samples"].get<int>();
    EXPECT_TRUE(samples == 401 || (s["stopped_by_safety"].get<bool>() && samples < 401))
        << s["ordinal"];
    EXPECT_EQ(s["transitions"].get<int>(), 2 * ((samples - 1) / 2)) << s["ordinal"];
    EXPECT_TRUE(fs::exists(out / s["recording"].get<std::string>()));
    transitions += s["transitions"].get<int>();
    all_samples += samples;
    stopped += s["stopped_by_safety"].get<bool>() ? 1 : 0;
  }
  EXPECT_EQ(j["sessions"][0]["adjustment"], "as learned");
  EXPECT_EQ(j["sessions"][0]["pattern"]["muscles"], j["model_based"]["pattern"]["muscles"]);
  EXPECT_EQ(j["transitions"].get<int>(), transitions);
  EXPECT_EQ(transitions, 4000 - 2 * ((10 * 401 - all_samples + 1) / 2)) << "none lost";
  EXPECT_GE(transitions, 3000) << "most sessions ride their 10 s";
  EXPECT_LE(stopped, 2);
  const auto& t = j["timings_s"];
  for (const char* key : {"train", "sessions", "finetune", "total"}) {
    ASSERT_TRUE(t.contains(key)) << key;
    EXPECT_GT(t[key].get<double>(), 0.0) << key;
  }
  EXPECT_GE(t["total"].get<double>(),
            t["train"].get<double>() + t["sessions"].get<double>() + t["finetune"].get<double>());
  EXPECT_EQ(j["finetune"]["steps"].get<int>(), 200);
  EXPECT_LE(j["training"]["episodes"].get<int>(), 80);
}

// The files and the database of a finished run in `out`.
void expectOutputsAndDatabase(const fs::path& out) {
  for (const char* f :
       {"patterns/model_based.json", "patterns/fine_tuned.json", "patterns/session_01.json",
        "patterns/session_10.json", "recordings/session_01.csv",
        "recordings/evaluation_model_based.csv", "recordings/evaluation_fine_tuned.csv",
        "plots/learning_curve.svg", "plots/patterns.svg", "plots/session_cadence.svg",
        "plots/evaluation_cadence.svg", "fescycle.db"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  // a recording: header + 401 rows
  std::ifstream csv(out / "recordings/session_03.csv");
  std::string line;
  int rows = -1;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 401);
  // no staging folder left behind
  for (const auto& e : fs::directory_iterator(out.parent_path())) {
    EXPECT_EQ(e.path().filename().string().find(".run1.partial"), std::string::npos);
  }
  auto db = fes::store::Store::open((out / "fescycle.db").string());
  ASSERT_TRUE(db) << db.error();
  // ten sessions, three evaluations, six start-check rides
  EXPECT_EQ(db->countRows("sessions").value(), 19);
  EXPECT_EQ(db->countRows("evaluations").value(), 3)
      << "the start check's rides are no evaluations";
  const auto j = readJson(out / "report.json");
  int samples = 0;
  for (const auto& s : j["sessions"]) samples += s["samples"].get<int>();
  EXPECT_EQ(db->countRows("transitions").value(), j["transitions"].get<int>());
  // + the three evaluations: 401 rows each unless the safety layer stopped one early (a
  // stalled rider; on this reduced budget the fine-tuned pattern can be all ON)
  int evaluation_rows = 0;
  for (const char* name : {"model_based", "fine_tuned", "emg"}) {
    std::ifstream evaluation(out / ("recordings/evaluation_" + std::string(name) + ".csv"));
    int n = -1;
    while (std::getline(evaluation, line)) ++n;
    if (j[name]["stopped_by_safety"].get<bool>()) {
      EXPECT_LT(n, 401) << name;
    } else {
      EXPECT_EQ(n, 401) << name;
    }
    evaluation_rows += n;
  }
  // + the six start-check rides: 401 rows each for 10 s, fewer when the layer stopped one
  const auto check_rows = db->sessionIds(1).value();
  int start_check_rows = 0, start_check_rides = 0;
  for (const auto id : check_rows) {
    const auto ride = db->loadSession(id).value();
    if (ride.record.kind != fes::store::SessionKind::start_check) continue;
    ++start_check_rides;
    const int n = static_cast<int>(ride.recording.samples.size());
    EXPECT_TRUE(n == 401 || (ride.recording.stopped_by_safety && n < 401))
        << ride.recording.session;
    start_check_rows += n;
  }
  EXPECT_EQ(start_check_rides, 6);
  EXPECT_EQ(db->countRows("session_samples").value(), samples + evaluation_rows + start_check_rows);
  EXPECT_EQ(db->countRows("evaluations").value(), 3);
  EXPECT_EQ(db->countRows("training_runs").value(), 2);  // SAC, then CQL
  // each training run records the reward and settings that produced its pattern
  const auto sac = db->loadTrainingRun(1);
  const auto cql = db->loadTrainingRun(2);
  ASSERT_TRUE(sac && cql);
  const auto sac_settings = nlohmann::json::parse(sac->settings_json);
  const auto cql_settings = nlohmann::json::parse(cql->settings_json);
  EXPECT_EQ(sac_settings.at("seed"), 3);
  EXPECT_EQ(sac_settings.at("beta"), j["settings"]["beta"]);
  EXPECT_EQ(sac_settings.at("max_episodes"), 80);
  EXPECT_EQ(sac_settings.at("learners"), 2);
  EXPECT_EQ(sac_settings.at("cadence_input"), "scaled");
  EXPECT_EQ(cql_settings.at("finetune_beta"), j["settings"]["finetune_beta"]);
  EXPECT_EQ(cql_settings.at("gradient_steps"), 200);
  EXPECT_EQ(cql_settings.at("cql_weight"), j["settings"]["cql_weight"]);
  EXPECT_EQ(db->journalMode().value(), "wal");
}

// One test, two runs of the method (each run costs ~25 s of a 2-core CI machine's time, and
// ctest starts every test case in its own process, so separate cases would each pay for
// their own run): the first run's report, files and database are checked, then the same
// command into another folder must give the same result.
TEST(Headless, RunsTheMethodWritesItsOutputsAndTheSameSeedRepeatsIt) {
  const fs::path out = scratch("run1");
  fs::remove_all(out);
  const CliRun first =
      run("--headless --seed 3 --cyclist typical" + kReduced + " --out " + out.string());
  ASSERT_EQ(first.exit_code, 0) << first.err;
  {
    SCOPED_TRACE("the report has the documented structure and plausible numbers");
    expectDocumentedReport(first, out);
  }
  {
    SCOPED_TRACE("patterns, recordings, plots and the database are written");
    expectOutputsAndDatabase(out);
  }
  SCOPED_TRACE("the same seed gives the same result");
  const fs::path again = scratch("run2");
  fs::remove_all(again);
  const CliRun second =
      run("--headless --seed 3 --cyclist typical" + kReduced + " --out " + again.string());
  ASSERT_EQ(second.exit_code, 0) << second.err;
  auto a = readJson(out / "report.json"), b = readJson(again / "report.json");
  // wall-clock timings differ between runs; everything else must not
  for (nlohmann::json* j : {&a, &b}) {
    j->erase("timings_s");
    (*j)["finetune"].erase("wall_s");
  }
  EXPECT_EQ(a, b);
}

TEST(HeadlessInput, InvalidArgumentsExitWithTwoAndWriteNothing) {
  const fs::path out = scratch("bad");
  fs::remove_all(out);
  const std::string o = " --out " + out.string();
  CliRun r = run("--headless --cyclist nobody" + o);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--cyclist"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("typical"), std::string::npos) << "lists the allowed profiles: " << r.err;
  EXPECT_EQ(run("--headless --muscles 4" + o).exit_code, 2);
  EXPECT_EQ(run("--headless --seed -1" + o).exit_code, 2);
  EXPECT_EQ(run("--headless --finetune-steps 5" + o).exit_code, 2);
  EXPECT_EQ(run("--headless --evaluation-seconds 1000" + o).exit_code, 2);
  r = run("--headless --start-check-angles 33" + o);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--start-check-angles = 33 is outside the allowed range [0, 32]"),
            std::string::npos)
      << r.err;
  r = run("--headless --setup /nonexistent/setup.json" + o);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/setup.json"), std::string::npos) << r.err;
  r = run("--headless --emg " + std::string(FES_RESOURCES_DIR) + "/setups/default.json" + o);
  EXPECT_EQ(r.exit_code, 2) << "a setup file is not an EMG recording";
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
