// The reduced robustness study (the first two cases of `fescycle study robustness`, same
// seeds). A study, not a unit test: ~5 min of two cores, so it carries the ctest label
// `study` and runs with `ctest --preset study`, not in CI's `.ci/run` (25-min budget).
#include <gtest/gtest.h>

#include <cstdio>

#include "study/robustness.h"

namespace {

// The reduced robustness study: the first two cases of `fescycle study robustness`
// (default setup, 2 and 3 muscles, seeds 1 and 2), one test each so that each stays
// well inside the per-test timeout on two shared cores. The learned pattern starts from
// all 8 angles and reaches the 90 % of the direct-search baseline's cadence
// (measured 0.936 and 0.928 with the delayed actor; 0.930 and 0.919 with every update an
// actor step, candidates from episode 40 and the 10-s extraction ride; 0.924 and 0.919
// before those; 0.954 and 0.915 with the three learners before; the 20-case tables are
// in rl/TRAINING.md).
void expectReducedRobustnessCase(int muscles, uint64_t seed) {
  fes::study::RobustnessOptions o;
  o.muscle_settings = {muscles};
  o.seed = seed;
  const auto cases = fes::study::runRobustnessStudy({fes::Setup{}}, o);
  ASSERT_EQ(cases.size(), 1u);
  const auto& c = cases[0];
  std::printf(
      "%s %d muscles: learned %.1f RPM (%d/8), baseline %.1f RPM, ratio %.3f, "
      "%d episodes, train %.1f s\n",
      c.setup_name.c_str(), c.muscles, c.learned_score.mean_rpm, c.learned_score.rides_cycling,
      c.baseline_score.mean_rpm, c.ratio(), c.episodes, c.train_wall_s);
  EXPECT_EQ(c.learned_score.rides_cycling, 8);
  EXPECT_GE(c.ratio(), 0.90);
}

TEST(RobustnessStudy, DefaultSetupTwoMusclesStartsEverywhereAndKeepsItsLevel) {
  expectReducedRobustnessCase(2, 1);
}

TEST(RobustnessStudy, DefaultSetupThreeMusclesStartsEverywhereAndKeepsItsLevel) {
  expectReducedRobustnessCase(3, 2);
}

}  // namespace
