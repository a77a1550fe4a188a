// The sim-to-real study's rules (study/sim_to_real.h) on small known inputs: the start
// angles of the repeated evaluations, the win rule (a gain must exceed the repeat
// spread), the rider groups (control, riders 1-10, held-out) and the summaries.
#include <gtest/gtest.h>

#include <cmath>

#include "study/sim_to_real.h"

namespace {

using fes::study::compareRepeats;
using fes::study::RiderGroup;
using fes::study::riderGroupOf;
using fes::study::StudyRider;

TEST(SimToRealStudyRules, StartAnglesAreEvenlySpacedFromZero) {
  const auto three = fes::study::evaluationStartAngles(3);
  ASSERT_EQ(three.size(), 3u);
  EXPECT_DOUBLE_EQ(three[0], 0.0);
  EXPECT_DOUBLE_EQ(three[1], 120.0);
  EXPECT_DOUBLE_EQ(three[2], 240.0);
  const auto four = fes::study::evaluationStartAngles(4);
  ASSERT_EQ(four.size(), 4u);
  EXPECT_DOUBLE_EQ(four[3], 270.0);
}

TEST(SimToRealStudyRules, AGainWithinTheRepeatSpreadIsNoWin) {
  // model-based 30, 32, 31 (range 2); fine-tuned 32, 33, 34 (range 2): +2 RPM, not > 2
  const auto within = compareRepeats({30.0, 32.0, 31.0}, {32.0, 33.0, 34.0});
  EXPECT_DOUBLE_EQ(within.model_based_rpm, 31.0);
  EXPECT_DOUBLE_EQ(within.fine_tuned_rpm, 33.0);
  EXPECT_DOUBLE_EQ(within.spread_rpm, 2.0);
  EXPECT_DOUBLE_EQ(within.gain_rpm, 2.0);
  EXPECT_NEAR(within.gain_percent, 100.0 * (33.0 / 31.0 - 1.0), 1e-12);
  EXPECT_TRUE(within.comparable);
  EXPECT_FALSE(within.win);
  EXPECT_FALSE(within.loss);
  // the same gain with a steadier fine-tuned pattern and model-based range 1.5: a win
  const auto beyond = compareRepeats({30.0, 31.5, 31.5}, {33.0, 33.0, 33.0});
  EXPECT_DOUBLE_EQ(beyond.spread_rpm, 1.5);
  EXPECT_TRUE(beyond.win);
  // the larger range decides: a fine-tuned pattern that stalls from one angle
  const auto unsteady = compareRepeats({30.0, 30.0, 30.0}, {40.0, 40.0, 10.0});
  EXPECT_DOUBLE_EQ(unsteady.spread_rpm, 30.0);
  EXPECT_FALSE(unsteady.win);
  EXPECT_FALSE(unsteady.loss);
}

TEST(SimToRealStudyRules, LossesAndRidersThatDoNotStart) {
  const auto loss = compareRepeats({40.0, 41.0, 40.5}, {35.0, 35.5, 35.0});
  EXPECT_TRUE(loss.loss);
  EXPECT_FALSE(loss.win);
  EXPECT_NEAR(loss.gain_percent, 100.0 * ((35.0 + 35.5 + 35.0) / 3.0 / 40.5 - 1.0), 1e-9);
  // neither pattern cycles: no gain, no verdict
  const auto crawl = compareRepeats({1.0, 0.5, 0.0}, {3.0, 4.0, 2.0});
  EXPECT_FALSE(crawl.comparable);
  EXPECT_FALSE(crawl.win);
  EXPECT_DOUBLE_EQ(crawl.gain_percent, 0.0);
  // only fine-tuned cycles: a win by the spread, but no percentage of a crawl
  const auto started = compareRepeats({1.0, 1.0, 1.0}, {20.0, 21.0, 20.0});
  EXPECT_TRUE(started.win);
  EXPECT_DOUBLE_EQ(started.gain_percent, 0.0);
  // one evaluation per pattern: spread 0, so any positive difference wins
  EXPECT_TRUE(compareRepeats({30.0}, {30.1}).win);
}

TEST(SimToRealStudyRules, AStartFailureCountsAsZeroAndIsNeverATie) {
  // rider 13, seed 1 (CQL.md): model-based 20.2 / 19.2 / -0.1, fine-tuned 0.4 / 18.2 / 0.0.
  // The former rule took the range 20.3 as the spread and called it "within".
  const auto stalled = compareRepeats({20.2, 19.2, -0.1}, {0.4, 18.2, 0.0});
  EXPECT_NEAR(stalled.model_based_rpm, (20.2 + 19.2) / 3.0, 1e-12);
  EXPECT_NEAR(stalled.fine_tuned_rpm, 18.2 / 3.0, 1e-12);
  EXPECT_NEAR(stalled.spread_rpm, 1.0, 1e-12);  // over the repeats that started
  EXPECT_EQ(stalled.model_based_start_failures, 1);
  EXPECT_EQ(stalled.fine_tuned_start_failures, 2);
  EXPECT_EQ(stalled.new_start_failures, 1);
  EXPECT_NEAR(stalled.gain_percent, 100.0 * (18.2 / (20.2 + 19.2) - 1.0), 1e-9);  // -53.8 %
  EXPECT_TRUE(stalled.loss);
  EXPECT_FALSE(stalled.win);
  // faster from two angles, stalled from the third: a loss, though its mean is close
  const auto fast_but_stalls = compareRepeats({30.0, 30.0, 30.0}, {44.0, 44.0, 2.0});
  EXPECT_NEAR(fast_but_stalls.fine_tuned_rpm, 88.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(fast_but_stalls.spread_rpm, 0.0);
  EXPECT_EQ(fast_but_stalls.new_start_failures, 1);
  EXPECT_TRUE(fast_but_stalls.loss);
  EXPECT_FALSE(fast_but_stalls.win);
  // even a higher mean does not win with a new start failure
  const auto higher_mean = compareRepeats({20.0, 20.0, 20.0}, {40.0, 40.0, 0.0});
  EXPECT_GT(higher_mean.gain_rpm, higher_mean.spread_rpm);
  EXPECT_FALSE(higher_mean.win);
  EXPECT_TRUE(higher_mean.loss);
  // starting the rider where the model-based pattern stalls is a gain
  const auto starts_more = compareRepeats({0.0, 30.0, 30.0}, {30.0, 30.0, 30.0});
  EXPECT_EQ(starts_more.model_based_start_failures, 1);
  EXPECT_EQ(starts_more.new_start_failures, 0);
  EXPECT_NEAR(starts_more.gain_percent, 50.0, 1e-9);
  EXPECT_TRUE(starts_more.win);
  // exactly kCyclingRpm counts as started
  EXPECT_EQ(compareRepeats({fes::study::kCyclingRpm}, {4.99}).new_start_failures, 1);
}

TEST(SimToRealStudyRules, TheStartCheckDeliversThePatternUnlessItLosesTheCheck) {
  const auto angles = fes::study::checkStartAngles(3);
  ASSERT_EQ(angles.size(), 3u);
  EXPECT_DOUBLE_EQ(angles[0], 60.0);
  EXPECT_DOUBLE_EQ(angles[1], 180.0);
  EXPECT_DOUBLE_EQ(angles[2], 300.0);
  // six: every 60 deg from 30, so none is one of the three evaluations' 0, 120, 240
  const auto six = fes::study::checkStartAngles(6);
  ASSERT_EQ(six.size(), 6u);
  for (size_t k = 0; k < six.size(); ++k) {
    EXPECT_DOUBLE_EQ(six[k], 30.0 + 60.0 * static_cast<double>(k));
  }
  for (const double e : fes::study::evaluationStartAngles(3)) {
    for (const double c : six) EXPECT_GE(std::abs(c - e), 30.0);
  }
  using fes::study::startCheckDeliversFineTuned;
  EXPECT_TRUE(startCheckDeliversFineTuned({20.0, 20.1, 20.0}, {21.0, 21.0, 21.1}));
  EXPECT_FALSE(startCheckDeliversFineTuned({20.0, 20.0, 20.0}, {25.0, 25.0, 0.3}));  // stalls
  // within the spread: the check cannot tell them apart, the rider's sessions can
  EXPECT_TRUE(startCheckDeliversFineTuned({20.0, 20.0, 20.0}, {20.5, 19.5, 20.4}));
  EXPECT_FALSE(startCheckDeliversFineTuned({20.0, 20.0, 20.0}, {18.0, 18.0, 18.0}));  // slower
  // slower by just more than the spread (0.5 RPM) is a loss; by just less it is not
  EXPECT_FALSE(startCheckDeliversFineTuned({20.0, 20.5, 20.0}, {19.4, 19.4, 19.4}));
  EXPECT_TRUE(startCheckDeliversFineTuned({20.0, 20.5, 20.0}, {19.9, 20.0, 19.9}));
  EXPECT_TRUE(startCheckDeliversFineTuned({1.0, 0.0, 2.0}, {3.0, 4.0, 0.0}));  // no one cycles
  // a start gained from the first angle, at the same steady cadence (within the spread)
  EXPECT_TRUE(startCheckDeliversFineTuned({0.0, 45.9, 46.1}, {45.8, 46.0, 45.9}));
  // a start gained outweighs a slower steady cadence (rider 16, seed 2: 2.4 RPM slower
  // where both started; CQL.md, "Fourth pass", says why this is kept)
  EXPECT_TRUE(startCheckDeliversFineTuned({0.0, 45.9, 46.1}, {43.5, 43.7, 43.6}));
  // the fine-tuned pattern starts the rider from an angle the model-based one never does
  EXPECT_TRUE(startCheckDeliversFineTuned({0.0, 0.0, 0.0}, {20.0, 0.0, 0.0}));
}

TEST(SimToRealStudyRules, RiderGroupsFollowTheSpec) {
  EXPECT_EQ(riderGroupOf("model"), RiderGroup::control);
  EXPECT_EQ(riderGroupOf("model:3"), RiderGroup::control);
  EXPECT_EQ(riderGroupOf("1"), RiderGroup::selection);
  EXPECT_EQ(riderGroupOf("10"), RiderGroup::selection);
  EXPECT_EQ(riderGroupOf("10:2"), RiderGroup::selection);
  EXPECT_EQ(riderGroupOf("11"), RiderGroup::held_out);
  EXPECT_EQ(riderGroupOf("0"), RiderGroup::held_out);
  EXPECT_EQ(riderGroupOf("30"), RiderGroup::held_out);
  EXPECT_EQ(riderGroupOf("typical"), RiderGroup::profile);
  EXPECT_EQ(riderGroupOf("10x"), RiderGroup::profile);
}

StudyRider rider(const std::string& spec, std::uint64_t seed, std::vector<double> mb,
                 std::vector<double> ft) {
  StudyRider r;
  r.spec = spec;
  r.group = riderGroupOf(spec);
  r.seed = seed;
  r.model_based_rpm = std::move(mb);
  r.fine_tuned_rpm = std::move(ft);
  r.comparison = compareRepeats(r.model_based_rpm, r.fine_tuned_rpm);
  return r;
}

TEST(SimToRealStudyRules, SummariesCountPerGroupAndSeedWithFailedRidersAsZero) {
  std::vector<StudyRider> riders{
      rider("model", 1, {40.0, 40.0, 40.0}, {40.4, 40.2, 40.0}),  // +0.5 %, within
      rider("11", 1, {20.0, 20.0, 20.0}, {22.0, 22.0, 22.0}),     // +10 %, win
      rider("12", 1, {20.0, 21.0, 22.0}, {18.5, 18.5, 18.5}),     // -11.9 %, loss (2.5 > 2)
      rider("3", 1, {30.0, 30.0, 30.0}, {33.0, 33.0, 33.0}),      // +10 %, win
      rider("model", 2, {40.0, 40.0, 40.0}, {39.6, 39.6, 39.6}),  // -1 %, loss (0.4 > 0)
      rider("11", 2, {20.0, 20.0, 20.0}, {21.0, 21.0, 21.0}),     // +5 %, win
  };
  riders.push_back(rider("14", 2, {20.0, 20.0, 20.0}, {30.0, 0.0, 30.0}));  // stalls at 120
  StudyRider failed;
  failed.spec = "13";
  failed.group = RiderGroup::held_out;
  failed.seed = 2;
  failed.error = "no usable transitions";
  riders.push_back(failed);

  const auto all = fes::study::summarise(riders);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].group, RiderGroup::control);
  EXPECT_EQ(all[0].riders, 2);
  EXPECT_EQ(all[0].wins, 0);
  EXPECT_EQ(all[0].losses, 1);
  EXPECT_NEAR(all[0].mean_gain_percent, 0.5 * (0.5 - 1.0), 1e-9);
  EXPECT_EQ(all[1].group, RiderGroup::selection);
  EXPECT_EQ(all[1].wins, 1);
  EXPECT_EQ(all[2].group, RiderGroup::held_out);
  EXPECT_EQ(all[2].riders, 5);
  EXPECT_EQ(all[2].wins, 2);
  EXPECT_EQ(all[2].losses, 2);
  EXPECT_EQ(all[2].without_result, 1);
  EXPECT_EQ(all[2].model_based_start_failures, 0);
  EXPECT_EQ(all[2].fine_tuned_start_failures, 1);
  EXPECT_EQ(all[2].riders_newly_stalled, 1);
  EXPECT_EQ(all[2].delivered_model_based, 0);
  // rider 14: (30 + 0 + 30) / 3 = 20 against 20, +0 %
  EXPECT_NEAR(all[2].mean_gain_percent,
              (10.0 + 100.0 * (18.5 / 21.0 - 1.0) + 5.0 + 0.0 + 0.0) / 5.0, 1e-9);
  EXPECT_NEAR(all[2].median_gain_percent, 0.0, 1e-9);
  EXPECT_NEAR(all[2].mean_spread_rpm, 2.0 / 4.0, 1e-9);  // 0, 2, 0, 0 over riders with a result

