// SessionRig::saveState / restoreState on the virtual rig: three sessions, a snapshot, a
// NEW rig restored from it, sessions 4-10 -> every recording identical, to the bit, to
// ten sessions ridden on one rig without a stop. What carries across sessions is the
// rider's fatigue and the sensor-noise generator (startSession resets the rest).
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <memory>

#include "../support/shipped_resources.h"
#include "pipeline/pipeline.h"
#include "virtual_rig/virtual_rig.h"

namespace {

using namespace fes;

std::unique_ptr<devices::VirtualRig> newRig(const std::string& spec = "fatigable") {
  auto rig =
      devices::VirtualRig::create(fes::testing::shippedDefaultSetup(), spec, {},
                                  devices::limitsFromSettings({}, "default settings").value());
  EXPECT_TRUE(rig) << rig.error();
  return std::move(rig).value();
}

bool sameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

void expectSameRecording(const session::Recording& a, const session::Recording& b) {
  ASSERT_EQ(a.samples.size(), b.samples.size()) << a.session;
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    const auto& x = a.samples[i];
    const auto& y = b.samples[i];
    ASSERT_TRUE(sameBits(x.time_s, y.time_s) && sameBits(x.crank_angle_deg, y.crank_angle_deg) &&
                sameBits(x.cadence_rpm, y.cadence_rpm))
        << a.session << ", sample " << i;
    for (int g = 0; g < kMuscleGroupCount; ++g) {
      ASSERT_TRUE(sameBits(x.stimulation_right[g], y.stimulation_right[g]) &&
                  sameBits(x.stimulation_left[g], y.stimulation_left[g]))
          << a.session << ", sample " << i;
    }
  }
  EXPECT_EQ(a.stopped_by_safety, b.stopped_by_safety);
}

TEST(RigState, ARestoredNewRigRidesOnAsIfNeverStopped) {
  const pipeline::PipelineOptions options;
  const auto plan = pipeline::plannedSessions(options, fes::testing::shippedDefaultPattern());
  ASSERT_TRUE(plan) << plan.error();
  ASSERT_EQ(plan->size(), 10u);
  auto ride = [&](devices::VirtualRig& rig, std::size_t k) {
    auto ridden = pipeline::ridePlannedSession(rig, options, plan.value()[k]);
    EXPECT_TRUE(ridden) << ridden.error();
    return std::move(ridden).value().session.recording;
  };
  auto uninterrupted = newRig();
  std::vector<session::Recording> expected;
  for (std::size_t k = 0; k < 10; ++k) expected.push_back(ride(*uninterrupted, k));

  auto first = newRig();
  for (std::size_t k = 0; k < 3; ++k) expectSameRecording(ride(*first, k), expected[k]);
  const std::optional<std::string> state = first->saveState();
  ASSERT_TRUE(state);
  first.reset();
  auto second = newRig();
  EXPECT_NE(second->saveState(), state) << "a fresh rider is not a fatigued one";
  ASSERT_TRUE(second->restoreState(*state));
  EXPECT_EQ(second->saveState(), state);
  for (std::size_t k = 3; k < 10; ++k) expectSameRecording(ride(*second, k), expected[k]);
  // the fatigable rider did fatigue: without the restore, session 4 would differ
  auto fresh = newRig();
  const session::Recording unrestored = ride(*fresh, 3);
  bool differs = false;
  for (std::size_t i = 0; i < unrestored.samples.size() && !differs; ++i) {
    differs = !sameBits(unrestored.samples[i].cadence_rpm, expected[3].samples[i].cadence_rpm);
  }
  EXPECT_TRUE(differs);
}

TEST(RigState, RestoreRefusesAnotherRidersOrBrokenState) {
  auto rig = newRig("typical");
  const std::string state = rig->saveState().value();
  const std::string before = state;
  EXPECT_FALSE(newRig("weak")->restoreState(state)) << "another rider spec";
  EXPECT_FALSE(rig->restoreState("fescycle.virtual-cyclist-state/1\nfitness 1 2"));
  EXPECT_FALSE(rig->restoreState(""));
  std::string truncated = state.substr(0, state.size() / 2);
  EXPECT_FALSE(rig->restoreState(truncated));
  EXPECT_EQ(rig->saveState().value(), before) << "a refused state changes nothing";
  EXPECT_TRUE(rig->restoreState(state));
}

}  // namespace
