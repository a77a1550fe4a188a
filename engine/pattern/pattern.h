#pragma once
// A stimulation pattern ("fescycle.pattern/1", "/2"): one ON interval of crank angle per
// stimulated muscle group and leg. Linked legs (every learned pattern): the left leg uses
// the right leg's intervals rotated by 180°. A therapist may unlink them (format /2) and
// give the left leg its own intervals, and ramp the intensity in at a window's ON edge and
// out before its OFF edge (/2). See FORMAT.md.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"

namespace fes {

enum class MuscleGroup { quadriceps = 0, hamstrings = 1, gluteus_maximus = 2 };
inline constexpr int kMuscleGroupCount = 3;
const char* toString(MuscleGroup group);
std::optional<MuscleGroup> muscleGroupFromString(const std::string& name);

struct StimulationWindow {
  MuscleGroup muscle = MuscleGroup::quadriceps;
  double on_deg = 0.0;     // right crank angle where stimulation starts, [0, 360)
  double off_deg = 0.0;    // where it stops; may be < on_deg (the interval wraps past 0°)
  double intensity = 1.0;  // normalised stimulation intensity in [0, 1]
  // /2: degrees over which the intensity rises from 0 after ON and falls to 0 before OFF
  // (each ramp at most half the window), [0, kMaxRampDeg]; 0 = a square window
  double ramp_deg = 0.0;
  bool operator==(const StimulationWindow&) const = default;
};

inline constexpr double kMaxRampDeg = 90.0;

enum class Leg { right = 0, left = 1 };
const char* toString(Leg leg);

struct Pattern {
  std::string name;
  std::vector<StimulationWindow> muscles;  // right leg; at most one window per muscle group
  std::string description;                 // optional in the file
  // /2, unlinked legs: the left leg's windows in LEFT-crank angle (= right crank + 180°),
  // so copying `muscles` here unchanged is the linked pattern. Empty = linked (the left
  // leg is the right + 180°).
  std::vector<StimulationWindow> left_muscles{};

  // Intensity of `group` on the right leg at right-crank angle `crank_rad` (any real
  // value; wrapped internally). 0 outside the window.
  [[nodiscard]] double rightIntensity(MuscleGroup group, double crank_rad) const;
  // Left leg at right-crank angle `crank_rad`: its window at left-crank angle crank + 180°
  // (linked: the right-leg pattern rotated by 180°).
  [[nodiscard]] double leftIntensity(MuscleGroup group, double crank_rad) const;
  [[nodiscard]] double intensity(Leg leg, MuscleGroup group, double crank_rad) const;
  // The right leg's window of `group`, or nullptr when the pattern does not stimulate it.
  [[nodiscard]] const StimulationWindow* window(MuscleGroup group) const;
  // A leg's window in that leg's crank angle (linked: the right window for both legs).
  [[nodiscard]] const StimulationWindow* window(Leg leg, MuscleGroup group) const;
  [[nodiscard]] bool linked() const { return left_muscles.empty(); }
  // The windows of a leg in its own crank angle (linked: `muscles` for both).
  [[nodiscard]] const std::vector<StimulationWindow>& windows(Leg leg) const;
  // True when the pattern needs format /2 (a ramp, or unlinked legs).
  [[nodiscard]] bool needsVersion2() const;

  bool operator==(const Pattern&) const = default;
};

// True when `angle_deg` (wrapped to [0, 360)) lies in [on_deg, off_deg), wrap-around aware.
bool insideWindow(double on_deg, double off_deg, double angle_deg);
// The window's intensity at `angle_deg` (its leg's crank angle): 0 outside, the ramps
// (each capped at half the window's width) at the edges, `intensity` in between.
double windowIntensity(const StimulationWindow& window, double angle_deg);
double wrapDegrees(double angle_deg);  // to [0, 360)

// The value of the file's "format" field: /1 for linked square windows (every pattern
// the method learns; byte-identical to before /2 existed), /2 when a ramp or unlinked
// legs need it. Both are read.
inline constexpr const char* kPatternFormat = "fescycle.pattern/1";
inline constexpr const char* kPatternFormatV2 = "fescycle.pattern/2";

// Checks a pattern built in code against the rules of the file format (names, ranges,
// on != off, one window per muscle, at least one). Empty string = valid.
std::string validatePattern(const Pattern& pattern, const std::string& source);

Result<Pattern> parsePattern(const std::string& json_text, const std::string& source);
Result<Pattern> loadPattern(const std::string& path);
std::string toJson(const Pattern& pattern);

}  // namespace fes
