// Recording -> transitions, checked against values computed by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "session/transitions.h"

namespace fes::session {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kRpm = 2.0 * kPi / 60.0;  // rad/s per RPM

RecordingSample sample(double t, double deg, double rpm, double q_r, double h_r, double q_l,
                       double h_l) {
  RecordingSample s;
  s.time_s = t;
  s.crank_angle_deg = deg;
  s.cadence_rpm = rpm;
  s.stimulation_right = {q_r, h_r, 0.0};
  s.stimulation_left = {q_l, h_l, 0.0};
  return s;
}

// Five samples 25 ms apart = two 50-ms steps; the crank wraps past 0 deg in step 2.
Recording handRecording() {
  Recording r;
  r.sample_period_s = 0.025;
  r.samples = {sample(0.000, 340.0, 30.0, 1.0, 0.0, 0.0, 0.6),
               sample(0.025, 345.0, 32.0, 0.5, 0.0, 0.0, 0.6),
               sample(0.050, 350.0, 36.0, 0.0, 0.2, 0.4, 0.0),
               sample(0.075, 356.0, 40.0, 0.0, 0.2, 0.4, 0.0),
               sample(0.100, 2.0, 42.0, 0.0, 0.0, 0.0, 0.0)};
  return r;
}

TEST(Transitions, MatchHandComputedValuesForBothLegs) {
  TransitionOptions o;
  o.beta = 1.0;
  const SessionTransitions out = toTransitions(handRecording(), o);
  ASSERT_EQ(out.steps, 2);
  ASSERT_EQ(out.transitions.size(), 4u);
  const auto& r0 = out.transitions[0];
  const auto& l0 = out.transitions[1];
  const auto& r1 = out.transitions[2];
  const auto& l1 = out.transitions[3];
  const double th0 = 340.0 * kPi / 180.0, th1 = 350.0 * kPi / 180.0, th2 = 2.0 * kPi / 180.0;
  constexpr float kTol = 1e-6f;
  // step 0, right: s = [sin 340, cos 340, 30 RPM, 0, 0], a = mean(1, 0.5) = 0.75, 0
  EXPECT_NEAR(r0.state.values[0], std::sin(th0), kTol);
  EXPECT_NEAR(r0.state.values[1], std::cos(th0), kTol);
  EXPECT_NEAR(r0.state.values[2], 30.0 * kRpm, kTol);
  EXPECT_EQ(r0.state.values[3], 0.0f);
  EXPECT_EQ(r0.state.values[4], 0.0f);
  EXPECT_NEAR(r0.action[0], 0.75f, kTol);
  EXPECT_NEAR(r0.action[1], 0.0f, kTol);
  // reward = th_dot(t+1) - beta sum a^2 = 36 RPM in rad/s - 0.5625
  EXPECT_NEAR(r0.reward, 36.0 * kRpm - 0.5625, 1e-5);
  EXPECT_NEAR(r0.next_state.values[0], std::sin(th1), kTol);
  EXPECT_NEAR(r0.next_state.values[2], 36.0 * kRpm, kTol);
  EXPECT_NEAR(r0.next_state.values[3], 0.75f, kTol);  // the step's own action
  // step 0, left: the crank seen rotated by 180 deg, its own action 0, 0.6
  EXPECT_NEAR(l0.state.values[0], -std::sin(th0), kTol);
  EXPECT_NEAR(l0.state.values[1], -std::cos(th0), kTol);
  EXPECT_NEAR(l0.state.values[2], 30.0 * kRpm, kTol);
  EXPECT_NEAR(l0.action[1], 0.6f, kTol);
  EXPECT_NEAR(l0.reward, 36.0 * kRpm - 0.36, 1e-5);
  // step 1: previous actions carried; next state after the wrap 356 -> 2 deg
  EXPECT_NEAR(r1.state.values[3], 0.75f, kTol);
  EXPECT_NEAR(r1.action[1], 0.2f, kTol);
  EXPECT_NEAR(r1.reward, 42.0 * kRpm - 0.04, 1e-5);
  EXPECT_NEAR(r1.next_state.values[0], std::sin(th2), kTol);
  EXPECT_NEAR(r1.next_state.values[1], std::cos(th2), kTol);
  EXPECT_NEAR(l1.state.values[4], 0.6f, kTol);
  EXPECT_NEAR(l1.action[0], 0.4f, kTol);
  EXPECT_NEAR(l1.reward, 42.0 * kRpm - 0.16, 1e-5);
  EXPECT_NEAR(l1.next_state.values[0], -std::sin(th2), kTol);
}

TEST(Transitions, TenSecondSessionGivesFourHundred) {
  Recording r;
  r.sample_period_s = 0.025;
  for (int i = 0; i <= 400; ++i) {
    r.samples.push_back(sample(0.025 * i, std::fmod(9.0 * i, 360.0), 50.0, 0.5, 0.5, 0.5, 0.5));
  }
  const SessionTransitions out = toTransitions(r, {});
  EXPECT_EQ(out.steps, 200);
  EXPECT_EQ(out.transitions.size(), 400u);
  EXPECT_EQ(out.discarded_steps, 0);
}

TEST(Transitions, MarkedSamplesAreDiscardedWholeSteps) {
  Recording r = handRecording();
  r.samples[1].assisted = true;  // inside step 0
  SessionTransitions out = toTransitions(r, {});
  EXPECT_EQ(out.steps, 1);
  EXPECT_EQ(out.discarded_steps, 1);
  // the kept step still sees the discarded step's action as its previous action
  EXPECT_NEAR(out.transitions[0].state.values[3], 0.75f, 1e-6f);
  TransitionOptions keep;
  keep.discard_assisted = false;
  EXPECT_EQ(toTransitions(r, keep).steps, 2);
  r.samples[1].assisted = false;
  r.samples[2].start_up = true;  // shared by both steps (end of 0, start of 1)
  TransitionOptions drop_start;
  drop_start.discard_start_up = true;
  EXPECT_EQ(toTransitions(r, drop_start).steps, 0);
  EXPECT_EQ(toTransitions(r, {}).steps, 2);
}

TEST(Transitions, ThreeMusclesAndBeta) {
  Recording r = handRecording();
  for (auto& s : r.samples) s.stimulation_right[2] = 0.5;
  TransitionOptions o;
  o.muscles = 3;
  o.beta = 2.0;
  const SessionTransitions out = toTransitions(r, o);
  ASSERT_EQ(out.steps, 2);
  EXPECT_NEAR(out.transitions[0].action[2], 0.5f, 1e-6f);
  EXPECT_NEAR(out.transitions[0].reward, 36.0 * kRpm - 2.0 * (0.5625 + 0.25), 1e-5);
  EXPECT_NEAR(out.transitions[2].state.values[5], 0.5f, 1e-6f);
}

TEST(Transitions, SamplePeriodThatDoesNotDivideTheStepGivesNothing) {
  Recording r = handRecording();
  r.sample_period_s = 0.03;
  EXPECT_EQ(toTransitions(r, {}).steps, 0);
}

}  // namespace
}  // namespace fes::session
