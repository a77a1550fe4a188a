// The direct-search baseline (engine/search): it beats the hand-found default pattern,
// is deterministic for any thread count, handles three muscles and cancellation, and
// produces valid (wrapping) patterns; pattern evaluation is the same on any thread count.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "search/direct_search.h"

namespace {

const fes::CyclingModel& defaultModel() {
  static const fes::CyclingModel model = [] {
    const auto setup = fes::loadSetup(std::string(FES_RESOURCES_DIR) + "/setups/default.json");
    EXPECT_TRUE(setup) << setup.error();
    auto built = fes::CyclingModel::build(setup.value());
    EXPECT_TRUE(built) << built.error();
    return std::move(built).value();
  }();
  return model;
}

// The default two-muscle search on the default setup, run once for several tests.
const fes::DirectSearchResult& defaultTwoMuscleResult() {
  static const fes::DirectSearchResult result = [] {
    fes::DirectSearchOptions options;
    int last = 0;
    options.progress = [&](int evaluations, double) {
      EXPECT_GT(evaluations, last);  // progress counts up
      last = evaluations;
    };
    return fes::directSearchPattern(defaultModel(), options);
  }();
  return result;
}

std::string describe(const fes::Pattern& pattern) {
  std::string text;
  for (const auto& w : pattern.muscles) {
    char buffer[96];
    std::snprintf(buffer, sizeof buffer, "%s %g->%g  ", fes::toString(w.muscle), w.on_deg,
                  w.off_deg);
    text += buffer;
  }
  return text;
}

fes::DirectSearchOptions smallBudget(int muscles, int budget, int threads) {
  fes::DirectSearchOptions options;
  options.muscles = muscles;
  options.max_evaluations = budget;
  options.threads = threads;
  return options;
}

// 1. The search finds at least the hand-found default pattern (within 1 RPM) and starts
// from at least 7 of 8 standstill start angles.
TEST(DirectSearch, BeatsTheHandFoundDefaultPatternOnTheDefaultSetup) {
  const auto& model = defaultModel();
  const auto hand = fes::loadPattern(std::string(FES_RESOURCES_DIR) + "/patterns/default.json");
  ASSERT_TRUE(hand) << hand.error();
  const fes::PatternScore hand_score = fes::evaluatePattern(model, hand.value());
  const auto& result = defaultTwoMuscleResult();
  std::printf("hand-found default: %s%.2f RPM, %d/%d rides cycling\n",
              describe(hand.value()).c_str(), hand_score.mean_rpm, hand_score.rides_cycling,
              hand_score.rides);
  std::printf("direct search:      %s%.2f RPM, %d/%d rides cycling, %d evaluations, %.1f s\n",
              describe(result.pattern).c_str(), result.score.mean_rpm, result.score.rides_cycling,
              result.score.rides, result.evaluations, result.wall_s);
  EXPECT_GE(result.score.mean_rpm, hand_score.mean_rpm - 1.0);
  EXPECT_GE(result.score.rides_cycling, 7);
  EXPECT_EQ(result.score.rides, 8);
  EXPECT_LE(result.evaluations, 300);
  // the reported score is the final protocol's score of the returned pattern
  EXPECT_EQ(fes::evaluatePattern(model, result.pattern).mean_rpm, result.score.mean_rpm);
}

// 2. Same options, same pattern; and the thread count does not change it.
TEST(DirectSearch, IsDeterministicAndIndependentOfTheThreadCount) {
  const auto& model = defaultModel();
  const auto a = fes::directSearchPattern(model, smallBudget(2, 32, 2));
  const auto b = fes::directSearchPattern(model, smallBudget(2, 32, 2));
  const auto c = fes::directSearchPattern(model, smallBudget(2, 32, 1));
  std::printf("budget 32: %s%.2f RPM\n", describe(a.pattern).c_str(), a.score.mean_rpm);
  EXPECT_EQ(a.pattern, b.pattern);
  EXPECT_EQ(a.pattern, c.pattern);
  EXPECT_EQ(a.score.mean_rpm, c.score.mean_rpm);
  EXPECT_EQ(a.evaluations, c.evaluations);
  // three muscles (the gluteus maximus stage) with three threads
  const auto d = fes::directSearchPattern(model, smallBudget(3, 24, 1));
  const auto e = fes::directSearchPattern(model, smallBudget(3, 24, 3));
  EXPECT_EQ(d.pattern, e.pattern);
  // the seed moves the coarse lattice
  auto other_seed = smallBudget(2, 32, 2);
  other_seed.seed = 7;
  EXPECT_NE(fes::directSearchPattern(model, other_seed).pattern, a.pattern);
}

// 3. Three muscles with a smaller budget (150 instead of 300). Assertion: at least 90 % of
// the two-muscle result. Why this and not ">= the two-muscle result": a three-muscle
// pattern must stimulate the gluteus maximus somewhere, so the two-muscle optimum is not a
// point of the three-muscle space, and the smaller budget leaves the quadriceps and
// hamstrings windows less refined; the gluteus maximus (a hip extensor) is expected to help
// on this recumbent rig, but it is not guaranteed to, and a badly placed window costs
// cadence. 90 % is the same margin the learned patterns are held to against this baseline.
TEST(DirectSearch, ThreeMusclesWithASmallBudgetKeepUpWithTwo) {
  const auto& model = defaultModel();
  const auto three = fes::directSearchPattern(model, smallBudget(3, 150, 2));
  const auto& two = defaultTwoMuscleResult();
  std::printf("3 muscles, 150 evaluations: %s%.2f RPM (%d/%d cycling, %.1f s); 2 muscles %.2f\n",
              describe(three.pattern).c_str(), three.score.mean_rpm, three.score.rides_cycling,
              three.score.rides, three.wall_s, two.score.mean_rpm);
  ASSERT_EQ(three.pattern.muscles.size(), 3u);
  EXPECT_NE(three.pattern.window(fes::MuscleGroup::gluteus_maximus), nullptr);
  EXPECT_GE(three.score.mean_rpm, 0.9 * two.score.mean_rpm);
  EXPECT_LE(three.evaluations, 150);
  EXPECT_EQ(fes::validatePattern(three.pattern, "three"), "");
}

// 4. Cancellation before the call and from the progress callback.
TEST(DirectSearch, CancellationReturnsPromptlyWithTheBestSoFar) {
  const auto& model = defaultModel();
  std::atomic<bool> cancel{true};
  auto options = smallBudget(2, 300, 2);
  options.cancel = &cancel;
  // promptness in work, not wall time (a shared CI core can take any time): no search
  // evaluation before the call's cancellation, at most one chunk after it during the call
  const auto before = fes::directSearchPattern(model, options);
  EXPECT_EQ(before.evaluations, 0);  // one final-protocol score and nothing else
  EXPECT_EQ(fes::validatePattern(before.pattern, "cancelled"), "");
  EXPECT_EQ(before.score.rides, 8);

  cancel = false;
  int reports = 0;
  options.progress = [&](int evaluations, double) {
    ++reports;
    if (evaluations >= 16) cancel = true;
  };
  const auto during = fes::directSearchPattern(model, options);
  std::printf("cancelled after %d evaluations (%d reports), %.2f s: %s%.2f RPM\n",
              during.evaluations, reports, during.wall_s, describe(during.pattern).c_str(),
              during.score.mean_rpm);
  EXPECT_GE(during.evaluations, 16);
  EXPECT_LE(during.evaluations, 24);  // stops within the next chunk of 8
  EXPECT_EQ(fes::validatePattern(during.pattern, "cancelled"), "");
  EXPECT_EQ(during.pattern.muscles.size(), 2u);

  auto three = smallBudget(3, 300, 2);
  cancel = true;
  three.cancel = &cancel;  // cancelled in stage 1: still a three-muscle pattern
  EXPECT_EQ(fes::directSearchPattern(model, three).pattern.muscles.size(), 3u);
}

// 5. Valid patterns; the default setup's best quadriceps window wraps past 0 deg, and the
// returned pattern stimulates it there.
TEST(DirectSearch, ProducesValidPatternsAndHandlesWrapAround) {
  const auto& result = defaultTwoMuscleResult();
  EXPECT_EQ(fes::validatePattern(result.pattern, "direct search"), "");
  ASSERT_EQ(result.pattern.muscles.size(), 2u);
  const auto* quadriceps = result.pattern.window(fes::MuscleGroup::quadriceps);
  const auto* hamstrings = result.pattern.window(fes::MuscleGroup::hamstrings);
  ASSERT_NE(quadriceps, nullptr);
  ASSERT_NE(hamstrings, nullptr);
  EXPECT_GT(quadriceps->on_deg, quadriceps->off_deg) << "the quadriceps window wraps past 0";
  EXPECT_TRUE(fes::insideWindow(quadriceps->on_deg, quadriceps->off_deg, 0.0));
  EXPECT_EQ(result.pattern.rightIntensity(fes::MuscleGroup::quadriceps, 0.0), 1.0);
  EXPECT_EQ(result.pattern.leftIntensity(fes::MuscleGroup::quadriceps, std::numbers::pi), 1.0);
  for (const auto& w : result.pattern.muscles) {
    const double width = fes::wrapDegrees(w.off_deg - w.on_deg);
    EXPECT_GE(width, 40.0) << fes::toString(w.muscle);
    EXPECT_LE(width, 220.0) << fes::toString(w.muscle);
    EXPECT_EQ(w.intensity, 1.0);
    EXPECT_EQ(w.on_deg, std::round(w.on_deg));
    EXPECT_EQ(w.off_deg, std::round(w.off_deg));
  }
  // a pattern file round trip keeps it
  const auto back = fes::parsePattern(fes::toJson(result.pattern), "round trip");
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back.value(), result.pattern);
}

