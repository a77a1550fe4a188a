#include "bike_sim.h"

#include <chrono>
#include <cmath>
#include <deque>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <limits>
#include <random>
#include <thread>

#include "dds/bus_messages.h"
#include "dds/dds_bus.h"
#include "dds/device_endpoint.h"
#include "device_bus.h"
#include "safety/command_lapse_watchdog.h"
#include "virtual_cyclist/virtual_cyclist.h"

namespace fes::bike_sim {
namespace dds = eprosima::fastdds::dds;
namespace msg = fescycle::msg;
using Clock = std::chrono::steady_clock;

namespace {

// the controller sends every 25 ms; four missed updates and the device stops by itself
constexpr std::chrono::milliseconds kCommandLapse{100};
// behind by more than this (a loaded machine): catch up at once instead of bursting
constexpr std::chrono::milliseconds kMaxLag{50};

double unitDraw(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double secondsBetween(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double>(to - from).count();
}

// Crank samples through the injected faults, in this order: drop, reorder (held back and
// sent after the next), delay, duplicate. Simulation thread only.
class FaultyCrankLink {
 public:
  explicit FaultyCrankLink(const CrankFaults& faults) : faults_(faults), rng_(faults.seed) {}

  void push(const msg::CrankState& sample, Clock::time_point now) {
    if (faults_.drop_p > 0.0 && unitDraw(rng_) < faults_.drop_p) return;
    if (held_) {
      enqueue(sample, now);
      enqueue(*held_, now);
      held_.reset();
      return;
    }
    if (faults_.reorder_p > 0.0 && unitDraw(rng_) < faults_.reorder_p) {
      held_ = sample;
      return;
    }
    enqueue(sample, now);
  }

  template <typename Send>
  void release(Clock::time_point now, Send&& send) {
    while (!queue_.empty() && queue_.front().due <= now) {
      send(queue_.front().sample);
      queue_.pop_front();
    }
  }

 private:
  struct Due {
    msg::CrankState sample;
    Clock::time_point due;
  };
  void enqueue(const msg::CrankState& sample, Clock::time_point now) {
    const auto due = now + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double, std::milli>(faults_.delay_ms));
    queue_.push_back({sample, due});
    if (faults_.duplicate_p > 0.0 && unitDraw(rng_) < faults_.duplicate_p) {
      queue_.push_back({sample, due});
    }
  }

  CrankFaults faults_;
  std::mt19937_64 rng_;
  std::optional<msg::CrankState> held_;
  std::deque<Due> queue_;
};

}  // namespace

// Members in destruction order reversed: the watchdog (its thread) first, then the
// endpoint (it deletes its readers before their listeners), then the bus, then the cyclist
// the endpoint's e-stop hook stops.
struct BikeSim::Impl {
  BikeSimOptions options;
  std::unique_ptr<devices::VirtualCyclist> cyclist;
  std::unique_ptr<devices::DdsBus> bus;
  std::unique_ptr<devices::DeviceEndpoint> endpoint;
  dds::DataWriter* crank_writer = nullptr;
  std::unique_ptr<devices::CommandLapseWatchdog> watchdog;

  // simulation thread only
  std::string stop_reason;  // latched until a start: "emergency stop", ...
  std::uint64_t applied_command = 0;

