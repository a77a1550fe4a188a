#include "headless_rig.h"

#include <cstdio>

#include "dds/dds_rig.h"
#include "virtual_rig/virtual_rig.h"

namespace fes::app {

Result<std::unique_ptr<HeadlessRig>> HeadlessRig::virtualCyclist(
    const Setup& setup, const std::string& cyclist, const session::StimulationSettings& settings,
    const devices::SafetyLimits& limits) {
  auto rig = devices::VirtualRig::create(setup, cyclist, settings, limits);
  if (!rig) return Error{"--cyclist: " + rig.error()};
  devices::SafetyLayer& layer = rig.value()->safety();
  return std::unique_ptr<HeadlessRig>(new HeadlessRig(std::move(rig).value(), layer));
}

Result<std::unique_ptr<HeadlessRig>> HeadlessRig::dds(const devices::DdsOptions& options,
                                                      const devices::SafetyLimits& limits) {
  auto rig = devices::DdsRig::create(options, limits, std::chrono::milliseconds{10000});
  if (!rig) return Error{rig.error()};
  devices::SafetyLayer& layer = rig.value()->safety();
  devices::DdsRig* dds = rig.value().get();
  return std::unique_ptr<HeadlessRig>(new HeadlessRig(std::move(rig).value(), layer, dds));
}

std::optional<HeadlessRig::StopTiming> HeadlessRig::stopTiming() const {
  const auto off = layer_->latchedAt();
  if (!off || dds_ == nullptr) return std::nullopt;
  const devices::WallSessionClock& clock = dds_->clock();
  const double off_s = clock.secondsAt(*off);
  StopTiming t;
  const session::StopCause fault = layer_->fault();
  if (fault == session::StopCause::device_fault || fault == session::StopCause::lost_device) {
    if (const auto age = dds_->stimulator().statusAge()) {
      const double status_s = clock.secondsAt(std::chrono::steady_clock::now() - *age);
      t.onset_to_off_ms = (off_s - status_s) * 1e3;
      t.onset = "the stimulator's last status";
      return t;
    }
  }
  const auto fresh = dds_->sensor().stats().last_fresh_arrival;
  const double fresh_s = fresh ? clock.secondsAt(*fresh) : 0.0;
  if (fresh_s > 0.0) {
    t.onset_to_off_ms = (off_s - fresh_s) * 1e3;
    t.onset = "the last crank sample that arrived fresh";
  } else {
    t.onset_to_off_ms = off_s * 1e3;
    t.onset = "the session's start (no fresh crank sample in it)";
  }
  return t;
}

std::string HeadlessRig::busState() const {
  if (dds_ == nullptr) return {};
  const devices::DdsCrankSensor::Stats s = dds_->sensor().stats();
  char text[256];
  std::snprintf(
      text, sizeof text,
      "crank samples received %llu, late (> 50 ms old) %llu, of an earlier session "
      "%llu, duplicate / reordered %llu; crank writers alive %d; stimulator: %s",
      static_cast<unsigned long long>(s.received), static_cast<unsigned long long>(s.late),
      static_cast<unsigned long long>(s.earlier_session),
      static_cast<unsigned long long>(s.discarded), s.alive_writers,
      dds_->stimulator().deviceFault().empty() ? "responding"
                                               : dds_->stimulator().deviceFault().c_str());
  return text;
}

}  // namespace fes::app
