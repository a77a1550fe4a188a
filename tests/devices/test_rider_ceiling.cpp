// The sim-to-real study's ceiling search (engine/study/rider_ceiling.h) on the rider
// "model": noise-free and without fatigue, so a pattern scores the same on every ride and
// the search's answers are exact. Evaluations are shortened to 8 s from one start angle.
#include <gtest/gtest.h>

#include <cmath>

#include "../support/model_rider.h"
#include "../support/shipped_resources.h"
#include "pipeline/pipeline.h"
#include "session/session_plan.h"
#include "study/rider_ceiling.h"
#include "study/sim_to_real.h"
#include "virtual_rig/virtual_rig.h"

namespace {

using namespace fes;
using fes::testing::modelRider;

pipeline::PipelineOptions shortEvaluation() {
  pipeline::PipelineOptions method;
  method.muscles = 2;
  method.evaluation_s = 8.0;
  return method;
}

double scoreOf(devices::VirtualRig& rig, const Pattern& p) {
  auto e = pipeline::evaluateOnRider(rig, shortEvaluation(), "check", p);
  EXPECT_TRUE(e) << e.error();
  return e ? e->mean_rpm : 0.0;
}

TEST(RiderCeiling, CyclingMeanCountsAStartFailureAsZero) {
  EXPECT_NEAR(study::cyclingMean({20.0, 3.0, 31.0}), 17.0, 1e-12);
  EXPECT_NEAR(study::cyclingMean({study::kCyclingRpm}), study::kCyclingRpm, 1e-12);
  EXPECT_DOUBLE_EQ(study::cyclingMean({}), 0.0);
}

TEST(RiderCeiling, RecoversADisplacedLocalOptimumAndRidesItAgainToTheSameScore) {
  auto rig = modelRider();
  const Pattern shipped = fes::testing::shippedDefaultPattern();
  study::CeilingOptions options;
  options.max_evaluations = 40;
  options.same_widths = true;
  const auto first = study::searchRiderCeiling(*rig, shortEvaluation(), {0.0}, {shipped}, options);
  ASSERT_TRUE(first) << first.error();
  // an independent ride of the shipped pattern: the search can only improve on it
  const double shipped_rpm = scoreOf(*rig, shipped);
  EXPECT_GE(first->search_score, shipped_rpm);
  // the rider has no noise or fatigue: the fresh ride reproduces the search's score
  ASSERT_EQ(first->rpm.size(), 1U);
  EXPECT_NEAR(first->mean_rpm, first->search_score, 1e-9);
  EXPECT_NEAR(scoreOf(*rig, first->pattern), first->search_score, 1e-9);
  for (size_t i = 0; i < shipped.muscles.size(); ++i) {  // widths kept, whole degrees
    const auto width = [](const StimulationWindow& w) {
      return std::fmod(w.off_deg - w.on_deg + 360.0, 360.0);
    };
    EXPECT_NEAR(width(first->pattern.muscles[i]), std::round(width(shipped.muscles[i])), 1e-9);
  }

  // displaced 24 deg later as a whole, the search finds its way back
  const Pattern displaced = session::adjustPattern(first->pattern, {"later", 24.0, 0.0, 0.0});
  const double displaced_rpm = scoreOf(*rig, displaced);
  const auto again =
      study::searchRiderCeiling(*rig, shortEvaluation(), {0.0}, {displaced}, options);
  ASSERT_TRUE(again) << again.error();
  EXPECT_GT(first->search_score - displaced_rpm, 0.5) << "the displacement must cost cadence";
  // back to within the search's own improvement threshold of the first optimum
  EXPECT_GE(again->mean_rpm, first->search_score - options.min_improvement_rpm);
  // the quadriceps window sits where it did; the hamstrings' optimum is flat (measured:
  // 8 deg later costs 0.02 RPM, below the 0.1 RPM a move must gain), so it may stop short
  EXPECT_LE(fes::testing::circularGapDeg(again->pattern.muscles[0].on_deg,
                                         first->pattern.muscles[0].on_deg),
            4.0);
  EXPECT_LE(fes::testing::circularGapDeg(again->pattern.muscles[1].on_deg,
                                         first->pattern.muscles[1].on_deg),
            12.0);
  EXPECT_LE(again->evaluations, options.max_evaluations + 1);  // + the start pattern
}

// Each start is scored as the search rides it, its edges to the whole degree: the shipped
// pattern 0.4 deg later rounds back to the shipped one, so search_rpm is the score of the
// reported pattern even when no poll fits the budget (before, it was the score of the
// start as given, 0.4 deg off the reported pattern).
TEST(RiderCeiling, StartsFromTheBestOfItsStartPatterns) {
  auto rig = modelRider();
  const Pattern shipped = fes::testing::shippedDefaultPattern();
  const Pattern nudged = session::adjustPattern(shipped, {"a little later", 0.4, 0.0, 0.0});
  const Pattern poor = session::adjustPattern(shipped, {"much later", 90.0, 0.0, 0.0});
  const double shipped_rpm = scoreOf(*rig, shipped);
  // the fraction of a degree changes the ride, so the test tells the two scores apart
  ASSERT_GT(std::abs(scoreOf(*rig, nudged) - shipped_rpm), 1e-6);
  study::CeilingOptions options;
  options.max_evaluations = 2;  // the two starts only: no poll fits the budget
  const auto c = study::searchRiderCeiling(*rig, shortEvaluation(), {0.0}, {poor, nudged}, options);
  ASSERT_TRUE(c) << c.error();
  EXPECT_EQ(c->evaluations, 2);
  EXPECT_NEAR(c->search_score, shipped_rpm, 1e-9);
  EXPECT_NEAR(scoreOf(*rig, c->pattern), c->search_score, 1e-9);
  ASSERT_EQ(c->pattern.muscles.size(), shipped.muscles.size());
  for (size_t i = 0; i < shipped.muscles.size(); ++i) {
    EXPECT_DOUBLE_EQ(c->pattern.muscles[i].on_deg, shipped.muscles[i].on_deg);
    EXPECT_DOUBLE_EQ(c->pattern.muscles[i].off_deg, shipped.muscles[i].off_deg);
  }
}

// A fine-tuned pattern can stimulate a muscle all the way round (0 -> 359.9 deg): to the
// whole degree that window is 359 deg wide, not an empty one.
TEST(RiderCeiling, KeepsANearlyFullWindowAWindow) {
  auto rig = modelRider();
  Pattern full = fes::testing::shippedDefaultPattern();
  full.muscles[1].on_deg = 0.0;
  full.muscles[1].off_deg = 359.9;
  study::CeilingOptions options;
  options.max_evaluations = 1;
  const auto c = study::searchRiderCeiling(*rig, shortEvaluation(), {0.0}, {full}, options);
  ASSERT_TRUE(c) << c.error();
  EXPECT_DOUBLE_EQ(c->pattern.muscles[1].on_deg, 0.0);
  EXPECT_DOUBLE_EQ(c->pattern.muscles[1].off_deg, 359.0);
}

double windowDegrees(const Pattern& p) {
  double sum = 0.0;
  for (const StimulationWindow& w : p.muscles)
    sum += std::fmod(w.off_deg - w.on_deg + 360.0, 360.0);
  return sum;
}

// rewardRate by hand on a made-up ride: samples before the start-up are left out, the
// cadence is in rad/s, and only the first `muscles` groups pay, half per leg.
TEST(RiderCeiling, RewardRateIsTheMethodsRewardPerLegAfterTheStartUp) {
  session::Recording ride;
  session::RecordingSample early;
  early.time_s = 1.0;
  early.cadence_rpm = 600.0;  // ignored: inside the start-up
  session::RecordingSample a;
  a.time_s = pipeline::kEvaluationStartUpS;
  a.cadence_rpm = 60.0;                   // 2 pi rad/s
  a.stimulation_right = {0.5, 0.0, 1.0};  // the third group is not one of the 2 muscles
  a.stimulation_left = {0.0, 1.0, 1.0};
  session::RecordingSample b = a;
  b.time_s = 9.0;
  b.cadence_rpm = 30.0;
  b.stimulation_right = {0.0, 0.0, 0.0};
  b.stimulation_left = {0.0, 0.0, 0.0};
  ride.samples = {early, a, b};
  const double beta = 2.0;
  const double pi = 3.14159265358979323846;
  const double reward_a = 2.0 * pi - beta * 0.5 * (0.25 + 1.0);
  const double reward_b = pi;
  EXPECT_NEAR(study::rewardRate(ride, 2, beta), 0.5 * (reward_a + reward_b), 1e-12);
  EXPECT_NEAR(study::rewardRate(ride, 3, beta), 0.5 * (reward_a - beta + reward_b), 1e-12);
  EXPECT_DOUBLE_EQ(study::rewardRate(session::Recording{}, 2, beta), 0.0);
}

// The shipped default pattern's ceiling on the rider "model" (30 candidates, from 0 deg)
// with the method's reward at `beta`, or its cadence.
Result<study::RiderCeiling> shippedCeiling(double beta, study::CeilingObjective objective) {
  auto rig = modelRider();
  pipeline::PipelineOptions method = shortEvaluation();
  method.beta = beta;
  study::CeilingOptions options;
  options.max_evaluations = 30;
  options.objective = objective;
  return study::searchRiderCeiling(*rig, method, {0.0}, {fes::testing::shippedDefaultPattern()},
                                   options);
}

// With beta 0 the reward is the cadence in rad/s: the reward search takes the cadence
// search's path (its threshold the same cadence in rad/s) and ends on the same pattern.
TEST(RiderCeiling, AFreeRewardSearchIsTheCadenceSearch) {
  const Pattern shipped = fes::testing::shippedDefaultPattern();
  const auto by_cadence = shippedCeiling(0.0, study::CeilingObjective::cadence);
  const auto by_reward = shippedCeiling(0.0, study::CeilingObjective::reward);
  ASSERT_TRUE(by_cadence) << by_cadence.error();
  ASSERT_TRUE(by_reward) << by_reward.error();
  EXPECT_EQ(by_reward->objective, study::CeilingObjective::reward);
  EXPECT_EQ(by_reward->pattern, by_cadence->pattern);
  EXPECT_EQ(by_reward->evaluations, by_cadence->evaluations);
  EXPECT_NEAR(by_reward->search_score,
              by_cadence->search_score * 2.0 * 3.14159265358979323846 / 60.0, 1e-9);
  EXPECT_NEAR(by_reward->mean_reward, by_reward->search_score, 1e-9);  // noise-free rider
  EXPECT_GT(windowDegrees(by_cadence->pattern), windowDegrees(shipped))
      << "cadence alone is bought with wider windows";
}

// Stimulation priced high, the reward's optimum narrows the windows and pays with cadence:
// the trade the cadence search never makes.
TEST(RiderCeiling, ADearRewardNarrowsTheWindows) {
  const Pattern shipped = fes::testing::shippedDefaultPattern();
  const auto c = shippedCeiling(8.0, study::CeilingObjective::reward);
  ASSERT_TRUE(c) << c.error();
  auto rig = modelRider();
  pipeline::PipelineOptions method = shortEvaluation();
  method.beta = 8.0;
  auto shipped_ride = pipeline::evaluateOnRider(*rig, method, "check", shipped);
  ASSERT_TRUE(shipped_ride) << shipped_ride.error();
  const double shipped_reward = study::rewardRate(shipped_ride->recording, 2, 8.0);
  EXPECT_GT(c->mean_reward, shipped_reward + 0.05);
  EXPECT_LT(windowDegrees(c->pattern), windowDegrees(shipped) - 20.0);
  EXPECT_LT(c->mean_rpm, shipped_ride->mean_rpm);
}

TEST(RiderCeiling, RefusesASearchWithoutAStartPatternOrAngle) {
  auto rig = modelRider();
  const Pattern shipped = fes::testing::shippedDefaultPattern();
  EXPECT_FALSE(study::searchRiderCeiling(*rig, shortEvaluation(), {0.0}, {}));
  EXPECT_FALSE(study::searchRiderCeiling(*rig, shortEvaluation(), {}, {shipped}));
}

}  // namespace
