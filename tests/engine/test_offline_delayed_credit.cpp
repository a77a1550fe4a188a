// Offline fine-tuning on a task with a known answer and a hidden delay, like the rider's
// activation dynamics: stimulation at crank phase phi acts on the speed 3 steps later,
// helping only in [90, 180) deg. Sessions ride fixed windows around that; the best
// policy stimulates exactly there. The previous action is in the state, the delayed
// effect is not, so one-step targets cannot credit it and m-step returns can.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "rl/offline_finetune.h"
#include "rl/pattern_extraction.h"

namespace fes::rl {
namespace {

constexpr double kDegPerStep = 15.0;
constexpr int kDelaySteps = 3;

bool inGoodWindow(double phase_deg) {
  const double p = std::fmod(phase_deg, 360.0);
  return p >= 90.0 && p < 180.0;
}

LegState state(double phase_deg, double speed, float previous) {
  const double rad = phase_deg * std::numbers::pi / 180.0;
  LegState s;
  s.values[0] = static_cast<float>(std::sin(rad));
  s.values[1] = static_cast<float>(std::cos(rad));
  s.values[2] = static_cast<float>(speed);
  s.values[3] = previous;
  return s;
}

// One 200-step session stimulating in [on, on + 90) deg from `start_deg`.
void rideSession(double on_deg, double start_deg, std::vector<LegTransition>& out) {
  std::vector<double> effect(kDelaySteps, 0.0);  // pushes still on their way
  double speed = 0.0;
  float previous = 0.0f;
  for (int k = 0; k < 200; ++k) {
    const double phase = start_deg + kDegPerStep * k;
    const double rel = std::fmod(phase - on_deg + 720.0, 360.0);
    const float a = rel < 90.0 ? 1.0f : 0.0f;
    effect.push_back(a * (inGoodWindow(phase) ? 1.0 : -0.5));
    const double next_speed = 0.9 * speed + 0.5 * effect.front();
    effect.erase(effect.begin());
    LegTransition t;
    t.state = state(phase, speed, previous);
    t.action[0] = a;
    t.reward = static_cast<float>(next_speed - 0.1 * a * a);
    t.next_state = state(phase + kDegPerStep, next_speed, a);
    out.push_back(t);
    speed = next_speed;
    previous = a;
  }
}

ExtractedPattern fineTune(const std::vector<LegTransition>& data, int return_steps) {
  SacConfig config;
  config.state_dim = 4;
  config.action_dim = 1;
  config.seed = 3;
  OfflineFineTuneOptions options;
  options.return_steps = return_steps;
  const auto tuned = fineTuneOffline(SacAgent(config).serialize(), data, 4, 1, options);
  EXPECT_TRUE(tuned) << (tuned ? "" : tuned.error());
  const auto extracted = fineTunedPatternOnStates(tuned->agent, 1, data);
  EXPECT_TRUE(extracted) << (extracted ? "" : extracted.error());
  return extracted.value();
}

// The sessions' windows start at 45 ... 135 deg, symmetric about the best one, so a
// fine-tuner that credits the delayed effect ends near [90, 180). One-step targets lag
// by more than a control step (the drift seen on the simulated riders, CQL.md).
// Seeds 1-5 gave 10-step ON 80-84 / OFF 178-202, one-step ON 107.6-107.8 / OFF 187-198.
TEST(OfflineDelayedCredit, MultiStepReturnsRemoveTheOneStepLag) {
  std::vector<LegTransition> data;
  for (int shift = -3; shift <= 3; ++shift) {
    for (double start : {0.0, 172.5}) rideSession(90.0 + 15.0 * shift, start, data);
  }
  const ExtractedPattern m10 = fineTune(data, 10);
  const ExtractedPattern m1 = fineTune(data, 1);
  ASSERT_EQ(m10.pattern.muscles.size(), 1u);
  ASSERT_EQ(m1.pattern.muscles.size(), 1u);
  const StimulationWindow& ten = m10.pattern.muscles[0];
  const StimulationWindow& one = m1.pattern.muscles[0];
  EXPECT_NEAR(ten.on_deg, 90.0, kDegPerStep) << "10-step ON";
  EXPECT_NEAR(ten.off_deg, 180.0, 1.5 * kDegPerStep) << "10-step OFF";
  EXPECT_GT(one.on_deg - 90.0, kDegPerStep) << "one-step ON " << one.on_deg;
  EXPECT_GT(one.on_deg - ten.on_deg, kDegPerStep);
}

}  // namespace
}  // namespace fes::rl
