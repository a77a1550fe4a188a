// Learning the model-based pattern: determinism, and the reduced robustness study that
// runs in CI (the first cases of `fescycle study robustness`, same seeds).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "rl/trainer.h"
#include "search/direct_search.h"
#include "study/robustness.h"

namespace {

const fes::CyclingModel& model() {
  static const fes::CyclingModel m = fes::CyclingModel::build(fes::Setup{}).value();
  return m;
}

TEST(Trainer, SameSeedGivesAByteIdenticalPattern) {
  fes::rl::TrainingOptions o;
  o.seed = 7;
  o.max_episodes = 30;
  const auto a = fes::rl::trainModelBasedPattern(model(), o);
  const auto b = fes::rl::trainModelBasedPattern(model(), o);
  EXPECT_EQ(fes::toJson(a.extracted.pattern), fes::toJson(b.extracted.pattern));
  EXPECT_EQ(a.episode_returns, b.episode_returns);
  EXPECT_EQ(a.test_returns, b.test_returns);
  EXPECT_EQ(a.agent, b.agent);
  o.seed = 8;
  const auto c = fes::rl::trainModelBasedPattern(model(), o);
  EXPECT_NE(a.episode_returns, c.episode_returns);
}

TEST(Trainer, RecordsEpisodesTestsAndStopsOnItsBudgetOrPlateau) {
  fes::rl::TrainingOptions o;
  o.max_episodes = 20;
  o.min_episodes = 20;
  int calls = 0;
  o.progress = [&](int, int, double, double, double) { ++calls; };
  const auto r = fes::rl::trainModelBasedPattern(model(), o);
  EXPECT_EQ(r.episodes, 20);
  EXPECT_EQ(calls, 20);
  EXPECT_EQ(r.episode_returns.size(), 20u);
  ASSERT_EQ(r.test_returns.size(), 4u);  // a test every 5 episodes
  EXPECT_EQ(r.test_episodes, (std::vector<int>{5, 10, 15, 20}));
  EXPECT_GT(r.update_s, 0.0);
  EXPECT_GT(r.simulation_s, 0.0);
  for (double v : r.episode_returns) EXPECT_TRUE(std::isfinite(v));
}

// With a penalty far above the cadence every return is negative; the best tested
// policy must still be kept (a relative "within 90 % of the best" once excluded it).
TEST(Trainer, KeepsTheBestTestedPolicyWhenReturnsAreNegative) {
  fes::rl::TrainingOptions o;
  o.beta = 10.0;
  o.max_episodes = 10;
  o.min_episodes = 10;
  const auto r = fes::rl::trainModelBasedPattern(model(), o);
  ASSERT_EQ(r.test_returns.size(), 2u);
  EXPECT_LT(std::max(r.test_returns[0], r.test_returns[1]), 0.0);
  EXPECT_FALSE(r.agent.empty());
  EXPECT_TRUE(r.selected_episode == 5 || r.selected_episode == 10) << r.selected_episode;
}

TEST(Trainer, CancellationStopsPromptly) {
  std::atomic<bool> cancel{false};
  fes::rl::TrainingOptions o;
  o.cancel = &cancel;
  o.progress = [&](int episode, int, double, double, double) {
    if (episode == 3) cancel = true;
  };
  const auto r = fes::rl::trainModelBasedPattern(model(), o);
  EXPECT_TRUE(r.cancelled);
  EXPECT_EQ(r.episodes, 3);
}

// The reduced robustness study (first two cases of `fescycle study robustness`, same
// seeds): the learned pattern starts from all 8 angles. The target of 90 % of
// the direct-search baseline's cadence is met for two muscles (0.906) but NOT for three
// (0.819; at beta 1 the learned windows stay narrower, see the issue note); this guards
// the present level, 78 %, against regressions.
TEST(RobustnessStudy, DefaultSetupLearnedPatternsStartEverywhereAndKeepTheirLevel) {
  fes::study::RobustnessOptions o;
  const auto cases = fes::study::runRobustnessStudy({fes::Setup{}}, o);
  ASSERT_EQ(cases.size(), 2u);
  for (const auto& c : cases) {
    std::printf(
        "%s %d muscles: learned %.1f RPM (%d/8), baseline %.1f RPM, ratio %.3f, "
        "%d episodes, train %.1f s\n",
        c.setup_name.c_str(), c.muscles, c.learned_score.mean_rpm, c.learned_score.rides_cycling,
        c.baseline_score.mean_rpm, c.ratio(), c.episodes, c.train_wall_s);
    EXPECT_EQ(c.learned_score.rides_cycling, 8) << c.muscles;
    EXPECT_GE(c.ratio(), 0.78) << c.muscles;
  }
}

}  // namespace
