// A true model whose stimulated muscles differ in structure from the measured model's
// (fes::MuscleStructure, the virtual riders' structural gap): identity scales are the model
// to the bit; a moment-arm scale multiplies the group's moment arms and keeps r = -dL/dq; a
// fibre-length scale moves the normalised fibre length as the rigid tendon predicts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "../support/shipped_resources.h"
#include "model/cycling_model.h"
#include "sim/simulate.h"

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using fes::model::MuscleId;

fes::CyclingModel buildWith(const fes::MuscleStructure& structure) {
  fes::ModelOptions options;
  options.muscle_structure = structure;
  auto model = fes::CyclingModel::build(fes::testing::shippedDefaultSetup(), options);
  EXPECT_TRUE(model) << model.error();
  return std::move(model).value();
}

// The group a muscle belongs to, written out here from DESIGN.md's stimulated groups
// (quadriceps = rectus femoris + vasti) rather than read from the model under test.
int groupOf(int muscle) {
  switch (static_cast<MuscleId>(muscle)) {
    case MuscleId::rect_fem:
    case MuscleId::vasti:
      return 0;
    case MuscleId::hamstrings:
      return 1;
    case MuscleId::glut_max:
      return 2;
    default:
      return -1;
  }
}

// Postures over the default rig's range (hip flexion 54-104 deg, knee flexion 30-110 deg),
// off the path tables' 1-degree nodes.
std::vector<std::array<double, 2>> postures() {
  std::vector<std::array<double, 2>> q;
  for (double hip = 54.3; hip <= 105.0; hip += 12.7) {
    for (double flexion = 30.4; flexion <= 111.0; flexion += 16.1) {
      q.push_back({hip * kDeg, -flexion * kDeg});
    }
  }
  return q;
}

// The cadence of the default pattern on the default setup from 0 deg, pinned on the code
// before MuscleStructure existed (GCC 12, the ci preset, where it matched to the bit):
// samples 40, 80, 119 of a 3 s ride (every 25 ms) and the mean over its second half. To
// 1e-6 RPM, because clang (the asan preset) does not fuse multiply-adds as the ci preset
// does and moves the last bits; a change to the model moves them by far more.
TEST(MuscleStructure, IdentityScalesRideLikeTheModel) {
  const fes::CyclingModel model = buildWith({});
  fes::SimulationOptions o;
  o.seconds = 3.0;
  std::vector<double> rpm;
  const auto summary =
      fes::simulatePattern(model, fes::testing::shippedDefaultPattern(), o,
                           [&](const fes::TraceSample& s) { rpm.push_back(s.cadence_rpm); });
  ASSERT_EQ(rpm.size(), 120u);
  EXPECT_NEAR(rpm[40], 47.058553833358225, 1e-6);
  EXPECT_NEAR(rpm[80], 58.759321800030122, 1e-6);
  EXPECT_NEAR(rpm[119], 55.868256856976267, 1e-6);
  EXPECT_NEAR(summary.mean_rpm, 55.214387007276983, 1e-6);
}

