// m-step returns along recorded sessions, checked against sums written out by hand, and
// their use as fine-tuning targets through the replay buffer's fractional done.
#include <gtest/gtest.h>

#include <cmath>

#include "rl/multi_step_returns.h"
#include "rl/replay_buffer.h"

namespace fes::rl {
namespace {

constexpr double kGamma = 0.9;

// A leg state whose first entry identifies it; chained states are bit-identical.
LegState stateNo(int id, int leg) {
  LegState s;
  s.values[0] = static_cast<float>(id);
  s.values[1] = static_cast<float>(leg);
  return s;
}

LegTransition transition(int from, int to, int leg, float reward) {
  LegTransition t;
  t.state = stateNo(from, leg);
  t.next_state = stateNo(to, leg);
  t.action[0] = 0.1f * static_cast<float>(from);
  t.reward = reward;
  return t;
}

// Session A: 3 steps (states 0 -> 1 -> 2 -> 3), right then left per step.
// Session B: 2 steps (10 -> 11, then a discarded step, then 12 -> 13): its chain breaks.
std::vector<LegTransition> twoSessions() {
  return {transition(0, 1, 0, 1.0f),   transition(0, 1, 1, 10.0f),  // A step 0
          transition(1, 2, 0, 2.0f),   transition(1, 2, 1, 20.0f),  // A step 1
          transition(2, 3, 0, 3.0f),   transition(2, 3, 1, 30.0f),  // A step 2
          transition(10, 11, 0, 4.0f), transition(10, 11, 1, 40.0f),
          transition(12, 13, 0, 5.0f), transition(12, 13, 1, 50.0f)};
}

TEST(MultiStepReturns, OneStepIsTheDataWithTheUsualDiscount) {
  const auto data = twoSessions();
  const auto out = multiStepReturns(data, 1, kGamma);
  ASSERT_EQ(out.size(), data.size());
  for (std::size_t k = 0; k < data.size(); ++k) {
    EXPECT_EQ(out[k].steps, 1);
    EXPECT_DOUBLE_EQ(out[k].bootstrap_discount, kGamma);
    EXPECT_EQ(out[k].transition.reward, data[k].reward);
    EXPECT_EQ(out[k].transition.next_state.values, data[k].next_state.values);
    EXPECT_EQ(out[k].transition.state.values, data[k].state.values);
    EXPECT_EQ(out[k].transition.action, data[k].action);
  }
}

TEST(MultiStepReturns, SumTheSameLegsRewardsAndStopAtSessionEndsAndGaps) {
  const auto out = multiStepReturns(twoSessions(), 3, kGamma);
  const double g = kGamma, g2 = kGamma * kGamma, g3 = g2 * kGamma;
  // A step 0, right: 1 + g 2 + g^2 3, bootstrapped from state 3 with g^3
  EXPECT_EQ(out[0].steps, 3);
  EXPECT_NEAR(out[0].transition.reward, 1.0 + g * 2.0 + g2 * 3.0, 1e-5);
  EXPECT_EQ(out[0].transition.next_state.values, stateNo(3, 0).values);
  EXPECT_DOUBLE_EQ(out[0].bootstrap_discount, g3);
  // A step 0, left leg: its own rewards only
  EXPECT_NEAR(out[1].transition.reward, 10.0 + g * 20.0 + g2 * 30.0, 1e-4);
  EXPECT_EQ(out[1].transition.next_state.values, stateNo(3, 1).values);
  // A step 1: the session ends after 2 steps
  EXPECT_EQ(out[2].steps, 2);
  EXPECT_NEAR(out[2].transition.reward, 2.0 + g * 3.0, 1e-5);
  EXPECT_DOUBLE_EQ(out[2].bootstrap_discount, g2);
  // A step 2 and session B (the chain breaks at the gap): one step each, never across
  for (std::size_t k : {4u, 5u, 6u, 7u, 8u, 9u}) {
    EXPECT_EQ(out[k].steps, 1) << k;
    EXPECT_DOUBLE_EQ(out[k].bootstrap_discount, g) << k;
  }
  EXPECT_EQ(out[6].transition.next_state.values, stateNo(11, 0).values);
  EXPECT_FLOAT_EQ(out[7].transition.reward, 40.0f);
  EXPECT_THROW(multiStepReturns(twoSessions(), 0, kGamma), std::invalid_argument);
}

TEST(MultiStepReturns, TheBufferBootstrapsWithTheStoredDiscount) {
  // the SAC target is r + gamma (1 - done) Q'; an m-step transition must give gamma^m
  ReplayBuffer buffer(4, 2, 1);
  const auto out = multiStepReturns(twoSessions(), 3, kGamma);
  const auto& t = out[0].transition;
  buffer.addMultiStep(t.state.values.data(), t.action.data(), t.reward, t.next_state.values.data(),
                      out[0].bootstrap_discount, kGamma);
  buffer.add(t.state.values.data(), t.action.data(), 1.0f, t.next_state.values.data(), false);
  EXPECT_NEAR(kGamma * (1.0 - buffer.done(0)), kGamma * kGamma * kGamma, 1e-7);
  EXPECT_EQ(buffer.done(1), 0.0f);
  EXPECT_FLOAT_EQ(buffer.reward(0), t.reward);
  EXPECT_EQ(buffer.nextState(0)[0], 3.0f);
}

}  // namespace
}  // namespace fes::rl