TEST(DirectSearch, NarrowWidthRangeIsRespectedAndBadOptionsAreRejected) {
  const auto& model = defaultModel();
  auto options = smallBudget(2, 20, 2);
  options.min_width_deg = 90.0;
  options.max_width_deg = 100.0;
  const auto result = fes::directSearchPattern(model, options);
  for (const auto& w : result.pattern.muscles) {
    const double width = fes::wrapDegrees(w.off_deg - w.on_deg);
    EXPECT_GE(width, 90.0);
    EXPECT_LE(width, 100.0);
  }
  auto bad = smallBudget(4, 20, 2);
  EXPECT_THROW(fes::directSearchPattern(model, bad), std::invalid_argument);
  bad = smallBudget(2, 20, 2);
  bad.min_width_deg = 200.0;
  bad.max_width_deg = 100.0;
  EXPECT_THROW(fes::directSearchPattern(model, bad), std::invalid_argument);
}

// 7. Pattern evaluation (the yardstick both the search and the trainer use) rides its
// start angles in parallel on request; every ride and the score are bit-identical to the
// serial evaluation, in start order.
TEST(PatternEvaluation, ParallelRidesEqualSerialRidesExactly) {
  const auto& model = defaultModel();
  const auto hand = fes::loadPattern(std::string(FES_RESOURCES_DIR) + "/patterns/default.json");
  ASSERT_TRUE(hand) << hand.error();
  const fes::EvaluationProtocol protocol{5, 4.0, 2.0};  // odd count: uneven split over threads
  const fes::PatternScore serial = fes::evaluatePattern(model, hand.value(), protocol, 1);
  for (const int threads : {2, 3, 8}) {
    const fes::PatternScore parallel = fes::evaluatePattern(model, hand.value(), protocol, threads);
    EXPECT_EQ(parallel.mean_rpm, serial.mean_rpm) << threads << " threads";
    EXPECT_EQ(parallel.rides_cycling, serial.rides_cycling);
    ASSERT_EQ(parallel.per_start.size(), 5u);
    for (size_t k = 0; k < 5; ++k) {
      EXPECT_EQ(parallel.per_start[k].mean_rpm, serial.per_start[k].mean_rpm) << k;
      EXPECT_EQ(parallel.per_start[k].revolutions, serial.per_start[k].revolutions) << k;
    }
  }
  // rides start 72 deg apart from 0 deg, so they differ (the order is the start order)
  EXPECT_NE(serial.per_start[0].mean_rpm, serial.per_start[1].mean_rpm);
  EXPECT_GT(serial.mean_rpm, 20.0);
}

}  // namespace
