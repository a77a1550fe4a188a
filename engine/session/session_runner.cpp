#include "session/session_runner.h"

#include <cmath>
#include <numbers>

#include "model/cycling_model.h"

namespace fes::session {

Recording runSession(const Pattern& pattern, const std::string& name,
                     const StimulationSettings& settings, const SessionOptions& options,
                     RigPorts& rig) {
  Recording rec;
  rec.session = name;
  rec.pattern = pattern;
  rec.sample_period_s = options.update_period_s;
  const long updates = std::lround(options.seconds / options.update_period_s);
  rec.samples.reserve(static_cast<size_t>(updates + 1));
  const double t0 = rig.clock->now_s();
  double forward_deg = 0.0, last_angle = NAN;
  bool assisting = false;
  for (long k = 0; k <= updates; ++k) {
    const double t = t0 + static_cast<double>(k) * options.update_period_s;
    rig.clock->waitUntil(t);
    if (options.cancel && options.cancel->load()) {
      rig.stimulator->stopAll();
      // a cancellation that came with a safety stop (a signal stops the layer first) is
      // recorded as that stop: what turned the stimulation off
      const StopCause latched = rig.stimulator->stopCause();
      rec.stopped_by_safety = latched != StopCause::none;
      rec.stop_cause = rec.stopped_by_safety ? latched : StopCause::cancelled;
      rec.stop_reason =
          rec.stopped_by_safety ? rig.stimulator->stopReason() : toString(StopCause::cancelled);
      if (rec.stop_reason.empty()) rec.stop_reason = "the stimulator stopped";
      break;
    }
    RecordingSample s;
    s.time_s = t - t0;
    const auto reading = rig.sensor->latest();
    std::array<double, kMuscleGroupCount> right{}, left{};
    if (reading) {
      s.crank_angle_deg = reading->crank_angle_deg;
      s.cadence_rpm = reading->cadence_rpm;
      const Excitation e =
          excitationFromPattern(pattern, reading->crank_angle_deg * std::numbers::pi / 180.0);
      right = e.right;
      left = e.left;
      if (!std::isnan(last_angle)) {
        // the shorter way round between two readings 25 ms apart
        const double d = std::remainder(reading->crank_angle_deg - last_angle, 360.0);
        forward_deg += d;
      }
      last_angle = reading->crank_angle_deg;
    }
    const bool assist_now = options.assisted_start && rig.assist && s.time_s < options.assist_s;
    if (rig.assist && assist_now != assisting) {
      rig.assist->setAssistTorque(assist_now ? options.assist_torque_Nm : 0.0);
      assisting = assist_now;
    }
    s.assisted = assist_now;
    s.start_up = assist_now || forward_deg < options.start_up_deg;
    // the last sample only observes the state the session ended in
    const bool final_sample = k == updates;
    const StimulationCommand wanted =
        final_sample ? commandFor(settings, {}, {}) : commandFor(settings, right, left);
    if (!rig.stimulator->send(wanted)) {
      rig.stimulator->stopAll();
      rec.stopped_by_safety = true;
      rec.stop_cause = rig.stimulator->stopCause();
      if (rec.stop_cause == StopCause::none) rec.stop_cause = StopCause::refused;
      rec.stop_reason = rig.stimulator->stopReason();
      if (rec.stop_reason.empty()) rec.stop_reason = toString(StopCause::refused);
      // the refused update is kept with nothing applied: what the rig showed at the stop
      // (a session refused at its first update still records its stop)
      rec.samples.push_back(s);
      break;
    }
    const StimulationCommand applied = rig.stimulator->lastApplied().value_or(wanted);
    for (int g = 0; g < kMuscleGroupCount; ++g) {
      s.stimulation_right[g] = intensityOf(settings, applied, g);
      s.stimulation_left[g] = intensityOf(settings, applied, kMuscleGroupCount + g);
    }
    rec.samples.push_back(s);
    if (options.progress) options.progress(s.time_s, s.cadence_rpm);
    if (options.on_sample) options.on_sample(s);
  }
  if (assisting && rig.assist) rig.assist->setAssistTorque(0.0);
  rig.stimulator->send(commandFor(settings, {}, {}));
  return rec;
}

}  // namespace fes::session
