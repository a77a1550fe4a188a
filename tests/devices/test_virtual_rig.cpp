// The virtual cyclist as a SessionRig: the stimulator a session gets is the safety layer,
// sessions ride as on the cyclist itself, and safety stops are cleared only when allowed.
#include <gtest/gtest.h>

#include <cmath>

#include "../support/shipped_resources.h"
#include "session/session_runner.h"
#include "sim/simulate.h"
#include "virtual_rig/virtual_rig.h"

namespace fes::devices {
namespace {

fes::Pattern defaultPattern() { return fes::testing::shippedDefaultPattern(); }

double meanAfter(const session::Recording& r, double from_s) {
  double sum = 0.0;
  int n = 0;
  for (const auto& s : r.samples) {
    if (s.time_s >= from_s) sum += s.cadence_rpm, ++n;
  }
  return n ? sum / n : 0.0;
}

TEST(VirtualRig, EverySessionStimulatesThroughTheSafetyLayer) {
  auto rig = VirtualRig::create(fes::Setup{}, "typical", {});
  ASSERT_TRUE(rig) << rig.error();
  session::RigPorts ports = rig.value()->ports();
  EXPECT_EQ(ports.stimulator, static_cast<session::Stimulator*>(&rig.value()->safety()));
  EXPECT_NE(ports.stimulator, &rig.value()->cyclist().device());
  EXPECT_NE(rig.value()->describe().find("typical"), std::string::npos);
}

TEST(VirtualRig, ModelRiderRidesLikeTheModelUpToTheSafetyRamp) {
  auto rig = VirtualRig::create(fes::Setup{}, "model", {});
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
  auto made = VirtualRig::create(fes::Setup{}, "typical", {});
  ASSERT_TRUE(made) << made.error();
  VirtualRig& rig = *made.value();
  rig.prepareSession(90.0);
  rig.cyclist().injectCrankStall(2.0);
  session::RigPorts ports = rig.ports();
  auto rec = session::runSession(defaultPattern(), "stall", {}, {}, ports);
  EXPECT_TRUE(rec.stopped_by_safety);
  EXPECT_EQ(rec.stop_reason, "crank stall");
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
  auto made = VirtualRig::create(fes::Setup{}, "typical", {});
  ASSERT_TRUE(made) << made.error();
  VirtualRig& rig = *made.value();
  rig.rest(60.0);
  rig.safety().emergencyStop();
  rig.prepareSession(0.0);
  session::RigPorts ports = rig.ports();
  const auto rec = session::runSession(defaultPattern(), "after e-stop", {}, {}, ports);
  EXPECT_TRUE(rec.stopped_by_safety);
  EXPECT_EQ(rec.stop_reason, "emergency stop");
  EXPECT_TRUE(rec.samples.empty()) << "not one command may reach the muscles";
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    EXPECT_EQ(rig.cyclist().appliedCommand().channels[c].current_mA, 0.0) << c;
  }
  EXPECT_FALSE(rig.clearSafetyStop());
}

TEST(VirtualRig, LostDeviceCannotBeCleared) {
  auto made = VirtualRig::create(fes::Setup{}, "typical", {});
  ASSERT_TRUE(made) << made.error();
  VirtualRig& rig = *made.value();
  rig.prepareSession(0.0);
  rig.cyclist().injectLinkLoss(1.0);
  session::RigPorts ports = rig.ports();
  const auto rec = session::runSession(defaultPattern(), "lost", {}, {}, ports);
  EXPECT_TRUE(rec.stopped_by_safety);
  EXPECT_EQ(rec.stop_reason, "lost device");
  EXPECT_NEAR(rec.samples.back().time_s, 0.975, 1e-9);
  EXPECT_FALSE(rig.clearSafetyStop());
}

TEST(VirtualRig, RestLetsFatigueRecover) {
  auto made = VirtualRig::create(fes::Setup{}, "fatigable", {});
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

TEST(VirtualRig, UnknownRiderNamesTheAllowedProfiles) {
  auto rig = VirtualRig::create(fes::Setup{}, "nobody", {});
  ASSERT_FALSE(rig);
  EXPECT_NE(rig.error().find("typical"), std::string::npos) << rig.error();
}

}  // namespace
}  // namespace fes::devices
