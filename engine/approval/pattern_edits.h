#pragma once
// The therapist's edits of a pattern as pure functions (no store, no Qt): each returns a
// new pattern and never breaks validatePattern (an edit that would is not made). Legs:
// linked (the left leg is the right + 180°, every learned pattern) an edit of either leg
// changes both; unlinkLegs() gives the left leg its own copy (format /2) and from then on
// each leg is edited alone; mirrorLeg() links them again from one leg's windows. The
// overloads without a Leg edit the right leg (= both, when linked).
#include <optional>
#include <string>
#include <vector>

#include "pattern/pattern.h"
#include "plot/dial_geometry.h"

namespace fes::approval {

// The window of `muscle` with ON and OFF set (wrapped to [0, 360)), its width kept within
// `limits` by moving OFF. A muscle the pattern does not stimulate gets a window
// (intensity 1). Unchanged when on == off after wrapping and limits give no width.
Pattern setWindow(const Pattern& pattern, MuscleGroup muscle, double on_deg, double off_deg,
                  const plot::WindowLimits& limits = {});
Pattern setWindow(const Pattern& pattern, Leg leg, MuscleGroup muscle, double on_deg,
                  double off_deg, const plot::WindowLimits& limits = {});
// One edge turned by delta_deg (plot::moveWindowEdge: the same rule as the dial's drag).
Pattern moveEdge(const Pattern& pattern, MuscleGroup muscle, plot::DialEdge edge, double delta_deg,
                 const plot::WindowLimits& limits = {});
Pattern moveEdge(const Pattern& pattern, Leg leg, MuscleGroup muscle, plot::DialEdge edge,
                 double delta_deg, const plot::WindowLimits& limits = {});
// The window shifted as a whole (positive = later in the crank cycle).
Pattern rotateWindow(const Pattern& pattern, MuscleGroup muscle, double delta_deg);
Pattern rotateWindow(const Pattern& pattern, Leg leg, MuscleGroup muscle, double delta_deg);
// Per-muscle intensity, clamped to [kMinIntensity, 1] (NaN -> kMinIntensity).
inline constexpr double kMinIntensity = 0.05;
Pattern setIntensity(const Pattern& pattern, MuscleGroup muscle, double intensity);
Pattern setIntensity(const Pattern& pattern, Leg leg, MuscleGroup muscle, double intensity);
// The ramp at the window's edges (pattern.h), clamped to [0, kMaxRampDeg] (NaN -> 0).
Pattern setRamp(const Pattern& pattern, Leg leg, MuscleGroup muscle, double ramp_deg);
// The muscle no longer stimulated; refused (unchanged) when it is the leg's last one.
Pattern removeWindow(const Pattern& pattern, MuscleGroup muscle);
Pattern removeWindow(const Pattern& pattern, Leg leg, MuscleGroup muscle);
// Unlinked legs: the left leg gets its own copy of the windows (unchanged stimulation).
Pattern unlinkLegs(const Pattern& pattern);
// Linked again from `from`'s windows: mirrorLeg(p, Leg::left) makes the right leg the
// left leg's windows - 180° (in right-crank angle), mirrorLeg(p, Leg::right) the reverse.
Pattern mirrorLeg(const Pattern& pattern, Leg from);

// How `other` differs from `base` per muscle group (and per leg when either has unlinked
// legs; each leg in its own crank angle): the signed shift of ON and OFF, the short way
// round, in (-180, 180] degrees (positive = `other` is later).
struct WindowDifference {
  MuscleGroup muscle = MuscleGroup::quadriceps;
  Leg leg = Leg::right;
  bool per_leg = false;  // the legs differ in either pattern: the lines name the leg
  bool in_base = false, in_other = false;
  double on_shift_deg = 0.0, off_shift_deg = 0.0;  // when in both
  double intensity_change = 0.0;                   // other - base, when in both
  double ramp_change_deg = 0.0;                    // other - base, when in both
};
std::vector<WindowDifference> difference(const Pattern& base, const Pattern& other);
double signedShiftDeg(double from_deg, double to_deg);  // (-180, 180]
// One line per muscle: "quadriceps: ON +12°, OFF -5°" ("left quadriceps: ..." per leg).
std::vector<std::string> differenceLines(const Pattern& base, const Pattern& other);

}  // namespace fes::approval
