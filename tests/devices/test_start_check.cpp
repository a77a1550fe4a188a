// The product's start check (engine/pipeline/start_check.h) on the rider "model": noise-free
// and without fatigue, so the same pattern rides the same from the same angle and a
// difference between the two patterns' rides is the patterns'. Rides are the default 10 s
// from 60, 180 and 300 deg, each after the evaluation's rest.
#include <gtest/gtest.h>

#include <cmath>

#include "../support/model_rider.h"
#include "../support/shipped_resources.h"
#include "pipeline/pipeline.h"
#include "pipeline/start_check.h"
#include "virtual_rig/virtual_rig.h"

namespace {

using namespace fes;
using fes::testing::modelRider;

pipeline::PipelineOptions checkOptions() {
  pipeline::PipelineOptions options;
  options.muscles = 2;
  return options;
}

// A pattern that cannot move anybody: both muscles on for 4 deg at 2 % intensity.
Pattern tooWeakToStart() {
  Pattern p;
  p.name = "too weak";
  p.muscles = {{MuscleGroup::quadriceps, 300.0, 304.0, 0.02},
               {MuscleGroup::hamstrings, 100.0, 104.0, 0.02}};
  return p;
}

TEST(StartCheck, AnglesLieHalfwayBetweenTheEvaluationsStarts) {
  EXPECT_EQ(pipeline::checkStartAngles(3), (std::vector<double>{60.0, 180.0, 300.0}));
  EXPECT_EQ(pipeline::checkStartAngles(1), (std::vector<double>{180.0}));
  const std::vector<double> six = pipeline::checkStartAngles(6);
  ASSERT_EQ(six.size(), 6u);
  EXPECT_DOUBLE_EQ(six.front(), 30.0);
  EXPECT_DOUBLE_EQ(six.back(), 330.0);
}

TEST(StartCheck, ThePatternAgainstItselfRidesTheSameAndIsAllowed) {
  auto rig = modelRider();
  const Pattern shipped = fes::testing::shippedDefaultPattern();
  const auto check = pipeline::runStartCheck(*rig, checkOptions(), shipped, shipped);
  ASSERT_TRUE(check) << check.error();
  ASSERT_EQ(check->start_deg, (std::vector<double>{60.0, 180.0, 300.0}));
  ASSERT_EQ(check->model_based_rides.size(), 3u);
  ASSERT_EQ(check->fine_tuned_rides.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    // a noise-free rider without fatigue rides the same pattern the same, to the bit
    EXPECT_EQ(check->model_based_rpm[k], check->fine_tuned_rpm[k]) << k;
    EXPECT_GE(check->model_based_rpm[k], pipeline::kCyclingRpm) << "the shipped pattern starts "
                                                                   "the model from "
                                                                << check->start_deg[k];
    const auto& samples = check->model_based_rides[k].samples;
    ASSERT_FALSE(samples.empty());
    EXPECT_LT(fes::testing::circularGapDeg(samples.front().crank_angle_deg, check->start_deg[k]),
              2.0)
        << k;
    EXPECT_NEAR(samples.back().time_s, 10.0, 0.03) << k;
    EXPECT_EQ(check->model_based_rides[k].session,
              "start check from " + std::to_string(static_cast<int>(check->start_deg[k])) +
                  " deg: model_based");
  }
  EXPECT_EQ(check->comparison.new_start_failures, 0);
  EXPECT_DOUBLE_EQ(check->comparison.gain_rpm, 0.0);
  EXPECT_TRUE(check->allows_fine_tuned);
  EXPECT_NE(pipeline::describeStartCheck(check.value()).find("may be recommended"),
            std::string::npos);
}

TEST(StartCheck, APatternThatStartsTheRiderFromNoAngleIsRuledOut) {
  auto rig = modelRider();
  const Pattern shipped = fes::testing::shippedDefaultPattern();
  const auto check = pipeline::runStartCheck(*rig, checkOptions(), shipped, tooWeakToStart());
  ASSERT_TRUE(check) << check.error();
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_GE(check->model_based_rpm[k], pipeline::kCyclingRpm) << k;
    EXPECT_LT(check->fine_tuned_rpm[k], pipeline::kCyclingRpm) << k;
  }
  EXPECT_EQ(check->comparison.new_start_failures, 3);
  EXPECT_TRUE(check->comparison.loss);
  EXPECT_FALSE(check->allows_fine_tuned);
  const std::string text = pipeline::describeStartCheck(check.value());
  EXPECT_NE(text.find("did not start the rider from 60, 180 and 300 deg"), std::string::npos)
      << text;
  EXPECT_NE(text.find("the model-based pattern is recommended"), std::string::npos) << text;
}

