#include "approval/pattern_edits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fes::approval {

namespace {

// The windows an edit of `leg` changes: linked legs share the right leg's list.
std::vector<StimulationWindow>& windowsOf(Pattern& p, Leg leg) {
  return leg == Leg::left && !p.linked() ? p.left_muscles : p.muscles;
}

StimulationWindow* find(Pattern& p, Leg leg, MuscleGroup muscle) {
  for (auto& w : windowsOf(p, leg)) {
    if (w.muscle == muscle) return &w;
  }
  return nullptr;
}

void sortWindows(std::vector<StimulationWindow>& windows) {
  std::sort(windows.begin(), windows.end(), [](const auto& a, const auto& b) {
    return static_cast<int>(a.muscle) < static_cast<int>(b.muscle);
  });
}

// the edit when it keeps the pattern valid, else the pattern unchanged
Pattern validOr(const Pattern& edited, const Pattern& pattern) {
  return validatePattern(edited, "edit").empty() ? edited : pattern;
}

double widthDeg(double on, double off) { return wrapDegrees(off - on); }

std::string signedText(double deg) {
  char text[32];
  std::snprintf(text, sizeof text, "%+.0f°", deg);
  return text;
}

}  // namespace

double signedShiftDeg(double from_deg, double to_deg) {
  double d = std::fmod(to_deg - from_deg, 360.0);
  if (d <= -180.0) d += 360.0;
  if (d > 180.0) d -= 360.0;
  return d;
}

Pattern setWindow(const Pattern& pattern, Leg leg, MuscleGroup muscle, double on_deg,
                  double off_deg, const plot::WindowLimits& limits) {
  if (!std::isfinite(on_deg) || !std::isfinite(off_deg)) return pattern;
  Pattern p = pattern;
  const double on = wrapDegrees(on_deg);
  double width = widthDeg(on, wrapDegrees(off_deg));
  width = std::clamp(width, limits.min_width_deg, limits.max_width_deg);
  if (!(width > 0.0 && width < 360.0)) return pattern;
  const double off = wrapDegrees(on + width);
  if (StimulationWindow* w = find(p, leg, muscle)) {
    w->on_deg = on;
    w->off_deg = off;
  } else {
    windowsOf(p, leg).push_back({muscle, on, off, 1.0});
    sortWindows(windowsOf(p, leg));
  }
  return validOr(p, pattern);
}

Pattern setWindow(const Pattern& pattern, MuscleGroup muscle, double on_deg, double off_deg,
                  const plot::WindowLimits& limits) {
  return setWindow(pattern, Leg::right, muscle, on_deg, off_deg, limits);
}

Pattern moveEdge(const Pattern& pattern, Leg leg, MuscleGroup muscle, plot::DialEdge edge,
                 double delta_deg, const plot::WindowLimits& limits) {
  if (!std::isfinite(delta_deg)) return pattern;
  Pattern p = pattern;
  StimulationWindow* w = find(p, leg, muscle);
  if (w == nullptr) return pattern;
  *w = plot::moveWindowEdge(*w, edge, delta_deg, limits);
  return validOr(p, pattern);
}

Pattern moveEdge(const Pattern& pattern, MuscleGroup muscle, plot::DialEdge edge, double delta_deg,
                 const plot::WindowLimits& limits) {
  return moveEdge(pattern, Leg::right, muscle, edge, delta_deg, limits);
}

Pattern rotateWindow(const Pattern& pattern, Leg leg, MuscleGroup muscle, double delta_deg) {
  if (!std::isfinite(delta_deg)) return pattern;
  Pattern p = pattern;
  StimulationWindow* w = find(p, leg, muscle);
  if (w == nullptr) return pattern;
  w->on_deg = wrapDegrees(w->on_deg + delta_deg);
  w->off_deg = wrapDegrees(w->off_deg + delta_deg);
  return validOr(p, pattern);
}

Pattern rotateWindow(const Pattern& pattern, MuscleGroup muscle, double delta_deg) {
  return rotateWindow(pattern, Leg::right, muscle, delta_deg);
}

