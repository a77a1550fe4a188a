#pragma once
// Bit-for-bit comparison of two method results (pipeline::PipelineResult): a resumed, a
// reloaded or an updated run must equal the uninterrupted one exactly, not within a
// tolerance. gtest assertions; a failing sample or transition is named.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <vector>

#include "pipeline/pipeline.h"

namespace fes::testing {

inline bool sameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
inline bool sameBits(float a, float b) {
  return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}

inline void expectSameRecording(const session::Recording& a, const session::Recording& b) {
  EXPECT_EQ(a.session, b.session);
  EXPECT_EQ(a.pattern, b.pattern) << a.session;
  EXPECT_TRUE(sameBits(a.sample_period_s, b.sample_period_s));
  EXPECT_EQ(a.stopped_by_safety, b.stopped_by_safety);
  EXPECT_EQ(a.stop_reason, b.stop_reason);
  // not stop_cause: it is not stored, a reloaded recording has none (session/recording.h)
  ASSERT_EQ(a.samples.size(), b.samples.size()) << a.session;
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    const auto& x = a.samples[i];
    const auto& y = b.samples[i];
    bool same = sameBits(x.time_s, y.time_s) && sameBits(x.crank_angle_deg, y.crank_angle_deg) &&
                sameBits(x.cadence_rpm, y.cadence_rpm) && x.assisted == y.assisted &&
                x.start_up == y.start_up;
    for (int g = 0; g < kMuscleGroupCount; ++g) {
      same = same && sameBits(x.stimulation_right[g], y.stimulation_right[g]) &&
             sameBits(x.stimulation_left[g], y.stimulation_left[g]);
    }
    ASSERT_TRUE(same) << a.session << ", sample " << i;
  }
}

inline void expectSameTransitions(const std::vector<rl::LegTransition>& a,
                                  const std::vector<rl::LegTransition>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    bool same = sameBits(a[i].reward, b[i].reward);
    for (std::size_t d = 0; d < a[i].state.values.size(); ++d) {
      same = same && sameBits(a[i].state.values[d], b[i].state.values[d]) &&
             sameBits(a[i].next_state.values[d], b[i].next_state.values[d]);
    }
    for (std::size_t m = 0; m < a[i].action.size(); ++m) {
      same = same && sameBits(a[i].action[m], b[i].action[m]);
    }
    ASSERT_TRUE(same) << "transition " << i;
  }
}

// Everything a run produces, to the bit: training, every session (pattern, recording,
// transitions), fine-tuning and every evaluation. The caller checks the counts it expects.
inline void expectSameResultToTheBit(const pipeline::PipelineResult& a,
                                     const pipeline::PipelineResult& b) {
  EXPECT_EQ(a.rig, b.rig);
  EXPECT_EQ(a.model_based, b.model_based);
  EXPECT_EQ(a.training.agent, b.training.agent);
  ASSERT_EQ(a.training.episode_returns.size(), b.training.episode_returns.size());
  for (std::size_t i = 0; i < a.training.episode_returns.size(); ++i) {
    EXPECT_TRUE(sameBits(a.training.episode_returns[i], b.training.episode_returns[i])) << i;
  }
  EXPECT_EQ(a.training.extracted.pattern, b.training.extracted.pattern);
  ASSERT_EQ(a.sessions.size(), b.sessions.size());
  for (std::size_t k = 0; k < a.sessions.size(); ++k) {
    EXPECT_EQ(a.sessions[k].plan.pattern, b.sessions[k].plan.pattern) << k;
    expectSameRecording(a.sessions[k].recording, b.sessions[k].recording);
    EXPECT_TRUE(sameBits(a.sessions[k].mean_rpm, b.sessions[k].mean_rpm)) << k;
    EXPECT_EQ(a.sessions[k].first_transition, b.sessions[k].first_transition) << k;
    EXPECT_EQ(a.sessions[k].transitions, b.sessions[k].transitions) << k;
  }
  expectSameTransitions(a.transitions, b.transitions);
  EXPECT_EQ(a.finetune.agent, b.finetune.agent);
  EXPECT_EQ(a.finetune.cql_agent, b.finetune.cql_agent);
  EXPECT_EQ(a.fine_tuned.pattern, b.fine_tuned.pattern);
  ASSERT_EQ(a.evaluations.size(), b.evaluations.size());
  for (std::size_t k = 0; k < a.evaluations.size(); ++k) {
    EXPECT_EQ(a.evaluations[k].label, b.evaluations[k].label);
    EXPECT_EQ(a.evaluations[k].pattern, b.evaluations[k].pattern);
    expectSameRecording(a.evaluations[k].recording, b.evaluations[k].recording);
    EXPECT_TRUE(sameBits(a.evaluations[k].mean_rpm, b.evaluations[k].mean_rpm)) << k;
  }
  ASSERT_EQ(a.start_check.has_value(), b.start_check.has_value());
  if (a.start_check) {
    const pipeline::StartCheck& x = *a.start_check;
    const pipeline::StartCheck& y = *b.start_check;
    EXPECT_TRUE(sameBits(x.ride_s, y.ride_s));
    ASSERT_EQ(x.start_deg.size(), y.start_deg.size());
    ASSERT_EQ(x.model_based_rides.size(), y.model_based_rides.size());
    ASSERT_EQ(x.fine_tuned_rides.size(), y.fine_tuned_rides.size());
    for (std::size_t k = 0; k < x.start_deg.size(); ++k) {
      EXPECT_TRUE(sameBits(x.start_deg[k], y.start_deg[k])) << k;
      EXPECT_TRUE(sameBits(x.model_based_rpm[k], y.model_based_rpm[k])) << k;
      EXPECT_TRUE(sameBits(x.fine_tuned_rpm[k], y.fine_tuned_rpm[k])) << k;
      expectSameRecording(x.model_based_rides[k], y.model_based_rides[k]);
      expectSameRecording(x.fine_tuned_rides[k], y.fine_tuned_rides[k]);
    }
    EXPECT_EQ(x.allows_fine_tuned, y.allows_fine_tuned);
    EXPECT_EQ(x.prefers_fine_tuned, y.prefers_fine_tuned);
    EXPECT_EQ(x.comparison.new_start_failures, y.comparison.new_start_failures);
  }
}

}  // namespace fes::testing