  void latch(const std::string& reason) {
    cyclist->device().stopAll();
    if (stop_reason.empty()) stop_reason = reason;
  }
  void handle(const msg::SessionControl& control, Clock::time_point now,
              Clock::time_point* session_origin);
  devices::DeviceStatusReport report() const;
};

void BikeSim::Impl::handle(const msg::SessionControl& control, Clock::time_point now,
                           Clock::time_point* session_origin) {
  switch (control.kind()) {
    case msg::SESSION_START:  // the one way out of a latched stop
      stop_reason.clear();
      watchdog->rearm();
      break;
    case msg::SESSION_STOP:
      cyclist->device().stopAll();
      break;
    case msg::SESSION_EMERGENCY_STOP:
      latch("emergency stop");
      break;
    case msg::SESSION_PREPARE:
      cyclist->device().stopAll();
      if (std::isfinite(control.start_crank_deg()))
        cyclist->startSession(control.start_crank_deg());
      *session_origin = now;
      break;
    case msg::SESSION_REST:
      cyclist->device().stopAll();
      if (std::isfinite(control.rest_s()) && control.rest_s() > 0.0)
        cyclist->rest(control.rest_s());
      break;
    default:
      return;  // unknown kind: not acknowledged
  }
  endpoint->acknowledgeControl(control.control_number());
}

devices::DeviceStatusReport BikeSim::Impl::report() const {
  devices::DeviceStatusReport r;
  r.applied = cyclist->appliedCommand();
  const std::string device_fault = cyclist->device().deviceFault();
  r.stop_reason = !stop_reason.empty() ? stop_reason : device_fault;
  r.electrode_fault = !device_fault.empty();
  r.connection_fault = false;
  r.acknowledged_command = applied_command;
  return r;
}

BikeSim::BikeSim(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
BikeSim::~BikeSim() = default;

Result<std::unique_ptr<BikeSim>> BikeSim::create(const BikeSimOptions& options, const Setup& setup,
                                                 const devices::RiderTruth& truth) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  auto cyclist = devices::VirtualCyclist::create(setup, truth);
  if (!cyclist) return Error{cyclist.error()};
  impl->cyclist = std::move(cyclist).value();
  auto bus = devices::DdsBus::create(options.dds);
  if (!bus) return Error{bus.error()};
  impl->bus = std::move(bus).value();
  devices::StimulatorDevice& device = impl->cyclist->device();
  auto endpoint =
      devices::DeviceEndpoint::create(*impl->bus, "bike-sim",
                                      {.on_command = {},
                                       // an atomic request; the physics honours it at its next step
                                       .on_emergency_stop = [&device] { device.stopAll(); }});
  if (!endpoint) return Error{endpoint.error()};
  impl->endpoint = std::move(endpoint).value();
  impl->crank_writer = impl->bus->createWriter(devices::BusTopic::crank_state);
  if (!impl->crank_writer) return Error{"DDS: cannot create the bike's crank writer"};
  impl->watchdog =
      std::make_unique<devices::CommandLapseWatchdog>(impl->cyclist->device(), kCommandLapse);
  return std::unique_ptr<BikeSim>(new BikeSim(std::move(impl)));
}

void BikeSim::run(const std::atomic<bool>& quit) {
  Impl& s = *impl_;
  devices::VirtualCyclist& cyclist = *s.cyclist;
  FaultyCrankLink link(s.options.faults);
  const auto start = Clock::now();
  Clock::time_point session_origin = start;
  Clock::time_point next = start;
  std::uint64_t crank_sequence = 0;
  // the rider's time of the last sample taken: a loop turn that simulated no new physics
  // step (two turns within one step, after a late wake-up) has no new sample to publish,
  // and a repeated one under a new sequence number would look like a held crank
  double taken_time_s = -std::numeric_limits<double>::infinity();
  double t = 0.0;

  while (!quit.load(std::memory_order_acquire)) {
    next += devices::kCrankPeriod;
    std::this_thread::sleep_until(next);
    const auto now = Clock::now();
    if (now - next > kMaxLag) next = now;
    if (s.options.duration_s && secondsBetween(start, now) >= *s.options.duration_s) break;
    bool changed = false;

    // session control, in order, then the latches, then the newest command
    for (const msg::SessionControl& control : s.endpoint->takeControls()) {
      s.handle(control, now, &session_origin);
      // a prepare restarts the rider's time at 0: its samples are new again
      if (control.kind() == msg::SESSION_PREPARE) {
        taken_time_s = -std::numeric_limits<double>::infinity();
      }
      changed = true;
    }
    const std::string before = s.stop_reason;
    if (s.watchdog->tripped()) s.latch("controller commands lapsed");
    if (s.endpoint->controllerLost() && devices::stimulates(cyclist.appliedCommand())) {
      s.latch("controller lost");
    }
    changed = changed || s.stop_reason != before;
    if (const auto command = s.endpoint->newestCommand();
        command && command->sample.sequence_number() != s.applied_command) {
      s.applied_command = command->sample.sequence_number();
      const session::StimulationCommand pulses = devices::fromMessage(command->sample);
      if (s.stop_reason.empty()) {
        s.watchdog->commandArrived(devices::stimulates(pulses));
        if (!cyclist.device().apply(pulses)) cyclist.device().stopAll();
      } else {
        cyclist.device().stopAll();
      }
      changed = true;
    }

    // the rider up to now, then the crank sample through the faults
    const auto before_applied = cyclist.appliedCommand();
    t = secondsBetween(session_origin, now);
    cyclist.waitUntil(t);
    // a trip during the step is reported with the stop it caused
    if (s.watchdog->tripped()) s.latch("controller commands lapsed");
    changed = changed || !(cyclist.appliedCommand() == before_applied) || s.stop_reason != before;
    const auto& faults = s.options.faults;
    if (s.crank_writer && faults.disconnect_at_s && t >= *faults.disconnect_at_s) {
      s.bus->deleteWriter(s.crank_writer);  // the sensor unplugged: readers lose the writer
      s.crank_writer = nullptr;
    }
    const bool frozen = faults.freeze_at_s && t >= *faults.freeze_at_s;
    if (const auto reading = cyclist.latest();
        reading && s.crank_writer && !frozen && reading->time_s != taken_time_s) {
      taken_time_s = reading->time_s;
      msg::CrankState state;
      state.time_s(reading->time_s);
      state.crank_angle_deg(reading->crank_angle_deg);
      state.cadence_rpm(reading->cadence_rpm);
      state.sequence_number(++crank_sequence);
      link.push(state, now);
    }
    link.release(now, [&](msg::CrankState& state) {
      if (s.crank_writer) s.crank_writer->write(&state);
    });

    s.endpoint->publishDue(now, changed, [&s] { return s.report(); });
  }
  // leaving the bus: stimulation off first, and said so
  cyclist.device().stopAll();
  cyclist.waitUntil(t + 2.0 * cyclist.physicsStep_s());
  s.endpoint->publishStatus(s.report());
}

}  // namespace fes::bike_sim
