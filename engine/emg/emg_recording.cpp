// The strict CSV reader and writer of EMG recordings. Checks run in the order a user fixes
// them: header, then each row (field count, numbers, finite, ranges, increasing time),
// then the whole file (sampling rate, uniform steps, forward pedalling, revolutions).
#include "emg/emg_recording.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <system_error>

#include "core/file_io.h"
#include "core/json_input.h"

namespace fes::emg {
namespace {

using json_input::formatNumber;

constexpr double kRateTolerance = 0.005;     // measured rate within +-0.5 % of 500 Hz
constexpr double kStepTolerance = 0.5;       // each step within +-50 % of the 2 ms period
constexpr double kMaxBackwardStepDeg = 2.0;  // encoder noise may step back this much
constexpr double kMaxForwardStepDeg = 30.0;  // 30 deg in 2 ms = 2500 RPM: a glitch
constexpr std::array<const char*, 2> kSideNames{"right", "left"};

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> splitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(trimmed(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

std::string quotedField(std::string_view field) {
  constexpr std::size_t kShown = 40;
  std::string text(field.substr(0, kShown));
  if (field.size() > kShown) text += "...";
  return "\"" + text + "\"";
}

std::string allowedChannelNames() {
  return "<group>_<side> with group quadriceps, hamstrings or gluteus_maximus and side right "
         "or left";
}

std::vector<std::string> allChannelNames() {
  std::vector<std::string> names;
  for (int g = 0; g < kMuscleGroupCount; ++g) {
    for (const char* side : kSideNames) {
      names.push_back(std::string(toString(static_cast<MuscleGroup>(g))) + "_" + side);
    }
  }
  return names;
}

// A finite decimal number filling the whole field.
enum class NumberStatus { ok, not_a_number, not_finite };
NumberStatus parseNumber(std::string_view field, double* out) {
  if (field.empty()) return NumberStatus::not_a_number;
  const char* first = field.data();
  const char* last = first + field.size();
  const auto [ptr, ec] = std::from_chars(first, last, *out);
  if (ec == std::errc::result_out_of_range && ptr == last) return NumberStatus::not_finite;
  if (ec != std::errc() || ptr != last) return NumberStatus::not_a_number;
  return std::isfinite(*out) ? NumberStatus::ok : NumberStatus::not_finite;
}

std::string lineRange(std::size_t first_line, std::size_t last_line) {
  return "lines " + std::to_string(first_line) + "-" + std::to_string(last_line);
}

std::string fixed(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

}  // namespace

const char* toString(Side side) { return kSideNames[side == Side::right ? 0 : 1]; }

std::string EmgChannel::name() const {
  return std::string(fes::toString(muscle)) + "_" + emg::toString(side);
}

std::optional<std::pair<MuscleGroup, Side>> parseChannelName(const std::string& name) {
  for (const Side side : {Side::right, Side::left}) {
    const std::string suffix = std::string("_") + toString(side);
    if (name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      const auto group = muscleGroupFromString(name.substr(0, name.size() - suffix.size()));
      if (group) return std::pair{*group, side};
    }
  }
  return std::nullopt;
}

double EmgRecording::completeRevolutions() const {
  if (crank_unwrapped_deg.size() < 2) return 0.0;
  return (crank_unwrapped_deg.back() - crank_unwrapped_deg.front()) / 360.0;
}

double EmgRecording::meanCadenceRpm() const {
  if (time_s.size() < 2) return 0.0;
  return completeRevolutions() / (time_s.back() - time_s.front()) * 60.0;
}

Result<EmgRecording> parseEmgRecording(std::string_view csv_text, const std::string& source) {
  const auto fail = [&source](const std::string& message) {
    return Error{source + ": " + message};
  };
  if (csv_text.substr(0, 3) == "\xEF\xBB\xBF") csv_text.remove_prefix(3);  // UTF-8 BOM
  if (const std::size_t line = firstNonUtf8Line(csv_text); line != 0) {
    return fail("line " + std::to_string(line) +
                " is not UTF-8 text; a recording is UTF-8 CSV with the header "
                "time_s,crank_angle_deg,<channel>...");
  }

  // lines without their "\n" / "\r\n"; trailing empty lines are dropped
  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start < csv_text.size();) {
    std::size_t end = csv_text.find('\n', start);
    if (end == std::string_view::npos) end = csv_text.size();
    std::string_view line = csv_text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    start = end + 1;
  }
  while (!lines.empty() && trimmed(lines.back()).empty()) lines.pop_back();
  const std::string header_help =
      "expected the header time_s,crank_angle_deg,<channel>... (" + allowedChannelNames() + ")";
  if (lines.empty()) return fail("the file is empty; " + header_help);

  // ---- header
  const std::vector<std::string_view> header = splitFields(lines[0]);
  const std::array<std::pair<const char*, const char*>, 2> fixed_columns{
      std::pair{"time_s", "the sample time in s"},
      std::pair{"crank_angle_deg", "the right crank angle in deg, [0, 360)"}};
  for (std::size_t c = 0; c < fixed_columns.size(); ++c) {
    const auto& [name, meaning] = fixed_columns[c];
    if (c >= header.size() || header[c] != name) {
      return fail("line 1, column " + std::to_string(c + 1) + ": expected \"" + name + "\" (" +
                  meaning + "), got " + (c < header.size() ? quotedField(header[c]) : "nothing") +
                  "; " + header_help);
    }
  }
  if (header.size() < 3) {
    return fail(
        "line 1: no EMG channel after time_s,crank_angle_deg; add at least one column "
        "named " +
        allowedChannelNames());
  }
  EmgRecording recording;
  recording.source = source;
  const std::vector<std::string> channel_names = allChannelNames();
  for (std::size_t c = 2; c < header.size(); ++c) {
    const std::string name(header[c]);
    const auto parsed = parseChannelName(name);
    if (!parsed) {
      return fail("line 1, column " + std::to_string(c + 1) + ": " + quotedField(name) +
                  " is not an EMG channel name; " +
                  json_input::suggestion(name, channel_names, "") +
                  "allowed: " + allowedChannelNames());
    }
    for (std::size_t k = 2; k < c; ++k) {
      if (header[k] == header[c]) {
        return fail("line 1, column " + std::to_string(c + 1) + ": " + quotedField(name) +
                    " repeats column " + std::to_string(k + 1) +
                    "; each channel may appear at most once");
      }
    }
    EmgChannel channel;
    channel.muscle = parsed->first;
    channel.side = parsed->second;
    recording.channels.push_back(channel);
  }

  // ---- rows
  const std::size_t columns = header.size();
  const auto at = [&](std::size_t line_index, std::size_t column) {
    return "line " + std::to_string(line_index + 1) + ", column " + std::to_string(column + 1) +
           " (" + std::string(header[column]) + "): ";
  };
  const std::size_t rows = lines.size() - 1;
  recording.time_s.reserve(rows);
  recording.crank_angle_deg.reserve(rows);
  for (EmgChannel& channel : recording.channels) channel.samples.reserve(rows);
  for (std::size_t l = 1; l < lines.size(); ++l) {
    if (trimmed(lines[l]).empty()) {
      return fail("line " + std::to_string(l + 1) + " is empty; every row needs " +
                  std::to_string(columns) + " fields");
    }
    const std::vector<std::string_view> fields = splitFields(lines[l]);
    if (fields.size() != columns) {
      return fail("line " + std::to_string(l + 1) + " has " + std::to_string(fields.size()) +
                  " fields, the header has " + std::to_string(columns));
    }
    for (std::size_t c = 0; c < columns; ++c) {
      double value = 0.0;
      switch (parseNumber(fields[c], &value)) {
        case NumberStatus::not_a_number:
          return fail(at(l, c) + quotedField(fields[c]) + " is not a number");
        case NumberStatus::not_finite:
          return fail(at(l, c) + quotedField(fields[c]) + " is not a finite number");
        case NumberStatus::ok:
          break;
      }
      if (c == 0) {
        if (!recording.time_s.empty() && !(value > recording.time_s.back())) {
          return fail(at(l, c) + formatNumber(value) + " s is not after the previous row's " +
                      formatNumber(recording.time_s.back()) + " s; time_s must increase");
        }
        recording.time_s.push_back(value);
      } else if (c == 1) {
        if (!(value >= 0.0 && value < 360.0)) {
          return fail(at(l, c) + formatNumber(value) +
                      " is outside the allowed range [0, 360) deg");
        }
        recording.crank_angle_deg.push_back(value);
      } else {
        recording.channels[c - 2].samples.push_back(value);
      }
    }
  }
  const std::size_t n = recording.time_s.size();
  if (n < 2) {
    return fail("only " + std::to_string(n) + " data row(s); a recording needs at least " +
                std::to_string(kMinCompleteRevolutions) + " complete crank revolutions at " +
                formatNumber(kEmgSampleRateHz) + " Hz");
  }
  const std::size_t first_line = 2, last_line = n + 1;

  // ---- sampling: the overall rate first (says what the file has), then every step
  const double duration = recording.time_s.back() - recording.time_s.front();
  const double rate = static_cast<double>(n - 1) / duration;
  if (std::abs(rate - kEmgSampleRateHz) > kRateTolerance * kEmgSampleRateHz) {
    return fail("column 1 (time_s): the measured sampling rate is " + fixed(rate, 2) + " Hz (" +
                std::to_string(n) + " rows over " + formatNumber(duration) + " s, " +
                lineRange(first_line, last_line) + "); EMG must be sampled at " +
                formatNumber(kEmgSampleRateHz) + " Hz (allowed " +
                fixed(kEmgSampleRateHz * (1.0 - kRateTolerance), 1) + " to " +
                fixed(kEmgSampleRateHz * (1.0 + kRateTolerance), 1) + " Hz)");
  }
  recording.sample_rate_hz = rate;
  const double period = 1.0 / kEmgSampleRateHz;
  for (std::size_t i = 1; i < n; ++i) {
    const double step = recording.time_s[i] - recording.time_s[i - 1];
    if (std::abs(step - period) > kStepTolerance * period) {
      return fail(at(i + 1, 0) + "step of " + fixed(step * 1e3, 3) + " ms from " +
                  formatNumber(recording.time_s[i - 1]) + " s; uniform " +
                  formatNumber(kEmgSampleRateHz) + " Hz sampling needs " +
                  formatNumber(period * 1e3) + " ms steps (allowed " +
                  formatNumber(period * (1.0 - kStepTolerance) * 1e3) + " to " +
                  formatNumber(period * (1.0 + kStepTolerance) * 1e3) +
                  " ms; a gap means dropped samples)");
    }
  }

  // ---- crank: forward pedalling, unwrapped across 360 -> 0
  recording.crank_unwrapped_deg.resize(n);
  recording.crank_unwrapped_deg[0] = recording.crank_angle_deg[0];
  for (std::size_t i = 1; i < n; ++i) {
    double step = recording.crank_angle_deg[i] - recording.crank_angle_deg[i - 1];
    if (step < -180.0) step += 360.0;  // wrapped past top dead centre
    if (step > 180.0) step -= 360.0;   // wrapped backwards
    if (step < -kMaxBackwardStepDeg) {
      return fail(at(i + 1, 1) + "the crank turns backwards from " +
                  formatNumber(recording.crank_angle_deg[i - 1]) + " to " +
                  formatNumber(recording.crank_angle_deg[i]) +
                  " deg; the recording must pedal forward (angle increasing, wrapping from 360 "
                  "to 0; at most " +
                  formatNumber(kMaxBackwardStepDeg) + " deg back for sensor noise)");
    }
    if (step > kMaxForwardStepDeg) {
      return fail(at(i + 1, 1) + "the crank jumps by " + fixed(step, 2) +
                  " deg in one sample (from " + formatNumber(recording.crank_angle_deg[i - 1]) +
                  " to " + formatNumber(recording.crank_angle_deg[i]) + " deg); allowed at most " +
                  formatNumber(kMaxForwardStepDeg) + " deg per sample (" +
                  formatNumber(kMaxForwardStepDeg / period / 6.0) + " RPM)");
    }
    recording.crank_unwrapped_deg[i] = recording.crank_unwrapped_deg[i - 1] + step;
  }
  const double revolutions = recording.completeRevolutions();
  if (revolutions < kMinCompleteRevolutions) {
    return fail("column 2 (crank_angle_deg): the crank turns " + fixed(revolutions, 2) +
                " revolutions (" + lineRange(first_line, last_line) + ", " +
                formatNumber(duration) + " s); at least " +
                std::to_string(kMinCompleteRevolutions) +
                " complete revolutions are needed to average the ON intervals");
  }
  return recording;
}

Result<EmgRecording> loadEmgRecording(const std::string& path) {
  Result<std::string> text = readTextFile(path);
  if (!text) return Error{text.error()};
  return parseEmgRecording(text.value(), path);
}

std::string formatEmgCsv(const EmgRecording& recording) {
  std::string csv = "time_s,crank_angle_deg";
  for (const EmgChannel& channel : recording.channels) {
    csv += ',';  // piecewise: GCC 12 reports a false -Wrestrict on "," + string
    csv += channel.name();
  }
  csv += "\n";
  char field[64];
  for (std::size_t i = 0; i < recording.time_s.size(); ++i) {
    std::snprintf(field, sizeof field, "%.4f", recording.time_s[i]);
    csv += field;
    // rounded to the printed 0.01 deg first, so 359.996 is written as 0.00, not 360.00
    double angle = std::round(recording.crank_angle_deg[i] * 100.0) / 100.0;
    if (angle >= 360.0) angle -= 360.0;
    if (angle <= 0.0) angle = 0.0;  // no "-0.00"
    std::snprintf(field, sizeof field, ",%.2f", angle);
    csv += field;
    for (const EmgChannel& channel : recording.channels) {
      std::snprintf(field, sizeof field, ",%.5f", channel.samples[i]);
      csv += field;
    }
    csv += "\n";
  }
  return csv;
}

}  // namespace fes::emg