TEST(MuscleStructure, MomentArmScaleMultipliesTheGroupsMomentArmsOnly) {
  const fes::CyclingModel measured = buildWith({});
  fes::MuscleStructure structure;
  structure.moment_arm_scale = {1.12, 0.87, 1.0};
  const fes::CyclingModel truth = buildWith(structure);
  const auto range = fes::model::legMotionRange(measured.geometry());
  std::printf("default rig: hip flexion %.1f-%.1f deg, knee flexion %.1f-%.1f deg\n",
              range.hip_flexion_min_rad / kDeg, range.hip_flexion_max_rad / kDeg,
              range.knee_flexion_min_rad / kDeg, range.knee_flexion_max_rad / kDeg);
  double worst_ratio = 0.0, worst_fd = 0.0;
  for (const auto& [qh, qk] : postures()) {
    for (int leg = 0; leg < 2; ++leg) {
      for (int i = 0; i < fes::kMusclesPerLeg; ++i) {
        if (!measured.spansHipOrKnee(i)) continue;
        const int group = groupOf(i);
        const double s = group >= 0 ? structure.moment_arm_scale[group] : 1.0;
        // what the physics step uses (the path tables) and the exact path
        const auto m = measured.muscleGeometry(leg, i, qh, qk);
        const auto t = truth.muscleGeometry(leg, i, qh, qk);
        const auto t_exact =
            fes::model::evaluatePath(truth.muscle(leg, i), qh, qk, truth.legScale());
        const auto m_exact =
            fes::model::evaluatePath(measured.muscle(leg, i), qh, qk, measured.legScale());
        if (s == 1.0) {  // other groups and the unstimulated muscles: the model's, exactly
          EXPECT_EQ(t.length_m, m.length_m) << i;
          EXPECT_EQ(t.moment_arm_hip_m, m.moment_arm_hip_m) << i;
          EXPECT_EQ(t.moment_arm_knee_m, m.moment_arm_knee_m) << i;
          continue;
        }
        // the interpolant is linear in its node values, so the ratio holds to rounding
        worst_ratio =
            std::max({worst_ratio, std::abs(t.moment_arm_hip_m - s * m.moment_arm_hip_m),
                      std::abs(t.moment_arm_knee_m - s * m.moment_arm_knee_m),
                      std::abs(t_exact.moment_arm_hip_m - s * m_exact.moment_arm_hip_m),
                      std::abs(t_exact.moment_arm_knee_m - s * m_exact.moment_arm_knee_m)});
        // r = -dL/dq by central differences of the true length the step uses (h = 1e-5 rad:
        // truncation ~h^2 L''' < 1e-10 m, rounding ~1e-16 m / h = 1e-11 m)
        constexpr double h = 1e-5;
        const double fd_hip = -(truth.muscleGeometry(leg, i, qh + h, qk).length_m -
                                truth.muscleGeometry(leg, i, qh - h, qk).length_m) /
                              (2 * h);
        const double fd_knee = -(truth.muscleGeometry(leg, i, qh, qk + h).length_m -
                                 truth.muscleGeometry(leg, i, qh, qk - h).length_m) /
                               (2 * h);
        worst_fd = std::max({worst_fd, std::abs(fd_hip - t.moment_arm_hip_m),
                             std::abs(fd_knee - t.moment_arm_knee_m)});
      }
    }
  }
  std::printf("worst |r_true - s r_model| %.2e m, worst |r + dL/dq| %.2e m\n", worst_ratio,
              worst_fd);
  EXPECT_LT(worst_ratio, 1e-12);
  EXPECT_LT(worst_fd, 1e-8);
  // the exact length is the model's at the reference posture and elsewhere differs from it
  // by s - 1 times the model's change from there (the path tables agree with the exact
  // path to < 1 um, so their lengths differ from these by < (s - 1) x 1 um)
  const int vasti = static_cast<int>(MuscleId::vasti);
  const auto exactLength = [&](const fes::CyclingModel& m, double qh, double qk) {
    return fes::model::evaluatePath(m.muscle(0, vasti), qh, qk, m.legScale()).length_m;
  };
  const double qh0 = fes::kMomentArmReferenceHip_rad, qk0 = fes::kMomentArmReferenceKnee_rad;
  const double l0 = exactLength(measured, qh0, qk0);
  EXPECT_NEAR(exactLength(truth, qh0, qk0), l0, 1e-15);
  EXPECT_NEAR(truth.muscleGeometry(0, vasti, qh0, qk0).length_m, l0, 0.12 * 1e-6);
  const double qk = qk0 - 30.0 * kDeg;
  const double change = exactLength(measured, qh0, qk) - l0;
  EXPECT_GT(change, 0.01);  // the vasti lengthen by centimetres with 30 deg more flexion
  EXPECT_NEAR(exactLength(truth, qh0, qk) - l0, 1.12 * change, 1e-15);
}

TEST(MuscleStructure, FibreLengthScaleMovesTheNormalisedFibreLengthAsTheRigidTendonPredicts) {
  const fes::CyclingModel measured = buildWith({});
  fes::MuscleStructure structure;
  structure.optimal_fiber_length_scale = {0.85, 1.08, 0.92};
  const fes::CyclingModel truth = buildWith(structure);
  double worst = 0.0, largest_shift = 0.0;
  for (const auto& [qh, qk] : postures()) {
    for (int leg = 0; leg < 2; ++leg) {
      for (int i = 0; i < fes::kMusclesPerLeg; ++i) {
        const auto& mp = measured.muscle(leg, i).parameters;
        const auto& tp = truth.muscle(leg, i).parameters;
        const int group = groupOf(i);
        const double s = group >= 0 ? structure.optimal_fiber_length_scale[group] : 1.0;
        EXPECT_EQ(tp.optimal_fiber_length_m, s * mp.optimal_fiber_length_m) << i;
        EXPECT_EQ(tp.tendon_slack_length_m, mp.tendon_slack_length_m) << i;
        EXPECT_EQ(tp.pennation_at_optimal_rad, mp.pennation_at_optimal_rad) << i;
        if (!measured.spansHipOrKnee(i)) continue;
        const double length = truth.muscleGeometry(leg, i, qh, qk).length_m;
        EXPECT_EQ(length, measured.muscleGeometry(leg, i, qh, qk).length_m) << i;
        // the expectation from the measured model's parameters: rigid tendon, fibre
        // projection w = L - l_ts, constant thickness l_opt' sin(alpha_opt), l_opt' = s l_opt
        const double l_opt = s * mp.optimal_fiber_length_m;
        const double w = length - mp.tendon_slack_length_m;
        const double thickness = l_opt * std::sin(mp.pennation_at_optimal_rad);
        if (!(w > 0.3 * l_opt) || w > 1.7 * l_opt) continue;  // inside the model's clamps
        const double expected = std::sqrt(w * w + thickness * thickness) / l_opt;
        const double on_truth =
            fes::model::rigidTendonMuscle(tp, length, 0.0, 0.0).norm_fiber_length;
        const double on_model =
            fes::model::rigidTendonMuscle(mp, length, 0.0, 0.0).norm_fiber_length;
        worst = std::max(worst, std::abs(on_truth - expected));
        largest_shift = std::max(largest_shift, std::abs(on_truth - on_model));
      }
    }
  }
  std::printf("worst |l~_true - expected| %.2e, largest shift of l~ from the model's %.3f\n", worst,
              largest_shift);
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(largest_shift, 0.1);  // a 15 % shorter l_opt moves l~ ~1 by ~0.15
}

