// The structural gap of drawn riders (issue 18, RIDERS.md "Structural gap"): half the
// seeded riders sit with the pelvis tilted off the backrest, have lighter legs than the
// model's scaled able-bodied segments, and stimulated muscles with other optimal fibre
// lengths and moment arms; the named profiles keep the model's structure, and the riders
// without the gap are the riders they were before the muscle scales existed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "../support/shipped_resources.h"
#include "model/leg_kinematics.h"
#include "sim/simulate.h"
#include "virtual_cyclist/rider_truth.h"
#include "virtual_cyclist/virtual_cyclist.h"

namespace {

using fes::devices::RiderTruth;

// FNV-1a over every field of a rider but its structural gap, each value to 1e-9 (a pinned
// value checks every older field): not to the bit, because the draws' a + (b - a) u is
// fused into one multiply-add by the ci preset (GCC, x86-64-v3) and not by the asan one
// (clang), which moves the last bits.
std::uint64_t fingerprintWithoutStructure(const RiderTruth& t) {
  std::uint64_t h = 1469598103934665603ull;
  const auto add = [&h](std::uint64_t v) {
    for (int b = 0; b < 8; ++b) {
      h ^= (v >> (8 * b)) & 0xffu;
      h *= 1099511628211ull;
    }
  };
  const auto add_double = [&add](double v) {
    add(static_cast<std::uint64_t>(std::llround(v * 1e9)));
  };
  for (const char c : t.name) add(static_cast<std::uint64_t>(c));
  add(t.noise_seed);
  const auto& e = t.measurement_error;
  for (const double v :
       {e.thigh_m, e.shank_m, e.crank_to_hip_horizontal_m, e.crank_to_hip_vertical_m}) {
    add_double(v);
  }
  for (const double v :
       {t.trainer.rolling_resistance_scale, t.trainer.viscous_scale, t.trainer.inertia_scale}) {
    add_double(v);
  }
  for (const auto& leg : t.physiology.strength) {
    for (const double v : leg) add_double(v);
  }
  for (const double v :
       {t.physiology.fes_activation_time_constant_s, t.physiology.passive_stiffness_scale,
        t.physiology.passive_damping_scale}) {
    add_double(v);
  }
  for (const auto& r : t.recruitment) {
    add_double(r.threshold_uC);
    add_double(r.saturation_uC);
    add(static_cast<std::uint64_t>(r.linear));
  }
  add_double(t.transport_delay_s);
  add(static_cast<std::uint64_t>(t.fatigue.enabled));
  for (const double v :
       {t.fatigue.minimum_fitness, t.fatigue.fatigue_time_s, t.fatigue.recovery_time_s}) {
    add_double(v);
  }
  add(static_cast<std::uint64_t>(t.sensor.counts_per_revolution));
  for (const double v : {t.sensor.angle_noise_deg, t.sensor.cadence_noise_rpm, t.sensor.latency_s,
                         t.sensor.sample_period_s}) {
    add_double(v);
  }
  return h;
}

// The group a muscle belongs to (DESIGN.md: quadriceps = rectus femoris + vasti), -1 if
// it is not stimulated; written out here rather than read from the model under test.
int groupOf(int muscle) {
  switch (static_cast<fes::model::MuscleId>(muscle)) {
    case fes::model::MuscleId::rect_fem:
    case fes::model::MuscleId::vasti:
      return 0;
    case fes::model::MuscleId::hamstrings:
      return 1;
    case fes::model::MuscleId::glut_max:
      return 2;
    default:
      return -1;
  }
}

TEST(RiderStructure, NamedProfilesKeepTheModelsStructure) {
  for (const RiderTruth& t :
       {fes::devices::modelRider(), fes::devices::typicalRider(), fes::devices::weakRider(),
        fes::devices::spasticRider(), fes::devices::fatigableRider()}) {
    EXPECT_EQ(t.structure, fes::devices::StructuralGap{}) << t.name;
  }
}

TEST(RiderStructure, HalfTheDrawnRidersHaveAGapInsideTheDocumentedRanges) {
  int with_gap = 0;
  for (std::uint64_t seed = 0; seed < 1000; ++seed) {
    const RiderTruth t = fes::devices::drawRider(seed);
    if (t.structure == fes::devices::StructuralGap{}) continue;
    ++with_gap;
    EXPECT_GE(t.structure.pelvis_tilt_deg, -5.0) << seed;
    EXPECT_LE(t.structure.pelvis_tilt_deg, 15.0) << seed;
    EXPECT_GE(t.structure.leg_mass_scale, 0.7) << seed;
    EXPECT_LE(t.structure.leg_mass_scale, 1.0) << seed;
    // every rider with the coin has its own muscle scales (continuous draws: never 1)
    for (int g = 0; g < fes::kMuscleGroupCount; ++g) {
      const double fibre = t.structure.muscles.optimal_fiber_length_scale[g];
      const double arm = t.structure.muscles.moment_arm_scale[g];
      EXPECT_TRUE(fibre >= 0.95 && fibre <= 1.10 && fibre != 1.0) << seed << ": " << fibre;
      EXPECT_TRUE(arm >= 0.85 && arm <= 1.15 && arm != 1.0) << seed << ": " << arm;
    }
  }
  // a fair coin over 1,000 seeds: 500 +- 3.5 SD (15.8)
  EXPECT_GT(with_gap, 445);
  EXPECT_LT(with_gap, 555);
  // the study's riders: which of 1-30 have a gap is part of the format (RIDERS.md)
  int first_thirty = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const auto gap = fes::devices::drawRider(seed).structure;
    if (gap == fes::devices::StructuralGap{}) continue;
    ++first_thirty;
    const auto& f = gap.muscles.optimal_fiber_length_scale;
    const auto& r = gap.muscles.moment_arm_scale;
    std::printf(
        "rider %2llu: pelvis %+5.1f deg, legs x%.2f, fibres (quad ham glut) x%.3f x%.3f x%.3f, "
        "moment arms x%.3f x%.3f x%.3f\n",
        static_cast<unsigned long long>(seed), gap.pelvis_tilt_deg, gap.leg_mass_scale, f[0], f[1],
        f[2], r[0], r[1], r[2]);
  }
  EXPECT_EQ(first_thirty, 17);
}

