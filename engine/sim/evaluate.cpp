#include "sim/evaluate.h"

#include "core/parallel.h"

namespace fes {

PatternScore evaluatePattern(const CyclingModel& model, const Pattern& pattern,
                             const EvaluationProtocol& protocol, int threads) {
  PatternScore score;
  score.rides = protocol.start_angles;
  score.per_start.resize(static_cast<size_t>(std::max(0, protocol.start_angles)));
  runParallel(protocol.start_angles, threads, [&](int k) {
    SimulationOptions o;
    o.seconds = protocol.seconds;
    o.start_crank_deg = 360.0 * k / protocol.start_angles;
    score.per_start[static_cast<size_t>(k)] = simulatePattern(model, pattern, o);
  });
  double sum = 0.0;  // in start order, whatever the thread count
  for (const SimulationSummary& s : score.per_start) {
    sum += s.mean_rpm;
    if (s.revolutions >= protocol.min_revolutions) ++score.rides_cycling;
  }
  score.mean_rpm = protocol.start_angles > 0 ? sum / protocol.start_angles : 0.0;
  return score;
}

}  // namespace fes
