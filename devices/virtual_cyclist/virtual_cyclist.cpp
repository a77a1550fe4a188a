#include "virtual_cyclist/virtual_cyclist.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/units.h"
#include "rl/rng.h"

namespace fes::devices {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// Times on the physics grid (k x 3.571 ms) are compared with a tolerance far below a step.
constexpr double kTimeEps_s = 1e-9;
// The jammed crank: a stiff spring-damper on the crank angle, natural frequency 40 rad/s
// (critically damped on the trainer inertia alone). 40 rad/s x 3.571 ms = 0.14 keeps the
// explicit torque well inside the step's stability limit (2); a 30 N m push deflects it
// by about 2 deg on a 0.5 kg m^2 trainer.
constexpr double kJamNaturalFrequency_rad_s = 40.0;

bool stimulates(const session::StimulationCommand& command) {
  return std::isfinite(command.frequency_Hz) && command.frequency_Hz > 0.0;
}

}  // namespace

// The raw simulated stimulator: forwards to the cyclist (apply and deviceFault on the
// session thread, stopAll from any thread).
class VirtualCyclist::Device final : public StimulatorDevice {
 public:
  explicit Device(VirtualCyclist& cyclist) : cyclist_(cyclist) {}
  bool apply(const session::StimulationCommand& command) override {
    return cyclist_.sendCommand(command);
  }
  void stopAll() override { cyclist_.requestStop(); }
  std::string deviceFault() const override {
    return cyclist_.now_s() >= cyclist_.device_fault_from_s_ - kTimeEps_s
               ? cyclist_.device_fault_text_
               : std::string{};
  }
  std::string describe() const override {
    return "virtual cyclist's stimulator ('" + cyclist_.truth().name + "')";
  }

 private:
  VirtualCyclist& cyclist_;
};

Result<std::unique_ptr<VirtualCyclist>> VirtualCyclist::create(
    const Setup& measured, const RiderTruth& truth, const session::StimulationSettings& settings) {
  if (const std::string problem = validateRiderTruth(truth); !problem.empty()) {
    return Error{"rider \"" + truth.name + "\": " + problem};
  }
  auto true_setup = trueSetupOf(measured, truth);
  if (!true_setup) return Error{true_setup.error()};
  auto model = CyclingModel::build(true_setup.value(), trueModelOptionsOf(truth),
                                   "rider \"" + truth.name + "\"");
  if (!model) return Error{model.error()};
  return std::unique_ptr<VirtualCyclist>(
      new VirtualCyclist(std::move(model).value(), truth, settings));
}

VirtualCyclist::VirtualCyclist(CyclingModel model, const RiderTruth& truth,
                               const session::StimulationSettings& settings)
    : truth_(truth),
      settings_(settings),
      model_(std::move(model)),
      state_(model_, 0.0),
      h_(model_.physicsStep()),
      device_(std::make_unique<Device>(*this)),
      noise_rng_(truth.noise_seed) {
  fitness_.fill(1.0);
  startSession(0.0);
}

VirtualCyclist::~VirtualCyclist() = default;

StimulatorDevice& VirtualCyclist::device() { return *device_; }

double VirtualCyclist::now_s() const { return static_cast<double>(steps_) * h_; }

double VirtualCyclist::trueCrankAngleDeg() const {
  return wrapDegrees(state_.crankAngle() * kRadToDeg);
}

double VirtualCyclist::trueCadenceRpm() const { return state_.cadence() * kRpmPerRadPerSecond; }

const session::StimulationCommand& VirtualCyclist::appliedCommand() const {
  static const session::StimulationCommand kStopped = [] {
    session::StimulationCommand c;
    c.frequency_Hz = 0.0;
    return c;
  }();
  // a stop not yet honoured by the physics loop takes effect at the next step, i.e. now
  return stop_epoch_.load(std::memory_order_acquire) != honoured_stop_epoch_ ? kStopped : applied_;
}

