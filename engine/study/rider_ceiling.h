#pragma once
// How much faster could this rider ride at all? The sim-to-real study's yardstick for the
// fine-tuning (CQL.md, "The ceiling"): a compass search (search/compass_search.h) of the
// pattern's ON/OFF angles on the rider itself, scored by the study's own evaluation (30-s
// rides after the rest from each evaluation start angle, a start failure counting 0 RPM).
// It rides the rider a hundred times and more, which no person would sit through, so it is
// a bound for what ten 10-s sessions can find, never a step of the product. It starts from
// the patterns the method already has, so it measures the gain within reach of adapting
// them, not a different way of cycling.
#include <vector>

#include "core/result.h"
#include "pattern/pattern.h"
#include "pipeline/pipeline.h"
#include "session/rig_ports.h"

namespace fes::study {

struct CeilingOptions {
  int max_evaluations = 120;  // candidate patterns scored (each one ride per start angle)
  int first_step_deg = 16;    // poll step: every ON and OFF edge, and all windows together
  int last_step_deg = 2;
  // a poll point must beat the best by more than this to be taken: the rider's sensor
  // noise moves a repeated score by ~0.1 RPM, and chasing it would spend the budget
  double min_improvement_rpm = 0.1;
  double min_width_deg = 40.0;  // the direct search's window widths (engine/search)
  double max_width_deg = 220.0;
  // true: each window keeps its width and only moves (its own shift, or all together),
  // so the ceiling is the best timing of the same stimulation. The method's reward pays
  // for stimulation (beta), a cadence-only search widens windows instead: false.
  bool same_widths = false;
};

struct RiderCeiling {
  Pattern pattern;          // the best pattern found (whole-degree edges)
  double search_rpm = 0.0;  // its score during the search (biased up: the best of many)
  std::vector<double> rpm;  // a fresh evaluation per start angle after the search
  double mean_rpm = 0.0;    // over `rpm`, a start failure as 0
  int evaluations = 0;      // candidates scored, the starting patterns included
};

// Searches from each of `starts` (in order; the best-scoring one is the first centre) on
// `rig` with `method`'s evaluation (rest, length, stimulation) from each of `start_deg`.
// Each start is scored with its edges to the whole degree (and its legs linked), as the
// search rides it, so `search_rpm` is the score of `pattern` also when the search never
// moves. Errors: no start pattern, no start angle, a last step below 1 deg, an evaluation
// the safety layer ends.
Result<RiderCeiling> searchRiderCeiling(session::SessionRig& rig,
                                        const pipeline::PipelineOptions& method,
                                        const std::vector<double>& start_deg,
                                        const std::vector<Pattern>& starts,
                                        const CeilingOptions& options = {});

}  // namespace fes::study