TEST(RiderStructure, ValidationNamesAnImplausibleGap) {
  RiderTruth t = fes::devices::modelRider();
  t.structure.pelvis_tilt_deg = 40.0;
  EXPECT_NE(fes::devices::validateRiderTruth(t).find("structure.pelvis_tilt_deg"),
            std::string::npos);
  t.structure = {};
  t.structure.leg_mass_scale = 0.1;
  EXPECT_NE(fes::devices::validateRiderTruth(t).find("structure.leg_mass_scale"),
            std::string::npos);
  t.structure = {};
  t.structure.muscles.optimal_fiber_length_scale[1] = 0.4;
  EXPECT_NE(fes::devices::validateRiderTruth(t).find(
                "structure.muscles.optimal_fiber_length_scale[hamstrings]"),
            std::string::npos);
  t.structure = {};
  t.structure.muscles.moment_arm_scale[2] = std::nan("");
  EXPECT_NE(fes::devices::validateRiderTruth(t).find("structure.muscles.moment_arm_scale[gluteus"),
            std::string::npos);
  t.structure.muscles.moment_arm_scale[2] = 2.0;  // the limit itself is plausible
  EXPECT_EQ(fes::devices::validateRiderTruth(t), "");
}

// 3 s of the default pattern from 0 deg on a rider's true model (as the virtual cyclist
// builds it): cadence samples 40, 80, 119 (every 25 ms) and the mean over the second half.
std::array<double, 4> trueRide(const RiderTruth& truth, double seconds = 3.0) {
  const auto cyclist =
      fes::devices::VirtualCyclist::create(fes::testing::shippedDefaultSetup(), truth);
  EXPECT_TRUE(cyclist) << cyclist.error();
  fes::SimulationOptions o;
  o.seconds = seconds;
  std::vector<double> rpm;
  const auto summary =
      fes::simulatePattern(cyclist.value()->trueModel(), fes::testing::shippedDefaultPattern(), o,
                           [&](const fes::TraceSample& s) { rpm.push_back(s.cadence_rpm); });
  EXPECT_GE(rpm.size(), 120u);
  return {rpm.at(40), rpm.at(80), rpm.at(119), summary.mean_rpm};
}