double VirtualCyclist::appliedIntensity(int channel) const {
  return session::intensityOf(settings_, appliedCommand(), channel);
}

void VirtualCyclist::setAssistTorque(double torque_Nm) {
  assist_torque_Nm_ = std::isfinite(torque_Nm) ? torque_Nm : 0.0;
}

void VirtualCyclist::startSession(double start_crank_deg) {
  const double start = std::isfinite(start_crank_deg) ? start_crank_deg : 0.0;
  state_.reset(model_, start / kRadToDeg, 0.0);
  steps_ = 0;
  in_flight_.clear();
  honoured_stop_epoch_ = stop_epoch_.load(std::memory_order_acquire);
  applyCommand(session::StimulationCommand{.channels = {}, .frequency_Hz = 0.0});
  assist_torque_Nm_ = 0.0;
  readings_in_flight_.clear();
  delivered_.reset();
  next_sample_s_ = 0.0;
  jam_angle_rad_.reset();
  sampleSensor();
}

void VirtualCyclist::rest(double seconds) {
  in_flight_.clear();
  applyCommand(session::StimulationCommand{.channels = {}, .frequency_Hz = 0.0});
  if (!(seconds > 0.0)) return;
  for (double& mu : fitness_) mu = advanceFitness(truth_.fatigue, mu, 0.0, seconds);
}

void VirtualCyclist::injectStaleSensor(double from_s) { stale_from_s_ = from_s; }
void VirtualCyclist::injectLinkLoss(double from_s) { link_lost_from_s_ = from_s; }
void VirtualCyclist::injectCrankStall(double from_s) {
  stall_from_s_ = from_s;
  jam_angle_rad_.reset();
}
void VirtualCyclist::injectDeviceFault(double from_s, const std::string& text) {
  device_fault_from_s_ = from_s;
  device_fault_text_ = text.empty() ? "fault" : text;
}
void VirtualCyclist::clearFailures() {
  stale_from_s_ = link_lost_from_s_ = stall_from_s_ = device_fault_from_s_ = kNever;
  jam_angle_rad_.reset();
}

std::optional<session::CrankReading> VirtualCyclist::latest() { return delivered_; }

void VirtualCyclist::waitUntil(double time_s) {
  if (!std::isfinite(time_s)) return;
  // the first whole step at or after time_s; the tolerance absorbs 25 ms / (50 ms / 14)
  // landing a rounding error above 7
  const auto target = static_cast<std::int64_t>(std::ceil(time_s / h_ - 1e-6));
  while (steps_ < target) advanceOneStep();
}

bool VirtualCyclist::sendCommand(const session::StimulationCommand& command) {
  const double now = now_s();
  if (now >= link_lost_from_s_ - kTimeEps_s) return false;
  if (in_flight_.full()) {
    // more commands in flight than a delay of <= 0.25 s needs at any sane rate: the
    // oldest is due soonest and would be replaced anyway; apply it now
    if (in_flight_.front().stop_epoch == honoured_stop_epoch_) {
      applyCommand(in_flight_.front().command);
    }
    in_flight_.pop();
  }
  in_flight_.push(
      {now + truth_.transport_delay_s, stop_epoch_.load(std::memory_order_acquire), command});
  return true;
}

void VirtualCyclist::applyCommand(const session::StimulationCommand& command) {
  applied_ = command;
  const bool on = stimulates(command);
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    // charge per pulse, uC = mA x us / 1000
    const double charge_uC =
        command.channels[c].current_mA * command.channels[c].pulse_width_us / 1000.0;
    drive_[c] = on ? recruitedFraction(truth_.recruitment[c], charge_uC) : 0.0;
  }
}

double VirtualCyclist::stallBrakeTorque() {
  if (now_s() < stall_from_s_ - kTimeEps_s) return 0.0;
  if (!jam_angle_rad_) jam_angle_rad_ = state_.crankAngle();
  const double inertia = model_.setup().trainer.inertia_kgm2;
  const double w = kJamNaturalFrequency_rad_s;
  return -inertia * w * w * (state_.crankAngle() - *jam_angle_rad_) -
         2.0 * inertia * w * state_.cadence();
}

