#pragma once
// From a session recording to RL transitions, exactly as in training (rl/cycling_env.h):
// 50 ms steps, one transition per leg per step, the left leg seeing the crank rotated
// by 180 deg, reward th_dot(t+1) - beta * sum a^2. A 10-s session at 25 ms samples
// (401 samples, t = 0 .. 10 s) gives 200 steps = 400 transitions.
//
// Step k spans samples [k m, (k + 1) m] with m = step_s / sample_period_s (2):
//   state       [±sin th, ±cos th, th_dot, a(k-1)]   at sample k m (measured values)
//   action a(k)  mean of the applied stimulation over samples k m .. k m + m - 1
//   next state  [±sin th', ±cos th', th_dot', a(k)]  at sample (k + 1) m
// a(-1) = 0, as at the start of a training episode. Cadence in rad/s.
#include <vector>

#include "rl/cycling_env.h"
#include "session/recording.h"

namespace fes::session {

struct TransitionOptions {
  int muscles = 2;  // the action's groups: quadriceps, hamstrings (, gluteus maximus)
  double beta = 1.0;
  double step_s = 0.05;
  bool discard_assisted = true;   // steps touching an assisted sample are dropped
  bool discard_start_up = false;  // steps touching a start-up sample are dropped
};

struct SessionTransitions {
  std::vector<rl::LegTransition> transitions;  // right leg, then left leg, per step
  int steps = 0;                               // steps kept
  int discarded_steps = 0;
};

// Requires the sample period to divide step_s (within 1e-9 s); otherwise no steps.
SessionTransitions toTransitions(const Recording& recording, const TransitionOptions& options);

}  // namespace fes::session
