// Runs the real fescycle binary: exit codes, JSON output, error messages, files.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../support/cli_run.h"

namespace {

namespace fs = std::filesystem;

using fes::testing::CliRun;

CliRun run(const std::string& args) {
  return fes::testing::runFescycle(
      args, fs::temp_directory_path() / ("fescycle_cli_" + std::to_string(::getpid())));
}

std::string res(const std::string& rel) { return std::string(FES_RESOURCES_DIR) + "/" + rel; }

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("fescycle_cli_files_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

TEST(Cli, SimulateJsonReportsCadenceRevolutionsAndLoopError) {
  const CliRun r = run("simulate --setup " + res("setups/default.json") + " --pattern " +
                       res("patterns/default.json") + " --seconds 6 --start-deg 90 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"mean_rpm", "revolutions", "max_loop_error_m"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_TRUE(std::isfinite(j[key].get<double>())) << key;
  }
  EXPECT_GT(j["mean_rpm"].get<double>(), 20.0);
  EXPECT_LT(j["mean_rpm"].get<double>(), 80.0);
  EXPECT_GT(j["revolutions"].get<double>(), 2.0);
  EXPECT_LT(j["max_loop_error_m"].get<double>(), 1e-3);
}

TEST(Cli, SimulatePrintsAHumanSummaryWithoutJson) {
  const CliRun r = run("simulate --seconds 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("mean cadence"), std::string::npos);
  EXPECT_NE(r.out.find("loop-closure error"), std::string::npos);
}

TEST(Cli, InvalidSetupExitsWithTwoAndNamesFileFieldAndRange) {
  const fs::path bad = scratch("bad_setup.json");
  std::ifstream in(res("setups/default.json"));
  auto j = nlohmann::json::parse(in);
  j["crank_arm_m"] = 0.5;
  std::ofstream(bad) << j.dump(2);
  const fs::path trace = scratch("never.csv");
  fs::remove(trace);
  const CliRun r =
      run("simulate --setup " + bad.string() + " --seconds 2 --trace " + trace.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("crank_arm_m"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0.5"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(trace)) << "nothing may be written for invalid input";
}

TEST(Cli, MissingPatternFileExitsWithTwo) {
  const CliRun r = run("simulate --pattern /nonexistent/pattern.json --seconds 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/pattern.json"), std::string::npos) << r.err;
}

TEST(Cli, OutOfRangeArgumentsExitWithTwo) {
  EXPECT_EQ(run("simulate --seconds -3").exit_code, 2);
  EXPECT_EQ(run("simulate --seconds abc").exit_code, 2);
  EXPECT_EQ(run("simulate --start-deg 400").exit_code, 2);
  EXPECT_EQ(run("frobnicate").exit_code, 2);
}

TEST(Cli, TraceIsACompleteCsv) {
  const fs::path trace = scratch("trace.csv");
  const CliRun r = run("simulate --seconds 1 --trace " + trace.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(trace);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("time_s,crank_deg,cadence_rpm", 0), 0u);
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 40);  // 1 s at one row per 25 ms
}

}  // namespace

namespace {

TEST(CliTrain, WritesPatternAndTrainingFiles) {
  const fs::path out = scratch("train_out");
  fs::remove_all(out);
  const CliRun r = run("train --max-episodes 50 --seed 1 --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("episode"), std::string::npos) << "progress on stderr";
  std::ifstream t(out / "training.json");
  const auto j = nlohmann::json::parse(t);
  for (const char* key :
       {"episode_returns", "test_returns", "episodes", "plateau_episode", "wall_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_LE(j["episodes"].get<int>(), 50);
  EXPECT_EQ(j["episode_returns"].size(), j["episodes"].get<size_t>());
  // two scaled SAC learners by default; the kept one's curves are the ones above
  ASSERT_EQ(j["learners"].size(), 2u);
  const int kept = j["kept_learner"].get<int>();
  ASSERT_TRUE(kept >= 0 && kept < 2);
  EXPECT_EQ(j["learners"][kept]["episodes"], j["episodes"]);
  EXPECT_EQ(j["learners"][0]["seed"], 1);
  EXPECT_NE(j["learners"][1]["seed"], 1);
  EXPECT_EQ(j["learners"][0]["cadence_input"], "scaled");
  EXPECT_EQ(j["learners"][1]["cadence_input"], "scaled");
  std::ifstream p(out / "pattern.json");
  const auto pj = nlohmann::json::parse(p);
  EXPECT_EQ(pj["format"], "fescycle.pattern/1");
}

TEST(CliTrain, InvalidArgumentsExitWithTwoAndWriteNothing) {
  const fs::path out = scratch("train_bad");
  fs::remove_all(out);
  const CliRun r = run("train --muscles 4 --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--muscles"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(run("train --beta -1 --out " + out.string()).exit_code, 2);
  EXPECT_EQ(run("train --seed x --out " + out.string()).exit_code, 2);
  EXPECT_EQ(run("train").exit_code, 2);  // --out is required
  for (const char* bad : {"--learners 0", "--learners 9", "--learners 1.5", "--cadence-input x"}) {
    const CliRun b = run(std::string("train ") + bad + " --out " + out.string());
    EXPECT_EQ(b.exit_code, 2) << bad;
    const std::string option = std::string(bad).substr(0, std::string(bad).find(' '));
    EXPECT_NE(b.err.find(option), std::string::npos) << bad << ": " << b.err;
    EXPECT_FALSE(fs::exists(out)) << bad;
  }
}

// The robustness study rejects bad options before any training: exit 2, the option and
// its allowed range named, no table file.
TEST(CliStudy, InvalidRobustnessOptionsExitWithTwoAndWriteNothing) {
  const fs::path out = scratch("study_bad.json");
  fs::remove(out);
  for (const char* bad : {"--beta 11", "--beta -0.5", "--beta x", "--limit 0", "--muscles 4",
                          "--seed x", "--learners 0", "--cadence-input radians"}) {
    const CliRun r = run(std::string("study robustness ") + bad + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << bad;
    const std::string option = std::string(bad).substr(0, std::string(bad).find(' '));
    EXPECT_NE(r.err.find(option), std::string::npos) << bad << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << bad;
  }
  const CliRun beta = run("study robustness --beta 11");
  EXPECT_NE(beta.err.find("[0, 10]"), std::string::npos) << beta.err;
  EXPECT_EQ(run("study nonsense").exit_code, 2);
}

// The sim-to-real study and the headless pipeline check their fine-tuning options before
// any work: exit 2, the option and its allowed range named, nothing written.
TEST(CliStudy, InvalidFineTuningOptionsExitWithTwoAndWriteNothing) {
  const fs::path out = scratch("sim_to_real_bad.json");
  fs::remove(out);
  for (const char* bad : {"--return-steps 0",
                          "--return-steps 201",
                          "--return-steps 2.5",
                          "--cql-weight -1",
                          "--cql-weight 101",
                          "--riders 0",
                          "--beta -0.1",
                          "--beta 11",
                          "--beta nan",
                          "--finetune-steps 100.5",
                          "--riders 2.5",
                          "--max-episodes 9",
                          "--finetune-beta -1",
                          "--learners 9",
                          "--cadence-input none",
                          "--ceiling 5",
                          "--ceiling 1001",
                          "--ceiling-same-widths",
                          "--ceiling-reward",
                          "--check-angles 6",
                          "--check-angles 4 --start-check",
                          "--check-angles 15 --start-check"}) {
    const CliRun r = run(std::string("study sim-to-real ") + bad + " --out " + out.string());
    EXPECT_EQ(r.exit_code, 2) << bad;
    const std::string option = std::string(bad).substr(0, std::string(bad).find(' '));
    EXPECT_NE(r.err.find(option), std::string::npos) << bad << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << bad;
  }
  EXPECT_NE(run("study sim-to-real --return-steps 0").err.find("[1, 200]"), std::string::npos);
  EXPECT_NE(run("study sim-to-real --beta 11").err.find("[0, 10]"), std::string::npos);
  const fs::path report_dir = scratch("headless_bad_return_steps");
  fs::remove_all(report_dir);
  const CliRun headless = run("--headless --return-steps 0 --out " + report_dir.string());
  EXPECT_EQ(headless.exit_code, 2);
  EXPECT_NE(headless.err.find("--return-steps"), std::string::npos) << headless.err;
  EXPECT_NE(headless.err.find("[1, 200]"), std::string::npos) << headless.err;
  EXPECT_FALSE(fs::exists(report_dir));
  const CliRun beta = run("--headless --finetune-beta 10.5 --out " + report_dir.string());
  EXPECT_EQ(beta.exit_code, 2);
  EXPECT_NE(beta.err.find("--finetune-beta"), std::string::npos) << beta.err;
  EXPECT_NE(beta.err.find("[0, 10]"), std::string::npos) << beta.err;
  EXPECT_FALSE(fs::exists(report_dir));
}

}  // namespace
