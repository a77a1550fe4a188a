#include "sim/evaluate.h"

#include <stdexcept>
#include <string>

#include "core/parallel.h"

namespace fes {
namespace {

SimulationSummary rideFrom(const CyclingModel& model, const Pattern& pattern,
                           const EvaluationProtocol& protocol, int start) {
  SimulationOptions o;
  o.seconds = protocol.seconds;
  o.start_crank_deg = 360.0 * start / protocol.start_angles;
  return simulatePattern(model, pattern, o);
}

// mean and count in start order, whatever the thread count or which rides were reused
void summarise(PatternScore& score, const EvaluationProtocol& protocol) {
  double sum = 0.0;
  score.rides_cycling = 0;
  for (const SimulationSummary& s : score.per_start) {
    sum += s.mean_rpm;
    if (s.revolutions >= protocol.min_revolutions) ++score.rides_cycling;
  }
  score.mean_rpm = protocol.start_angles > 0 ? sum / protocol.start_angles : 0.0;
}

}  // namespace

PatternScore evaluatePattern(const CyclingModel& model, const Pattern& pattern,
                             const EvaluationProtocol& protocol, int threads) {
  PatternScore score;
  score.rides = protocol.start_angles;
  score.per_start.resize(static_cast<size_t>(std::max(0, protocol.start_angles)));
  runParallel(protocol.start_angles, threads, [&](int k) {
    score.per_start[static_cast<size_t>(k)] = rideFrom(model, pattern, protocol, k);
  });
  summarise(score, protocol);
  return score;
}

PatternScore completeEvaluation(const CyclingModel& model, const Pattern& pattern,
                                const EvaluationProtocol& protocol, const PatternScore& subset,
                                int threads) {
  const int n = protocol.start_angles;
  const int m = subset.rides;
  if (m < 1 || n < m || n % m != 0 || subset.per_start.size() != static_cast<size_t>(m)) {
    throw std::invalid_argument("completeEvaluation: " + std::to_string(m) +
                                " rides do not divide the protocol's " + std::to_string(n));
  }
  const int stride = n / m;
  // start j of the subset is 360 j / m deg = 360 (j stride) / n deg: the same double,
  // since both are one rounding of the same quotient, so its ride is reused as is
  std::vector<int> missing;
  for (int k = 0; k < n; ++k) {
    if (k % stride != 0) missing.push_back(k);
  }
  PatternScore score;
  score.rides = n;
  score.per_start.resize(static_cast<size_t>(n));
  for (int j = 0; j < m; ++j)
    score.per_start[static_cast<size_t>(j * stride)] = subset.per_start[j];
  runParallel(static_cast<int>(missing.size()), threads, [&](int i) {
    const int k = missing[static_cast<size_t>(i)];
    score.per_start[static_cast<size_t>(k)] = rideFrom(model, pattern, protocol, k);
  });
  summarise(score, protocol);
  return score;
}

}  // namespace fes
