// From a continuous policy to ON/OFF angles: thresholding circular curves, and the
// extraction of a known policy on the model.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rl/pattern_extraction.h"

namespace {

std::vector<double> window(int bins, double on_deg, double off_deg, double high = 1.0) {
  std::vector<double> c(bins, 0.0);
  for (int b = 0; b < bins; ++b) {
    const double centre = (b + 0.5) * 360.0 / bins;
    if (fes::insideWindow(on_deg, off_deg, centre)) c[b] = high;
  }
  return c;
}

TEST(ThresholdInterval, FindsASimpleWindow) {
  double on = 0, off = 0;
  ASSERT_TRUE(fes::rl::thresholdInterval(window(72, 100, 200), 0.5, &on, &off));
  // crossings halfway between the bin centres either side of each edge
  EXPECT_NEAR(on, 100.0, 2.5);
  EXPECT_NEAR(off, 200.0, 2.5);
}

TEST(ThresholdInterval, HandlesWrapAroundZero) {
  double on = 0, off = 0;
  ASSERT_TRUE(fes::rl::thresholdInterval(window(72, 300, 60), 0.5, &on, &off));
  EXPECT_NEAR(on, 300.0, 2.5);
  EXPECT_NEAR(off, 60.0, 2.5);
}

TEST(ThresholdInterval, InterpolatesTheCrossing) {
  // a ramp from 0 at 90 deg to 1 at 180 deg, then 1 until 270, 0 after
  std::vector<double> c(72, 0.0);
  for (int b = 0; b < 72; ++b) {
    const double x = (b + 0.5) * 5.0;
    if (x > 90 && x < 180) c[b] = (x - 90) / 90.0;
    if (x >= 180 && x < 270) c[b] = 1.0;
  }
  double on = 0, off = 0;
  ASSERT_TRUE(fes::rl::thresholdInterval(c, 0.5, &on, &off));
  EXPECT_NEAR(on, 135.0, 0.11);
  EXPECT_NEAR(off, 270.0, 2.5);
}

TEST(ThresholdInterval, KeepsTheDominantOfTwoWindowsAndRejectsSilence) {
  std::vector<double> c = window(72, 20, 40);
  const auto big = window(72, 150, 260);
  for (int b = 0; b < 72; ++b) c[b] = std::max(c[b], big[b]);
  double on = 0, off = 0;
  ASSERT_TRUE(fes::rl::thresholdInterval(c, 0.5, &on, &off));
  EXPECT_NEAR(on, 150.0, 2.5);
  EXPECT_NEAR(off, 260.0, 2.5);
  EXPECT_FALSE(fes::rl::thresholdInterval(std::vector<double>(72, 0.3), 0.5, &on, &off));
}

// A policy that is itself a pattern (ON inside the default windows by crank angle,
// read from its sin/cos state): extraction must give back those windows.
TEST(ExtractPattern, RecoversThePatternOfAPatternPolicy) {
  const auto model = fes::CyclingModel::build(fes::Setup{});
  ASSERT_TRUE(model) << model.error();
  const double q_on = 300, q_off = 80, h_on = 75, h_off = 205;
  const fes::rl::Policy policy = [&](const float* s, float* a) {
    double deg = std::atan2(s[0], s[1]) * 180.0 / std::numbers::pi;  // theta from (sin, cos)
    deg = fes::wrapDegrees(deg);
    a[0] = fes::insideWindow(q_on, q_off, deg) ? 1.0f : 0.0f;
    a[1] = fes::insideWindow(h_on, h_off, deg) ? 1.0f : 0.0f;
  };
  const auto out = fes::rl::extractPattern(model.value(), {}, policy);
  ASSERT_TRUE(out.steady);
  std::printf("steady %.1f RPM over %d revolutions\n", out.curve.steady_rpm, out.curve.revolutions);
  ASSERT_EQ(out.pattern.muscles.size(), 2u);
  // the policy switches at the start of a 50 ms step (about 15 deg of crank at 50 RPM),
  // so the extracted edges may lead by up to one step's sweep
  const auto* q = out.pattern.window(fes::MuscleGroup::quadriceps);
  const auto* h = out.pattern.window(fes::MuscleGroup::hamstrings);
  ASSERT_NE(q, nullptr);
  ASSERT_NE(h, nullptr);
  const auto angle_diff = [](double a, double b) { return std::abs(std::remainder(a - b, 360.0)); };
  EXPECT_LT(angle_diff(q->on_deg, q_on), 20.0) << q->on_deg;
  EXPECT_LT(angle_diff(q->off_deg, q_off), 20.0) << q->off_deg;
  EXPECT_LT(angle_diff(h->on_deg, h_on), 20.0) << h->on_deg;
  EXPECT_LT(angle_diff(h->off_deg, h_off), 20.0) << h->off_deg;
}

// Session-like data: a crank turning at `omega` rad/s from 0.3 rad, 50 ms steps, both
// legs (left = right + pi), the applied action being the given windows at the step's
// start angle, a(t-1) in the state as recorded.
std::vector<fes::rl::LegTransition> windowRide(double omega, int steps, double q_on, double q_off,
                                               double h_on, double h_off) {
  std::vector<fes::rl::LegTransition> out;
  const double dt = 0.05;
  const auto act = [&](double theta, float* a) {
    const double deg = fes::wrapDegrees(theta * 180.0 / std::numbers::pi);
    a[0] = fes::insideWindow(q_on, q_off, deg) ? 1.0f : 0.0f;
    a[1] = fes::insideWindow(h_on, h_off, deg) ? 1.0f : 0.0f;
  };
  for (int k = 1; k < steps; ++k) {
    for (const double leg : {0.0, std::numbers::pi}) {
      const double th = 0.3 + omega * dt * k + leg;
      fes::rl::LegTransition t;
      float previous[2], now[2];
      act(th - omega * dt, previous);
      act(th, now);
      t.state.values = {static_cast<float>(std::sin(th)), static_cast<float>(std::cos(th)),
                        static_cast<float>(omega), previous[0], previous[1]};
      const double next = th + omega * dt;
      t.next_state.values = {static_cast<float>(std::sin(next)), static_cast<float>(std::cos(next)),
                             static_cast<float>(omega), now[0], now[1]};
      t.action = {now[0], now[1]};
      out.push_back(t);
    }
  }
  return out;
}

double angleDiff(double a, double b) { return std::abs(std::remainder(a - b, 360.0)); }

// A pattern policy asked on recorded states gives back its windows (edges may lead by one
// step's sweep, omega * 50 ms = 10.6 deg here, as in extractPattern).
TEST(ExtractPatternOnStates, RecoversThePatternOfAPatternPolicy) {
  const double omega = 3.7;                              // 35 RPM
  const auto data = windowRide(omega, 400, 0, 0, 0, 0);  // actions unused here
  const double q_on = 300, q_off = 80, h_on = 75, h_off = 205;
  const fes::rl::Policy policy = [&](const float* s, float* a) {
    const double deg = fes::wrapDegrees(std::atan2(s[0], s[1]) * 180.0 / std::numbers::pi);
    a[0] = fes::insideWindow(q_on, q_off, deg) ? 1.0f : 0.0f;
    a[1] = fes::insideWindow(h_on, h_off, deg) ? 1.0f : 0.0f;
  };
  fes::rl::ExtractionOptions options;
  options.close_start_gaps = false;
  const auto out = fes::rl::extractPatternOnStates(policy, 2, data, options);
  EXPECT_TRUE(out.steady);
  EXPECT_NEAR(out.curve.steady_rpm, omega * 30.0 / std::numbers::pi, 1e-3);
  EXPECT_EQ(out.curve.revolutions, 11);  // 399 steps x 0.185 rad
  const auto* q = out.pattern.window(fes::MuscleGroup::quadriceps);
  const auto* h = out.pattern.window(fes::MuscleGroup::hamstrings);
  ASSERT_NE(q, nullptr);
  ASSERT_NE(h, nullptr);
  std::printf("Q %.1f-%.1f H %.1f-%.1f\n", q->on_deg, q->off_deg, h->on_deg, h->off_deg);
  EXPECT_LT(angleDiff(q->on_deg, q_on), 11.0) << q->on_deg;
  EXPECT_LT(angleDiff(q->off_deg, q_off), 11.0) << q->off_deg;
  EXPECT_LT(angleDiff(h->on_deg, h_on), 11.0) << h->on_deg;
  EXPECT_LT(angleDiff(h->off_deg, h_off), 11.0) << h->off_deg;
}

// A policy that only copies a(t-1): on the recorded states it reproduces the recorded
// windows shifted by a bounded lag (no drift), whereas a self-fed ride from a(-1) = 0 never starts
// stimulating at all. Why the fine-tuned pattern is extracted on the states (CQL.md).
TEST(ExtractPatternOnStates, ACopyingPolicyCannotStretchItsOwnWindows) {
  const double omega = 3.7, step_deg = omega * 0.05 * 180.0 / std::numbers::pi;  // 10.6
  const double q_on = 290, q_off = 85, h_on = 85, h_off = 170;
  const auto data = windowRide(omega, 400, q_on, q_off, h_on, h_off);
  const fes::rl::Policy copy = [](const float* s, float* a) {
    a[0] = s[3];
    a[1] = s[4];
  };
  fes::rl::ExtractionOptions options;
  options.close_start_gaps = false;
  const auto out = fes::rl::extractPatternOnStates(copy, 2, data, options);
  const auto* q = out.pattern.window(fes::MuscleGroup::quadriceps);
  const auto* h = out.pattern.window(fes::MuscleGroup::hamstrings);
  ASSERT_NE(q, nullptr);
  ASSERT_NE(h, nullptr);
  std::printf("copy: Q %.1f-%.1f H %.1f-%.1f\n", q->on_deg, q->off_deg, h->on_deg, h->off_deg);
  // the copy lags the applied action by one step and is credited over the next step's
  // sweep: every edge moves later by one to two steps (10.6-21.2 deg, +-2.5 deg of bin);
  // measured +15.0 / +18.1 / +18.1 / +18.3
  const auto later = [&](double got, double applied) {
    const double shift = std::remainder(got - applied, 360.0);
    return shift > step_deg - 2.5 && shift < 2.0 * step_deg + 2.5;
  };
  EXPECT_TRUE(later(q->on_deg, q_on)) << q->on_deg;
  EXPECT_TRUE(later(q->off_deg, q_off)) << q->off_deg;
  EXPECT_TRUE(later(h->on_deg, h_on)) << h->on_deg;
  EXPECT_TRUE(later(h->off_deg, h_off)) << h->off_deg;
  const auto fed = fes::rl::extractPatternAtCadence(copy, 2, omega, 0.05, options);
  EXPECT_TRUE(fed.pattern.muscles.empty());
}

}  // namespace

