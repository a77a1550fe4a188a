#include "virtual_cyclist/rider_truth.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <random>
#include <utility>

#include "rl/rng.h"

namespace fes::devices {
namespace {

// The ranges drawRider draws from; RIDERS.md documents each one and its source.
struct Range {
  double lo, hi;
};
constexpr Range kMeasurementError_m{-0.015, 0.015};
constexpr Range kRollingResistanceScale{0.7, 1.5};
constexpr Range kViscousScale{0.7, 1.5};
constexpr Range kInertiaScale{0.9, 1.1};
constexpr Range kRiderStrength{0.5, 1.3};      // the whole rider
constexpr Range kChannelStrength{0.85, 1.15};  // each group and leg around the rider's level
constexpr Range kActivationTimeConstant_s{0.07, 0.15};
constexpr Range kPassiveStiffnessScale{0.7, 2.5};
constexpr Range kPassiveDampingScale{0.7, 3.0};
constexpr Range kThreshold_uC{3.0, 9.0};
constexpr Range kSaturation_uC{31.0, 40.0};
constexpr Range kTransportDelay_s{0.0, 0.06};
constexpr Range kMinimumFitness{0.1, 0.35};
constexpr Range kFatigueTime_s{15.0, 60.0};
constexpr Range kRecoveryTime_s{30.0, 90.0};
constexpr std::array<int, 4> kEncoderCounts{360, 1024, 2048, 4096};
constexpr Range kAngleNoise_deg{0.0, 0.5};
constexpr Range kCadenceNoise_rpm{0.0, 1.0};
constexpr Range kLatency_s{0.002, 0.02};
constexpr std::array<double, 3> kSamplePeriods_s{0.002, 0.005, 0.010};
constexpr double kStructuralGapShare = 0.5;  // of the drawn riders
constexpr Range kPelvisTilt_deg{-5.0, 15.0};
constexpr Range kLegMassScale{0.7, 1.0};
constexpr Range kOptimalFiberLengthScale{0.95, 1.10};  // each stimulated group
constexpr Range kMomentArmScale{0.85, 1.15};           // each stimulated group

double draw(std::mt19937_64& rng, Range r) { return r.lo + (r.hi - r.lo) * rl::uniform01(rng); }

// The sensor and fatigue of the named profiles other than `model`.
SensorParameters typicalSensor() {
  return {.counts_per_revolution = 1024,
          .angle_noise_deg = 0.2,
          .cadence_noise_rpm = 0.5,
          .latency_s = 0.010,
          .sample_period_s = 0.005};
}

RiderTruth typicalBase(const char* name) {
  RiderTruth t;
  t.name = name;
  t.noise_seed = 101;
  t.measurement_error = {.thigh_m = 0.008,
                         .shank_m = -0.006,
                         .crank_to_hip_horizontal_m = 0.010,
                         .crank_to_hip_vertical_m = -0.007};
  t.trainer = {.rolling_resistance_scale = 1.15, .viscous_scale = 1.10, .inertia_scale = 1.05};
  t.physiology.strength = {{{1.00, 0.95, 1.00}, {0.90, 0.90, 0.95}}};
  t.physiology.fes_activation_time_constant_s = 0.110;
  t.physiology.passive_stiffness_scale = 1.3;
  t.physiology.passive_damping_scale = 1.3;
  // the deeper gluteus needs more charge than the quadriceps and hamstrings
  constexpr std::array<RecruitmentCurve, kMuscleGroupCount> kCurves{
      {{4.5, 33.0, false}, {5.5, 35.0, false}, {6.5, 36.0, false}}};
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    t.recruitment[c] = kCurves[c % kMuscleGroupCount];
  }
  t.transport_delay_s = 0.025;
  t.fatigue = {
      .enabled = true, .minimum_fitness = 0.2, .fatigue_time_s = 30.0, .recovery_time_s = 50.0};
  t.sensor = typicalSensor();
  return t;
}

bool finiteIn(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

std::string number(double v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

std::string outside(const std::string& field, double v, double lo, double hi, const char* unit) {
  return "rider truth: " + field + " = " + number(v) + " is outside [" + number(lo) + ", " +
         number(hi) + "] " + unit;
}

}  // namespace

double recruitedFraction(const RecruitmentCurve& curve, double charge_uC) {
  if (!(charge_uC > curve.threshold_uC)) return 0.0;  // also NaN
  if (charge_uC >= curve.saturation_uC) return 1.0;
  const double x = (charge_uC - curve.threshold_uC) / (curve.saturation_uC - curve.threshold_uC);
  // smoothstep: slow onset above threshold, steep middle, flattening towards saturation
  return curve.linear ? x : x * x * (3.0 - 2.0 * x);
}

double advanceFitness(const FatigueParameters& fatigue, double fitness, double drive, double dt_s) {
  if (!fatigue.enabled || !(dt_s > 0.0)) return fitness;
  const double a = std::clamp(drive, 0.0, 1.0);
  const double fatigue_rate = a / fatigue.fatigue_time_s;
  const double recovery_rate = (1.0 - a) / fatigue.recovery_time_s;
  const double rate = fatigue_rate + recovery_rate;  // 1 / tau, > 0 for any a in [0, 1]
  const double mu_inf = (fatigue.minimum_fitness * fatigue_rate + recovery_rate) / rate;
  return mu_inf + (fitness - mu_inf) * std::exp(-rate * dt_s);
}

RiderTruth modelRider(const session::StimulationSettings& settings) {
  RiderTruth t;
  t.name = "model";
  t.noise_seed = 0;
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    // intensity = current / configured maximum at the configured pulse width
    t.recruitment[c] = {0.0, settings.max_current_mA[c] * settings.pulse_width_us / 1000.0, true};
  }
  t.fatigue.enabled = false;
  return t;
}

RiderTruth typicalRider() { return typicalBase("typical"); }

RiderTruth weakRider() {
  RiderTruth t = typicalBase("weak");
  t.noise_seed = 102;
  t.physiology.strength = {{{0.62, 0.58, 0.60}, {0.55, 0.55, 0.58}}};
  t.physiology.fes_activation_time_constant_s = 0.130;
  for (auto& curve : t.recruitment) {
    curve.threshold_uC += 2.5;  // atrophied muscle under thicker tissue: more charge needed
    curve.saturation_uC += 5.0;
  }
  t.transport_delay_s = 0.035;
  return t;
}

RiderTruth spasticRider() {
  RiderTruth t = typicalBase("spastic");
  t.noise_seed = 103;
  t.physiology.strength = {{{0.95, 0.90, 0.95}, {0.90, 0.85, 0.90}}};
  t.physiology.fes_activation_time_constant_s = 0.120;
  t.physiology.passive_stiffness_scale = 2.5;
  t.physiology.passive_damping_scale = 3.0;
  t.transport_delay_s = 0.040;
  return t;
}

RiderTruth fatigableRider() {
  RiderTruth t = typicalBase("fatigable");
  t.noise_seed = 104;
  t.fatigue = {
      .enabled = true, .minimum_fitness = 0.1, .fatigue_time_s = 12.0, .recovery_time_s = 90.0};
  return t;
}

RiderTruth drawRider(std::uint64_t seed) {
  // The draw order is part of the format: new parameters go at the end so that existing
  // seeds keep their riders.
  std::mt19937_64 rng(seed);
  RiderTruth t;
  t.name = "seed " + std::to_string(seed);
  t.measurement_error.thigh_m = draw(rng, kMeasurementError_m);
  t.measurement_error.shank_m = draw(rng, kMeasurementError_m);
  t.measurement_error.crank_to_hip_horizontal_m = draw(rng, kMeasurementError_m);
  t.measurement_error.crank_to_hip_vertical_m = draw(rng, kMeasurementError_m);
  t.trainer.rolling_resistance_scale = draw(rng, kRollingResistanceScale);
  t.trainer.viscous_scale = draw(rng, kViscousScale);
  t.trainer.inertia_scale = draw(rng, kInertiaScale);
  const double rider_strength = draw(rng, kRiderStrength);
  for (auto& leg : t.physiology.strength) {
    for (double& s : leg) s = rider_strength * draw(rng, kChannelStrength);
  }
  t.physiology.fes_activation_time_constant_s = draw(rng, kActivationTimeConstant_s);
  t.physiology.passive_stiffness_scale = draw(rng, kPassiveStiffnessScale);
  t.physiology.passive_damping_scale = draw(rng, kPassiveDampingScale);
  for (auto& curve : t.recruitment) {
    curve.threshold_uC = draw(rng, kThreshold_uC);
    curve.saturation_uC = draw(rng, kSaturation_uC);
    curve.linear = false;
  }
  t.transport_delay_s = draw(rng, kTransportDelay_s);
  t.fatigue.enabled = true;
  t.fatigue.minimum_fitness = draw(rng, kMinimumFitness);
  t.fatigue.fatigue_time_s = draw(rng, kFatigueTime_s);
  t.fatigue.recovery_time_s = draw(rng, kRecoveryTime_s);
  t.sensor.counts_per_revolution = kEncoderCounts[rl::uniformIndex(rng, kEncoderCounts.size())];
  t.sensor.angle_noise_deg = draw(rng, kAngleNoise_deg);
  t.sensor.cadence_noise_rpm = draw(rng, kCadenceNoise_rpm);
  t.sensor.latency_s = draw(rng, kLatency_s);
  t.sensor.sample_period_s = kSamplePeriods_s[rl::uniformIndex(rng, kSamplePeriods_s.size())];
  t.noise_seed = rng();
  // issue 18: a structural gap for some riders, drawn for every seed so that the order
  // stays fixed
  const bool structural = rl::uniform01(rng) < kStructuralGapShare;
  const double pelvis_tilt_deg = draw(rng, kPelvisTilt_deg);
  const double leg_mass_scale = draw(rng, kLegMassScale);
  // the stimulated muscles' structure, after every older draw (so each seed keeps the rest
  // of its rider) and, like the tilt, drawn for every seed: fibre lengths of quadriceps,
  // hamstrings, gluteus, then their moment arms
  MuscleStructure muscles;
  for (double& s : muscles.optimal_fiber_length_scale) s = draw(rng, kOptimalFiberLengthScale);
  for (double& s : muscles.moment_arm_scale) s = draw(rng, kMomentArmScale);
  if (structural) {
    t.structure = {
        .pelvis_tilt_deg = pelvis_tilt_deg, .leg_mass_scale = leg_mass_scale, .muscles = muscles};
  }
  return t;
}

namespace {

// A profile name or a drawRider seed; errors quote `shown_spec` (the whole spec given).
Result<RiderTruth> parseRiderBase(const std::string& base, const std::string& shown_spec) {
  if (base == "model") return modelRider();
  if (base == "typical") return typicalRider();
  if (base == "weak") return weakRider();
  if (base == "spastic") return spasticRider();
  if (base == "fatigable") return fatigableRider();
  std::uint64_t seed = 0;
  const char* end = base.data() + base.size();
  const auto parsed = std::from_chars(base.data(), end, seed);
  if (!base.empty() && parsed.ec == std::errc() && parsed.ptr == end) return drawRider(seed);
  std::string allowed;
  for (const char* name : kRiderProfiles)
    allowed += std::string(allowed.empty() ? "" : ", ") + name;
  return Error{
      "rider \"" + shown_spec + "\" is neither a profile nor a seed; allowed: " + allowed +
      ", or a seed 0-18446744073709551615 for a random rider (e.g. \"1234\"), either with an " +
      "optional \":N\" for sensor-noise stream N"};
}

}  // namespace

Result<RiderTruth> parseRiderSpec(const std::string& spec) {
  const auto colon = spec.rfind(':');
  if (colon == std::string::npos) return parseRiderBase(spec, spec);
  // "PROFILE:N": the same rider with sensor-noise stream N, so a study can tell how much of
  // a result is the sensor's noise (the same rider, another noise realisation).
  const std::string stream = spec.substr(colon + 1);
  std::uint64_t noise_seed = 0;
  const char* stream_end = stream.data() + stream.size();
  const auto parsed = std::from_chars(stream.data(), stream_end, noise_seed);
  if (stream.empty() || parsed.ec != std::errc() || parsed.ptr != stream_end) {
    return Error{"rider \"" + spec + "\": the sensor-noise stream after ':' must be a number " +
                 "0-18446744073709551615 (e.g. \"typical:7\")"};
  }
  auto base = parseRiderBase(spec.substr(0, colon), spec);
  if (!base) return base;
  RiderTruth truth = std::move(base).value();
  truth.noise_seed = noise_seed;
  return truth;
}

std::string validateRiderTruth(const RiderTruth& t) {
  const MeasurementError& e = t.measurement_error;
  for (const auto& [field, v] :
       {std::pair{"measurement_error.thigh_m", e.thigh_m},
        {"measurement_error.shank_m", e.shank_m},
        {"measurement_error.crank_to_hip_horizontal_m", e.crank_to_hip_horizontal_m},
        {"measurement_error.crank_to_hip_vertical_m", e.crank_to_hip_vertical_m}}) {
    if (!finiteIn(v, -0.05, 0.05)) return outside(field, v, -0.05, 0.05, "m");
  }
  for (const auto& [field, v] :
       {std::pair{"trainer.rolling_resistance_scale", t.trainer.rolling_resistance_scale},
        {"trainer.viscous_scale", t.trainer.viscous_scale},
        {"trainer.inertia_scale", t.trainer.inertia_scale}}) {
    if (!finiteIn(v, 0.2, 5.0)) return outside(field, v, 0.2, 5.0, "(factor)");
  }
  for (int leg = 0; leg < 2; ++leg) {
    for (int g = 0; g < kMuscleGroupCount; ++g) {
      const double s = t.physiology.strength[leg][g];
      if (!finiteIn(s, 0.0, 5.0)) {
        return outside(std::string("physiology.strength[") + (leg == 0 ? "right" : "left") + "][" +
                           toString(static_cast<MuscleGroup>(g)) + "]",
                       s, 0.0, 5.0, "(factor)");
      }
    }
  }
  const Physiology& p = t.physiology;
  if (!finiteIn(p.fes_activation_time_constant_s, 0.01, 0.5)) {
    return outside("physiology.fes_activation_time_constant_s", p.fes_activation_time_constant_s,
                   0.01, 0.5, "s");
  }
  if (!finiteIn(p.passive_stiffness_scale, 0.0, 10.0)) {
    return outside("physiology.passive_stiffness_scale", p.passive_stiffness_scale, 0.0, 10.0,
                   "(factor)");
  }
  if (!finiteIn(p.passive_damping_scale, 0.0, 10.0)) {
    return outside("physiology.passive_damping_scale", p.passive_damping_scale, 0.0, 10.0,
                   "(factor)");
  }
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    const RecruitmentCurve& r = t.recruitment[c];
    const std::string field = "recruitment[" + std::to_string(c) + "]";
    if (!finiteIn(r.threshold_uC, 0.0, 100.0)) {
      return outside(field + ".threshold_uC", r.threshold_uC, 0.0, 100.0, "uC");
    }
    if (!finiteIn(r.saturation_uC, r.threshold_uC + 0.1, 200.0)) {
      return outside(field + ".saturation_uC", r.saturation_uC, r.threshold_uC + 0.1, 200.0,
                     "uC (above the threshold)");
    }
  }
  if (!finiteIn(t.transport_delay_s, 0.0, 0.25)) {
    return outside("transport_delay_s", t.transport_delay_s, 0.0, 0.25, "s");
  }
  const FatigueParameters& f = t.fatigue;
  if (!finiteIn(f.minimum_fitness, 0.0, 1.0)) {
    return outside("fatigue.minimum_fitness", f.minimum_fitness, 0.0, 1.0, "(fraction)");
  }
  if (!finiteIn(f.fatigue_time_s, 1.0, 3600.0)) {
    return outside("fatigue.fatigue_time_s", f.fatigue_time_s, 1.0, 3600.0, "s");
  }
  if (!finiteIn(f.recovery_time_s, 1.0, 3600.0)) {
    return outside("fatigue.recovery_time_s", f.recovery_time_s, 1.0, 3600.0, "s");
  }
  if (!finiteIn(t.structure.pelvis_tilt_deg, -30.0, 30.0)) {
    return outside("structure.pelvis_tilt_deg", t.structure.pelvis_tilt_deg, -30.0, 30.0, "deg");
  }
  if (!finiteIn(t.structure.leg_mass_scale, 0.3, 2.0)) {
    return outside("structure.leg_mass_scale", t.structure.leg_mass_scale, 0.3, 2.0, "(factor)");
  }
  // the limits CyclingModel::build accepts
  constexpr double lo = kMinMuscleStructureScale, hi = kMaxMuscleStructureScale;
  for (int g = 0; g < kMuscleGroupCount; ++g) {
    const std::string group = std::string("[") + toString(static_cast<MuscleGroup>(g)) + "]";
    const MuscleStructure& m = t.structure.muscles;
    if (!finiteIn(m.optimal_fiber_length_scale[g], lo, hi)) {
      return outside("structure.muscles.optimal_fiber_length_scale" + group,
                     m.optimal_fiber_length_scale[g], lo, hi, "(factor)");
    }
    if (!finiteIn(m.moment_arm_scale[g], lo, hi)) {
      return outside("structure.muscles.moment_arm_scale" + group, m.moment_arm_scale[g], lo, hi,
                     "(factor)");
    }
  }
  const SensorParameters& s = t.sensor;
  if (s.counts_per_revolution < 0 || s.counts_per_revolution > (1 << 20)) {
    return outside("sensor.counts_per_revolution", s.counts_per_revolution, 0, 1 << 20,
                   "(0 = ideal)");
  }
  if (!finiteIn(s.angle_noise_deg, 0.0, 10.0)) {
    return outside("sensor.angle_noise_deg", s.angle_noise_deg, 0.0, 10.0, "deg");
  }
  if (!finiteIn(s.cadence_noise_rpm, 0.0, 20.0)) {
    return outside("sensor.cadence_noise_rpm", s.cadence_noise_rpm, 0.0, 20.0, "RPM");
  }
  if (!finiteIn(s.latency_s, 0.0, 0.25)) {
    return outside("sensor.latency_s", s.latency_s, 0.0, 0.25, "s");
  }
  if (!finiteIn(s.sample_period_s, 0.0, 0.1)) {
    return outside("sensor.sample_period_s", s.sample_period_s, 0.0, 0.1, "s (0 = every step)");
  }
  return {};
}

