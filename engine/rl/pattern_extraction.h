#pragma once
// From a learned continuous policy to a conventional pattern (paper: threshold 0.5):
// ride the deterministic policy on the model until cadence is steady, record the right
// leg's stimulation against crank angle over many revolutions, average it per angle
// bin (the policy curve, kept for display), and threshold each muscle's curve at 0.5 to
// one ON interval (the dominant one when the curve crosses more than twice).
#include <array>
#include <functional>
#include <vector>

#include "pattern/pattern.h"
#include "rl/cycling_env.h"
#include "rl/sac.h"

namespace fes::rl {

// Deterministic policy: state (stateDim floats) -> action (actionDim floats in [0, 1]).
using Policy = std::function<void(const float* state, float* action)>;

// The deterministic policy of `agent` (sigmoid of the mean; draws no noise). The agent
// must outlive the Policy, and like the agent it serves one thread at a time.
Policy deterministicPolicy(const SacAgent& agent);

struct PolicyCurve {
  int bins = 72;  // 5-degree bins, bin b covers [5b, 5b + 5) deg of right-crank angle
  std::array<std::vector<double>, kMaxMuscles> intensity;  // per muscle group, per bin
  double steady_rpm = 0.0;                                 // mean cadence of the recorded rollout
  int revolutions = 0;                                     // revolutions recorded
};

struct ExtractionOptions {
  double threshold = 0.5;
  bool close_start_gaps = true;
  double warmup_s = 5.0;  // discarded: start-up transient
  double record_s = 15.0;
};

struct ExtractedPattern {
  Pattern pattern;
  PolicyCurve curve;
  bool steady = false;  // the policy sustained cycling during the recording
  // Degrees of crank angle added to windows so the pattern can start from rest there
  // (see closeStartGaps); 0 when the thresholded pattern already covers every angle.
  double start_gap_closed_deg = 0.0;
};

// A conventional pattern must start the crank from a standstill at any angle, but the
// steady-state curve says nothing about rest. Where no muscle of either leg is ON, ask
// the policy what it does at rest there (zero cadence, no previous stimulation): each
// muscle it drives >= threshold has its window extended to cover that angle, from the
// nearer edge. Angles where the policy itself would not stimulate stay uncovered.
// Returns the degrees of crank angle newly covered.
double closeStartGaps(Pattern& pattern, const Policy& policy, int muscles, double threshold);

ExtractedPattern extractPattern(const CyclingModel& model, const CyclingEnvConfig& env_config,
                                const Policy& policy, const ExtractionOptions& options = {});

// The same extraction along a steady ride at a given cadence instead of on a model: the
// crank turns at `cadence_rad_s`, the policy sees [±sin, ±cos, cadence, its own previous
// action] every step, and its right-leg output is averaged per bin and thresholded as in
// extractPattern. For a policy fine-tuned on a rider's sessions, whose data hold the
// rider's cadence and not the model's: querying it at the model's faster cadence would
// ask it about states it has never seen.
ExtractedPattern extractPatternAtCadence(const Policy& policy, int muscles, double cadence_rad_s,
                                         double step_s = 0.05,
                                         const ExtractionOptions& options = {});

// The same extraction on recorded states instead of a rollout: the policy is asked at
// every state of `transitions` (each leg in its own frame, a(t-1) as the rider got it),
// its output is credited to the bins the crank swept during that step, averaged and
// thresholded as in extractPattern. No self-fed rollout: the previous action the policy
// sees is the one actually applied, so a policy that mostly copies a(t-1) cannot drift
// its windows by feeding itself. steady_rpm is the data's mean cadence.
ExtractedPattern extractPatternOnStates(const Policy& policy, int muscles,
                                        const std::vector<LegTransition>& transitions,
                                        const ExtractionOptions& options = {});

// Thresholds one circular curve (bins over 360 deg) into the dominant ON interval;
// false when the curve never reaches the threshold. Crossing angles are interpolated
// linearly between bin centres and rounded to 0.1 deg.
bool thresholdInterval(const std::vector<double>& curve, double threshold, double* on_deg,
                       double* off_deg);

}  // namespace fes::rl
