// What a ride's safety stop means for the method is decided on the stop's cause
// (session::StopCause), which the stimulator port reports beside its text: a crank stall
// stays one of the sessions, a fault the rig clears is kept as stopped early and ridden
// again, an emergency stop or a lost device ends the method. The text is for people and
// may be reworded, so these rigs report causes with texts that the old prefix rules
// ("crank stall", "emergency stop") would have misread.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "../support/shipped_resources.h"
#include "pipeline/pipeline.h"

namespace fes::pipeline {
namespace {

using session::StopCause;

constexpr double kCadence_rpm = 40.0;  // the fake crank turns steadily at this cadence
constexpr int kSendsBeforeStop = 200;  // 5 s of 25-ms updates, then the stimulator stops

// A rig whose crank turns at kCadence_rpm on a simulated clock and whose stimulator stops
// after kSendsBeforeStop commands with the configured cause and text.
class StoppingStimulatorRig final : public session::SessionRig,
                                    session::CrankSensor,
                                    session::Stimulator,
                                    session::SessionClock {
 public:
  StoppingStimulatorRig(StopCause cause, std::string text, bool rig_clears)
      : cause_(cause), text_(std::move(text)), rig_clears_(rig_clears) {}

  session::RigPorts ports() override { return {this, this, this, nullptr}; }
  void rest(double) override {}
  void prepareSession(double start_crank_deg) override {
    start_deg_ = start_crank_deg;
    now_ = 0.0;
    sends_ = 0;
  }
  bool clearSafetyStop() override {
    ++clear_calls;
    return rig_clears_;
  }
  std::string describe() const override { return "stopping stimulator"; }

  std::optional<session::CrankReading> latest() override {
    const double deg = std::fmod(start_deg_ + kCadence_rpm * 6.0 * now_, 360.0);
    return session::CrankReading{now_, deg, kCadence_rpm};
  }
  bool send(const session::StimulationCommand&) override { return ++sends_ <= kSendsBeforeStop; }
  void stopAll() override {}
  std::string stopReason() const override { return stopped() ? text_ : std::string(); }
  StopCause stopCause() const override { return stopped() ? cause_ : StopCause::none; }
  double now_s() const override { return now_; }
  void waitUntil(double time_s) override { now_ = time_s; }

  int clear_calls = 0;

 private:
  bool stopped() const { return sends_ > kSendsBeforeStop; }

  StopCause cause_;
  std::string text_;
  bool rig_clears_;
  double start_deg_ = 0.0, now_ = 0.0;
  int sends_ = 0;
};

RiddenSession rideFirstSession(StoppingStimulatorRig& rig) {
  PipelineOptions options;
  auto plan = plannedSessions(options, fes::testing::shippedDefaultPattern());
  EXPECT_TRUE(plan) << plan.error();
  auto ridden = ridePlannedSession(rig, options, plan->front());
  EXPECT_TRUE(ridden) << ridden.error();
  return std::move(ridden).value();
}

TEST(PipelineStops, EachCauseMapsToItsDecision) {
  EXPECT_EQ(stopDecision(StopCause::none), StopDecision::session);
  EXPECT_EQ(stopDecision(StopCause::cancelled), StopDecision::session);
  EXPECT_EQ(stopDecision(StopCause::crank_stall), StopDecision::session);
  EXPECT_EQ(stopDecision(StopCause::stale_crank_data), StopDecision::ride_again);
  EXPECT_EQ(stopDecision(StopCause::controller_lapse), StopDecision::ride_again);
  EXPECT_EQ(stopDecision(StopCause::device_fault), StopDecision::ride_again);
  EXPECT_EQ(stopDecision(StopCause::refused), StopDecision::ride_again);
  EXPECT_EQ(stopDecision(StopCause::emergency_stop), StopDecision::method_ends);
  EXPECT_EQ(stopDecision(StopCause::lost_device), StopDecision::method_ends);
}

TEST(PipelineStops, ARewordedCrankStallStaysOneOfTheSessions) {
  StoppingStimulatorRig rig(StopCause::crank_stall, "the rider's crank stopped turning", true);
  const RiddenSession r = rideFirstSession(rig);
  const session::Recording& rec = r.session.recording;
  EXPECT_TRUE(rec.stopped_by_safety);
  EXPECT_EQ(rec.stop_cause, StopCause::crank_stall);
  EXPECT_EQ(rec.stop_reason, "the rider's crank stopped turning") << "the text kept as given";
  EXPECT_FALSE(stoppedForAFault(rec));
  EXPECT_FALSE(r.ride_again);
  EXPECT_TRUE(r.run_ends.empty()) << r.run_ends;
  EXPECT_EQ(r.session.stopped_early, "");
  EXPECT_EQ(rig.clear_calls, 1) << "the stall is cleared for the next session";
  // 200 applied updates and the refused one (0 to 5 s); its transitions up to the stop,
  // two per 50-ms step (one per leg): 100 steps over the 201 samples
  ASSERT_EQ(rec.samples.size(), static_cast<std::size_t>(kSendsBeforeStop + 1));
  EXPECT_NEAR(rec.samples.back().time_s, 5.0, 1e-9);
  EXPECT_EQ(r.transitions.size(), 200u);
  EXPECT_EQ(r.session.transitions, static_cast<int>(r.transitions.size()));
}

TEST(PipelineStops, AFaultWordedLikeAStallIsRiddenAgain) {
  StoppingStimulatorRig rig(StopCause::stale_crank_data, "crank stall? no: stale crank data", true);
  const RiddenSession r = rideFirstSession(rig);
  EXPECT_TRUE(stoppedForAFault(r.session.recording));
  EXPECT_TRUE(r.ride_again);
  EXPECT_TRUE(r.run_ends.empty()) << r.run_ends;
  EXPECT_EQ(r.session.stopped_early, "safety stop");
  EXPECT_TRUE(r.transitions.empty()) << "a ride stopped for a fault gives fine-tuning nothing";
  EXPECT_EQ(r.session.transitions, 0);
}

TEST(PipelineStops, ADeviceFaultIsRiddenAgainOnlyWhenTheRigClearsIt) {
  {
    StoppingStimulatorRig rig(StopCause::device_fault, "electrode off (channel 2)", true);
    const RiddenSession r = rideFirstSession(rig);
    EXPECT_TRUE(r.ride_again);
    EXPECT_EQ(r.session.stopped_early, "safety stop");
    EXPECT_EQ(rig.clear_calls, 1);
  }
  {
    StoppingStimulatorRig rig(StopCause::device_fault, "electrode off (channel 2)", false);
    const RiddenSession r = rideFirstSession(rig);
    EXPECT_FALSE(r.ride_again);
    EXPECT_EQ(r.session.stopped_early, "devices lost");
    EXPECT_NE(r.run_ends.find("electrode off (channel 2)"), std::string::npos) << r.run_ends;
  }
}

TEST(PipelineStops, ARewordedEmergencyStopEndsTheMethodWhateverTheRig) {
  // a rig that would clear it: an emergency stop is the user's to release, never the method's
  StoppingStimulatorRig rig(StopCause::emergency_stop, "E-STOP pressed by the therapist", true);
  const RiddenSession r = rideFirstSession(rig);
  EXPECT_TRUE(stoppedForAFault(r.session.recording));
  EXPECT_FALSE(r.ride_again);
  EXPECT_EQ(r.session.stopped_early, "emergency stop");
  EXPECT_NE(r.run_ends.find("E-STOP pressed by the therapist"), std::string::npos) << r.run_ends;
  EXPECT_EQ(rig.clear_calls, 0) << "the method does not ask the rig to clear an emergency stop";
  EXPECT_TRUE(r.transitions.empty());
}

TEST(PipelineStops, ALostDeviceEndsTheMethodWhateverTheRig) {
  StoppingStimulatorRig rig(StopCause::lost_device, "stimulator gone from the bus", true);
  const RiddenSession r = rideFirstSession(rig);
  EXPECT_FALSE(r.ride_again);
  EXPECT_EQ(r.session.stopped_early, "devices lost");
  EXPECT_FALSE(r.run_ends.empty());
  EXPECT_EQ(rig.clear_calls, 0);
}

}  // namespace
}  // namespace fes::pipeline