Result<Setup> trueSetupOf(const Setup& measured, const RiderTruth& truth) {
  if (const std::string problem = validateSetup(measured, "measured setup"); !problem.empty()) {
    return Error{problem};
  }
  double share = 1.0;  // of the error that is applied
  for (int attempt = 0; attempt <= 8; ++attempt, share *= 0.5) {
    Setup s = measured;
    const MeasurementError& e = truth.measurement_error;
    s.thigh_m += share * e.thigh_m;
    s.shank_m += share * e.shank_m;
    s.crank_to_hip_horizontal_m += share * e.crank_to_hip_horizontal_m;
    s.crank_to_hip_vertical_m += share * e.crank_to_hip_vertical_m;
    const TrainerTruth& tr = truth.trainer;
    s.trainer.rolling_resistance_Nm *= 1.0 + share * (tr.rolling_resistance_scale - 1.0);
    s.trainer.viscous_Nm_per_rad_s *= 1.0 + share * (tr.viscous_scale - 1.0);
    s.trainer.inertia_kgm2 *= 1.0 + share * (tr.inertia_scale - 1.0);
    s.seat_angle_deg += share * truth.structure.pelvis_tilt_deg;
    s.body_mass_kg *= 1.0 + share * (truth.structure.leg_mass_scale - 1.0);
    if (validateSetup(s, "true setup").empty()) return s;
  }
  return Error{"rider \"" + truth.name +
               "\": no share of its measurement error keeps the setup \"" + measured.name +
               "\" valid"};
}

ModelOptions trueModelOptionsOf(const RiderTruth& truth) {
  ModelOptions options;
  options.physiology = truth.physiology;
  options.muscle_structure = truth.structure.muscles;
  return options;
}

}  // namespace fes::devices
