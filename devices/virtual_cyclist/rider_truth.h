#pragma once
// The virtual cyclist's hidden "true" parameters: how the simulated person differs from
// the model built from the user's measurements. Named profiles and seeded random riders;
// every range and its source is in RIDERS.md. The learner never sees these values: only
// the virtual cyclist and test/report code read them.
#include <array>
#include <cstdint>
#include <string>

#include "core/result.h"
#include "model/cycling_model.h"
#include "session/rig_ports.h"
#include "setup/setup.h"

namespace fes::devices {

// Charge per pulse (current x pulse width) -> fraction of the channel's recruitable
// motor units that fire. 1 mA x 1 us = 1 nC; charges here are in uC (mA x us / 1000).
struct RecruitmentCurve {
  double threshold_uC = 0.0;    // below: no motor unit fires
  double saturation_uC = 30.0;  // above: everything recruitable fires
  // true: a straight line from threshold to saturation (the measured model's assumption
  // that intensity is linear in activation); false: the S-shaped curve of surface FES
  bool linear = false;
  bool operator==(const RecruitmentCurve&) const = default;
};

// Recruited fraction in [0, 1] at `charge_uC` (non-finite or negative charge: 0).
double recruitedFraction(const RecruitmentCurve& curve, double charge_uC);

// Riener-Veltink muscle fitness mu in [mu_min, 1] (Riener, Quintern & Schmidt 1996):
// dmu/dt = (mu_min - mu) a / T_fat + (1 - mu)(1 - a) / T_rec, a = recruited fraction.
struct FatigueParameters {
  bool enabled = true;  // false: mu stays 1
  double minimum_fitness = 0.2;
  double fatigue_time_s = 30.0;
  double recovery_time_s = 50.0;
  bool operator==(const FatigueParameters&) const = default;
};

// mu after `dt_s` with the drive `a` held: the ODE is linear in mu for constant a, so
// this is its exact solution mu_inf + (mu - mu_inf) exp(-dt / tau).
double advanceFitness(const FatigueParameters& fatigue, double fitness, double drive, double dt_s);

// The crank encoder as the rig delivers it.
struct SensorParameters {
  int counts_per_revolution = 0;   // angle quantisation; 0 = ideal (no quantisation)
  double angle_noise_deg = 0.0;    // SD of Gaussian angle noise, before quantisation
  double cadence_noise_rpm = 0.0;  // SD of Gaussian cadence noise
  double latency_s = 0.0;          // measurement -> delivery to the controller
  double sample_period_s = 0.0;    // 0 = every physics step
  bool operator==(const SensorParameters&) const = default;
};

// True minus measured setup geometry, m (palpated joint centres are off by 1-2 cm).
struct MeasurementError {
  double thigh_m = 0.0;
  double shank_m = 0.0;
  double crank_to_hip_horizontal_m = 0.0;
  double crank_to_hip_vertical_m = 0.0;
  bool operator==(const MeasurementError&) const = default;
};

// The trainer as truly present, as factors on the measured (or assumed) values.
struct TrainerTruth {
  double rolling_resistance_scale = 1.0;
  double viscous_scale = 1.0;
  double inertia_scale = 1.0;
  bool operator==(const TrainerTruth&) const = default;
};

// How the person's body differs from the model's structure, not only in scale (issue
// 18): the model's hip angle is the seat's recline, its leg segments are an able-bodied
// model's scaled by body mass, and its muscles are gait10dof18musc's scaled by segment
// length. A pelvis tilted off the backrest moves every hip-spanning muscle's fibre length
// and moment arm at every crank angle; atrophied legs are lighter than the tables say;
// the stimulated muscles' fibres may be shorter and their moment arms other than the
// model's. Zero / ones: the model's structure.
struct StructuralGap {
  double pelvis_tilt_deg = 0.0;  // posterior (more reclined) positive, added to the seat angle
  double leg_mass_scale = 1.0;   // true leg segment masses and inertias / the model's
  // per stimulated group, both legs alike: optimal fibre length and moment-arm scales
  MuscleStructure muscles{};
  bool operator==(const StructuralGap&) const = default;
};

struct RiderTruth {
  std::string name;
  std::uint64_t noise_seed = 1;  // the sensor-noise stream
  MeasurementError measurement_error;
  TrainerTruth trainer;
  // per-leg per-group strength, FES activation time constant, passive joint scales
  Physiology physiology;
  std::array<RecruitmentCurve, session::kStimulationChannels> recruitment{};
  double transport_delay_s = 0.0;  // extra delay: command sent -> pulses on the muscle
  FatigueParameters fatigue;
  SensorParameters sensor;
  StructuralGap structure;
  bool operator==(const RiderTruth&) const = default;
};

// The profile names parseRiderSpec accepts, in documentation order.
inline constexpr std::array<const char*, 5> kRiderProfiles = {"model", "typical", "weak", "spastic",
                                                              "fatigable"};

// Identical to the measured model when the rig uses `settings`: no error, no noise, no
// delay, no fatigue, recruitment linear up to each channel's configured maximum charge.
RiderTruth modelRider(const session::StimulationSettings& settings = {});
RiderTruth typicalRider();
RiderTruth weakRider();
RiderTruth spasticRider();
RiderTruth fatigableRider();
// Every parameter drawn from the ranges of RIDERS.md; the same seed gives the same rider
// on every platform (hand-written distributions on std::mt19937_64).
RiderTruth drawRider(std::uint64_t seed);

// "typical" (a profile name) or "1234" (a seed for drawRider), optionally followed by ":N"
// for the same rider with sensor-noise stream N ("typical:7").
Result<RiderTruth> parseRiderSpec(const std::string& spec);

// Plausibility limits (wider than the drawn ranges); empty string = valid.
std::string validateRiderTruth(const RiderTruth& truth);

// The rider's true setup: measured geometry plus the measurement error, the trainer as
// truly present, the seat angle plus the pelvis tilt, the body mass times the leg mass
// scale (the model scales only the leg segments by it). If the error would push a setup near its
// limits out of validation, the error is halved (up to 8 times) until it passes.
Result<Setup> trueSetupOf(const Setup& measured, const RiderTruth& truth);

// The options of the rider's true model (with trueSetupOf's setup): its physiology and its
// stimulated muscles' structure (truth.structure.muscles); the rest the model's defaults.
ModelOptions trueModelOptionsOf(const RiderTruth& truth);

}  // namespace fes::devices