// Riders 2, 5, 7 have no gap: every field and their true model's ride are what they were
// before the muscle scales existed (pinned on that code, GCC 12, the ci preset, where the
// fingerprint of every field's bits matched too).
TEST(RiderStructure, RidersWithoutTheGapAreTheRidersTheyWere) {
  struct Pin {
    std::uint64_t seed, fingerprint;
  };
  for (const Pin& pin : {Pin{2, 0x1169a4d3b01e7997ull}, Pin{5, 0x390a407bc7802014ull},
                         Pin{7, 0x6441c8d303eb5734ull}}) {
    const RiderTruth t = fes::devices::drawRider(pin.seed);
    EXPECT_EQ(fingerprintWithoutStructure(t), pin.fingerprint) << pin.seed;
    EXPECT_EQ(t.structure, fes::devices::StructuralGap{}) << pin.seed;
  }
  // rider 2 does not start from 0 deg with the default pattern; 5 and 7 ride
  // to 1e-6 RPM: another compiler's rounding (see the fingerprint) moves the last bits,
  // any change to the ride moves these by far more
  const std::array<double, 4> five = trueRide(fes::devices::drawRider(5));
  EXPECT_NEAR(five[0], 53.777001786005371, 1e-6);
  EXPECT_NEAR(five[1], 63.849176776584564, 1e-6);
  EXPECT_NEAR(five[2], 78.704490074435199, 1e-6);
  EXPECT_NEAR(five[3], 69.10044576360005, 1e-6);
  const std::array<double, 4> seven = trueRide(fes::devices::drawRider(7));
  EXPECT_NEAR(seven[0], 39.733155213357279, 1e-6);
  EXPECT_NEAR(seven[1], 48.538479485691397, 1e-6);
  EXPECT_NEAR(seven[2], 52.913298031592653, 1e-6);
  EXPECT_NEAR(seven[3], 54.052201960730606, 1e-6);
}

// Riders with the gap keep every older draw (pelvis tilt and leg mass included) and add
// their muscle scales after it; pinned on the code before the muscle scales existed.
TEST(RiderStructure, RidersWithTheGapKeepTheirOlderDraws) {
  struct Pin {
    std::uint64_t seed, fingerprint;
    double pelvis_tilt_deg, leg_mass_scale;
  };
  for (const Pin& pin : {Pin{1, 0x1c87d377e1c5f925ull, 12.706091135010132, 0.77853244389835008},
                         Pin{11, 0x6f14acda04c9db23ull, 14.461698862398682, 0.89791970570756863},
                         Pin{13, 0x3e0db5f29f2cc2ceull, 4.8080100860139012, 0.85094787430052665},
                         Pin{14, 0x2024838ba6f9ec20ull, -3.3494223752730279, 0.81972307423340496},
                         Pin{19, 0x684dc32a49d1f529ull, 10.158413739563279, 0.7042145298103446}}) {
    const RiderTruth t = fes::devices::drawRider(pin.seed);
    EXPECT_EQ(fingerprintWithoutStructure(t), pin.fingerprint) << pin.seed;
    EXPECT_NEAR(t.structure.pelvis_tilt_deg, pin.pelvis_tilt_deg, 1e-12) << pin.seed;
    EXPECT_NEAR(t.structure.leg_mass_scale, pin.leg_mass_scale, 1e-12) << pin.seed;
    EXPECT_NE(t.structure.muscles, fes::MuscleStructure{}) << pin.seed;
  }
}

// The virtual cyclist's true model carries the rider's muscle scales: against a model of
// the same true setup and physiology without them, each stimulated muscle's l_opt is
// s_fibre times and its moment arms s_arm times the model's; the other muscles are equal.
TEST(RiderStructure, TheVirtualCyclistsTrueModelCarriesTheMuscleScales) {
  const RiderTruth t = fes::devices::drawRider(13);  // held-out, with the gap
  const auto cyclist = fes::devices::VirtualCyclist::create(fes::testing::shippedDefaultSetup(), t);
  ASSERT_TRUE(cyclist) << cyclist.error();
  const fes::CyclingModel& truth = cyclist.value()->trueModel();
  fes::ModelOptions without;
  without.physiology = t.physiology;
  const auto reference = fes::CyclingModel::build(cyclist.value()->trueSetup(), without);
  ASSERT_TRUE(reference) << reference.error();
  const double qh = 80.3 * std::numbers::pi / 180.0, qk = -75.6 * std::numbers::pi / 180.0;
  for (int leg = 0; leg < 2; ++leg) {
    for (int i = 0; i < fes::kMusclesPerLeg; ++i) {
      const int g = groupOf(i);
      const double fibre = g >= 0 ? t.structure.muscles.optimal_fiber_length_scale[g] : 1.0;
      const double arm = g >= 0 ? t.structure.muscles.moment_arm_scale[g] : 1.0;
      EXPECT_EQ(truth.muscle(leg, i).parameters.optimal_fiber_length_m,
                fibre * reference->muscle(leg, i).parameters.optimal_fiber_length_m)
          << i;
      if (!truth.spansHipOrKnee(i)) continue;
      const auto r = reference->muscleGeometry(leg, i, qh, qk);
      const auto m = truth.muscleGeometry(leg, i, qh, qk);
      EXPECT_NEAR(m.moment_arm_hip_m, arm * r.moment_arm_hip_m, 1e-12) << i;
      EXPECT_NEAR(m.moment_arm_knee_m, arm * r.moment_arm_knee_m, 1e-12) << i;
    }
  }
}

