#include "model/cycling_model.h"

#include <cmath>
#include <numbers>

namespace fes {

namespace {

bool validPhysiology(const Physiology& p) {
  for (const auto& leg : p.strength) {
    for (double s : leg) {
      if (!(s >= 0.0 && s <= 5.0)) return false;
    }
  }
  return p.fes_activation_time_constant_s > 0.005 && p.fes_activation_time_constant_s < 1.0 &&
         p.passive_stiffness_scale >= 0.0 && p.passive_stiffness_scale <= 10.0 &&
         p.passive_damping_scale >= 0.0 && p.passive_damping_scale <= 10.0;
}

bool validMuscleStructure(const MuscleStructure& m) {
  for (const auto* scales : {&m.optimal_fiber_length_scale, &m.moment_arm_scale}) {
    for (double s : *scales) {
      if (!(s >= kMinMuscleStructureScale && s <= kMaxMuscleStructureScale)) return false;
    }
  }
  return true;
}

// A true muscle's structure (MuscleStructure) on the model's path of `group`. Before the
// path tables are built: they sample evaluatePath, which applies the moment-arm scale.
void applyMuscleStructure(const MuscleStructure& structure, int group, const model::LegScale& scale,
                          model::MusclePath& path) {
  path.parameters.optimal_fiber_length_m *= structure.optimal_fiber_length_scale[group];
  const double moment_arm_scale = structure.moment_arm_scale[group];
  if (moment_arm_scale != 1.0) {
    path.reference_length_m =
        model::evaluatePath(path, kMomentArmReferenceHip_rad, kMomentArmReferenceKnee_rad, scale)
            .length_m;
    path.moment_arm_scale = moment_arm_scale;
  }
}

}  // namespace

Excitation excitationFromPattern(const Pattern& pattern, double crank_rad) {
  Excitation e;
  for (int g = 0; g < kMuscleGroupCount; ++g) {
    const auto group = static_cast<MuscleGroup>(g);
    e.right[g] = pattern.rightIntensity(group, crank_rad);
    e.left[g] = pattern.leftIntensity(group, crank_rad);
  }
  return e;
}

Result<CyclingModel> CyclingModel::build(const Setup& setup, const ModelOptions& options,
                                         const std::string& source) {
  if (const std::string problem = validateSetup(setup, source); !problem.empty()) {
    return Error{problem};
  }
  if (options.physics_substeps < 1 || options.control_step_s <= 0.0 ||
      options.solver_iterations < 1 || !(options.loop_erp > 0.0 && options.loop_erp <= 1.0) ||
      !validPhysiology(options.physiology) || !validMuscleStructure(options.muscle_structure)) {
    return Error{source + ": invalid model options"};
  }
  CyclingModel m;
  m.setup_ = setup;
  m.options_ = options;
  m.geometry_ = model::legGeometryFrom(setup);
  m.leg_mass_ = model::legMassFor(setup);
  m.leg_scale_ = {setup.thigh_m, setup.shank_m};
  const double ks = setup.shank_m / model::kNominalShank_m;
  m.pedal_x_ = ks * model::kPedalInTibiaX_m;
  m.pedal_y_ = ks * model::kPedalInTibiaY_m;
  m.muscles_[0] = model::buildLegMuscles(model::Side::right, m.leg_scale_);
  m.muscles_[1] = model::buildLegMuscles(model::Side::left, m.leg_scale_);
  // stimulated groups (DESIGN.md): quadriceps = rectus femoris + vasti; hamstrings;
  // gluteus maximus. The others are paralysed and unstimulated: passive forces only, so
  // their active force scale is 0 (a rider with a complete lesion recruits none of them).
  for (int i = 0; i < kMusclesPerLeg; ++i) {
    m.stimulated_group_[i] = -1;
    m.active_force_scale_[0][i] = m.active_force_scale_[1][i] = 0.0;
    switch (static_cast<model::MuscleId>(i)) {
      case model::MuscleId::rect_fem:
      case model::MuscleId::vasti:
        m.stimulated_group_[i] = static_cast<int>(MuscleGroup::quadriceps);
        break;
      case model::MuscleId::hamstrings:
        m.stimulated_group_[i] = static_cast<int>(MuscleGroup::hamstrings);
        break;
      case model::MuscleId::glut_max:
        m.stimulated_group_[i] = static_cast<int>(MuscleGroup::gluteus_maximus);
        break;
      default:
        break;
    }
    if (m.stimulated_group_[i] >= 0) {
      const int group = m.stimulated_group_[i];
      for (int leg = 0; leg < kLegs; ++leg) {
        m.active_force_scale_[leg][i] =
            setup.stimulation_max_recruitment * options.physiology.strength[leg][group];
        // FES-induced activation is slower than natural activation (paper: 100 ms)
        m.muscles_[leg][i].parameters.activation_time_constant_s =
            options.physiology.fes_activation_time_constant_s;
        applyMuscleStructure(options.muscle_structure, group, m.leg_scale_, m.muscles_[leg][i]);
      }
    }
  }
  // a muscle spans the hip or knee if its moment arm there is non-zero anywhere in the
  // joint range (sampled; the ankle-only muscles give exactly zero)
  for (int i = 0; i < kMusclesPerLeg; ++i) {
    bool spans = false;
    for (double qh = -0.5; qh <= 2.0 && !spans; qh += 0.25) {
      for (double qk = -2.2; qk <= 0.0 && !spans; qk += 0.25) {
        const auto g = model::evaluatePath(m.muscles_[0][i], qh, qk, m.leg_scale_);
        spans = std::abs(g.moment_arm_hip_m) > 1e-9 || std::abs(g.moment_arm_knee_m) > 1e-9;
      }
    }
    m.spans_hip_or_knee_[i] = spans;
  }
  // path interpolants over the joint range this rig sweeps, with a wide margin for
  // transients (1 deg grid: length error < 1 um, moment-arm error < 0.05 mm, tested)
  const auto range = model::legMotionRange(m.geometry_);
  constexpr double kMargin = 25.0 * std::numbers::pi / 180.0;
  const model::JointGrid grid{
      range.hip_flexion_min_rad - kMargin, range.hip_flexion_max_rad + kMargin,
      -(range.knee_flexion_max_rad + kMargin), -(range.knee_flexion_min_rad - kMargin),
      1.0 * std::numbers::pi / 180.0};
  for (int leg = 0; leg < kLegs; ++leg) {
    for (int i = 0; i < kMusclesPerLeg; ++i) {
      if (m.spans_hip_or_knee_[i]) {
        m.path_tables_[leg][i] = model::MusclePathTable(m.muscles_[leg][i], m.leg_scale_, grid);
      }
    }
  }
  m.hip_passive_ = model::hipPassiveParameters();
  m.knee_passive_ = model::kneePassiveParameters();
  for (auto* joint : {&m.hip_passive_, &m.knee_passive_}) {
    joint->stiffness_Nm *= options.physiology.passive_stiffness_scale;
    joint->damping_Nm_per_rad_s *= options.physiology.passive_damping_scale;
  }
  return m;
}

}  // namespace fes
