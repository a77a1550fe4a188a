#pragma once
// The bike simulator: the virtual cyclist in real time behind the device bus. One
// simulation thread paces the cyclist to the wall clock and publishes its crank state
// every 5 ms (through the fault injection), applies the newest stimulation command,
// honours session control and publishes status (20 Hz and at every change) and heartbeat
// (10 Hz). DDS listeners (devices/dds/device_endpoint.h) only store into slots (an
// emergency stop also stops the device at once: an atomic request the physics honours at
// its next step). A CommandLapseWatchdog on
// its own thread stops stimulation when the controller's commands lapse for 100 ms.
#include <atomic>
#include <memory>

#include "bike_sim_options.h"
#include "core/result.h"
#include "setup/setup.h"
#include "virtual_cyclist/rider_truth.h"

namespace fes::bike_sim {

class BikeSim {
 public:
  static Result<std::unique_ptr<BikeSim>> create(const BikeSimOptions& options, const Setup& setup,
                                                 const devices::RiderTruth& truth);
  ~BikeSim();
  // Runs until `quit` is set or the duration passed; stimulation off on return.
  void run(const std::atomic<bool>& quit);

 private:
  struct Impl;
  explicit BikeSim(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fes::bike_sim