// A rider identical to the model but for the gap: the true hip flexes less by the tilt at
// every crank angle, the true legs are lighter, and the same pattern rides slower on a
// pelvis tilted back by 15 deg (measured 55.3 against 57.2 RPM over 5-10 s from 0 deg). A
// mild gap in cadence: its weight is in where the windows should sit, which the study
// measures.
TEST(RiderStructure, TheGapChangesTheTrueHipAngleAndTheRide) {
  const fes::Setup measured = fes::testing::shippedDefaultSetup();
  RiderTruth t = fes::devices::modelRider();
  t.structure = {10.0, 0.8};
  const auto true_setup = fes::devices::trueSetupOf(measured, t);
  ASSERT_TRUE(true_setup) << true_setup.error();
  EXPECT_DOUBLE_EQ(true_setup->seat_angle_deg, measured.seat_angle_deg + 10.0);
  EXPECT_DOUBLE_EQ(true_setup->body_mass_kg, measured.body_mass_kg * 0.8);
  const auto g_model = fes::model::legGeometryFrom(measured);
  const auto g_true = fes::model::legGeometryFrom(true_setup.value());
  for (const double crank_deg : {0.0, 90.0, 180.0, 270.0}) {
    const double rad = crank_deg * std::numbers::pi / 180.0;
    const double diff_deg = (fes::model::solveLegPose(g_model, rad, false).hip_flexion_rad -
                             fes::model::solveLegPose(g_true, rad, false).hip_flexion_rad) *
                            180.0 / std::numbers::pi;
    EXPECT_NEAR(diff_deg, 10.0, 1e-9) << crank_deg;
  }
  const auto model = fes::CyclingModel::build(measured);
  const auto truth = fes::CyclingModel::build(true_setup.value());
  ASSERT_TRUE(model && truth);
  fes::SimulationOptions o;
  o.seconds = 10.0;
  const auto pattern = fes::testing::shippedDefaultPattern();
  const double on_model = fes::simulatePattern(model.value(), pattern, o).mean_rpm;
  const double on_truth = fes::simulatePattern(truth.value(), pattern, o).mean_rpm;
  RiderTruth tilted = fes::devices::modelRider();
  tilted.structure = {15.0, 1.0};
  const auto tilted_model =
      fes::CyclingModel::build(fes::devices::trueSetupOf(measured, tilted).value());
  ASSERT_TRUE(tilted_model);
  const double on_tilted = fes::simulatePattern(tilted_model.value(), pattern, o).mean_rpm;
  std::printf(
      "default pattern from 0 deg: model %.2f RPM, pelvis +10 deg and legs x0.8 %.2f, "
      "pelvis +15 deg %.2f\n",
      on_model, on_truth, on_tilted);
  EXPECT_LT(on_tilted, on_model - 0.5);
  EXPECT_NE(on_truth, on_model);
}

// The measured effect of the muscle scales: the `model` rider but for each gap of riders
// 1-30, the default pattern on the default setup from 0 deg, mean over 5-10 s, with the
// pelvis tilt and leg mass alone and with the whole gap (RIDERS.md's table).
TEST(RiderStructure, TheMuscleScalesChangeTheRide) {
  const fes::Setup measured = fes::testing::shippedDefaultSetup();
  const auto pattern = fes::testing::shippedDefaultPattern();
  fes::SimulationOptions o;
  o.seconds = 10.0;
  const auto ride = [&](const fes::devices::StructuralGap& gap) {
    RiderTruth t = fes::devices::modelRider();
    t.structure = gap;
    const auto model = fes::CyclingModel::build(fes::devices::trueSetupOf(measured, t).value(),
                                                fes::devices::trueModelOptionsOf(t));
    EXPECT_TRUE(model) << model.error();
    return fes::simulatePattern(model.value(), pattern, o).mean_rpm;
  };
  const double on_model = ride({});
  std::printf("model %.2f RPM\n", on_model);
  int riders = 0;
  double largest_change = 0.0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    const auto gap = fes::devices::drawRider(seed).structure;
    if (gap == fes::devices::StructuralGap{}) continue;
    ++riders;
    auto posture_only = gap;
    posture_only.muscles = {};
    const double without_muscles = ride(posture_only);
    const double whole = ride(gap);
    std::printf("rider %2llu: pelvis and legs %.2f RPM, whole gap %.2f RPM\n",
                static_cast<unsigned long long>(seed), without_muscles, whole);
    EXPECT_NE(whole, without_muscles) << seed;
    largest_change = std::max(largest_change, std::abs(whole - without_muscles));
  }
  EXPECT_EQ(riders, 17);
  EXPECT_GT(largest_change, 1.0);  // the muscle scales are not negligible for every rider
}

}  // namespace
