#pragma once
// A stimulation pattern on a dial (SVG): crank angle 0° at the top (right pedal at top
// dead centre), increasing clockwise = forward pedalling. One ring per muscle group: the
// right leg's ON interval solid, the left leg's (right + 180°) lighter on an inner track,
// and optionally the learned continuous policy as a radial intensity band (its radius
// grows with intensity; a dashed circle marks the 0.5 threshold). Two or three patterns
// side by side share the ring layout, so they can be compared angle by angle.
#include <array>
#include <string>
#include <vector>

#include "pattern/pattern.h"
#include "plot/dial_geometry.h"
#include "plot/svg_document.h"

namespace fes::plot {

struct DialPattern {
  std::string label;  // "model-based", "fine-tuned"
  Pattern pattern;
  // Optional, per MuscleGroup index: right-leg policy intensity in [0, 1] over n equal bins
  // of right-crank angle, bin b covering [b, b + 1) x 360/n degrees (as rl::PolicyCurve).
  // Empty: no band for that muscle.
  std::array<std::vector<double>, kMuscleGroupCount> policy_curve;
};

struct DialOptions {
  std::string title;
  bool show_left = true;   // the left leg's intervals (right + 180°)
  int tick_step_deg = 30;  // labelled ticks; must divide 360 and be >= 10 (else 30, noted)
  int columns = 3;         // dials per row
};

// DialRing, DialFrame and the angle <-> point functions: plot/dial_geometry.h.

struct DialLayout {
  double width = 0.0, height = 0.0;
  int tick_step_deg = 30;
  std::vector<DialFrame> dials;
  std::vector<std::string> notes;
};

// Filled ring sector from `from_deg` clockwise to `to_deg` (wraps past 0°):
// M outer(from) A outer(to) L inner(to) A inner(from) Z.
PathData annularSector(Point centre, double inner_radius, double outer_radius, double from_deg,
                       double to_deg);

DialLayout layoutDials(const std::vector<DialPattern>& patterns, const DialOptions& options = {});
// Element ids: "dial<k>-<muscle>-right" / "-left" (ON arcs), "dial<k>-<muscle>-policy".
std::string patternDialSvg(const std::vector<DialPattern>& patterns,
                           const DialOptions& options = {});

}  // namespace fes::plot
