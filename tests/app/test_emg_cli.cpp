// `fescycle emg` run as a user would: the shipped example gives its known windows; bad
// recordings (wrong rate, missing column, NaN, too few revolutions) exit with 2, name the
// file, line, column and allowed range, and write nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../support/cli_run.h"
#include "emg/emg_recording.h"
#include "emg/synthetic_emg.h"

namespace {

namespace fs = std::filesystem;
using namespace fes;
using namespace fes::emg;

using fes::testing::CliRun;
using fes::testing::slurp;

fs::path scratch(const std::string& name) {
  return fes::testing::scratchPath("fescycle_emg_cli", name);
}

// `cd` into `cwd` first when given (for the default ./pattern.json)
CliRun run(const std::string& args, const fs::path& cwd = {}) {
  return fes::testing::runFescycle(args, scratch("").parent_path(), cwd);
}

const std::string kExample = std::string(FES_RESOURCES_DIR) + "/emg/example_recording.csv";

double circularError(double a, double b) { return std::abs(std::remainder(a - b, 360.0)); }

TEST(EmgCli, ExampleRecordingGivesItsTrueWindowsAsAPatternFile) {
  const fs::path out = scratch("example_pattern.json");
  fs::remove(out);
  const CliRun r = run("emg --recording " + kExample + " --out " + out.string() + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto summary = nlohmann::json::parse(r.out);
  EXPECT_EQ(summary["format"], "fescycle.emg-summary/1");
  EXPECT_NEAR(summary["sample_rate_hz"].get<double>(), 500.0, 0.01);
  EXPECT_GT(summary["revolutions"].get<double>(), 19.0);
  ASSERT_EQ(summary["channels"].size(), 4u);
  for (const auto& c : summary["channels"]) {
    EXPECT_TRUE(c["used"].get<bool>()) << c.dump();
    EXPECT_GE(c["revolutions"].get<int>(), 17) << c.dump();
    EXPECT_GT(c["on_sd_deg"].get<double>(), 0.0);
  }
  const auto pattern = nlohmann::json::parse(slurp(out));
  EXPECT_EQ(pattern["format"], "fescycle.pattern/1");
  EXPECT_EQ(pattern["name"], "emg-based");
  const std::string description = pattern["description"];
  EXPECT_NE(description.find("example_recording.csv"), std::string::npos) << description;
  EXPECT_NE(description.find("revolutions"), std::string::npos) << description;
  // the truth the example was generated with (resources/emg/README.md)
  const SyntheticEmgSpec spec = exampleRecordingSpec();
  ASSERT_EQ(pattern["muscles"].size(), 3u);
  double worst = 0.0;
  for (const auto& w : pattern["muscles"]) {
    for (const SyntheticChannel& truth : spec.channels) {
      if (toString(truth.muscle) != w["name"].get<std::string>()) continue;
      worst = std::max({worst, circularError(w["on_deg"].get<double>(), truth.on_deg),
                        circularError(w["off_deg"].get<double>(), truth.off_deg)});
    }
  }
  EXPECT_LT(worst, 5.0);
  std::printf("example through the CLI: worst ON/OFF error %.2f deg\n", worst);
}

TEST(EmgCli, WritesPatternJsonInTheCurrentFolderByDefaultAndPrintsASummary) {
  const fs::path dir = scratch("default_out");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const CliRun r = run("emg --recording " + kExample + " --name rider7", dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("quadriceps"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wrote pattern.json"), std::string::npos) << r.out;
  const auto pattern = nlohmann::json::parse(slurp(dir / "pattern.json"));
  EXPECT_EQ(pattern["name"], "rider7");
}

// Each bad recording: exit 2, the message names the file and the given parts, and the
// pattern file is not written.
void expectRejected(const std::string& csv, const std::string& file,
                    std::initializer_list<const char*> parts) {
  const fs::path recording = scratch(file);
  std::ofstream(recording) << csv;
  const fs::path out = scratch("never_" + file + ".json");
  fs::remove(out);
  const CliRun r = run("emg --recording " + recording.string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(recording.string()), std::string::npos) << r.err;
  for (const char* part : parts) EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "nothing may be written for invalid input";
  EXPECT_TRUE(r.out.empty()) << r.out;
}

SyntheticEmgSpec smallSpec() {
  SyntheticEmgSpec spec;
  spec.seconds = 6.0;
  spec.channels = {{MuscleGroup::quadriceps, Side::right, 300.0, 80.0, 0.6}};
  return spec;
}

TEST(EmgCli, RejectsAnotherSamplingRateNamingTheMeasuredRate) {
  SyntheticEmgSpec spec = smallSpec();
  spec.sample_rate_hz = 1000.0;
  expectRejected(
      formatEmgCsv(synthesizeEmgRecording(spec)), "rate_1000.csv",
      {"column 1 (time_s)", "measured sampling rate is 1000.00 Hz", "500 Hz", "497.5 to 502.5 Hz"});
}

TEST(EmgCli, RejectsAMissingCrankAngleColumn) {
  std::string csv = formatEmgCsv(synthesizeEmgRecording(smallSpec()));
  std::string without;
  std::istringstream in(csv);
  for (std::string line; std::getline(in, line);) {
    const std::size_t first = line.find(','), second = line.find(',', first + 1);
    without += line.substr(0, first) + line.substr(second) + "\n";  // drop column 2
  }
  expectRejected(without, "no_crank.csv",
                 {"line 1, column 2", "expected \"crank_angle_deg\"", "[0, 360)"});
}

TEST(EmgCli, RejectsANotANumberSample) {
  std::string csv = formatEmgCsv(synthesizeEmgRecording(smallSpec()));
  std::istringstream in(csv);
  std::string edited, line;
  for (int l = 1; std::getline(in, line); ++l) {
    if (l == 1234) line = line.substr(0, line.rfind(',')) + ",NaN";
    edited += line + "\n";
  }
  expectRejected(edited, "nan.csv",
                 {"line 1234, column 3 (quadriceps_right)", "\"NaN\"", "not a finite number"});
}

TEST(EmgCli, RejectsTooFewRevolutions) {
  SyntheticEmgSpec spec = smallSpec();
  spec.seconds = 2.0;
  spec.cadence_swing_rpm = 0.0;
  expectRejected(formatEmgCsv(synthesizeEmgRecording(spec)), "short.csv",
                 {"column 2 (crank_angle_deg)", "2.00 revolutions", "at least 3 complete"});
}

TEST(EmgCli, RejectsARecordingWithoutAnyBurst) {
  SyntheticEmgSpec spec = smallSpec();
  spec.channels[0].amplitude_mV = 0.0;
  expectRejected(formatEmgCsv(synthesizeEmgRecording(spec)), "silent.csv",
                 {"quadriceps_right", "no crank-locked burst"});
}

TEST(EmgCli, RejectsBadArguments) {
  EXPECT_EQ(run("emg").exit_code, 2);  // --recording is required
  const CliRun missing = run("emg --recording /nonexistent/ride.csv");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/ride.csv"), std::string::npos) << missing.err;
  EXPECT_EQ(run("emg --recording " + kExample + " --name ''").exit_code, 2);
  EXPECT_EQ(run("emg --recording " + kExample + " --frobnicate").exit_code, 2);
  const CliRun unwritable =
      run("emg --recording " + kExample + " --out /nonexistent/dir/pattern.json");
  EXPECT_EQ(unwritable.exit_code, 1) << "a run-time I/O failure, not invalid input";
}

}  // namespace
