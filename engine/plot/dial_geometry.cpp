#include "plot/dial_geometry.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fes::plot {

Point dialPoint(Point centre, double radius, double angle_deg) {
  const double a = angle_deg * std::numbers::pi / 180.0;
  // 0° at the top and clockwise on screen, where y grows downwards
  return {centre.x + radius * std::sin(a), centre.y - radius * std::cos(a)};
}

double dialAngle(Point centre, Point p) {
  const double dx = p.x - centre.x, dy = p.y - centre.y;
  if (dx == 0.0 && dy == 0.0) return 0.0;
  // the inverse of dialPoint: x = sin a, -y = cos a
  return wrapDegrees(std::atan2(dx, -dy) * 180.0 / std::numbers::pi);
}

double dialDistance(Point centre, Point p) { return std::hypot(p.x - centre.x, p.y - centre.y); }

double sweepDegrees(double from_deg, double to_deg) {
  const double span = wrapDegrees(to_deg - from_deg);
  return span == 0.0 ? 360.0 : span;
}

double signedDegrees(double from_deg, double to_deg) {
  const double d = wrapDegrees(to_deg - from_deg);
  return d > 180.0 ? d - 360.0 : d;
}

double midAngle(double from_deg, double to_deg) {
  return wrapDegrees(from_deg + sweepDegrees(from_deg, to_deg) / 2.0);
}

std::vector<Point> sectorOutline(Point centre, double inner_radius, double outer_radius,
                                 double from_deg, double to_deg, double max_step_deg) {
  const double span = sweepDegrees(from_deg, to_deg);
  const double step = max_step_deg > 0.0 ? max_step_deg : 1.0;
  const int n = std::max(1, static_cast<int>(std::ceil(span / step)));
  std::vector<Point> points;
  points.reserve(2 * static_cast<size_t>(n) + 2);
  for (int i = 0; i <= n; ++i) {
    points.push_back(dialPoint(centre, outer_radius, from_deg + span * i / n));
  }
  for (int i = n; i >= 0; --i) {
    points.push_back(dialPoint(centre, inner_radius, from_deg + span * i / n));
  }
  return points;
}

bool drawableWindow(const StimulationWindow& w) {
  return std::isfinite(w.on_deg) && std::isfinite(w.off_deg) &&
         wrapDegrees(w.on_deg) != wrapDegrees(w.off_deg);
}

std::vector<DialRing> layoutRings(double radius, double hub_radius,
                                  const std::array<bool, kMuscleGroupCount>& shown,
                                  const std::array<bool, kMuscleGroupCount>& band, bool show_left) {
  std::vector<DialRing> rings;
  for (size_t m = 0; m < kMuscleGroupCount; ++m) {
    if (shown[m]) rings.push_back({static_cast<MuscleGroup>(m)});
  }
  if (rings.empty()) return rings;
  // each ring from outside in: band, right leg, left leg, gap (relative widths)
  const double ring_width = (radius - hub_radius) / static_cast<double>(rings.size());
  for (size_t i = 0; i < rings.size(); ++i) {
    DialRing& r = rings[i];
    const double w_band = band[static_cast<size_t>(r.muscle)] ? 0.75 : 0.0;
    const double w_right = 1.0, w_left = show_left ? 0.6 : 0.0, w_gap = 0.2;
    const double unit = ring_width / (w_band + w_right + w_left + w_gap);
    double outer = radius - ring_width * static_cast<double>(i);
    if (w_band > 0.0) {
      r.band_outer = outer;
      r.band_inner = outer - w_band * unit;
      outer = r.band_inner;
    }
    r.right_outer = outer;
    r.right_inner = outer - w_right * unit;
    outer = r.right_inner;
    if (w_left > 0.0) {
      r.left_outer = outer;
      r.left_inner = outer - w_left * unit;
    }
  }
  return rings;
}

const DialRing* findRing(const DialFrame& frame, MuscleGroup muscle) {
  for (const DialRing& r : frame.rings) {
    if (r.muscle == muscle) return &r;
  }
  return nullptr;
}