// The other way round, a start rescue: the fine-tuned pattern starts the rider from every
// angle where the model-based one starts from none, so the check prefers it.
TEST(StartCheck, APatternThatStartsTheRiderWhereTheOtherDoesNotIsPreferred) {
  auto rig = modelRider();
  const Pattern shipped = fes::testing::shippedDefaultPattern();
  const auto check = pipeline::runStartCheck(*rig, checkOptions(), tooWeakToStart(), shipped);
  ASSERT_TRUE(check) << check.error();
  EXPECT_EQ(check->comparison.new_start_failures, 0);
  EXPECT_EQ(check->comparison.model_based_start_failures, 3);
  EXPECT_EQ(check->comparison.fine_tuned_start_failures, 0);
  EXPECT_TRUE(check->allows_fine_tuned);
  EXPECT_TRUE(check->prefers_fine_tuned);
  EXPECT_EQ(pipeline::rescuedStartAngles(check.value()), (std::vector<double>{60.0, 180.0, 300.0}));
  EXPECT_TRUE(pipeline::newStartFailureAngles(check.value()).empty());
  const std::string text = pipeline::describeStartCheck(check.value());
  EXPECT_NE(text.find("the fine-tuned pattern is recommended"), std::string::npos) << text;
}

// The check judges starts; cadence is the 30-s evaluation's. A weaker copy of the pattern
// starts the rider from every angle but rides slower from each: the product may still
// recommend it (if it rode faster in the evaluation, which it would not), while the study's
// delivery rule, which has no evaluation to lean on, counts it a loss.
TEST(StartCheck, ASlowerPatternThatStartsTheRiderIsLeftToTheEvaluation) {
  auto rig = modelRider();
  const Pattern shipped = fes::testing::shippedDefaultPattern();
  Pattern weaker = shipped;
  for (auto& w : weaker.muscles) w.intensity *= 0.8;
  const auto check = pipeline::runStartCheck(*rig, checkOptions(), shipped, weaker);
  ASSERT_TRUE(check) << check.error();
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_GE(check->fine_tuned_rpm[k], pipeline::kCyclingRpm) << k;
    EXPECT_LT(check->fine_tuned_rpm[k], check->model_based_rpm[k]) << k;
  }
  EXPECT_EQ(check->comparison.new_start_failures, 0);
  EXPECT_TRUE(check->comparison.loss) << "slower beyond the spread of a noise-free rider";
  EXPECT_TRUE(check->allows_fine_tuned);
  EXPECT_FALSE(check->prefers_fine_tuned) << "it rescues no start";
  EXPECT_FALSE(
      pipeline::startCheckDeliversFineTuned(check->model_based_rpm, check->fine_tuned_rpm));
}

TEST(StartCheck, TheRecommendationLeavesOutAFineTunedPatternTheCheckRuledOut) {
  pipeline::PipelineResult r;
  pipeline::Evaluation mb, ft;
  mb.label = "model_based";
  mb.mean_rpm = 40.0;
  ft.label = "fine_tuned";
  ft.mean_rpm = 45.0;
  r.evaluations = {mb, ft};
  ASSERT_NE(pipeline::recommended(r), nullptr);
  EXPECT_EQ(pipeline::recommended(r)->label, "fine_tuned") << "no check: the faster";
  pipeline::StartCheck check;
  check.allows_fine_tuned = true;
  r.start_check = check;
  EXPECT_EQ(pipeline::recommended(r)->label, "fine_tuned") << "allowed: the faster";
  r.start_check->allows_fine_tuned = false;
  EXPECT_EQ(pipeline::recommended(r)->label, "model_based") << "ruled out, however fast";
  r.evaluations[1].mean_rpm = 30.0;
  r.start_check->allows_fine_tuned = true;
  EXPECT_EQ(pipeline::recommended(r)->label, "model_based") << "allowed but slower";
  r.start_check->prefers_fine_tuned = true;
  EXPECT_EQ(pipeline::recommended(r)->label, "fine_tuned") << "a start rescue, though slower";
  r.evaluations.pop_back();
  EXPECT_EQ(pipeline::recommended(r)->label, "model_based") << "no fine-tuned evaluation";
}

