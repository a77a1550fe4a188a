// `fescycle study sim-to-real` through the binary on a reduced budget (issue "Step 3",
// acceptance 5; issue 18): the options reach the pipeline and the JSON, the control
// rider comes first, each rider is evaluated from three start angles, the verdict (win:
// a gain beyond the repeat spread and no new start failure), the start check's choice
// and the group summaries follow from the per-rider numbers, and a rider without usable
// data is a recorded result, not the end of the study.
#include <gtest/gtest.h>

#include <algorithm>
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

// below this a rider is not cycling (the study's rule, study/sim_to_real.h)
constexpr double kCyclingRpm = 5.0;

// a start failure (below kCyclingRpm) counts as 0 RPM
double meanOf(const nlohmann::json& list) {
  double sum = 0.0;
  for (const auto& v : list) sum += v.get<double>() >= kCyclingRpm ? v.get<double>() : 0.0;
  return sum / static_cast<double>(list.size());
}

// over the repeats that started
double rangeOf(const nlohmann::json& list) {
  double lo = 1e9, hi = -1e9;
  for (const auto& v : list) {
    if (v.get<double>() < kCyclingRpm) continue;
    lo = std::min(lo, v.get<double>());
    hi = std::max(hi, v.get<double>());
  }
  return hi < lo ? 0.0 : hi - lo;
}

// start angles the model-based repeats started from and the fine-tuned ones did not
int newStartFailures(const nlohmann::json& mb, const nlohmann::json& ft) {
  int n = 0;
  for (size_t k = 0; k < mb.size(); ++k) {
    n += mb[k].get<double>() >= kCyclingRpm && ft[k].get<double>() < kCyclingRpm ? 1 : 0;
  }
  return n;
}

// the study's win rule on two lists of per-start cadences
bool wins(const nlohmann::json& mb, const nlohmann::json& ft) {
  const double m = meanOf(mb), f = meanOf(ft);
  return std::max(m, f) >= kCyclingRpm && newStartFailures(mb, ft) == 0 &&
         f - m > std::max(rangeOf(mb), rangeOf(ft));
}

// the study's loss rule: a new start failure, or slower beyond the spread
bool loses(const nlohmann::json& mb, const nlohmann::json& ft) {
  const double m = meanOf(mb), f = meanOf(ft);
  return std::max(m, f) >= kCyclingRpm &&
         (newStartFailures(mb, ft) > 0 || m - f > std::max(rangeOf(mb), rangeOf(ft)));
}

const nlohmann::json* groupSummary(const nlohmann::json& j, const std::string& group) {
  for (const auto& g : j.at("summary")) {
    if (g.at("group") == group) return &g;
  }
  return nullptr;
}

