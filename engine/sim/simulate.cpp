#include "sim/simulate.h"

#include <cmath>
#include <numbers>

#include "core/units.h"

namespace fes {
namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
}  // namespace

SimulationSummary simulatePattern(const CyclingModel& model, const Pattern& pattern,
                                  const SimulationOptions& options, const TraceSink& sink) {
  const double start = options.start_crank_deg / kRadToDeg;
  CyclingState state(model, start, options.start_cadence_rpm / kRpmPerRadPerSecond);
  const int updates = static_cast<int>(std::lround(options.seconds / options.pattern_update_s));
  const int half = updates / 2;
  double sum = 0.0, sum_sq = 0.0;
  int count = 0;
  for (int k = 0; k < updates; ++k) {
    Excitation e = excitationFromPattern(pattern, state.crankAngle());
    for (int g = 0; g < kMuscleGroupCount; ++g) {
      e.right[g] *= options.intensity_scale;
      e.left[g] *= options.intensity_scale;
    }
    step(model, state, e, options.pattern_update_s);
    const double rpm = state.cadence() * kRpmPerRadPerSecond;
    if (k >= half) {
      sum += rpm;
      sum_sq += rpm * rpm;
      ++count;
    }
    if (sink) {
      TraceSample s{};
      s.time_s = static_cast<double>(k + 1) * options.pattern_update_s;
      s.crank_deg = wrapDegrees(state.crankAngle() * kRadToDeg);
      s.cadence_rpm = rpm;
      const LegJoints r = state.joints(0), l = state.joints(1);
      s.hip_r_deg = r.hip_rad * kRadToDeg;
      s.knee_r_deg = r.knee_rad * kRadToDeg;
      s.hip_l_deg = l.hip_rad * kRadToDeg;
      s.knee_l_deg = l.knee_rad * kRadToDeg;
      s.stimulation_right = e.right;
      s.stimulation_left = e.left;
      s.muscle_crank_torque_Nm = state.muscleCrankTorque();
      s.loop_error_m = std::max(state.loopError(0), state.loopError(1));
      sink(s);
    }
  }
  SimulationSummary out;
  // updates x the update period, not the model's summed physics steps: --seconds 10 reads
  // 10, not 10.000000000000213 (the dynamics never read the time, so nothing else changes)
  out.seconds = static_cast<double>(updates) * options.pattern_update_s;
  out.mean_rpm = count > 0 ? sum / count : 0.0;
  out.sd_rpm =
      count > 1 ? std::sqrt(std::max(0.0, sum_sq / count - out.mean_rpm * out.mean_rpm)) : 0.0;
  out.revolutions = (state.crankAngle() - start) / (2.0 * std::numbers::pi);
  out.max_loop_error_m = state.maxLoopError();
  out.final_rpm = state.cadence() * kRpmPerRadPerSecond;
  return out;
}

}  // namespace fes