// judgeStartCheck's start rescue needs both: a start the model-based pattern missed, and a
// faster check counting a failed start as 0 RPM (a fine-tuned pattern that starts from one
// more angle at a crawl is no rescue).
TEST(StartCheck, AStartRescueMustAlsoRideFasterOverTheCheck) {
  pipeline::StartCheck check;
  check.start_deg = {60.0, 180.0, 300.0};
  check.model_based_rpm = {0.0, 46.0, 46.0};  // mean 30.7 with the stall as 0
  check.fine_tuned_rpm = {43.5, 43.7, 43.6};  // rider 16, seed 2 (CQL.md)
  pipeline::judgeStartCheck(&check);
  EXPECT_TRUE(check.prefers_fine_tuned);
  check.fine_tuned_rpm = {8.0, 9.0, 9.0};  // starts everywhere, at a crawl: mean 8.7
  pipeline::judgeStartCheck(&check);
  EXPECT_TRUE(check.allows_fine_tuned);
  EXPECT_FALSE(check.prefers_fine_tuned);
  check.fine_tuned_rpm = {43.5, 0.0, 43.6};  // rescues 60 deg, loses 180 deg
  pipeline::judgeStartCheck(&check);
  EXPECT_FALSE(check.allows_fine_tuned);
  EXPECT_FALSE(check.prefers_fine_tuned);
}

TEST(StartCheck, OptionsOutsideTheirRangeAreRefusedByName) {
  pipeline::PipelineOptions options = checkOptions();
  options.start_check_angles = -1;
  EXPECT_EQ(pipeline::validatePipelineOptions(options),
            "pipeline: start_check_angles must be in [0, 32], got -1");
  options.start_check_angles = 33;
  EXPECT_EQ(pipeline::validatePipelineOptions(options),
            "pipeline: start_check_angles must be in [0, 32], got 33");
  options.start_check_angles = 0;
  EXPECT_EQ(pipeline::validatePipelineOptions(options), "");
  options.start_check_s = 4.0;
  EXPECT_EQ(pipeline::validatePipelineOptions(options),
            "pipeline: start_check_s must be in [5, 60] s");
  EXPECT_FALSE(pipeline::startCheckApplies(checkOptions(), Pattern{}))
      << "no fine-tuned pattern, nothing to check";
  EXPECT_TRUE(pipeline::startCheckApplies(checkOptions(), tooWeakToStart()));
}

// One verdict for every text: a lost start comes first, even when neither pattern cycled
// over the check (the model-based pattern started from one angle at a crawl).
TEST(StartCheck, TheVerdictIsTheFirstThatHolds) {
  auto verdict = [](std::vector<double> mb, std::vector<double> ft) {
    pipeline::StartCheck check;
    check.start_deg = {60.0, 180.0, 300.0};
    check.model_based_rpm = std::move(mb);
    check.fine_tuned_rpm = std::move(ft);
    pipeline::judgeStartCheck(&check);
    return pipeline::startCheckVerdict(check);
  };
  using V = pipeline::StartCheckVerdict;
  EXPECT_EQ(verdict({39.0, 40.0, 41.0}, {42.0, 0.2, 43.0}), V::start_lost);
  EXPECT_EQ(verdict({6.0, 0.0, 0.0}, {0.0, 0.0, 0.0}), V::start_lost);
  EXPECT_EQ(verdict({0.1, 0.0, 0.3}, {0.2, 0.1, 0.0}), V::nobody_started);
  EXPECT_EQ(verdict({0.0, 46.0, 46.0}, {43.5, 43.7, 43.6}), V::start_rescued);
  EXPECT_EQ(verdict({39.0, 40.0, 41.0}, {38.0, 39.0, 40.0}), V::no_start_lost);
}

}  // namespace
