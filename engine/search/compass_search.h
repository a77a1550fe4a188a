#pragma once
// One compass search over whole-degree stimulation windows (engine/search/README.md,
// "Compass search"): per window an ON crank angle and a width; a poll moves each ON edge
// and each OFF edge +-s, and all windows together +-s; the best improving poll point is
// taken, and a poll without one halves s. Used by the direct search on the model (stage 3)
// and by the sim-to-real ceiling search on a rider (study/rider_ceiling.h). It knows no
// Pattern: each caller turns an EdgePoint into the pattern it scores.
#include <compare>
#include <functional>
#include <vector>

namespace fes {

// A whole-degree crank angle in [0, 360).
int wrap360(int deg);

// A candidate: per window its ON angle in [0, 360) and its width (OFF = ON + width), both
// in whole degrees. Ordered, so candidates can be memoised and compared.
struct EdgePoint {
  std::vector<int> on, width;
  bool operator==(const EdgePoint&) const = default;
  auto operator<=>(const EdgePoint&) const = default;
};

// The order of a poll's moves. It decides ties (the first best point wins), which points
// are scored when a budget runs out mid-poll, and, on a rider whose every ride draws
// sensor noise, every later score; so each caller keeps the order it was measured with.
enum class PollOrder {
  // per window: ON edge later, earlier, then OFF edge later, earlier; then all windows
  // later, earlier (the direct search)
  kLaterFirstEdgeByEdge,
  // per window: ON and OFF edge earlier, then ON and OFF edge later (same widths: the
  // window earlier, later); then all windows earlier, later (the ceiling search)
  kEarlierFirstBothEdges,
};

struct PollOptions {
  // a move that changes a width to outside [min, max] is dropped (whole-window moves keep
  // widths and are always polled, also for a start width outside the range)
  int min_width_deg = 1;
  int max_width_deg = 359;
  // true: no edge moves alone; each window moves as a whole (its own shift, or all together)
  bool same_widths = false;
  // true: after a poll that moved the search, also twice that last move (widths clamped to
  // the range), as the last poll point
  bool extrapolate = false;
  PollOrder order = PollOrder::kLaterFirstEdgeByEdge;
};

// The poll set around `x` with step `step` (deg) in `options.order`, without `x` itself
// and without repeats: per window 4 edge moves (2 whole-window moves with same widths),
// then 2 rotations of all windows, then the extrapolation from `previous` when given and
// `options.extrapolate`.
std::vector<EdgePoint> compassPoll(const EdgePoint& x, int step, const PollOptions& options,
                                   const EdgePoint* previous = nullptr);

// Scores a batch of candidates in order: one value per candidate, higher is better; NaN
// for a candidate not scored (budget spent, cancelled, a ride that failed).
using BatchObjective = std::function<std::vector<double>(const std::vector<EdgePoint>&)>;

struct CompassOptions {
  int first_step_deg = 16;
  int last_step_deg = 2;  // >= 1; the search ends when the step halves below it
  // a poll point is taken only when it beats the incumbent by more than this
  double min_improvement = 0.0;
  PollOptions poll;
};

struct CompassResult {
  EdgePoint best;
  double value = 0.0;  // the objective's value of `best` (the start value if never moved)
  int polls = 0;       // batches given to the objective
};

// Compass search from `start` (whose value is `start_value`). Before every poll `stop` (may
// be empty) is asked whether to end, e.g. on cancellation or a spent budget. NaN values
// are never taken: the best is chosen among the scored points of a poll, and a poll with
// no scored improvement halves the step like any unsuccessful one. A caller that must stop
// at its first unscored candidate returns NaN for all later ones of that batch too.
// Throws std::invalid_argument for a last step below 1 or an objective that returns a
// value count other than the candidate count.
CompassResult compassSearch(const EdgePoint& start, double start_value,
                            const BatchObjective& objective, const std::function<bool()>& stop,
                            const CompassOptions& options);

}  // namespace fes
