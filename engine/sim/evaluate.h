#pragma once
// How a pattern is judged on a model: ride it from a standstill from several evenly
// spaced start angles and look at the cadence it sustains. Used by the direct-search
// baseline, the robustness study and the tests, so all compare like with like.
#include <vector>

#include "sim/simulate.h"

namespace fes {

struct EvaluationProtocol {
  int start_angles = 8;          // evenly spaced over a revolution, starting at 0 deg
  double seconds = 10.0;         // per ride, from rest
  double min_revolutions = 5.0;  // a ride "sustains cycling" with at least this many
};

struct PatternScore {
  double mean_rpm = 0.0;  // mean over rides of each ride's last-half mean cadence
  int rides_cycling = 0;  // rides with >= min_revolutions
  int rides = 0;
  std::vector<SimulationSummary> per_start;
};

// The rides are independent; `threads` > 1 rides them in parallel (the model is
// immutable and shared). The score does not depend on the thread count.
PatternScore evaluatePattern(const CyclingModel& model, const Pattern& pattern,
                             const EvaluationProtocol& protocol = {}, int threads = 1);

// The score under `protocol` when `subset` is the score of the same pattern under a
// coarser protocol (start_angles dividing protocol's, so its starts are every k-th of
// protocol's; same seconds): only the missing starts are ridden. The result is, to the
// bit, evaluatePattern(model, pattern, protocol). Throws std::invalid_argument when
// `subset` does not fit `protocol`.
PatternScore completeEvaluation(const CyclingModel& model, const Pattern& pattern,
                                const EvaluationProtocol& protocol, const PatternScore& subset,
                                int threads = 1);

}  // namespace fes
