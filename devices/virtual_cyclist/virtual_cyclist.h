#pragma once
// The virtual cyclist: the simulated rider used when no hardware is connected, and in CI.
// It rides its own TRUE model (the measured setup plus the hidden RiderTruth) and talks
// to a session only through the rig ports: a crank sensor that samples, quantises, adds
// noise and delivers late; a session clock whose waiting is simulating; an assisting push;
// and a raw simulated stimulator whose pulses recruit muscle through a non-linear curve,
// reach the muscle after a transport delay and fatigue it (Riener-Veltink).
//
// Like QGroundControl's MockLink it can inject failures from a given session time: the
// sensor goes stale, the stimulator link is lost, or the crank stalls (jams).
//
// Threads: latest(), waitUntil(), send() and the rest run on the session's thread;
// device().stopAll() may be called from any thread (it only raises an atomic request that
// the physics loop honours at its next step).
#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "core/result.h"
#include "model/cycling_state.h"
#include "safety/stimulator_device.h"
#include "session/rig_ports.h"
#include "setup/setup.h"
#include "virtual_cyclist/rider_truth.h"
#include "virtual_cyclist/timed_queue.h"

namespace fes::devices {

class VirtualCyclist final : public session::CrankSensor,
                             public session::SessionClock,
                             public session::CrankAssist {
 public:
  // `measured` is the user's setup (what the learner's model is built from); `settings`
  // is how the rig turns intensities into pulses (used for appliedIntensity()). The
  // cyclist starts a session at crank 0 deg; call startSession to choose.
  static Result<std::unique_ptr<VirtualCyclist>> create(
      const Setup& measured, const RiderTruth& truth,
      const session::StimulationSettings& settings = {});
  ~VirtualCyclist() override;
  VirtualCyclist(const VirtualCyclist&) = delete;
  VirtualCyclist& operator=(const VirtualCyclist&) = delete;

  // --- the ports ---
  // The newest delivered reading: sampled every sensor period (at the first physics step
  // at or after it), quantised, noisy, delivered `latency` after time_s (when measured).
  std::optional<session::CrankReading> latest() override;
  double now_s() const override;
  // Simulates whole physics steps until now_s() >= time_s (25 ms = 7 steps of 3.571 ms).
  void waitUntil(double time_s) override;
  void setAssistTorque(double torque_Nm) override;
  // The raw simulated stimulator: a StimulatorDevice, not a session::Stimulator, so it
  // cannot be given to a session; only the safety layer (devices/safety) wraps it into one.
  // Tests reach it here to drive the muscles directly.
  StimulatorDevice& device();

  // --- sessions ---
  // Crank at rest at `start_crank_deg`, session clock 0, no stimulation, no assist, no
  // reading yet (the first sample is measured at 0). Fatigue carries over.
  void startSession(double start_crank_deg);
  // Time off the bike: no stimulation, fatigue recovers (exactly, with a = 0). The
  // session clock does not move.
  void rest(double seconds);
  // What carries from one session to the next (startSession resets the rest): fatigue
  // (fitness per channel), the sensor-noise generator, injected failures. Text,
  // "fescycle.virtual-cyclist-state/1"; restoreState returns false on anything else and
  // then changes nothing.
  std::string saveState() const;
  bool restoreState(const std::string& state);

  // --- failure injection, from a session time on, until clearFailures() ---
  void injectStaleSensor(double from_s);  // no reading delivered any more
  void injectLinkLoss(double from_s);     // send() refuses; the device stops stimulating
  void injectCrankStall(double from_s);   // the crank jams (a stiff brake holds it)
  // the stimulator reports `text` as its own fault (an electrode off) and stops
  void injectDeviceFault(double from_s, const std::string& text);
  void clearFailures();

  // --- the truth, for tests and reports only: never passed to the learner ---
  const RiderTruth& truth() const { return truth_; }
  const Setup& trueSetup() const { return model_.setup(); }
  const CyclingModel& trueModel() const { return model_; }
  double trueCrankAngleDeg() const;  // wrapped to [0, 360)
  double trueCadenceRpm() const;
  double fitness(int channel) const { return fitness_[channel]; }  // Riener mu, [mu_min, 1]
  // The command the muscles receive now (after the transport delay, zero after a stop).
  const session::StimulationCommand& appliedCommand() const;
  // appliedCommand() as normalised intensity of the rig's settings (what a recording holds).
  double appliedIntensity(int channel) const;
  double physicsStep_s() const { return h_; }

 private:
  class Device;
  struct InFlightCommand {
    double due_s = 0.0;
    std::uint64_t stop_epoch = 0;  // commands sent before a stop are discarded
    session::StimulationCommand command;
  };

  VirtualCyclist(CyclingModel model, const RiderTruth& truth,
                 const session::StimulationSettings& settings);
  bool sendCommand(const session::StimulationCommand& command);
  void requestStop() { stop_epoch_.fetch_add(1, std::memory_order_acq_rel); }
  void advanceOneStep();
  void applyCommand(const session::StimulationCommand& command);
  void sampleSensor();
  double stallBrakeTorque();

  RiderTruth truth_;
  session::StimulationSettings settings_;
  CyclingModel model_;
  CyclingState state_;
  double h_ = 0.0;          // physics step
  std::int64_t steps_ = 0;  // physics steps since the session started: now = steps_ * h_
  std::unique_ptr<Device> device_;

  // stimulation
  TimedQueue<InFlightCommand, 256> in_flight_;
  session::StimulationCommand applied_{};
  std::array<double, session::kStimulationChannels> drive_{};    // recruited fraction a
  std::array<double, session::kStimulationChannels> fitness_{};  // mu
  std::atomic<std::uint64_t> stop_epoch_{0};
  std::uint64_t honoured_stop_epoch_ = 0;
  double assist_torque_Nm_ = 0.0;

  // sensor
  TimedQueue<session::CrankReading, 256> readings_in_flight_;
  std::optional<session::CrankReading> delivered_;
  double next_sample_s_ = 0.0;
  std::mt19937_64 noise_rng_;

  // failures
  static constexpr double kNever = std::numeric_limits<double>::infinity();
  double stale_from_s_ = kNever;
  double link_lost_from_s_ = kNever;
  double stall_from_s_ = kNever;
  double device_fault_from_s_ = kNever;
  std::string device_fault_text_;
  std::optional<double> jam_angle_rad_;
};

}  // namespace fes::devices
