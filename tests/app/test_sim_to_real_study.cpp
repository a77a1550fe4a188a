// `fescycle study sim-to-real` through the binary on a reduced budget (issue "Step 3",
// acceptance 5): the options reach the pipeline and the JSON, the summary (wins, gains,
// riders not started) follows from the per-rider numbers by the study's rules, and a
// rider without usable data is a recorded result, not the end of the study.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "../support/cli_run.h"

namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  return fes::testing::scratchPath("fescycle_sim_to_real", name);
}

// The study run with `options`, writing scratch file `name`, and its JSON (null when the
// run did not exit 0; the failure is recorded).
struct StudyRun {
  fes::testing::CliRun run;
  nlohmann::json json;
};
StudyRun runStudy(const std::string& options, const std::string& name) {
  const fs::path out = scratch(name);
  fs::remove(out);
  StudyRun s{fes::testing::runFescycle("study sim-to-real " + options + " --out " + out.string(),
                                       scratch("")),
             nullptr};
  EXPECT_EQ(s.run.exit_code, 0) << s.run.err;
  if (s.run.exit_code == 0) {
    std::ifstream in(out);
    s.json = nlohmann::json::parse(in);
  }
  return s;
}

// below this a rider is not cycling (the study's rule, sim_to_real_command.cpp)
constexpr double kCyclingRpm = 5.0;

TEST(SimToRealStudy, ReducedRunRecordsItsOptionsAndASummaryThatFollowsFromTheRows) {
  const StudyRun study = runStudy(
      "--riders 3 --first-rider 5 --seed 2 --beta 0.25 --finetune-beta 0.5 --max-episodes 30 "
      "--finetune-steps 300 --cql-weight 1.5 --return-steps 4 --assisted-start --learners 2 "
      "--cadence-input rad-s",
      "study.json");
  ASSERT_FALSE(study.json.is_null());
  const auto& r = study.run;
  const auto& j = study.json;
  EXPECT_EQ(j.at("format"), "fescycle.sim-to-real/1");
  EXPECT_EQ(j.at("seed"), 2);
  EXPECT_DOUBLE_EQ(j.at("beta").get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(j.at("finetune_beta").get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j.at("cql_weight").get<double>(), 1.5);
  EXPECT_EQ(j.at("return_steps"), 4);
  EXPECT_EQ(j.at("assisted_start"), true);
  EXPECT_LE(j.at("model_based_episodes").get<int>(), 30);
  EXPECT_EQ(j.at("learners"), 2);
  EXPECT_EQ(j.at("cadence_input"), "rad-s");
  EXPECT_TRUE(j.at("kept_learner") == 0 || j.at("kept_learner") == 1);
  ASSERT_EQ(j.at("riders").size(), 3u);

  int wins = 0;
  double gain_sum = 0.0;
  std::vector<std::string> not_started;
  for (size_t k = 0; k < 3; ++k) {
    const auto& row = j["riders"][k];
    EXPECT_EQ(row.at("rider"), std::to_string(5 + k));
    const double mb = row.at("model_based_rpm"), ft = row.at("fine_tuned_rpm");
    const double gain = row.at("gain_percent");
    for (const double v : {mb, ft, gain, row.at("model_based_sd_rpm").get<double>(),
                           row.at("fine_tuned_sd_rpm").get<double>()}) {
      EXPECT_TRUE(std::isfinite(v)) << row.dump();
    }
    // a 30-s evaluation of a pattern on a virtual rider: between a stall and a sprint
    EXPECT_GT(mb, -5.0);
    EXPECT_LT(mb, 150.0);
    EXPECT_GT(ft, -5.0);
    EXPECT_LT(ft, 150.0);
    const double expected_gain = mb >= kCyclingRpm ? 100.0 * (ft / mb - 1.0) : 0.0;
    EXPECT_NEAR(gain, expected_gain, 1e-9) << row.dump();
    const bool comparable = std::max(mb, ft) >= kCyclingRpm;
    wins += comparable && ft > mb ? 1 : 0;
    if (!comparable) not_started.push_back(row.at("rider"));
    gain_sum += gain;
    // ten sessions of 10 s at 50 ms, two legs: at most 4,000 transitions; the assisted
    // second of each session is discarded
    const int transitions = row.at("transitions");
    EXPECT_GT(transitions, 0);
    EXPECT_LE(transitions, 4000 - 10 * 2 * 20);
    EXPECT_FALSE(row.at("fine_tuned").at("muscles").empty());
  }
  EXPECT_EQ(j.at("wins"), wins);
  EXPECT_NEAR(j.at("mean_gain_percent").get<double>(), gain_sum / 3.0, 1e-9);
  EXPECT_EQ(j.at("riders_not_started").get<std::vector<std::string>>(), not_started);
  EXPECT_NE(r.out.find("fine-tuned wins on " + std::to_string(wins) + " of 3 riders"),
            std::string::npos)
      << r.out;
}

// Rider 20 is one no session moves from a standstill (0.1 RPM with every pattern, measured
// in CQL.md); with the start-up samples discarded it leaves no transitions. The study
// records that rider as a result (no fine-tuned pattern, gain 0, no win) and goes on.
TEST(SimToRealStudy, RiderWithoutUsableSessionsIsRecordedAndTheStudyGoesOn) {
  const StudyRun study = runStudy(
      "--riders 2 --first-rider 19 --discard-start-up --max-episodes 30 --finetune-steps 100",
      "study_no_data.json");
  ASSERT_FALSE(study.json.is_null());
  const auto& r = study.run;
  const auto& j = study.json;
  ASSERT_EQ(j.at("riders").size(), 2u);
  EXPECT_FALSE(j["riders"][0].contains("error")) << j["riders"][0].dump();
  const auto& failed = j["riders"][1];
  EXPECT_EQ(failed.at("rider"), "20");
  EXPECT_NE(failed.at("error").get<std::string>().find("no usable transitions"), std::string::npos);
  EXPECT_EQ(failed.at("gain_percent"), 0.0);
  EXPECT_EQ(j.at("riders_without_result").get<std::vector<std::string>>(),
            std::vector<std::string>{"20"});
  EXPECT_EQ(j.at("discard_start_up"), true);
  EXPECT_NEAR(j.at("mean_gain_percent").get<double>(),
              j["riders"][0].at("gain_percent").get<double>() / 2.0, 1e-9);
  EXPECT_NE(r.out.find("no result"), std::string::npos) << r.out;
}

}  // namespace