TEST(SimToRealStudy, ReducedRunRecordsItsOptionsAndASummaryThatFollowsFromTheRows) {
  const StudyRun study = runStudy(
      "--control --riders 2 --first-rider 10 --seed 2 --beta 0.25 --finetune-beta 0.5 "
      "--max-episodes 30 --finetune-steps 300 --cql-weight 1.5 --return-steps 4 "
      "--assisted-start --learners 2 --cadence-input rad-s --start-check --check-angles 6",
      "study.json");
  ASSERT_FALSE(study.json.is_null());
  const auto& r = study.run;
  const auto& j = study.json;
  EXPECT_EQ(j.at("format"), "fescycle.sim-to-real/3");
  EXPECT_EQ(j.at("start_check"), true);
  EXPECT_EQ(j.at("check_angles"), 6);
  EXPECT_EQ(j.at("seeds"), nlohmann::json::array({2}));
  EXPECT_EQ(j.at("repeats"), 3);
  EXPECT_DOUBLE_EQ(j.at("beta").get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(j.at("finetune_beta").get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j.at("cql_weight").get<double>(), 1.5);
  EXPECT_EQ(j.at("return_steps"), 4);
  EXPECT_EQ(j.at("assisted_start"), true);
  ASSERT_EQ(j.at("model_based").size(), 1u);
  EXPECT_LE(j["model_based"][0].at("episodes").get<int>(), 30);
  EXPECT_EQ(j.at("learners"), 2);
  EXPECT_EQ(j.at("cadence_input"), "rad-s");
  const int kept = j["model_based"][0].at("kept_learner");
  EXPECT_TRUE(kept == 0 || kept == 1);
  ASSERT_EQ(j.at("riders").size(), 3u);

  // the control first, then rider 10 (the selection riders 1-10) and 11 (held out)
  const std::vector<std::pair<std::string, std::string>> expected{
      {"model", "control"}, {"10", "riders 1-10"}, {"11", "held-out"}};
  for (size_t k = 0; k < 3; ++k) {
    const auto& row = j["riders"][k];
    EXPECT_EQ(row.at("rider"), expected[k].first);
    EXPECT_EQ(row.at("group"), expected[k].second);
    EXPECT_EQ(row.at("seed"), 2);
    EXPECT_EQ(row.at("start_deg"), nlohmann::json::array({0.0, 120.0, 240.0}));
    const auto& mb_runs = row.at("model_based_rpm_per_start");
    const auto& ft_runs = row.at("fine_tuned_rpm_per_start");
    ASSERT_EQ(mb_runs.size(), 3u);
    ASSERT_EQ(ft_runs.size(), 3u);
    for (const auto* runs : {&mb_runs, &ft_runs}) {
      for (const auto& v : *runs) {
        // a 30-s evaluation of a pattern on a virtual rider: between a stall and a sprint
        EXPECT_GT(v.get<double>(), -5.0) << row.dump();
        EXPECT_LT(v.get<double>(), 150.0) << row.dump();
      }
    }
    // the fine-tuned pattern's own verdict, start failures as 0 RPM
    const double mb = meanOf(mb_runs), ft = meanOf(ft_runs);
    const double ft_spread = std::max(rangeOf(mb_runs), rangeOf(ft_runs));
    const int new_failures = newStartFailures(mb_runs, ft_runs);
    const double ft_gain = mb >= kCyclingRpm ? 100.0 * (ft / mb - 1.0) : 0.0;
    EXPECT_NEAR(row.at("fine_tuned_gain_percent").get<double>(), ft_gain, 1e-9) << row.dump();
    EXPECT_EQ(row.at("fine_tuned_win"), wins(mb_runs, ft_runs)) << row.dump();
    EXPECT_EQ(row.at("fine_tuned_loss"), loses(mb_runs, ft_runs)) << row.dump();
    // the start check: both patterns from 30, 90, ..., 330 deg (--check-angles 6);
    // fine-tuned delivered unless it loses those rides by the same rule
    EXPECT_EQ(row.at("check_start_deg"),
              nlohmann::json::array({30.0, 90.0, 150.0, 210.0, 270.0, 330.0}));
    EXPECT_EQ(row.at("check_model_based_rpm").size(), 6u);
    const bool delivered_ft =
        !loses(row.at("check_model_based_rpm"), row.at("check_fine_tuned_rpm"));
    EXPECT_EQ(row.at("delivered"), delivered_ft ? "fine_tuned" : "model_based") << row.dump();
    // the delivered pattern's verdict: the fine-tuned one's, or none (the model-based
    // pattern against itself)
    EXPECT_NEAR(row.at("model_based_rpm").get<double>(), mb, 1e-9);
    EXPECT_NEAR(row.at("fine_tuned_rpm").get<double>(), delivered_ft ? ft : mb, 1e-9);
    const double gain = row.at("gain_percent");
    EXPECT_NEAR(gain, delivered_ft ? ft_gain : 0.0, 1e-9) << row.dump();
    EXPECT_EQ(row.at("win"), delivered_ft && wins(mb_runs, ft_runs)) << row.dump();
    EXPECT_EQ(row.at("new_start_failures"), delivered_ft ? new_failures : 0) << row.dump();
    EXPECT_NEAR(row.at("spread_rpm").get<double>(), delivered_ft ? ft_spread : rangeOf(mb_runs),
                1e-9);
    // ten sessions of 10 s at 50 ms, two legs: at most 4,000 transitions; the assisted
    // second of each session is discarded
    const int transitions = row.at("transitions");
    EXPECT_GT(transitions, 0);
    EXPECT_LE(transitions, 4000 - 10 * 2 * 20);
    EXPECT_FALSE(row.at("fine_tuned").at("muscles").empty());
    // one summary per group, here of one rider each
    const nlohmann::json* g = groupSummary(j, expected[k].second);
    ASSERT_NE(g, nullptr) << expected[k].second;
    EXPECT_EQ(g->at("riders"), 1);
    EXPECT_EQ(g->at("wins"), row.at("win").get<bool>() ? 1 : 0);
    EXPECT_EQ(g->at("start_check_kept_model_based"), delivered_ft ? 0 : 1);
    EXPECT_NEAR(g->at("mean_gain_percent").get<double>(), gain, 1e-9);
    EXPECT_NE(r.out.find(expected[k].second), std::string::npos) << r.out;
  }
  EXPECT_NE(r.out.find("held-out    seed all   1 riders: fine-tuned wins"), std::string::npos)
      << r.out;
}

// Rider 20 is one no session moves from a standstill (0.1 RPM with every pattern, measured
// in CQL.md); with the start-up samples discarded it leaves no transitions. The study
// records that rider as a result (no fine-tuned pattern, gain 0, no win) and goes on.
TEST(SimToRealStudy, RiderWithoutUsableSessionsIsRecordedAndTheStudyGoesOn) {
  const StudyRun study = runStudy(
      "--riders 2 --first-rider 19 --repeats 1 --discard-start-up --max-episodes 30 "
      "--finetune-steps 100 --ceiling 12 --ceiling-same-widths",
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
  EXPECT_EQ(j.at("discard_start_up"), true);
  const nlohmann::json* held_out = groupSummary(j, "held-out");
  ASSERT_NE(held_out, nullptr);
  EXPECT_EQ(held_out->at("riders"), 2);
  EXPECT_EQ(held_out->at("without_result"), 1);
  EXPECT_NEAR(held_out->at("mean_gain_percent").get<double>(),
              j["riders"][0].at("gain_percent").get<double>() / 2.0, 1e-9);
  EXPECT_NE(r.out.find("no result"), std::string::npos) << r.out;

  // the ceiling search (--ceiling 12 --ceiling-same-widths) on the rider with a result
  EXPECT_EQ(j.at("ceiling_candidates"), 12);
  EXPECT_EQ(j.at("ceiling_same_widths"), true);
  EXPECT_EQ(j.at("ceiling_objective"), "cadence");
  EXPECT_FALSE(failed.contains("ceiling"));
  const auto& row = j["riders"][0];
  ASSERT_TRUE(row.contains("ceiling")) << row.dump();
  const auto& c = row.at("ceiling");
  ASSERT_EQ(c.at("rpm_per_start").size(), 1u);
  EXPECT_NEAR(c.at("rpm").get<double>(), meanOf(c.at("rpm_per_start")), 1e-9);
  EXPECT_EQ(c.at("objective"), "cadence");
  ASSERT_EQ(c.at("reward_per_start").size(), 1u);
  EXPECT_DOUBLE_EQ(c.at("reward").get<double>(), c.at("reward_per_start")[0].get<double>());
  // the reward is the cadence in rad/s less the stimulation's price: below the cadence
  EXPECT_LT(c.at("reward").get<double>(),
            c.at("rpm").get<double>() * 2.0 * 3.141592653589793 / 60.0);
  EXPECT_EQ(row.at("model_based_reward_per_start").size(), 1u);
  const int evaluations = c.at("evaluations");
  EXPECT_GE(evaluations, 2) << "the model-based and the fine-tuned pattern";
  EXPECT_LE(evaluations, 12);
  const double mb = row.at("model_based_rpm");
  const bool started = mb >= kCyclingRpm;
  EXPECT_NEAR(c.at("gain_percent").get<double>(),
              started ? 100.0 * (c.at("rpm").get<double>() / mb - 1.0) : 0.0, 1e-9);
  // same widths: each window of the ceiling is one of a start pattern's, moved (to the
  // whole degree, and never wider than 359 deg)
  const auto width = [](const nlohmann::json& w) {
    const double deg =
        std::fmod(w.at("off_deg").get<double>() - w.at("on_deg").get<double>() + 360.0, 360.0);
    return std::clamp(std::round(deg), 1.0, 359.0);
  };
  const auto& windows = c.at("pattern").at("muscles");
  const auto& ft_windows = row.at("fine_tuned").at("muscles");
  const auto& mb_windows = j["model_based"][0].at("model_based").at("muscles");
  ASSERT_EQ(windows.size(), ft_windows.size());
  bool like_ft = true, like_mb = true;
  for (size_t i = 0; i < windows.size(); ++i) {
    like_ft = like_ft && std::abs(width(windows[i]) - width(ft_windows[i])) < 1e-9;
    like_mb = like_mb && std::abs(width(windows[i]) - width(mb_windows[i])) < 1e-9;
  }
  EXPECT_TRUE(like_ft || like_mb) << c.dump();
  EXPECT_EQ(held_out->at("ceiling_riders"), started ? 1 : 0);
  EXPECT_NEAR(held_out->at("mean_ceiling_gain_percent").get<double>(),
              started ? c.at("gain_percent").get<double>() : 0.0, 1e-9);
  EXPECT_NE(r.out.find("ceiling"), std::string::npos) << r.out;
}

}  // namespace
