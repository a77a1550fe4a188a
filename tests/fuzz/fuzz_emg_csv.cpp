// Fuzz target: the EMG recording parser (engine/emg/emg_recording.h parseEmgRecording,
// what loadEmgRecording runs on a file's text), then what `fescycle emg` does with an
// accepted recording (emgPattern). An accepted recording must hold what the parser
// promises (finite numbers, angles in [0, 360), equal column lengths, forward pedalling,
// at least kMinCompleteRevolutions); formatEmgCsv of it must parse again to the same
// shape; a pattern made from it must validate.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "emg/emg_pattern.h"
#include "emg/emg_recording.h"
#include "fuzz_check.h"

namespace {

void checkRecording(const fes::emg::EmgRecording& r, const char* which) {
  using fes::fuzz::check;
  const std::size_t n = r.time_s.size();
  check(n >= 2 && r.crank_angle_deg.size() == n && r.crank_unwrapped_deg.size() == n,
        "an accepted recording's columns have one length", [&] { return std::string(which); });
  check(!r.channels.empty(), "an accepted recording has a channel",
        [&] { return std::string(which); });
  for (const auto& c : r.channels) {
    check(c.samples.size() == n, "every channel has one sample per row",
          [&] { return std::string(which); });
    for (const double v : c.samples)
      check(std::isfinite(v), "EMG samples are finite", [&] { return std::string(which); });
  }
  for (std::size_t i = 0; i < n; ++i) {
    check(std::isfinite(r.time_s[i]), "times are finite", [&] { return std::string(which); });
    check(r.crank_angle_deg[i] >= 0.0 && r.crank_angle_deg[i] < 360.0,
          "crank angles lie in [0, 360)", [&] { return std::string(which); });
    if (i > 0)
      check(r.time_s[i] > r.time_s[i - 1], "time increases", [&] { return std::string(which); });
  }
  check(r.completeRevolutions() >= fes::emg::kMinCompleteRevolutions,
        "an accepted recording has the minimum revolutions", [&] { return std::string(which); });
  check(std::isfinite(r.sample_rate_hz) && std::fabs(r.sample_rate_hz / 500.0 - 1.0) < 0.01,
        "the measured rate is 500 Hz",
        [&] { return std::string(std::to_string(r.sample_rate_hz)); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto parsed = fes::emg::parseEmgRecording(text, "fuzz.csv");
  if (!parsed) {
    fes::fuzz::check(!parsed.error().empty(), "a refused recording has a message");
    return 0;
  }
  const fes::emg::EmgRecording& recording = parsed.value();
  checkRecording(recording, "parsed");

  const std::string csv = fes::emg::formatEmgCsv(recording);
  const auto again = fes::emg::parseEmgRecording(csv, "fuzz-again.csv");
  fes::fuzz::check(again.ok(), "formatEmgCsv of an accepted recording parses",
                   [&] { return std::string(again.ok() ? "" : again.error()); });
  checkRecording(again.value(), "formatted");
  fes::fuzz::check(again->time_s.size() == recording.time_s.size() &&
                       again->channels.size() == recording.channels.size(),
                   "formatEmgCsv keeps every row and channel");

  const auto pattern = fes::emg::emgPattern(recording);
  if (pattern) {
    const std::string problem = fes::validatePattern(pattern->pattern, "fuzz.csv");
    fes::fuzz::check(problem.empty(), "an EMG-based pattern validates",
                     [&] { return std::string(problem); });
  }
  return 0;
}
