#include "session/transitions.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/units.h"

namespace fes::session {

namespace {

rl::LegState legState(const RecordingSample& s, bool left, const std::array<float, 3>& last,
                      int muscles) {
  const double theta = s.crank_angle_deg * std::numbers::pi / 180.0;
  const double sign = left ? -1.0 : 1.0;
  rl::LegState out;
  out.values[0] = static_cast<float>(sign * std::sin(theta));
  out.values[1] = static_cast<float>(sign * std::cos(theta));
  out.values[2] = static_cast<float>(s.cadence_rpm * kRadPerSecondPerRpm);
  for (int i = 0; i < muscles; ++i) out.values[3 + i] = last[i];
  return out;
}

}  // namespace

SessionTransitions toTransitions(const Recording& recording, const TransitionOptions& options) {
  SessionTransitions out;
  const double ratio = options.step_s / recording.sample_period_s;
  const long m = std::lround(ratio);
  const int muscles = std::clamp(options.muscles, 1, rl::kMaxMuscles);
  if (m < 1 || std::abs(ratio - static_cast<double>(m)) * recording.sample_period_s > 1e-9) {
    return out;
  }
  const auto& samples = recording.samples;
  const long steps = samples.empty() ? 0 : static_cast<long>(samples.size() - 1) / m;
  std::array<float, 3> last_right{}, last_left{};
  for (long k = 0; k < steps; ++k) {
    const long begin = k * m, end = (k + 1) * m;  // the step's samples and the next state's
    std::array<float, 3> right{}, left{};
    bool flagged = false;
    for (long i = begin; i < end; ++i) {
      for (int g = 0; g < muscles; ++g) {
        right[g] += static_cast<float>(samples[i].stimulation_right[g] / static_cast<double>(m));
        left[g] += static_cast<float>(samples[i].stimulation_left[g] / static_cast<double>(m));
      }
    }
    for (long i = begin; i <= end; ++i) {
      flagged = flagged || (options.discard_assisted && samples[i].assisted) ||
                (options.discard_start_up && samples[i].start_up);
    }
    if (flagged) {
      ++out.discarded_steps;
    } else {
      const double next_cadence = samples[end].cadence_rpm * kRadPerSecondPerRpm;
      for (int leg = 0; leg < 2; ++leg) {
        const bool is_left = leg == 1;
        const auto& action = is_left ? left : right;
        rl::LegTransition t;
        t.state = legState(samples[begin], is_left, is_left ? last_left : last_right, muscles);
        t.next_state = legState(samples[end], is_left, action, muscles);
        for (int g = 0; g < muscles; ++g) t.action[g] = action[g];
        t.reward = rl::CyclingEnv::reward(next_cadence, action.data(), muscles, options.beta);
        out.transitions.push_back(t);
      }
      ++out.steps;
    }
    last_right = right;
    last_left = left;
  }
  return out;
}

}  // namespace fes::session
