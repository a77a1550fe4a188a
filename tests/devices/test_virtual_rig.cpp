// The virtual cyclist as a SessionRig: the stimulator a session gets is the safety layer,
// sessions ride as on the cyclist itself, and safety stops are cleared only when allowed.
#include <gtest/gtest.h>

#include <cmath>
#include <type_traits>

#include "../support/shipped_resources.h"
#include "session/session_runner.h"
#include "sim/simulate.h"
#include "virtual_rig/virtual_rig.h"

namespace fes::devices {
namespace {

fes::Pattern defaultPattern() { return fes::testing::shippedDefaultPattern(); }

// a rig on the default settings, with their limits (as --headless builds it)
Result<std::unique_ptr<VirtualRig>> makeRig(const std::string& spec) {
  return VirtualRig::create(fes::Setup{}, spec, {}, limitsFromSettings({}, "settings").value());
}

double meanAfter(const session::Recording& r, double from_s) {
  double sum = 0.0;
  int n = 0;
  for (const auto& s : r.samples) {
    if (s.time_s >= from_s) sum += s.cadence_rpm, ++n;
  }
  return n ? sum / n : 0.0;
}

TEST(VirtualRig, EverySessionStimulatesThroughTheSafetyLayer) {
  auto rig = makeRig("typical");
  ASSERT_TRUE(rig) << rig.error();
  session::RigPorts ports = rig.value()->ports();
  EXPECT_EQ(ports.stimulator, static_cast<session::Stimulator*>(&rig.value()->safety()));
  // the raw device is no session::Stimulator: it cannot be handed to a session at all
  static_assert(!std::is_convertible_v<StimulatorDevice*, session::Stimulator*>);
  static_assert(std::is_same_v<decltype(rig.value()->cyclist().device()), StimulatorDevice&>);
  EXPECT_NE(rig.value()->describe().find("typical"), std::string::npos);
}

TEST(VirtualRig, ModelRiderRidesLikeTheModelUpToTheSafetyRamp) {
  auto rig = makeRig("model");
  ASSERT_TRUE(rig) << rig.error();
  rig.value()->prepareSession(0.0);
  session::RigPorts ports = rig.value()->ports();
  const auto rec = session::runSession(defaultPattern(), "s", {}, {}, ports);
  ASSERT_EQ(rec.samples.size(), 401u);
  const auto model = CyclingModel::build(fes::Setup{}).value();
  const auto sim = simulatePattern(model, defaultPattern(), {});
  // the layer's rise ramp (2000 mA/s) delays each switch-on by one 25 ms update
  EXPECT_NEAR(meanAfter(rec, 5.0), sim.mean_rpm, 1.5);
  EXPECT_FALSE(rec.stopped_by_safety);
}

TEST(VirtualRig, StallEndsOnlyThatSessionButEmergencyStopEndsTheMethod) {
  auto made = makeRig("typical");
  ASSERT_TRUE(made) << made.error();
  VirtualRig& rig = *made.value();
  rig.prepareSession(90.0);
  rig.cyclist().injectCrankStall(2.0);
  session::RigPorts ports = rig.ports();
  auto rec = session::runSession(defaultPattern(), "stall", {}, {}, ports);
  EXPECT_TRUE(rec.stopped_by_safety);
  EXPECT_EQ(rec.stop_reason, "crank stall");
  EXPECT_EQ(rec.stop_cause, session::StopCause::crank_stall);
  EXPECT_LT(rec.samples.back().time_s, 10.0);
  EXPECT_TRUE(rig.clearSafetyStop());
  rig.cyclist().clearFailures();
  rig.prepareSession(90.0);
  rec = session::runSession(defaultPattern(), "after", {}, {}, ports);
  EXPECT_FALSE(rec.stopped_by_safety);
  EXPECT_GT(meanAfter(rec, 5.0), 10.0);
  rig.safety().emergencyStop();
  EXPECT_FALSE(rig.clearSafetyStop()) << "an e-stop is the user's to clear";
}

TEST(VirtualRig, EmergencyStopDuringTheRestHoldsThroughTheNextSession) {
  auto made = makeRig("typical");
  ASSERT_TRUE(made) << made.error();
  VirtualRig& rig = *made.value();
  rig.rest(60.0);
  rig.safety().emergencyStop();
  rig.prepareSession(0.0);
  session::RigPorts ports = rig.ports();
  const auto rec = session::runSession(defaultPattern(), "after e-stop", {}, {}, ports);
  EXPECT_TRUE(rec.stopped_by_safety);
  EXPECT_EQ(rec.stop_reason, "emergency stop");
  EXPECT_EQ(rec.stop_cause, session::StopCause::emergency_stop);
  // only the refused first update is recorded, with nothing applied
  ASSERT_EQ(rec.samples.size(), 1u) << "not one command may reach the muscles";
  for (const double i : rec.samples.back().stimulation_right) EXPECT_EQ(i, 0.0);
  for (const double i : rec.samples.back().stimulation_left) EXPECT_EQ(i, 0.0);
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    EXPECT_EQ(rig.cyclist().appliedCommand().channels[c].current_mA, 0.0) << c;
  }
  EXPECT_FALSE(rig.clearSafetyStop());
}

TEST(VirtualRig, LostDeviceCannotBeCleared) {
  auto made = makeRig("typical");
  ASSERT_TRUE(made) << made.error();
  VirtualRig& rig = *made.value();
  rig.prepareSession(0.0);
  rig.cyclist().injectLinkLoss(1.0);
  session::RigPorts ports = rig.ports();
  const auto rec = session::runSession(defaultPattern(), "lost", {}, {}, ports);
  EXPECT_TRUE(rec.stopped_by_safety);
  EXPECT_EQ(rec.stop_reason, "lost device");
  EXPECT_EQ(rec.stop_cause, session::StopCause::lost_device);
  // the last update applied at 0.975 s, the refused one at 1.0 s with nothing applied
  EXPECT_NEAR(rec.samples.back().time_s, 1.0, 1e-9);
  for (const double i : rec.samples.back().stimulation_right) EXPECT_EQ(i, 0.0);
  for (const double i : rec.samples.back().stimulation_left) EXPECT_EQ(i, 0.0);
  EXPECT_FALSE(rig.clearSafetyStop());
}

TEST(VirtualRig, RestLetsFatigueRecover) {
  auto made = makeRig("fatigable");
  ASSERT_TRUE(made) << made.error();
  VirtualRig& rig = *made.value();
  rig.prepareSession(0.0);
  session::RigPorts ports = rig.ports();
  (void)session::runSession(defaultPattern(), "tiring", {}, {}, ports);
  const int quadriceps_right = session::channelOf(0, MuscleGroup::quadriceps);
  const double tired = rig.cyclist().fitness(quadriceps_right);
  EXPECT_LT(tired, 0.95);
  rig.rest(100.0);
  // no stimulation: 1 - mu decays with the recovery time constant (Riener-Veltink)
  const double t_rec = rig.cyclist().truth().fatigue.recovery_time_s;
  EXPECT_NEAR(rig.cyclist().fitness(quadriceps_right),
              1.0 - (1.0 - tired) * std::exp(-100.0 / t_rec), 1e-9);
}

TEST(VirtualRig, SettingsAboveTheLimitsAreRefused) {
  session::StimulationSettings settings;
  SafetyLimits limits = limitsFromSettings(settings, "settings").value();
  limits.max_current_mA[1] = 80.0;  // the right hamstrings' limit below the setting
  auto rig = VirtualRig::create(fes::Setup{}, "typical", settings, limits);
  ASSERT_FALSE(rig);
  EXPECT_EQ(rig.error(),
            "stimulation settings: max_current_mA[right hamstrings] = 100 mA exceeds the safety "
            "limit 80 mA");
  limits = limitsFromSettings(settings, "settings").value();
  limits.max_charge_per_pulse_uC = 25.0;
  rig = VirtualRig::create(fes::Setup{}, "typical", settings, limits);
  ASSERT_FALSE(rig);
  EXPECT_NE(rig.error().find("charge_per_pulse_uC[right quadriceps] = 30 uC exceeds"),
            std::string::npos)
      << rig.error();
  limits = {};
  limits.max_current_mA[0] = 500.0;  // above the device: invalid limits
  rig = VirtualRig::create(fes::Setup{}, "typical", settings, limits);
  ASSERT_FALSE(rig);
  EXPECT_NE(rig.error().find("[0, 126] mA"), std::string::npos) << rig.error();
  // the layer holds the limits it was built with
  auto ok = makeRig("typical");
  ASSERT_TRUE(ok) << ok.error();
  EXPECT_DOUBLE_EQ(ok.value()->safety().limits().max_charge_per_pulse_uC, 30.0);
  EXPECT_EQ(ok.value()->safety().watchdog(), nullptr) << "no wall-clock watchdog on a fast rig";
}

// The stimulator's own fault ends the session with its text as the recorded cause, and a
// person must see to it: the method cannot clear it.
TEST(VirtualRig, DeviceFaultIsRecordedAndCannotBeCleared) {
  auto made = makeRig("typical");
  ASSERT_TRUE(made) << made.error();
  VirtualRig& rig = *made.value();
  rig.prepareSession(0.0);
  rig.cyclist().injectDeviceFault(2.0, "electrode off (left quadriceps)");
  session::RigPorts ports = rig.ports();
  const auto rec = session::runSession(defaultPattern(), "fault", {}, {}, ports);
  EXPECT_TRUE(rec.stopped_by_safety);
  EXPECT_EQ(rec.stop_reason, "device fault: electrode off (left quadriceps)");
  EXPECT_EQ(rec.stop_cause, session::StopCause::device_fault);
  // the last update applied at 1.975 s, the refused one at 2.0 s with nothing applied
  EXPECT_NEAR(rec.samples.back().time_s, 2.0, 1e-9);
  for (const double i : rec.samples.back().stimulation_right) EXPECT_EQ(i, 0.0);
  for (const double i : rec.samples.back().stimulation_left) EXPECT_EQ(i, 0.0);
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    EXPECT_EQ(rig.cyclist().appliedCommand().channels[c].current_mA, 0.0) << c;
  }
  EXPECT_FALSE(rig.clearSafetyStop());
}

TEST(VirtualRig, UnknownRiderNamesTheAllowedProfiles) {
  auto rig = makeRig("nobody");
  ASSERT_FALSE(rig);
  EXPECT_NE(rig.error().find("typical"), std::string::npos) << rig.error();
}

}  // namespace
}  // namespace fes::devices
