#pragma once
// The customised musculoskeletal cycling model: built once from a Setup, immutable
// afterwards (like MuJoCo's mjModel). All mutable simulation data lives in
// CyclingState; `step` reads the model and advances a state.
#include <array>
#include <numbers>
#include <vector>

#include "core/result.h"
#include "model/body_parameters.h"
#include "model/leg_kinematics.h"
#include "model/muscle_path.h"
#include "model/muscle_path_table.h"
#include "model/passive_joint.h"
#include "pattern/pattern.h"
#include "setup/setup.h"

namespace fes {

// How a body differs from the nominal model built from the measurements. Identity for
// the measured model the learner uses; the virtual cyclist sets its hidden "true"
// values here (devices/virtual_cyclist).
struct Physiology {
  // multiplies each stimulated group's active force (after FES recruitment), per leg
  // (0 = right, 1 = left); weaker or stronger than assumed, and asymmetric
  std::array<std::array<double, kMuscleGroupCount>, 2> strength{{{1.0, 1.0, 1.0}, {1.0, 1.0, 1.0}}};
  double fes_activation_time_constant_s = model::kFesActivationTimeConstant_s;
  double passive_stiffness_scale = 1.0;  // multiplies the joints' passive stiffening moment
  double passive_damping_scale = 1.0;    // multiplies the joints' viscous damping
  bool operator==(const Physiology&) const = default;
};

// How a true body's stimulated muscles differ in structure from the model's, per
// stimulated group and alike in both legs (a virtual rider's structural gap,
// devices/virtual_cyclist/RIDERS.md; MUSCLES.md). Ones: the model exactly, to the bit. The
// learner's model never sets them.
struct MuscleStructure {
  // each muscle's optimal fibre length l_opt times this, the tendon slack length and the
  // pennation at l_opt unchanged: the force-length operating point through the turn moves
  // (shorter fibres: chronic shortening, sarcomeres lost in paralysed, atrophied muscle);
  // the maximum shortening velocity, in l_opt per second, follows l_opt
  std::array<double, kMuscleGroupCount> optimal_fiber_length_scale{{1.0, 1.0, 1.0}};
  // every moment arm about hip and knee times this, and the muscle-tendon length's change
  // from its length at the reference posture (kMomentArmReferenceHip_rad, ..Knee_rad) times
  // it too, so r = -dL/dq holds (bone and insertion geometry differ between people)
  std::array<double, kMuscleGroupCount> moment_arm_scale{{1.0, 1.0, 1.0}};
  bool operator==(const MuscleStructure&) const = default;
};

// The scales CyclingModel::build accepts in a MuscleStructure (a rider's validation
// names them too).
inline constexpr double kMinMuscleStructureScale = 0.5;
inline constexpr double kMaxMuscleStructureScale = 2.0;

// The posture where a moment-arm scale keeps the model's muscle-tendon length: hip flexed
// 85 deg, knee 70 deg, the middle of the shipped rigs' joint ranges (hip 54.8-117.0 deg,
// knee 28.8-113.7 deg), so that the moment-arm scale changes the torque per force and the
// excursion through the turn and the fibre-length scale, not it, moves the operating point.
inline constexpr double kMomentArmReferenceHip_rad = 85.0 * std::numbers::pi / 180.0;
inline constexpr double kMomentArmReferenceKnee_rad = -70.0 * std::numbers::pi / 180.0;

struct ModelOptions {
  double control_step_s = 0.05;   // the RL time step; physics substeps divide it
  int physics_substeps = 14;      // 50 ms / 14 = 3.57 ms physics step
  bool exact_loop_solver = true;  // Bullet MLCP (Dantzig); false: sequential impulses
  int solver_iterations = 20;     // sequential-impulse iterations (when not exact)
  double loop_erp = 0.8;          // Baumgarte factor of the pedal loop closure
  bool muscles = true;            // false: rigid linkage only (oracle and energy tests)
  bool passive_joint_moments = true;
  bool trainer_losses = true;  // rolling resistance + viscous loss
  double gravity_m_s2 = 9.81;
  Physiology physiology{};
  MuscleStructure muscle_structure{};
};

// Moments about one leg's hip and knee, N m, OpenSim signs (RIG.md): hip positive
// flexes, knee positive extends (knee_angle is flexion negative).
struct JointMoments {
  double hip_Nm = 0.0;
  double knee_Nm = 0.0;
};

// Normalised stimulation per stimulated muscle group and leg, [0, 1].
struct Excitation {
  std::array<double, kMuscleGroupCount> right{};
  std::array<double, kMuscleGroupCount> left{};
  // an external forward torque on the crank (an assisting push or motor), N m; not
  // stimulation, but held over the same step
  double assist_crank_torque_Nm = 0.0;
  // external joint moments per leg (0 = right, 1 = left), added to the muscle and passive
  // moments and held over the same step: an actuated orthosis, or a known load that the
  // tests compare with the oracle (tests/engine/test_rig_oracle_loads.cpp)
  std::array<JointMoments, 2> joint_moments{};
};

// Excitation that `pattern` prescribes at right-crank angle `crank_rad` (left leg +180°).
Excitation excitationFromPattern(const Pattern& pattern, double crank_rad);

inline constexpr int kLegs = 2;
inline constexpr int kMusclesPerLeg = model::kMusclesPerLeg;

class CyclingModel {
 public:
  // Validates the setup (engine/setup) and builds the model; errors name the source.
  static Result<CyclingModel> build(const Setup& setup, const ModelOptions& options = {},
                                    const std::string& source = "setup");