std::optional<DialHit> hitDial(const DialFrame& frame, Point p, double hub_radius) {
  const double d = dialDistance(frame.centre, p);
  if (d > frame.radius || d < hub_radius) return std::nullopt;
  DialHit hit;
  hit.angle_deg = dialAngle(frame.centre, p);
  hit.distance = d;
  // a ring reaches from its outer edge down to the next ring's (the last one to its
  // innermost track)
  const auto ringOuter = [](const DialRing& r) {
    return r.band_outer > r.band_inner ? r.band_outer : r.right_outer;
  };
  const auto n = frame.rings.size();
  for (size_t i = 0; i < n; ++i) {
    const DialRing& r = frame.rings[i];
    const double inner = i + 1 < n                     ? ringOuter(frame.rings[i + 1])
                         : r.left_outer > r.left_inner ? r.left_inner
                                                       : r.right_inner;
    if (d > ringOuter(r) || d <= inner) continue;
    hit.muscle = r.muscle;
    if (d >= r.right_inner && d <= r.right_outer) hit.left_leg = false;
    if (r.left_outer > r.left_inner && d >= r.left_inner && d < r.left_outer) hit.left_leg = true;
    break;
  }
  return hit;
}

std::vector<DialHandle> dialHandles(const DialFrame& frame, const Pattern& pattern) {
  std::vector<DialHandle> handles;
  for (const DialRing& r : frame.rings) {
    for (const Leg leg : {Leg::right, Leg::left}) {
      // linked legs are edited on the right track alone (the left follows)
      if (leg == Leg::left && (pattern.linked() || !(r.left_outer > r.left_inner))) continue;
      const StimulationWindow* w = pattern.window(leg, r.muscle);
      if (w == nullptr || !drawableWindow(*w)) continue;
      const double mid_radius = leg == Leg::right ? (r.right_inner + r.right_outer) / 2.0
                                                  : (r.left_inner + r.left_outer) / 2.0;
      const double shown = leg == Leg::right ? 0.0 : 180.0;
      for (const DialEdge edge : {DialEdge::on, DialEdge::off}) {
        const double a = wrapDegrees((edge == DialEdge::on ? w->on_deg : w->off_deg) + shown);
        handles.push_back({r.muscle, edge, a, dialPoint(frame.centre, mid_radius, a), leg});
      }
    }
  }
  return handles;
}

std::optional<size_t> hitHandle(const std::vector<DialHandle>& handles, Point p,
                                double hit_radius) {
  std::optional<size_t> best;
  double best_d = hit_radius;
  for (size_t i = 0; i < handles.size(); ++i) {
    const double d = dialDistance(handles[i].position, p);
    if (d <= best_d && (!best || d < best_d)) {
      best = i;
      best_d = d;
    }
  }
  return best;
}

StimulationWindow moveWindowEdge(StimulationWindow window, DialEdge edge, double delta_deg,
                                 const WindowLimits& limits) {
  if (!std::isfinite(delta_deg) || !drawableWindow(window)) return window;
  const double min_w = std::clamp(limits.min_width_deg, 0.0, 360.0);
  const double max_w = std::clamp(limits.max_width_deg, min_w, 360.0);
  const double on = wrapDegrees(window.on_deg), off = wrapDegrees(window.off_deg);
  const double width = sweepDegrees(on, off);
  // moving ON forwards or OFF backwards narrows the window; it stops at the limit it
  // moves towards (a window already outside the limits is not pushed further out)
  const double grow = edge == DialEdge::on ? -delta_deg : delta_deg;
  double new_width = width + grow;
  if (grow < 0.0) {
    new_width = std::max(new_width, std::min(width, min_w));
  } else {
    new_width = std::min(new_width, std::max(width, max_w));
  }
  if (edge == DialEdge::on) {
    window.on_deg = wrapDegrees(off - new_width);
    window.off_deg = off;
  } else {
    window.on_deg = on;
    window.off_deg = wrapDegrees(on + new_width);
  }
  return window;
}

}  // namespace fes::plot
