// The session loop over the rig ports. The rig here is a perfect one (exact sensor, no
// delay) around the measured model, so a session must ride exactly like simulatePattern.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <numbers>

#include "../support/shipped_resources.h"
#include "model/cycling_state.h"
#include "session/session_runner.h"
#include "session/transitions.h"
#include "sim/simulate.h"

namespace fes::session {
namespace {

class PerfectRig : public CrankSensor, public Stimulator, public SessionClock, public CrankAssist {
 public:
  PerfectRig(const CyclingModel& model, double start_deg)
      : model_(model), state_(model, start_deg * std::numbers::pi / 180.0) {}
  std::optional<CrankReading> latest() override {
    const double deg = std::fmod(state_.crankAngle() * 180.0 / std::numbers::pi, 360.0);
    return CrankReading{now_, deg < 0 ? deg + 360.0 : deg,
                        state_.cadence() * 60.0 / (2 * std::numbers::pi)};
  }
  bool send(const StimulationCommand& c) override {
    ++sends;
    if (refusing()) return false;
    for (int g = 0; g < kMuscleGroupCount; ++g) {
      excitation_.right[g] = c.channels[g].current_mA / 100.0;
      excitation_.left[g] = c.channels[3 + g].current_mA / 100.0;
    }
    return true;
  }
  void stopAll() override {
    ++stops;
    excitation_ = {};
  }
  // once refusing: refusal_cause with a text of the test's (the runner copies both)
  std::string stopReason() const override { return refusing() ? "test refusal" : ""; }
  StopCause stopCause() const override { return refusing() ? refusal_cause : StopCause::none; }
  double now_s() const override { return now_; }
  void waitUntil(double t) override {
    if (t > now_ + 1e-12) fes::step(model_, state_, excitation_, t - now_);
    now_ = t;
  }
  void setAssistTorque(double torque) override {
    excitation_.assist_crank_torque_Nm = torque;
    assist_log.push_back({now_, torque});
  }
  RigPorts ports() { return {this, this, this, this}; }
  bool refusing() const { return refuse_after >= 0 && sends > refuse_after; }

  int sends = 0, stops = 0, refuse_after = -1;
  StopCause refusal_cause = StopCause::device_fault;
  std::vector<std::pair<double, double>> assist_log;