void VirtualCyclist::advanceOneStep() {
  const double now = now_s();
  // a stop request (from any thread) zeroes the output and voids what is in flight
  const std::uint64_t epoch = stop_epoch_.load(std::memory_order_acquire);
  if (epoch != honoured_stop_epoch_) {
    honoured_stop_epoch_ = epoch;
    applyCommand(session::StimulationCommand{.channels = {}, .frequency_Hz = 0.0});
  }
  // a lost link or a fault: the stimulator's own watchdog stops the pulses
  if (now >= std::min(link_lost_from_s_, device_fault_from_s_) - kTimeEps_s) {
    in_flight_.clear();
    if (stimulates(applied_)) {
      applyCommand(session::StimulationCommand{.channels = {}, .frequency_Hz = 0.0});
    }
  }
  while (!in_flight_.empty() && in_flight_.front().due_s <= now + kTimeEps_s) {
    if (in_flight_.front().stop_epoch == honoured_stop_epoch_) {
      applyCommand(in_flight_.front().command);
    }
    in_flight_.pop();
  }
  // recruited fraction x fitness as the model's excitation: this scales the activation
  // the model drives towards, which approximates scaling the active force (the model's
  // activation dynamics are only mildly non-linear in the excitation)
  Excitation excitation;
  for (int g = 0; g < kMuscleGroupCount; ++g) {
    const int right = session::channelOf(0, static_cast<MuscleGroup>(g));
    const int left = session::channelOf(1, static_cast<MuscleGroup>(g));
    excitation.right[g] = drive_[right] * fitness_[right];
    excitation.left[g] = drive_[left] * fitness_[left];
  }
  excitation.assist_crank_torque_Nm = assist_torque_Nm_ + stallBrakeTorque();
  step(model_, state_, excitation, h_);
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    fitness_[c] = advanceFitness(truth_.fatigue, fitness_[c], drive_[c], h_);
  }
  ++steps_;
  sampleSensor();
}

void VirtualCyclist::sampleSensor() {
  const double now = now_s();
  const SensorParameters& sensor = truth_.sensor;
  if (now >= next_sample_s_ - kTimeEps_s) {
    double angle_deg = state_.crankAngle() * kRadToDeg;
    if (sensor.angle_noise_deg > 0.0) {
      angle_deg += sensor.angle_noise_deg * rl::standardNormal(noise_rng_);
    }
    if (sensor.counts_per_revolution > 0) {
      // an incremental encoder reports whole counts (floor, like a counter)
      const double per_count_deg = 360.0 / sensor.counts_per_revolution;
      angle_deg = std::floor(angle_deg / per_count_deg) * per_count_deg;
    }
    double cadence_rpm = state_.cadence() * kRpmPerRadPerSecond;
    if (sensor.cadence_noise_rpm > 0.0) {
      cadence_rpm += sensor.cadence_noise_rpm * rl::standardNormal(noise_rng_);
    }
    if (readings_in_flight_.full()) readings_in_flight_.pop();  // cannot happen within limits
    readings_in_flight_.push({now, wrapDegrees(angle_deg), cadence_rpm});
    next_sample_s_ = sensor.sample_period_s > 0.0
                         ? (std::floor((now + kTimeEps_s) / sensor.sample_period_s) + 1.0) *
                               sensor.sample_period_s
                         : now;
  }
  // delivery; a stale sensor delivers nothing from its failure time on
  while (!readings_in_flight_.empty() &&
         readings_in_flight_.front().time_s + sensor.latency_s <= now + kTimeEps_s) {
    if (now < stale_from_s_ - kTimeEps_s) delivered_ = readings_in_flight_.front();
    readings_in_flight_.pop();
  }
}

}  // namespace fes::devices