  const auto seed2 = fes::study::summarise(riders, 2);
  ASSERT_EQ(seed2.size(), 2u);
  EXPECT_EQ(seed2[1].group, RiderGroup::held_out);
  EXPECT_EQ(seed2[1].riders, 3);
  EXPECT_EQ(seed2[1].wins, 1);
  EXPECT_NEAR(seed2[1].mean_gain_percent, 5.0 / 3.0, 1e-9);

  // a rider the start check kept on the model-based pattern is counted as such
  riders[1].delivered_fine_tuned = false;
  EXPECT_EQ(fes::study::summarise(riders)[2].delivered_model_based, 1);
}

TEST(SimToRealStudyRules, InvalidOptionsAreRefusedBeforeAnyTraining) {
  const auto model = fes::CyclingModel::build(fes::Setup{}, fes::ModelOptions{}, "default");
  ASSERT_TRUE(model);
  fes::study::SimToRealOptions o;
  o.riders = {"model"};
  o.repeats = 0;
  auto r = fes::study::runSimToRealStudy(model.value(), o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("repeats must be in [1, 24]"), std::string::npos) << r.error();
  o.repeats = 25;
  r = fes::study::runSimToRealStudy(model.value(), o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("repeats must be in [1, 24], got 25"), std::string::npos) << r.error();
  // the study's check-angle bound never passes the method's own (32): with 12 repeats the
  // multiples of 12 within 4 x 12 = 48 and 32 are 12 and 24
  EXPECT_EQ(fes::study::maxCheckAngles(3), 12);
  EXPECT_EQ(fes::study::maxCheckAngles(8), 32);
  EXPECT_EQ(fes::study::maxCheckAngles(12), 24);
  EXPECT_EQ(fes::study::maxCheckAngles(24), 24);
  o.repeats = 12;
  o.start_check = true;
  o.check_angles = 36;
  r = fes::study::runSimToRealStudy(model.value(), o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("check_angles must be 0 or a multiple of repeats (12) up to 24, got 36"),
            std::string::npos)
      << r.error();
  o.check_angles = 0;
  o.repeats = 3;
  o.check_s = 2.0;  // too short to see the rider past start-up
  r = fes::study::runSimToRealStudy(model.value(), o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("check_s must be in [5, 60] s"), std::string::npos) << r.error();
  o.check_s = 10.0;
  r = fes::study::runSimToRealStudy(model.value(), o);  // no rig factory
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("rig factory"), std::string::npos) << r.error();
  o.riders.clear();
  r = fes::study::runSimToRealStudy(model.value(), o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("at least one seed and one rider"), std::string::npos) << r.error();
}

}  // namespace
