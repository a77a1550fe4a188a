#include "emg_command.h"

#include <QCommandLineParser>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_input.h"
#include "core/file_io.h"
#include "emg/emg_pattern.h"
#include "emg/emg_recording.h"
#include "exit_codes.h"

namespace fes::app {
namespace {

int invalid(const std::string& message) { return reportInvalidInput("emg", message); }

// NaN / infinite spreads (a degenerate set of angles) are written as null
nlohmann::ordered_json number(double value) {
  return std::isfinite(value) ? nlohmann::ordered_json(value) : nlohmann::ordered_json(nullptr);
}

nlohmann::ordered_json summaryJson(const emg::EmgRecording& recording,
                                   const emg::EmgPatternResult& result,
                                   const emg::EmgPatternOptions& options,
                                   const std::string& pattern_path) {
  nlohmann::ordered_json j;
  j["format"] = "fescycle.emg-summary/1";
  j["recording"] = recording.source;
  j["pattern_file"] = pattern_path;
  j["sample_rate_hz"] = recording.sample_rate_hz;
  j["revolutions"] = result.revolutions;
  j["mean_cadence_rpm"] = result.mean_cadence_rpm;
  j["method"] = {{"filter_order", options.envelope.filter_order},
                 {"band_low_hz", options.envelope.low_hz},
                 {"band_high_hz", options.envelope.high_hz},
                 {"rms_window_s", static_cast<double>(emg::rmsWindowSamples(
                                      options.envelope, recording.sample_rate_hz)) /
                                      recording.sample_rate_hz},
                 {"detection_fraction", options.detection_fraction},
                 {"edge_fraction", options.edge_fraction}};
  j["muscles"] = nlohmann::ordered_json::array();
  for (std::size_t g = 0; g < result.groups.size(); ++g) {
    const emg::GroupActivity& group = result.groups[g];
    const StimulationWindow& window = result.pattern.muscles[g];
    j["muscles"].push_back({{"name", toString(group.muscle)},
                            {"on_deg", window.on_deg},
                            {"off_deg", window.off_deg},
                            {"on_sd_deg", number(group.on.sd_deg)},
                            {"off_sd_deg", number(group.off.sd_deg)},
                            {"revolutions", group.revolutions},
                            {"channels", group.channels}});
  }
  j["channels"] = nlohmann::ordered_json::array();
  for (const emg::ChannelActivity& c : result.channels) {
    nlohmann::ordered_json channel{{"name", c.channel},
                                   {"muscle", toString(c.muscle)},
                                   {"side", emg::toString(c.side)},
                                   {"used", c.used}};
    if (c.used) {
      channel["on_deg"] = c.on.mean_deg;  // right-leg convention (left channels -180 deg)
      channel["off_deg"] = c.off.mean_deg;
      channel["on_sd_deg"] = number(c.on.sd_deg);
      channel["off_sd_deg"] = number(c.off.sd_deg);
      channel["revolutions"] = c.on_deg.size();
      channel["edge_level"] = c.edge_level;
    } else {
      channel["reason"] = c.reason;
    }
    channel["peak_rms"] = c.peak_rms;
    channel["rest_level"] = c.rest_level;
    channel["detection_level"] = c.detection_level;
    j["channels"].push_back(channel);
  }
  return j;
}

void printSummary(const emg::EmgRecording& recording, const emg::EmgPatternResult& result,
                  const std::string& pattern_path) {
  std::printf("%s: %.1f crank revolutions at %.1f RPM mean, %.1f Hz\n", recording.source.c_str(),
              result.revolutions, result.mean_cadence_rpm, recording.sample_rate_hz);
  for (std::size_t g = 0; g < result.groups.size(); ++g) {
    const emg::GroupActivity& group = result.groups[g];
    const StimulationWindow& w = result.pattern.muscles[g];
    std::string channels;
    for (const std::string& name : group.channels)
      channels += (channels.empty() ? "" : ", ") + name;
    std::printf(
        "  %-16s ON %5.1f deg  OFF %5.1f deg  (sd %.1f / %.1f deg over %d revolutions; %s)\n",
        toString(group.muscle), w.on_deg, w.off_deg, group.on.sd_deg, group.off.sd_deg,
        group.revolutions, channels.c_str());
  }
  for (const emg::ChannelActivity& c : result.channels) {
    if (!c.used) std::printf("  %s not used: %s\n", c.channel.c_str(), c.reason.c_str());
  }
  std::printf("wrote %s (right leg; left = +180 deg)\n", pattern_path.c_str());
}

}  // namespace

int runEmgCommand(const QStringList& arguments) {
  QCommandLineParser parser;
  parser.setApplicationDescription(
      "Make the EMG-based pattern from a voluntary-cycling recording (crank angle + EMG at "
      "500 Hz; format in engine/emg/README.md).");
  parser.addHelpOption();
  parser.addPositionalArgument("emg", "the command");
  const QCommandLineOption recording_opt(
      "recording", "CSV: time_s,crank_angle_deg,<group>_<side>... at 500 Hz.", "FILE.csv");
  const QCommandLineOption out_opt(
      "out", "Pattern file to write (fescycle.pattern/1; default ./pattern.json).", "FILE",
      "pattern.json");
  const QCommandLineOption name_opt("name", "The pattern's name.", "NAME", "emg-based");
  const QCommandLineOption json_opt("json", "Print the summary as JSON.");
  parser.addOptions({recording_opt, out_opt, name_opt, json_opt});
  if (!parser.parse(arguments)) return invalid(parser.errorText().toStdString());
  if (parser.isSet("help")) {
    std::cout << parser.helpText().toStdString();
    return kExitOk;
  }
  if (!parser.isSet(recording_opt)) return invalid("--recording FILE.csv is required");
  if (parser.positionalArguments().size() > 1) {
    return invalid("unexpected argument '" + parser.positionalArguments().at(1).toStdString() +
                   "'");
  }
  emg::EmgPatternOptions options;
  options.name = parser.value(name_opt).trimmed().toStdString();
  if (options.name.empty()) return invalid("--name must not be empty");
  const std::string out_path = parser.value(out_opt).toStdString();
  if (out_path.empty()) return invalid("--out must name a file");

  // everything is checked before anything is written
  const auto recording = emg::loadEmgRecording(parser.value(recording_opt).toStdString());
  if (!recording) return invalid(recording.error());
  const auto result = emg::emgPattern(recording.value(), options);
  if (!result) return invalid(result.error());
  const std::string error = writeTextFileAtomically(out_path, toJson(result->pattern));
  if (!error.empty()) {
    std::cerr << "fescycle emg: " << error << "\n";
    return kExitFailure;
  }
  if (parser.isSet(json_opt)) {
    std::cout << summaryJson(recording.value(), result.value(), options, out_path).dump(2) << "\n";
  } else {
    printSummary(recording.value(), result.value(), out_path);
  }
  return kExitOk;
}

}  // namespace fes::app