 private:
  const CyclingModel& model_;
  CyclingState state_;
  Excitation excitation_{};
  double now_ = 0.0;
};

const CyclingModel& defaultModel() {
  static const CyclingModel m = CyclingModel::build(Setup{}).value();
  return m;
}

fes::Pattern defaultPattern() { return fes::testing::shippedDefaultPattern(); }

TEST(SessionRunner, PerfectRigRidesLikeTheSimulator) {
  for (double start : {0.0, 135.0}) {
    PerfectRig rig(defaultModel(), start);
    RigPorts ports = rig.ports();
    const Recording rec = runSession(defaultPattern(), "s1", {}, {}, ports);
    ASSERT_EQ(rec.samples.size(), 401u);
    EXPECT_FALSE(rec.stopped_by_safety);
    EXPECT_DOUBLE_EQ(rec.samples.back().time_s, 10.0);
    double sum = 0.0;
    int n = 0;
    for (const auto& s : rec.samples) {
      if (s.time_s >= 5.0) sum += s.cadence_rpm, ++n;
    }
    SimulationOptions o;
    o.start_crank_deg = start;
    const SimulationSummary sim = simulatePattern(defaultModel(), defaultPattern(), o);
    EXPECT_NEAR(sum / n, sim.mean_rpm, 0.3) << "start " << start;
    EXPECT_GT(sim.mean_rpm, 40.0);
    // the recorded stimulation is the pattern at the recorded angle
    for (const auto& s : rec.samples) {
      if (&s == &rec.samples.back()) break;
      const double th = s.crank_angle_deg * std::numbers::pi / 180.0;
      EXPECT_NEAR(s.stimulation_right[0],
                  defaultPattern().rightIntensity(MuscleGroup::quadriceps, th), 1e-12);
      EXPECT_NEAR(s.stimulation_left[1],
                  defaultPattern().leftIntensity(MuscleGroup::hamstrings, th), 1e-12);
    }
    // the first revolution is start-up, later samples are not
    EXPECT_TRUE(rec.samples.front().start_up);
    EXPECT_FALSE(rec.samples.back().start_up);
    EXPECT_EQ(toTransitions(rec, {}).transitions.size(), 400u);
  }
}

TEST(SessionRunner, RefusedCommandStopsTheSessionAndTheStimulator) {
  PerfectRig rig(defaultModel(), 0.0);
  rig.refuse_after = 100;
  RigPorts ports = rig.ports();
  const Recording rec = runSession(defaultPattern(), "s", {}, {}, ports);
  EXPECT_TRUE(rec.stopped_by_safety);
  EXPECT_EQ(rec.stop_reason, "test refusal");
  EXPECT_EQ(rec.stop_cause, StopCause::device_fault) << "the stimulator's cause, copied";
  // 100 updates applied, then the refused one, recorded with no stimulation
  ASSERT_EQ(rec.samples.size(), 101u);
  for (const double intensity : rec.samples.back().stimulation_right) EXPECT_EQ(intensity, 0.0);
  for (const double intensity : rec.samples.back().stimulation_left) EXPECT_EQ(intensity, 0.0);
  EXPECT_GE(rig.stops, 1);

  // a stimulator that refuses without a cause is still a stop, of its own kind
  PerfectRig silent(defaultModel(), 0.0);
  silent.refuse_after = 40;
  silent.refusal_cause = StopCause::none;
  RigPorts silent_ports = silent.ports();
  const Recording unexplained = runSession(defaultPattern(), "s", {}, {}, silent_ports);
  EXPECT_TRUE(unexplained.stopped_by_safety);
  EXPECT_EQ(unexplained.stop_cause, StopCause::refused);
  EXPECT_EQ(unexplained.samples.size(), 41u);
}

TEST(SessionRunner, ACancelWithoutASafetyStopIsRecordedAsCancelled) {
  PerfectRig rig(defaultModel(), 0.0);
  RigPorts ports = rig.ports();
  const std::atomic<bool> cancel{true};
  SessionOptions o;
  o.cancel = &cancel;
  const Recording rec = runSession(defaultPattern(), "s", {}, o, ports);
  EXPECT_FALSE(rec.stopped_by_safety);
  EXPECT_EQ(rec.stop_cause, StopCause::cancelled);
  EXPECT_EQ(rec.stop_reason, "cancelled");
  EXPECT_TRUE(rec.samples.empty()) << "cancelled before the first update";
}

TEST(SessionRunner, AssistedStartPushesThenReleasesAndMarksSamples) {
  PerfectRig rig(defaultModel(), 0.0);
  RigPorts ports = rig.ports();
  SessionOptions o;
  o.assisted_start = true;
  o.assist_s = 1.0;
  o.assist_torque_Nm = 10.0;
  const Recording rec = runSession(defaultPattern(), "s", {}, o, ports);
  ASSERT_EQ(rig.assist_log.size(), 2u);
  EXPECT_DOUBLE_EQ(rig.assist_log[0].first, 0.0);
  EXPECT_DOUBLE_EQ(rig.assist_log[0].second, 10.0);
  EXPECT_NEAR(rig.assist_log[1].first, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(rig.assist_log[1].second, 0.0);
  int assisted = 0;
  for (const auto& s : rec.samples) assisted += s.assisted ? 1 : 0;
  EXPECT_EQ(assisted, 40);  // t = 0 .. 0.975 s
  const auto kept = toTransitions(rec, {});
  EXPECT_EQ(kept.discarded_steps, 20);
  EXPECT_EQ(kept.steps, 180);
}

}  // namespace
}  // namespace fes::session