Pattern setIntensity(const Pattern& pattern, Leg leg, MuscleGroup muscle, double intensity) {
  Pattern p = pattern;
  StimulationWindow* w = find(p, leg, muscle);
  if (w == nullptr) return pattern;
  w->intensity = std::isnan(intensity) ? kMinIntensity : std::clamp(intensity, kMinIntensity, 1.0);
  return p;
}

Pattern setIntensity(const Pattern& pattern, MuscleGroup muscle, double intensity) {
  return setIntensity(pattern, Leg::right, muscle, intensity);
}

Pattern setRamp(const Pattern& pattern, Leg leg, MuscleGroup muscle, double ramp_deg) {
  Pattern p = pattern;
  StimulationWindow* w = find(p, leg, muscle);
  if (w == nullptr) return pattern;
  w->ramp_deg = std::isnan(ramp_deg) ? 0.0 : std::clamp(ramp_deg, 0.0, kMaxRampDeg);
  return validOr(p, pattern);
}

Pattern removeWindow(const Pattern& pattern, Leg leg, MuscleGroup muscle) {
  Pattern p = pattern;
  std::vector<StimulationWindow>& windows = windowsOf(p, leg);
  if (windows.size() <= 1) return pattern;  // a leg keeps at least one window
  std::erase_if(windows, [&](const auto& w) { return w.muscle == muscle; });
  return validOr(p, pattern);
}

Pattern removeWindow(const Pattern& pattern, MuscleGroup muscle) {
  return removeWindow(pattern, Leg::right, muscle);
}

Pattern unlinkLegs(const Pattern& pattern) {
  if (!pattern.linked()) return pattern;
  Pattern p = pattern;
  p.left_muscles = p.muscles;  // in left-crank angle the linked left windows are the right's
  return p;
}

Pattern mirrorLeg(const Pattern& pattern, Leg from) {
  Pattern p = pattern;
  if (from == Leg::left && !p.linked()) p.muscles = p.left_muscles;
  p.left_muscles.clear();
  return validOr(p, pattern);
}

std::vector<WindowDifference> difference(const Pattern& base, const Pattern& other) {
  std::vector<WindowDifference> out;
  // the left leg has its own lines only when either pattern gives it its own windows
  const bool per_leg = !base.linked() || !other.linked();
  for (const Leg leg : {Leg::right, Leg::left}) {
    if (leg == Leg::left && !per_leg) break;
    for (int m = 0; m < kMuscleGroupCount; ++m) {
      const auto muscle = static_cast<MuscleGroup>(m);
      const StimulationWindow* a = base.window(leg, muscle);
      const StimulationWindow* b = other.window(leg, muscle);
      if (a == nullptr && b == nullptr) continue;
      WindowDifference d;
      d.muscle = muscle;
      d.leg = leg;
      d.per_leg = per_leg;
      d.in_base = a != nullptr;
      d.in_other = b != nullptr;
      if (a != nullptr && b != nullptr) {
        d.on_shift_deg = signedShiftDeg(a->on_deg, b->on_deg);
        d.off_shift_deg = signedShiftDeg(a->off_deg, b->off_deg);
        d.intensity_change = b->intensity - a->intensity;
        d.ramp_change_deg = b->ramp_deg - a->ramp_deg;
      }
      out.push_back(d);
    }
  }
  return out;
}

std::vector<std::string> differenceLines(const Pattern& base, const Pattern& other) {
  std::vector<std::string> lines;
  for (const WindowDifference& d : difference(base, other)) {
    std::string line = d.per_leg ? std::string(toString(d.leg)) + " " : std::string();
    line += std::string(toString(d.muscle)) + ": ";
    if (!d.in_other) {
      line += "not stimulated in the second";
    } else if (!d.in_base) {
      line += "not stimulated in the first";
    } else {
      line += "ON " + signedText(d.on_shift_deg) + ", OFF " + signedText(d.off_shift_deg);
      if (d.ramp_change_deg != 0.0) line += ", ramp " + signedText(d.ramp_change_deg);
    }
    lines.push_back(line);
  }
  return lines;
}

}  // namespace fes::approval
