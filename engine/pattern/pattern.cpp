// "fescycle.pattern/1" and "/2": crank-angle windows per muscle group, their evaluation for both
// legs, and the file format (see FORMAT.md beside this file). Rejections are one message
// naming source, JSON path, value and allowed range, as for setups.
#include "pattern/pattern.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <set>
#include <string_view>
#include <tuple>
#include <vector>

#include "core/file_io.h"
#include "core/json_input.h"

namespace fes {

namespace {

using nlohmann::json;

constexpr std::array<const char*, kMuscleGroupCount> kGroupNames{"quadriceps", "hamstrings",
                                                                 "gluteus_maximus"};

using json_input::describeJson;
using json_input::formatNumber;
using json_input::joined;
using json_input::ParseOutcome;
using json_input::parseStrict;
using json_input::suggestion;
using json_input::unknownFields;

std::string musclePath(std::size_t index, const char* list = "muscles") {
  return std::string(list) + "[" + std::to_string(index) + "]";
}

}  // namespace

// ---- muscle groups

const char* toString(MuscleGroup group) {
  const int index = static_cast<int>(group);
  return index >= 0 && index < kMuscleGroupCount ? kGroupNames[static_cast<std::size_t>(index)]
                                                 : "unknown";
}

std::optional<MuscleGroup> muscleGroupFromString(const std::string& name) {
  for (int i = 0; i < kMuscleGroupCount; ++i) {
    if (name == kGroupNames[static_cast<std::size_t>(i)]) return static_cast<MuscleGroup>(i);
  }
  return std::nullopt;
}

// ---- windows

double wrapDegrees(double angle_deg) {
  double wrapped = std::fmod(angle_deg, 360.0);
  if (wrapped < 0.0) wrapped += 360.0;
  // a tiny negative input rounds to exactly 360 above; keep the half-open interval
  if (wrapped >= 360.0) wrapped = 0.0;
  return wrapped;
}

bool insideWindow(double on_deg, double off_deg, double angle_deg) {
  const double on = wrapDegrees(on_deg);
  const double off = wrapDegrees(off_deg);
  const double angle = wrapDegrees(angle_deg);
  if (on < off) return on <= angle && angle < off;
  if (on > off) return angle >= on || angle < off;  // wraps past 0°
  return false;                                     // on == off: empty by definition
}

const char* toString(Leg leg) { return leg == Leg::left ? "left" : "right"; }

double windowIntensity(const StimulationWindow& w, double angle_deg) {
  if (!insideWindow(w.on_deg, w.off_deg, angle_deg)) return 0.0;
  if (!(w.ramp_deg > 0.0)) return w.intensity;  // square: bit-identical to before ramps
  const double width = wrapDegrees(w.off_deg - w.on_deg);
  const double from_on = wrapDegrees(wrapDegrees(angle_deg) - w.on_deg);
  const double ramp = std::min(w.ramp_deg, 0.5 * width);
  const double rise = std::min({1.0, from_on / ramp, (width - from_on) / ramp});
  return w.intensity * std::max(0.0, rise);
}

namespace {

const StimulationWindow* findWindow(const std::vector<StimulationWindow>& list, MuscleGroup group) {
  const auto found = std::find_if(
      list.begin(), list.end(), [group](const StimulationWindow& w) { return w.muscle == group; });
  return found == list.end() ? nullptr : &*found;
}

double toDegrees(double angle_rad) { return angle_rad * 180.0 / std::numbers::pi; }

}  // namespace

const StimulationWindow* Pattern::window(MuscleGroup group) const {
  return findWindow(muscles, group);
}

const StimulationWindow* Pattern::window(Leg leg, MuscleGroup group) const {
  return findWindow(windows(leg), group);
}

const std::vector<StimulationWindow>& Pattern::windows(Leg leg) const {
  return leg == Leg::left && !linked() ? left_muscles : muscles;
}

bool Pattern::needsVersion2() const {
  if (!linked()) return true;
  return std::any_of(muscles.begin(), muscles.end(),
                     [](const StimulationWindow& w) { return w.ramp_deg != 0.0; });
}

double Pattern::rightIntensity(MuscleGroup group, double crank_rad) const {
  const StimulationWindow* w = window(group);
  return w == nullptr ? 0.0 : windowIntensity(*w, toDegrees(crank_rad));
}

double Pattern::leftIntensity(MuscleGroup group, double crank_rad) const {
  // +180° added in degrees, so that the left window edges are exactly on + 180, off + 180
  const StimulationWindow* w = window(Leg::left, group);
  return w == nullptr ? 0.0 : windowIntensity(*w, wrapDegrees(toDegrees(crank_rad)) + 180.0);
}

double Pattern::intensity(Leg leg, MuscleGroup group, double crank_rad) const {
  return leg == Leg::left ? leftIntensity(group, crank_rad) : rightIntensity(group, crank_rad);
}

// ---- validation

namespace {

std::string validateWindows(const std::vector<StimulationWindow>& windows, const char* list) {
  std::array<int, kMuscleGroupCount> first_index{-1, -1, -1};
  for (std::size_t i = 0; i < windows.size(); ++i) {
    const StimulationWindow& w = windows[i];
    const std::string path = musclePath(i, list);
    const int group = static_cast<int>(w.muscle);
    if (group < 0 || group >= kMuscleGroupCount) {
      return path + ".name is not a muscle group (" + std::to_string(group) + ")";
    }
    int& first = first_index[static_cast<std::size_t>(group)];
    if (first >= 0) {
      return path + ".name = \"" + toString(w.muscle) + "\" repeats " +
             musclePath(static_cast<std::size_t>(first), list) +
             "; a muscle may appear at most once";
    }
    first = static_cast<int>(i);
    for (const auto& [key, value] : {std::pair{"on_deg", w.on_deg}, {"off_deg", w.off_deg}}) {
      if (!(value >= 0.0 && value < 360.0)) {  // also rejects NaN
        return path + "." + key + " = " + formatNumber(value) +
               " is outside the allowed range [0, 360) deg";
      }
    }
    if (!(w.intensity >= 0.0 && w.intensity <= 1.0)) {
      return path + ".intensity = " + formatNumber(w.intensity) +
             " is outside the allowed range [0, 1]";
    }
    if (!(w.ramp_deg >= 0.0 && w.ramp_deg <= kMaxRampDeg)) {
      return path + ".ramp_deg = " + formatNumber(w.ramp_deg) +
             " is outside the allowed range [0, " + formatNumber(kMaxRampDeg) + "] deg";
    }
    if (w.on_deg == w.off_deg) {
      return path + " (" + toString(w.muscle) + "): on_deg = off_deg = " + formatNumber(w.on_deg) +
             " deg is ambiguous (an empty or a full window); give the window a width";
    }
  }
  return {};
}

}  // namespace

std::string validatePattern(const Pattern& pattern, const std::string& source) {
  const auto fail = [&source](const std::string& message) { return source + ": " + message; };
  if (pattern.name.empty()) return fail("name must not be empty");
  if (pattern.muscles.empty()) {
    return fail(
        "muscles must list at least one muscle window (quadriceps, hamstrings, "
        "gluteus_maximus)");
  }
  if (std::string message = validateWindows(pattern.muscles, "muscles"); !message.empty()) {
    return fail(message);
  }
  if (std::string message = validateWindows(pattern.left_muscles, "left_muscles");
      !message.empty()) {
    return fail(message);
  }
  return {};
}

// ---- parsing

namespace {

// One window list ("muscles" or "left_muscles"); `version2` allows ramp_deg. Empty string
// and `out` filled, or the message.
std::string parseWindows(const json& muscles, const char* list, bool version2,
                         std::vector<StimulationWindow>& out) {
  if (!muscles.is_array()) {
    return std::string(list) + " must be an array, got " + describeJson(muscles);
  }
  std::vector<std::string> window_keys{"name", "on_deg", "off_deg", "intensity"};
  if (version2) window_keys.push_back("ramp_deg");
  const std::vector<std::string> group_names(kGroupNames.begin(), kGroupNames.end());
  for (std::size_t i = 0; i < muscles.size(); ++i) {
    const json& entry = muscles[i];
    const std::string path = musclePath(i, list);
    if (!entry.is_object()) return path + " must be an object, got " + describeJson(entry);
    if (std::string message = unknownFields(entry, path + ".", window_keys); !message.empty()) {
      if (!version2 && entry.contains("ramp_deg")) {
        message += " (ramp_deg needs \"format\": \"" + std::string(kPatternFormatV2) + "\")";
      }
      return message;
    }
    StimulationWindow w;
    if (!entry.contains("name")) {
      return "missing required field \"" + path + ".name\" (" + joined(group_names) + ")";
    }
    if (!entry["name"].is_string()) {
      return path + ".name must be a string, got " + describeJson(entry["name"]);
    }
    const std::string name = entry["name"].get<std::string>();
    const std::optional<MuscleGroup> group = muscleGroupFromString(name);
    if (!group) {
      return path + ".name = \"" + name + "\" is not a stimulated muscle group; " +
             suggestion(name, group_names, "") + "allowed: " + joined(group_names);
    }
    w.muscle = *group;
    for (const auto& [key, target] : {std::pair{"on_deg", &w.on_deg}, {"off_deg", &w.off_deg}}) {
      const std::string field = path + "." + key;
      if (!entry.contains(key)) {
        return "missing required field \"" + field +
               "\" (crank angle in deg, allowed range [0, 360])";
      }
      if (!entry[key].is_number()) {
        return field + " must be a number in [0, 360] deg, got " + describeJson(entry[key]);
      }
      const double value = entry[key].get<double>();
      if (!(value >= 0.0 && value <= 360.0)) {
        return field + " = " + formatNumber(value) + " is outside the allowed range [0, 360] deg";
      }
      *target = value == 360.0 ? 0.0 : value;  // 360° is top dead centre, as 0°
    }
    for (const auto& [key, target, range] : {std::tuple{"intensity", &w.intensity, "[0, 1]"},
                                             std::tuple{"ramp_deg", &w.ramp_deg, "[0, 90] deg"}}) {
      if (!entry.contains(key)) continue;
      if (!entry[key].is_number()) {
        return path + "." + key + " must be a number in " + range + ", got " +
               describeJson(entry[key]);
      }
      *target = entry[key].get<double>();
    }
    out.push_back(w);
  }
  return {};
}

}  // namespace

Result<Pattern> parsePattern(const std::string& json_text, const std::string& source) {
  const auto fail = [&source](const std::string& message) {
    return Error{source + ": " + message};
  };
  ParseOutcome parsed = parseStrict(json_text);
  if (!parsed.error.empty()) {
    return fail(parsed.error + "; a pattern is a \"" + kPatternFormat + "\" or \"" +
                kPatternFormatV2 + "\" JSON document");
  }
  const json& doc = parsed.document;
  if (!doc.is_object()) return fail("a pattern must be a JSON object, got " + describeJson(doc));

  if (!doc.contains("format")) {
    return fail(std::string("missing required field \"format\" (expected \"") + kPatternFormat +
                "\" or \"" + kPatternFormatV2 + "\")");
  }
  const bool is_string = doc["format"].is_string();
  const std::string format = is_string ? doc["format"].get<std::string>() : std::string();
  if (format != kPatternFormat && format != kPatternFormatV2) {
    return fail("format = " + doc["format"].dump() + " is not supported; expected \"" +
                kPatternFormat + "\" or \"" + kPatternFormatV2 + "\"");
  }
  const bool version2 = format == kPatternFormatV2;
  std::vector<std::string> keys{"format", "name", "description", "muscles"};
  if (version2) keys.push_back("left_muscles");
  if (std::string message = unknownFields(doc, "", keys); !message.empty()) {
    if (!version2 && doc.contains("left_muscles")) {
      message += " (left_muscles needs \"format\": \"" + std::string(kPatternFormatV2) + "\")";
    }
    return fail(message);
  }

  Pattern pattern;
  if (!doc.contains("name")) return fail("missing required field \"name\" (a non-empty string)");
  if (!doc["name"].is_string())
    return fail("name must be a string, got " + describeJson(doc["name"]));
  pattern.name = doc["name"].get<std::string>();
  if (doc.contains("description")) {
    if (!doc["description"].is_string()) {
      return fail("description must be a string, got " + describeJson(doc["description"]));
    }
    pattern.description = doc["description"].get<std::string>();
  }

  if (!doc.contains("muscles")) {
    return fail("missing required field \"muscles\" (an array of muscle windows)");
  }
  if (std::string message = parseWindows(doc["muscles"], "muscles", version2, pattern.muscles);
      !message.empty()) {
    return fail(message);
  }
  if (doc.contains("left_muscles")) {
    if (doc["left_muscles"].is_array() && doc["left_muscles"].empty()) {
      return fail(
          "left_muscles is empty; leave it out for linked legs (left = right + 180 deg) or "
          "list the left leg's windows");
    }
    if (std::string message =
            parseWindows(doc["left_muscles"], "left_muscles", version2, pattern.left_muscles);
        !message.empty()) {
      return fail(message);
    }
  }

  if (std::string message = validatePattern(pattern, source); !message.empty()) {
    return Error{message};
  }
  return pattern;
}

Result<Pattern> loadPattern(const std::string& path) {
  Result<std::string> text = readTextFile(path);
  if (!text) return Error{text.error()};
  return parsePattern(text.value(), path);
}

// ---- writing

namespace {

nlohmann::ordered_json windowsJson(const std::vector<StimulationWindow>& windows, bool version2) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const StimulationWindow& w : windows) {
    nlohmann::ordered_json entry;
    entry["name"] = toString(w.muscle);
    entry["on_deg"] = w.on_deg;
    entry["off_deg"] = w.off_deg;
    entry["intensity"] = w.intensity;
    if (version2 && w.ramp_deg != 0.0) entry["ramp_deg"] = w.ramp_deg;
    list.push_back(entry);
  }
  return list;
}

}  // namespace

std::string toJson(const Pattern& pattern) {
  // ordered_json keeps this key order; nlohmann writes the shortest round-trip digits
  const bool version2 = pattern.needsVersion2();
  nlohmann::ordered_json doc;
  doc["format"] = version2 ? kPatternFormatV2 : kPatternFormat;
  doc["name"] = pattern.name;
  if (!pattern.description.empty()) doc["description"] = pattern.description;
  doc["muscles"] = windowsJson(pattern.muscles, version2);
  if (!pattern.linked()) doc["left_muscles"] = windowsJson(pattern.left_muscles, version2);
  return doc.dump(2) + "\n";
}

}  // namespace fes
