#pragma once
// How much faster could this rider ride at all? The sim-to-real study's yardstick for the
// fine-tuning (CQL.md, "The ceiling"): a compass search (search/compass_search.h) of the
// pattern's ON/OFF angles on the rider itself, scored by the study's own evaluation (30-s
// rides after the rest from each evaluation start angle, a start failure counting 0 RPM).
// It rides the rider a hundred times and more, which no person would sit through, so it is
// a bound for what ten 10-s sessions can find, never a step of the product. It starts from
// the patterns the method already has, so it measures the gain within reach of adapting
// them, not a different way of cycling.
//
// Two objectives. Cadence (the evaluation's own figure) is what the goal counts, but a
// cadence-only search widens windows, buying cadence with stimulation. The reward is what
// the method itself maximises (rl/cycling_env.h: th_dot - beta sum a^2 per leg and step,
// with the sessions' beta): its optimum on the rider is where a fine-tuning faithful to
// the method would go, so its cadence is the gain that adaptation can be asked for.
#include <vector>

#include "core/result.h"
#include "pattern/pattern.h"
#include "pipeline/pipeline.h"
#include "session/rig_ports.h"

namespace fes::study {

enum class CeilingObjective {
  cadence,  // the evaluations' mean cadence, a start failure as 0 RPM
  reward,   // the mean of the rides' rewardRate (a stall scores its real, low reward)
};
const char* toString(CeilingObjective objective);

struct CeilingOptions {
  CeilingObjective objective = CeilingObjective::cadence;
  int max_evaluations = 120;  // candidate patterns scored (each one ride per start angle)
  int first_step_deg = 16;    // poll step: every ON and OFF edge, and all windows together
  int last_step_deg = 2;
  // a poll point must beat the best by more than this to be taken: the rider's sensor
  // noise moves a repeated score by ~0.1 RPM, and chasing it would spend the budget (the
  // reward objective takes the same cadence in rad/s, the unit of its cadence term)
  double min_improvement_rpm = 0.1;
  double min_width_deg = 40.0;  // the direct search's window widths (engine/search)
  double max_width_deg = 220.0;
  // true: each window keeps its width and only moves (its own shift, or all together),
  // so the ceiling is the best timing of the same stimulation. The method's reward pays
  // for stimulation (beta), a cadence-only search widens windows instead: false.
  bool same_widths = false;
};

struct RiderCeiling {
  CeilingObjective objective = CeilingObjective::cadence;
  Pattern pattern;  // the best pattern found (whole-degree edges)
  // its score during the search in the objective's unit, RPM or reward (rad/s); biased up:
  // the best of many
  double search_score = 0.0;
  std::vector<double> rpm;     // a fresh evaluation per start angle after the search
  double mean_rpm = 0.0;       // over `rpm`, a start failure as 0
  std::vector<double> reward;  // the same rides' rewardRate
  double mean_reward = 0.0;
  // each start pattern's own score when the search rode it first (its edges to the whole
  // degree), in the order given: cadence with a start failure as 0 RPM, and reward
  std::vector<double> start_mean_rpm, start_mean_reward;
  int evaluations = 0;  // candidates scored, the starting patterns included
};

// The method's reward per leg and step, averaged over a ride after kEvaluationStartUpS:
// cadence (rad/s) - beta * the sum over the first `muscles` groups of the applied
// stimulation squared, the mean of both legs (rl/cycling_env.h's reward on the ride's
// samples; no samples -> 0).
double rewardRate(const session::Recording& ride, int muscles, double beta);

// Searches from each of `starts` (in order; the best-scoring one is the first centre) on
// `rig` with `method`'s evaluation (rest, length, stimulation) from each of `start_deg`;
// the reward objective with method's muscles and sessions' beta (sessionRewardBeta).
// Each start is scored with its edges to the whole degree (and its legs linked), as the
// search rides it, so `search_score` is the score of `pattern` also when the search never
// moves. Errors: no start pattern, no start angle, a last step below 1 deg, an evaluation
// the safety layer ends.
Result<RiderCeiling> searchRiderCeiling(session::SessionRig& rig,
                                        const pipeline::PipelineOptions& method,
                                        const std::vector<double>& start_deg,
                                        const std::vector<Pattern>& starts,
                                        const CeilingOptions& options = {});

}  // namespace fes::study
