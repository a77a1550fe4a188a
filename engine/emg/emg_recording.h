#pragma once
// An EMG recording of voluntary cycling: crank angle and surface-EMG channels sampled at
// 500 Hz, read from a strict CSV file (format in README.md beside this file). Every
// rejection names the file, the line, the column and the allowed range.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"
#include "pattern/pattern.h"

namespace fes::emg {

inline constexpr double kEmgSampleRateHz = 500.0;  // the paper's Olimex EKG-EMG shield
inline constexpr int kMinCompleteRevolutions = 3;

enum class Side { right, left };
const char* toString(Side side);

struct EmgChannel {
  MuscleGroup muscle = MuscleGroup::quadriceps;
  Side side = Side::right;
  std::vector<double> samples;             // raw EMG, any consistent unit (the example uses mV)
  [[nodiscard]] std::string name() const;  // "<group>_<side>", the CSV column name
};

// "<group>_<side>" -> the channel's muscle group and side, nullopt for anything else.
std::optional<std::pair<MuscleGroup, Side>> parseChannelName(const std::string& name);

struct EmgRecording {
  std::string source;  // the file it was read from, for messages and descriptions
  double sample_rate_hz = kEmgSampleRateHz;  // measured from time_s
  std::vector<double> time_s;
  std::vector<double> crank_angle_deg;      // right crank, [0, 360), as recorded
  std::vector<double> crank_unwrapped_deg;  // the same, continuous (adds 360 at each wrap)
  std::vector<EmgChannel> channels;

  [[nodiscard]] double completeRevolutions() const;  // (last - first unwrapped angle) / 360
  [[nodiscard]] double meanCadenceRpm() const;
};

// The CSV text of `source` (a file name, used in messages) -> a checked recording: header,
// finite numbers, angles in [0, 360), uniform 500 Hz timestamps, forward pedalling, at
// least kMinCompleteRevolutions.
Result<EmgRecording> parseEmgRecording(std::string_view csv_text, const std::string& source);
Result<EmgRecording> loadEmgRecording(const std::string& path);

// The CSV form of a recording (time 0.1 ms, angle 0.01 deg, EMG 10 nV resolution), e.g.
// for synthetic recordings; parseEmgRecording reads it back.
std::string formatEmgCsv(const EmgRecording& recording);

}  // namespace fes::emg
