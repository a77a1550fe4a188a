#include "plot/pattern_dial.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "plot/palette.h"

namespace fes::plot {

namespace {

constexpr double kCellWidth = 400.0;
constexpr double kRadius = 140.0;    // outer edge of the outermost ring
constexpr double kHubRadius = 38.0;  // the empty centre
constexpr double kLabelBand = 34.0;  // dial label above each dial
constexpr double kTickSpace = 40.0;  // ticks and their labels around the dial
constexpr double kInfoRow = 20.0;    // "quadriceps 300° → 80°" lines under each dial
constexpr double kLegendRow = 20.0;
constexpr double kNoteRow = 16.0;
constexpr const char* kDeg = "\u00B0";

std::string muscleName(MuscleGroup g) {
  std::string name = toString(g);
  std::replace(name.begin(), name.end(), '_', ' ');
  return name;
}

std::string dialName(const DialPattern& p, size_t k) {
  return p.label.empty() ? "dial " + std::to_string(k + 1) : "'" + p.label + "'";
}

// for notes about bad input: the value as given, never "nan"
std::string describe(double value) {
  if (std::isnan(value)) return "not a number";
  if (!std::isfinite(value)) return value > 0 ? "+infinity" : "-infinity";
  return formatNumber(value, 1);
}

std::vector<std::string> noteLines(const std::vector<std::string>& notes, double width) {
  std::vector<std::string> lines;
  for (const std::string& note : notes) {
    for (std::string& l : wrapText(note, width - 16.0, 12.0)) lines.push_back(std::move(l));
  }
  return lines;
}

std::string degrees(double value) { return formatNumber(value, 1) + kDeg; }

bool validTickStep(int step) { return step >= 10 && step <= 180 && 360 % step == 0; }

double cellHeight(size_t info_rows) {
  return kLabelBand + 2.0 * (kRadius + kTickSpace) + kInfoRow * static_cast<double>(info_rows) +
         10.0;
}

}  // namespace

PathData annularSector(Point centre, double inner_radius, double outer_radius, double from_deg,
                       double to_deg) {
  const double span = sweepDegrees(from_deg, to_deg);
  const bool large = span > 180.0;
  PathData d;
  if (span >= 360.0) {
    // a full ring: two half circles each way (one arc cannot start and end at one point)
    const double mid = from_deg + 180.0;
    d.moveTo(dialPoint(centre, outer_radius, from_deg))
        .arcTo(outer_radius, false, true, dialPoint(centre, outer_radius, mid))
        .arcTo(outer_radius, false, true, dialPoint(centre, outer_radius, from_deg))
        .lineTo(dialPoint(centre, inner_radius, from_deg))
        .arcTo(inner_radius, false, false, dialPoint(centre, inner_radius, mid))
        .arcTo(inner_radius, false, false, dialPoint(centre, inner_radius, from_deg))
        .close();
    return d;
  }
  d.moveTo(dialPoint(centre, outer_radius, from_deg))
      .arcTo(outer_radius, large, true, dialPoint(centre, outer_radius, to_deg))
      .lineTo(dialPoint(centre, inner_radius, to_deg))
      .arcTo(inner_radius, large, false, dialPoint(centre, inner_radius, from_deg))
      .close();
  return d;
}

DialLayout layoutDials(const std::vector<DialPattern>& patterns, const DialOptions& options) {
  DialLayout layout;
  layout.tick_step_deg = options.tick_step_deg;
  if (!validTickStep(options.tick_step_deg)) {
    layout.notes.push_back("note: tick_step_deg = " + std::to_string(options.tick_step_deg) +
                           " must divide 360 and lie in [10, 180]; used 30");
    layout.tick_step_deg = 30;
  }
  // the rings: every muscle group any dial stimulates or has a policy curve for
  std::array<bool, kMuscleGroupCount> shown{};
  std::array<bool, kMuscleGroupCount> band{};
  for (size_t k = 0; k < patterns.size(); ++k) {
    const DialPattern& p = patterns[k];
    std::vector<StimulationWindow> windows = p.pattern.muscles;
    windows.insert(windows.end(), p.pattern.left_muscles.begin(), p.pattern.left_muscles.end());
    for (const StimulationWindow& w : windows) {
      if (drawableWindow(w)) {
        shown[static_cast<size_t>(w.muscle)] = true;
      } else {
        layout.notes.push_back("note: " + dialName(p, k) + ": " + muscleName(w.muscle) +
                               " window ON " + describe(w.on_deg) + ", OFF " + describe(w.off_deg) +
                               " deg is empty or not finite; not drawn");
      }
    }
    for (size_t m = 0; m < kMuscleGroupCount; ++m) {
      const auto& curve = p.policy_curve[m];
      if (curve.empty()) continue;
      if (curve.size() < 2) {
        layout.notes.push_back("note: " + dialName(p, k) + ": policy curve of " +
                               muscleName(static_cast<MuscleGroup>(m)) +
                               " needs at least 2 bins; not drawn");
        continue;
      }
      shown[m] = band[m] = true;
      const auto bad = std::count_if(curve.begin(), curve.end(), [](double v) {
        return !std::isfinite(v) || v < 0.0 || v > 1.0;
      });
      if (bad > 0) {
        layout.notes.push_back("note: " + dialName(p, k) + ": " + std::to_string(bad) +
                               " policy intensities of " + muscleName(static_cast<MuscleGroup>(m)) +
                               " outside [0, 1] or not finite; drawn clamped (non-finite as 0)");
      }
    }
  }
  const std::vector<DialRing> rings =
      layoutRings(kRadius, kHubRadius, shown, band, options.show_left);
  const auto max_columns = static_cast<size_t>(std::max(1, options.columns));
  const size_t columns = std::clamp<size_t>(patterns.size(), 1, max_columns);
  const size_t rows = patterns.empty() ? 1 : (patterns.size() + columns - 1) / columns;
  const double top = options.title.empty() ? 12.0 : 48.0;
  const double cell_h = cellHeight(std::max<size_t>(1, rings.size()));
  for (size_t k = 0; k < patterns.size(); ++k) {
    const double col = static_cast<double>(k % columns), row = static_cast<double>(k / columns);
    DialFrame f;
    f.centre = {kCellWidth * (col + 0.5), top + row * cell_h + kLabelBand + kTickSpace + kRadius};
    f.radius = kRadius;
    f.rings = rings;
    layout.dials.push_back(f);
  }
  if (patterns.empty()) layout.notes.push_back("note: no pattern to show");
  const bool any_band = std::any_of(band.begin(), band.end(), [](bool b) { return b; });
  const double legend_rows = 3.0 + (any_band ? 1.0 : 0.0);
  layout.width = kCellWidth * static_cast<double>(columns);
  layout.height = top + cell_h * static_cast<double>(rows) + kLegendRow * legend_rows + 8.0 +
                  kNoteRow * static_cast<double>(noteLines(layout.notes, layout.width).size());
  return layout;
}

namespace {

void drawTicks(SvgDocument& doc, const DialFrame& f, int step_deg) {
  TextStyle style;
  style.size = 13.0;
  style.anchor = "middle";
  for (int a = 0; a < 360; a += 10) {
    const bool major = a % step_deg == 0;
    doc.line(dialPoint(f.centre, f.radius + 3.0, a),
             dialPoint(f.centre, f.radius + (major ? 11.0 : 7.0), a), kInkColour,
             major ? 1.5 : 1.0);
  }
  for (int a = 0; a < 360; a += step_deg) {
    const Point p = dialPoint(f.centre, f.radius + 26.0, a);
    doc.text({p.x, p.y + 4.5}, std::to_string(a) + kDeg, style);
  }
}

// The pedalling direction: a clockwise arrow in the hub.
void drawDirectionArrow(SvgDocument& doc, const DialFrame& f) {
  const double r = kHubRadius * 0.6;
  PathData arc;
  arc.moveTo(dialPoint(f.centre, r, -50.0)).arcTo(r, false, true, dialPoint(f.centre, r, 38.0));
  doc.path(arc, {{"fill", "none"}, {"stroke", "#777777"}, {"stroke-width", "2"}});
  PathData head;
  head.moveTo(dialPoint(f.centre, r, 62.0))
      .lineTo(dialPoint(f.centre, r - 5.0, 38.0))
      .lineTo(dialPoint(f.centre, r + 5.0, 38.0))
      .close();
  doc.path(head, {{"fill", "#777777"}});
}

void drawTrack(SvgDocument& doc, const DialFrame& f, double inner, double outer) {
  if (outer <= inner) return;
  doc.circle(
      f.centre, (inner + outer) / 2.0,
      {{"fill", "none"}, {"stroke", "#EDEDED"}, {"stroke-width", formatNumber(outer - inner)}});
}

void drawBand(SvgDocument& doc, const DialFrame& f, const DialRing& r,
              const std::vector<double>& curve, const std::string& id) {
  const double width = r.band_outer - r.band_inner - 2.0;  // 2 units of air to the right arc
  const double base = r.band_inner;
  doc.circle(f.centre, base, {{"fill", "none"}, {"stroke", "#C8C8C8"}, {"stroke-width", "1"}});
  // outer edge through the bin centres, back along the base circle at the same angles
  const double bin_deg = 360.0 / static_cast<double>(curve.size());
  PathData d;
  for (size_t b = 0; b <= curve.size(); ++b) {
    const size_t i = b % curve.size();
    const double v = std::isfinite(curve[i]) ? std::clamp(curve[i], 0.0, 1.0) : 0.0;
    const Point p = dialPoint(f.centre, base + v * width, (static_cast<double>(i) + 0.5) * bin_deg);
    if (b == 0) {
      d.moveTo(p);
    } else {
      d.lineTo(p);
    }
  }
  for (size_t b = 0; b <= curve.size(); ++b) {
    const size_t i = (curve.size() - b) % curve.size();
    d.lineTo(dialPoint(f.centre, base, (static_cast<double>(i) + 0.5) * bin_deg));
  }
  d.close();
  doc.path(d, {{"id", id},
               {"fill", muscleColour(r.muscle)},
               {"fill-opacity", "0.55"},
               {"stroke", muscleColour(r.muscle)},
               {"stroke-width", "1"}});
  doc.circle(f.centre, base + 0.5 * width,
             {{"fill", "none"},
              {"stroke", "#555555"},
              {"stroke-width", "1"},
              {"stroke-dasharray", "3 3"}});
}

void drawDial(SvgDocument& doc, const DialPattern& p, const DialFrame& f, size_t k,
              const DialLayout& layout, bool show_left) {
  const std::string prefix = "dial" + std::to_string(k) + "-";
  doc.openGroup({{"id", "dial" + std::to_string(k)}});
  TextStyle label_style;
  label_style.size = 17.0;
  label_style.bold = true;
  label_style.anchor = "middle";
  const double label_y = f.centre.y - f.radius - kTickSpace - 10.0;
  doc.text({f.centre.x, label_y}, fitText(p.label, kCellWidth - 20.0, 17.0), label_style);
  // tracks and angle grid under the arcs
  for (const DialRing& r : f.rings) {
    drawTrack(doc, f, r.right_inner, r.right_outer);
    if (show_left) drawTrack(doc, f, r.left_inner, r.left_outer);
  }
  const double grid_inner = f.rings.empty() ? kHubRadius : f.rings.back().right_inner;
  for (int a = 0; a < 360; a += layout.tick_step_deg) {
    doc.line(dialPoint(f.centre, grid_inner, a), dialPoint(f.centre, f.radius, a), "#D5D5D5", 1.0);
  }
  for (const DialRing& r : f.rings) {
    const std::string id = prefix + toString(r.muscle);
    const auto m = static_cast<size_t>(r.muscle);
    if (r.band_outer > r.band_inner && p.policy_curve[m].size() >= 2) {
      drawBand(doc, f, r, p.policy_curve[m], id + "-policy");
    }
    const StimulationWindow* w = p.pattern.window(r.muscle);
    if (w != nullptr && drawableWindow(*w)) {
      const double on = wrapDegrees(w->on_deg), off = wrapDegrees(w->off_deg);
      doc.path(annularSector(f.centre, r.right_inner, r.right_outer, on, off),
               {{"id", id + "-right"}, {"fill", muscleColour(r.muscle)}});
    }
    const StimulationWindow* left = p.pattern.window(Leg::left, r.muscle);
    if (show_left && r.left_outer > r.left_inner && left != nullptr && drawableWindow(*left)) {
      // the left leg's window, in its own crank angle, drawn where the right crank is
      doc.path(annularSector(f.centre, r.left_inner, r.left_outer,
                             wrapDegrees(wrapDegrees(left->on_deg) + 180.0),
                             wrapDegrees(wrapDegrees(left->off_deg) + 180.0)),
               {{"id", id + "-left"}, {"fill", muscleColour(r.muscle)}, {"fill-opacity", "0.4"}});
    }
  }
  drawTicks(doc, f, layout.tick_step_deg);
  drawDirectionArrow(doc, f);
  // the numbers under the dial
  TextStyle info_style;
  info_style.size = 13.0;
  const double info_x = f.centre.x - kCellWidth / 2.0 + 40.0;
  double y = f.centre.y + f.radius + kTickSpace + 16.0;
  if (f.rings.empty()) {
    doc.text({info_x, y}, "no stimulated muscle", info_style);
  }
  for (const DialRing& r : f.rings) {
    doc.rect(info_x, y - 11.0, 12.0, 12.0, muscleColour(r.muscle));
    std::string line = muscleName(r.muscle) + ": ";
    const StimulationWindow* w = p.pattern.window(r.muscle);
    if (w == nullptr || !drawableWindow(*w)) {
      line += "not stimulated";
    } else {
      line += degrees(wrapDegrees(w->on_deg)) + " \u2192 " + degrees(wrapDegrees(w->off_deg));
      if (w->intensity < 1.0) line += ", intensity " + formatNumber(w->intensity, 2);
      if (w->ramp_deg > 0.0) line += ", ramp " + degrees(w->ramp_deg);
      const StimulationWindow* left = p.pattern.window(Leg::left, r.muscle);
      if (!p.pattern.linked()) {
        line += left == nullptr ? "; left not stimulated"
                                : "; left " + degrees(wrapDegrees(left->on_deg)) + " \u2192 " +
                                      degrees(wrapDegrees(left->off_deg));
      }
    }
    doc.text({info_x + 18.0, y}, fitText(line, kCellWidth - 58.0, 13.0), info_style);
    y += kInfoRow;
  }
  doc.closeGroup();
}

}  // namespace

std::string patternDialSvg(const std::vector<DialPattern>& patterns, const DialOptions& options) {
  const DialLayout layout = layoutDials(patterns, options);
  SvgDocument doc(layout.width, layout.height);
  doc.rect(0.0, 0.0, layout.width, layout.height, "#FFFFFF");
  if (!options.title.empty()) {
    TextStyle title_style;
    title_style.size = 19.0;
    title_style.bold = true;
    title_style.anchor = "middle";
    doc.text({layout.width / 2.0, 30.0}, fitText(options.title, layout.width - 20.0, 19.0),
             title_style, {{"id", "title"}});
  }
  for (size_t k = 0; k < patterns.size(); ++k) {
    drawDial(doc, patterns[k], layout.dials[k], k, layout, options.show_left);
  }
  // legend: muscle colours, then how to read the dial
  const std::vector<std::string> notes = noteLines(layout.notes, layout.width);
  double y = layout.height - kNoteRow * static_cast<double>(notes.size()) - 8.0;
  const std::vector<DialRing> rings =
      layout.dials.empty() ? std::vector<DialRing>{} : layout.dials.front().rings;
  const bool any_band = std::any_of(rings.begin(), rings.end(),
                                    [](const DialRing& r) { return r.band_outer > r.band_inner; });
  std::vector<std::string> lines = {"solid: right leg; light, inner: left leg (+180\u00B0)",
                                    "0\u00B0 = right pedal at top; clockwise = forward"};
  if (!options.show_left) lines[0] = "right leg ON intervals (left leg = right + 180\u00B0)";
  if (any_band) lines.push_back("band: policy intensity; dashed circle = 0.5");
  y -= kLegendRow * static_cast<double>(lines.size());
  doc.openGroup({{"id", "legend"}});
  TextStyle style;
  style.size = 13.0;
  double x = 16.0;
  for (const DialRing& r : rings) {
    doc.rect(x, y - 11.0, 12.0, 12.0, muscleColour(r.muscle));
    doc.text({x + 17.0, y}, muscleName(r.muscle), style);
    x += 17.0 + estimateTextWidth(muscleName(r.muscle), 13.0) + 18.0;
  }
  for (const std::string& line : lines) {
    y += kLegendRow;
    doc.text({16.0, y}, fitText(line, layout.width - 24.0, 13.0), style);
  }
  doc.closeGroup();
  if (!notes.empty()) {
    doc.openGroup({{"id", "notes"}});
    TextStyle note_style;
    note_style.size = 12.0;
    note_style.fill = "#555555";
    for (const std::string& line : notes) {
      y += kNoteRow;
      doc.text({8.0, y}, line, note_style);
    }
    doc.closeGroup();
  }
  return doc.str();
}

}  // namespace fes::plot
