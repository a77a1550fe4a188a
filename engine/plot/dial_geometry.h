#pragma once
// The geometry of a pattern dial, shared by the SVG dial of the report (pattern_dial.cpp)
// and the Qt PatternDialWidget (ui/widgets/), so the two cannot drift apart. No Qt, no
// SVG, no fixed scale: everything follows from a centre and a radius in any unit whose
// y axis grows downwards (SVG user units, widget pixels).
//
// Crank angle 0° (right pedal at top dead centre) at the top, increasing clockwise
// (forward pedalling). A window runs clockwise from its ON angle to its OFF angle and may
// wrap past 0° (ON 300°, OFF 40°).
#include <array>
#include <optional>
#include <vector>

#include "pattern/pattern.h"
#include "plot/svg_document.h"  // Point

namespace fes::plot {

// The point at `angle_deg` of crank angle on a circle: 0° at the top, clockwise.
Point dialPoint(Point centre, double radius, double angle_deg);
// The inverse: the crank angle of `p` seen from `centre`, in [0, 360); 0 at the centre.
double dialAngle(Point centre, Point p);
double dialDistance(Point centre, Point p);

// Degrees swept clockwise from `from_deg` to `to_deg`, in (0, 360]: equal angles (after
// wrapping) are a full turn.
double sweepDegrees(double from_deg, double to_deg);
// The shortest signed turn from `from_deg` to `to_deg`, in (-180, 180] (positive =
// clockwise = forward).
double signedDegrees(double from_deg, double to_deg);
// The angle halfway along the clockwise sweep from `from_deg` to `to_deg`, in [0, 360).
double midAngle(double from_deg, double to_deg);

// Outline of a ring sector from `from_deg` clockwise to `to_deg` (wraps past 0°), as a
// polygon: the outer arc from -> to, then the inner arc back, points at most
// `max_step_deg` apart on each arc (both ends included).
std::vector<Point> sectorOutline(Point centre, double inner_radius, double outer_radius,
                                 double from_deg, double to_deg, double max_step_deg = 1.0);

// A window worth drawing: finite edges that differ after wrapping.
bool drawableWindow(const StimulationWindow& window);

// One muscle ring, radii in the dial's units; a zero-width part is not drawn.
struct DialRing {
  MuscleGroup muscle = MuscleGroup::quadriceps;
  double band_inner = 0.0, band_outer = 0.0;    // policy intensity band
  double right_inner = 0.0, right_outer = 0.0;  // right leg ON arc
  double left_inner = 0.0, left_outer = 0.0;    // left leg ON arc
};

struct DialFrame {
  Point centre;
  double radius = 0.0;          // outer edge of the outermost ring
  std::vector<DialRing> rings;  // outermost first, in MuscleGroup order
};

// The empty hub in the middle of a dial, as a fraction of its radius (38 of 140 SVG units).
inline constexpr double kDialHubFraction = 38.0 / 140.0;

// The rings between `hub_radius` and `radius`, outermost first, one per shown muscle in
// MuscleGroup order, all of equal width. Each ring from outside in: the policy band (if
// `band[m]`, relative width 0.75), the right leg's arc (1), the left leg's (0.6, if
// `show_left`) and a gap (0.2).
std::vector<DialRing> layoutRings(double radius, double hub_radius,
                                  const std::array<bool, kMuscleGroupCount>& shown,
                                  const std::array<bool, kMuscleGroupCount>& band, bool show_left);

// The ring of `muscle`, or nullptr when the frame has none.
const DialRing* findRing(const DialFrame& frame, MuscleGroup muscle);

// What lies under a point of a dial: the crank angle there and, on a ring, its muscle
// and which leg's track (a policy band or a gap counts as the ring, leg unset).
struct DialHit {
  double angle_deg = 0.0;
  double distance = 0.0;  // from the centre
  std::optional<MuscleGroup> muscle;
  std::optional<bool> left_leg;
};
// Nothing when `p` lies outside the dial's radius (or inside the hub, when `hub_radius` > 0).
std::optional<DialHit> hitDial(const DialFrame& frame, Point p, double hub_radius = 0.0);

// The ON / OFF handles of the right leg's arcs: one per window edge, centred on the
// middle of the right track at the edge's angle. A pattern with unlinked legs also has
// handles on the left track (at the left edge + 180°, where the right crank is then).
enum class DialEdge { on, off };
struct DialHandle {
  MuscleGroup muscle = MuscleGroup::quadriceps;
  DialEdge edge = DialEdge::on;
  double angle_deg = 0.0;  // where it is drawn, in right-crank angle, wrapped to [0, 360)
  Point position;
  Leg leg = Leg::right;
};
// In ring order (outermost first), right before left, ON before OFF; windows that are not
// drawable or whose muscle has no ring (or no left track) are left out.
std::vector<DialHandle> dialHandles(const DialFrame& frame, const Pattern& pattern);
// The handle whose centre is nearest to `p` and at most `hit_radius` away; a tie goes to
// the earlier handle.
std::optional<size_t> hitHandle(const std::vector<DialHandle>& handles, Point p, double hit_radius);

// Limits of an edited window: its clockwise width from ON to OFF in degrees.
struct WindowLimits {
  double min_width_deg = 10.0;
  double max_width_deg = 350.0;
};
// `window` with its `edge` turned by `delta_deg` (positive = clockwise), its width kept
// within `limits` (the edge stops at the limit in the direction it moves) and both
// angles wrapped to [0, 360).
StimulationWindow moveWindowEdge(StimulationWindow window, DialEdge edge, double delta_deg,
                                 const WindowLimits& limits = {});

}  // namespace fes::plot