TEST(MuscleStructure, ScalesChangeTheRideAndImplausibleOnesAreRejected) {
  fes::SimulationOptions o;
  o.seconds = 10.0;
  const auto pattern = fes::testing::shippedDefaultPattern();
  const double on_model = fes::simulatePattern(buildWith({}), pattern, o).mean_rpm;
  fes::MuscleStructure short_fibres;
  short_fibres.optimal_fiber_length_scale = {0.95, 0.95, 0.95};
  fes::MuscleStructure long_fibres;
  long_fibres.optimal_fiber_length_scale = {1.1, 1.1, 1.1};
  fes::MuscleStructure small_arms;
  small_arms.moment_arm_scale = {0.85, 0.85, 0.85};
  fes::MuscleStructure large_arms;
  large_arms.moment_arm_scale = {1.15, 1.15, 1.15};
  const double on_short = fes::simulatePattern(buildWith(short_fibres), pattern, o).mean_rpm;
  const double on_long = fes::simulatePattern(buildWith(long_fibres), pattern, o).mean_rpm;
  const double on_small = fes::simulatePattern(buildWith(small_arms), pattern, o).mean_rpm;
  const double on_large = fes::simulatePattern(buildWith(large_arms), pattern, o).mean_rpm;
  std::printf(
      "default pattern from 0 deg, 5-10 s: model %.2f RPM, fibres x0.95 %.2f, x1.1 %.2f, moment "
      "arms x0.85 %.2f, x1.15 %.2f\n",
      on_model, on_short, on_long, on_small, on_large);
  // shorter fibres stretch the vasti further past l_opt at deep knee flexion (more passive,
  // less active force); longer ones the reverse. Smaller moment arms: less crank torque.
  EXPECT_LT(on_short, on_model - 1.0);
  EXPECT_GT(on_long, on_model + 1.0);
  EXPECT_LT(on_small, on_model - 1.0);
  // where shorter fibres stop the ride (why RIDERS.md draws them no shorter than x0.95):
  // the model's vasti reach 1.36 l_opt at the default rig's deepest knee flexion, and a
  // few per cent less l_opt puts their passive force in the way of the crank's start
  const auto fibres = [&](double quadriceps, double hamstrings, double gluteus) {
    fes::MuscleStructure m;
    m.optimal_fiber_length_scale = {quadriceps, hamstrings, gluteus};
    return fes::simulatePattern(buildWith(m), pattern, o).mean_rpm;
  };
  const double quad_093 = fibres(0.93, 1.0, 1.0), quad_092 = fibres(0.92, 1.0, 1.0);
  const double ham_085 = fibres(1.0, 0.85, 1.0), ham_080 = fibres(1.0, 0.80, 1.0);
  const double all_093 = fibres(0.93, 0.93, 0.93), all_092 = fibres(0.92, 0.92, 0.92);
  std::printf(
      "fibres: quadriceps x0.93 %.2f RPM, x0.92 %.2f; hamstrings x0.85 %.2f, x0.80 %.2f; "
      "all x0.93 %.2f, x0.92 %.2f\n",
      quad_093, quad_092, ham_085, ham_080, all_093, all_092);
  EXPECT_GT(quad_093, 40.0);
  EXPECT_LT(quad_092, 5.0);
  EXPECT_GT(ham_085, 40.0);
  EXPECT_LT(ham_080, 5.0);
  EXPECT_GT(all_093, 40.0);
  EXPECT_LT(all_092, 5.0);
  for (const double bad : {0.3, 2.5, std::nan("")}) {
    fes::ModelOptions options;
    options.muscle_structure.moment_arm_scale[1] = bad;
    EXPECT_FALSE(fes::CyclingModel::build(fes::testing::shippedDefaultSetup(), options));
    options = {};
    options.muscle_structure.optimal_fiber_length_scale[2] = bad;
    EXPECT_FALSE(fes::CyclingModel::build(fes::testing::shippedDefaultSetup(), options));
  }
}

}  // namespace
