#include "approval/pattern_edits.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fes::approval {

namespace {

StimulationWindow* find(Pattern& p, MuscleGroup muscle) {
  for (auto& w : p.muscles) {
    if (w.muscle == muscle) return &w;
  }
  return nullptr;
}

void sortWindows(Pattern& p) {
  std::sort(p.muscles.begin(), p.muscles.end(), [](const auto& a, const auto& b) {
    return static_cast<int>(a.muscle) < static_cast<int>(b.muscle);
  });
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

Pattern setWindow(const Pattern& pattern, MuscleGroup muscle, double on_deg, double off_deg,
                  const plot::WindowLimits& limits) {
  if (!std::isfinite(on_deg) || !std::isfinite(off_deg)) return pattern;
  Pattern p = pattern;
  const double on = wrapDegrees(on_deg);
  double width = widthDeg(on, wrapDegrees(off_deg));
  width = std::clamp(width, limits.min_width_deg, limits.max_width_deg);
  if (!(width > 0.0 && width < 360.0)) return pattern;
  const double off = wrapDegrees(on + width);
  if (StimulationWindow* w = find(p, muscle)) {
    w->on_deg = on;
    w->off_deg = off;
  } else {
    p.muscles.push_back({muscle, on, off, 1.0});
    sortWindows(p);
  }
  return validatePattern(p, "edit").empty() ? p : pattern;
}

Pattern moveEdge(const Pattern& pattern, MuscleGroup muscle, plot::DialEdge edge, double delta_deg,
                 const plot::WindowLimits& limits) {
  if (!std::isfinite(delta_deg)) return pattern;
  Pattern p = pattern;
  StimulationWindow* w = find(p, muscle);
  if (w == nullptr) return pattern;
  *w = plot::moveWindowEdge(*w, edge, delta_deg, limits);
  return validatePattern(p, "edit").empty() ? p : pattern;
}

Pattern rotateWindow(const Pattern& pattern, MuscleGroup muscle, double delta_deg) {
  if (!std::isfinite(delta_deg)) return pattern;
  Pattern p = pattern;
  StimulationWindow* w = find(p, muscle);
  if (w == nullptr) return pattern;
  w->on_deg = wrapDegrees(w->on_deg + delta_deg);
  w->off_deg = wrapDegrees(w->off_deg + delta_deg);
  return validatePattern(p, "edit").empty() ? p : pattern;
}

Pattern setIntensity(const Pattern& pattern, MuscleGroup muscle, double intensity) {
  Pattern p = pattern;
  StimulationWindow* w = find(p, muscle);
  if (w == nullptr) return pattern;
  w->intensity = std::isnan(intensity) ? kMinIntensity : std::clamp(intensity, kMinIntensity, 1.0);
  return p;
}

Pattern removeWindow(const Pattern& pattern, MuscleGroup muscle) {
  if (pattern.muscles.size() <= 1) return pattern;
  Pattern p = pattern;
  std::erase_if(p.muscles, [&](const auto& w) { return w.muscle == muscle; });
  return p;
}

std::vector<WindowDifference> difference(const Pattern& base, const Pattern& other) {
  std::vector<WindowDifference> out;
  for (int m = 0; m < kMuscleGroupCount; ++m) {
    const auto muscle = static_cast<MuscleGroup>(m);
    const StimulationWindow* a = base.window(muscle);
    const StimulationWindow* b = other.window(muscle);
    if (a == nullptr && b == nullptr) continue;
    WindowDifference d;
    d.muscle = muscle;
    d.in_base = a != nullptr;
    d.in_other = b != nullptr;
    if (a != nullptr && b != nullptr) {
      d.on_shift_deg = signedShiftDeg(a->on_deg, b->on_deg);
      d.off_shift_deg = signedShiftDeg(a->off_deg, b->off_deg);
      d.intensity_change = b->intensity - a->intensity;
    }
    out.push_back(d);
  }
  return out;
}

std::vector<std::string> differenceLines(const Pattern& base, const Pattern& other) {
  std::vector<std::string> lines;
  for (const WindowDifference& d : difference(base, other)) {
    std::string line = std::string(toString(d.muscle)) + ": ";
    if (!d.in_other) {
      line += "not stimulated in the second";
    } else if (!d.in_base) {
      line += "not stimulated in the first";
    } else {
      line += "ON " + signedText(d.on_shift_deg) + ", OFF " + signedText(d.off_shift_deg);
    }
    lines.push_back(line);
  }
  return lines;
}

}  // namespace fes::approval
