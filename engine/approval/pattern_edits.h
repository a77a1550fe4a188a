#pragma once
// The therapist's edits of a pattern as pure functions (no store, no Qt): each returns a
// new pattern and never breaks validatePattern. A pattern holds the right leg; the left
// leg is always the right one turned by 180° (engine/pattern/FORMAT.md), so "mirror the
// left leg to the right" is what every pattern already is, and legs cannot be unlinked in
// this format (a per-leg format would be a new pattern format version).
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
// One edge turned by delta_deg (plot::moveWindowEdge: the same rule as the dial's drag).
Pattern moveEdge(const Pattern& pattern, MuscleGroup muscle, plot::DialEdge edge, double delta_deg,
                 const plot::WindowLimits& limits = {});
// The window shifted as a whole (positive = later in the crank cycle).
Pattern rotateWindow(const Pattern& pattern, MuscleGroup muscle, double delta_deg);
// Per-muscle intensity, clamped to [kMinIntensity, 1] (NaN -> kMinIntensity).
inline constexpr double kMinIntensity = 0.05;
Pattern setIntensity(const Pattern& pattern, MuscleGroup muscle, double intensity);
// The muscle no longer stimulated; refused (unchanged) when it is the pattern's last one.
Pattern removeWindow(const Pattern& pattern, MuscleGroup muscle);

// How `other` differs from `base` per muscle group: the signed shift of ON and OFF, the
// short way round, in (-180, 180] degrees (positive = `other` is later).
struct WindowDifference {
  MuscleGroup muscle = MuscleGroup::quadriceps;
  bool in_base = false, in_other = false;
  double on_shift_deg = 0.0, off_shift_deg = 0.0;  // when in both
  double intensity_change = 0.0;                   // other - base, when in both
};
std::vector<WindowDifference> difference(const Pattern& base, const Pattern& other);
double signedShiftDeg(double from_deg, double to_deg);  // (-180, 180]
// One line per muscle: "quadriceps: ON +12°, OFF -5°" / "hamstrings: only in B".
std::vector<std::string> differenceLines(const Pattern& base, const Pattern& other);

}  // namespace fes::approval