  const Setup& setup() const { return setup_; }
  const ModelOptions& options() const { return options_; }
  const model::LegGeometry& geometry() const { return geometry_; }
  const model::LegMass& legMass() const { return leg_mass_; }
  const model::LegScale& legScale() const { return leg_scale_; }
  // pedal spindle point on the foot, in the tibia frame (RIG.md S)
  double pedalInTibiaX() const { return pedal_x_; }
  double pedalInTibiaY() const { return pedal_y_; }
  double hipZ(int leg) const { return leg == 0 ? 0.0835 : -0.0835; }
  double physicsStep() const { return options_.control_step_s / options_.physics_substeps; }

  const model::MusclePath& muscle(int leg, int index) const { return muscles_[leg][index]; }
  // Length and moment arms from the model's cached path interpolant (exact path outside
  // the rig's joint range); what the physics step uses.
  model::MuscleGeometry muscleGeometry(int leg, int index, double q_hip, double q_knee) const {
    return path_tables_[leg][index].evaluate(muscles_[leg][index], q_hip, q_knee, leg_scale_);
  }
  // The stimulated group a muscle belongs to, or -1 (not stimulated).
  int stimulatedGroup(int index) const { return stimulated_group_[index]; }
  // False for the muscles that span only the (locked) ankle.
  bool spansHipOrKnee(int index) const { return spans_hip_or_knee_[index]; }
  // Fraction of the maximum active force at full excitation (FES recruitment times the
  // physiology's strength) or 1 for the unstimulated muscles.
  double activeForceScale(int leg, int index) const { return active_force_scale_[leg][index]; }
  // The activation a Hill muscle model is driven with: the share of motor units making
  // active force at `activation` (model::activeFraction) times activeForceScale(). The one
  // rule for every muscle, those that move the rig and the ankle-only ones alike.
  double activeDrive(int leg, int index, double activation) const {
    return model::activeFraction(muscles_[leg][index].parameters, activation) *
           active_force_scale_[leg][index];
  }
  const model::PassiveJointParameters& hipPassive() const { return hip_passive_; }
  const model::PassiveJointParameters& kneePassive() const { return knee_passive_; }

 private:
  CyclingModel() = default;
  Setup setup_;
  ModelOptions options_;
  model::LegGeometry geometry_{};
  model::LegMass leg_mass_;
  model::LegScale leg_scale_;
  double pedal_x_ = 0.0, pedal_y_ = 0.0;
  std::array<std::vector<model::MusclePath>, kLegs> muscles_;
  std::array<std::array<model::MusclePathTable, kMusclesPerLeg>, kLegs> path_tables_;
  std::array<int, kMusclesPerLeg> stimulated_group_{};
  std::array<std::array<double, kMusclesPerLeg>, kLegs> active_force_scale_{};
  std::array<bool, kMusclesPerLeg> spans_hip_or_knee_{};
  model::PassiveJointParameters hip_passive_{};
  model::PassiveJointParameters knee_passive_{};
};

}  // namespace fes