namespace {

// Where neither leg has a muscle ON, the policy's own choice at rest decides.
TEST(CloseStartGaps, ExtendsAWindowWhereThePolicyStimulatesAtRest) {
  fes::Pattern p;
  p.muscles = {{fes::MuscleGroup::quadriceps, 300.0, 60.0, 1.0},
               {fes::MuscleGroup::hamstrings, 100.0, 200.0, 1.0}};
  // angles where no window of either leg is ON
  const auto uncovered = [](const fes::Pattern& pattern) {
    int n = 0;
    for (int deg = 0; deg < 360; ++deg) {
      bool on = false;
      for (const auto& w : pattern.muscles) {
        on = on || fes::insideWindow(w.on_deg, w.off_deg, deg) ||
             fes::insideWindow(w.on_deg, w.off_deg, deg + 180.0);
      }
      n += on ? 0 : 1;
    }
    return n;
  };
  const int gaps_before = uncovered(p);
  ASSERT_GT(gaps_before, 0);
  // a policy that never stimulates at rest leaves the pattern as it is
  fes::Pattern unchanged = p;
  const fes::rl::Policy silent = [](const float*, float* a) { a[0] = a[1] = 0.2f; };
  EXPECT_EQ(fes::rl::closeStartGaps(unchanged, silent, 2, 0.5), 0.0);
  EXPECT_EQ(unchanged, p);
  // a policy that fires the quadriceps at rest covers every gap by extending that window
  const fes::rl::Policy quads_at_rest = [](const float* s, float* a) {
    a[0] = s[2] == 0.0f ? 1.0f : 0.0f;
    a[1] = 0.0f;
  };
  fes::Pattern closed = p;
  const double added = fes::rl::closeStartGaps(closed, quads_at_rest, 2, 0.5);
  EXPECT_EQ(added, gaps_before);
  EXPECT_EQ(uncovered(closed), 0);
  EXPECT_EQ(*closed.window(fes::MuscleGroup::hamstrings), *p.window(fes::MuscleGroup::hamstrings));
}

}  // namespace
