#include "plot/line_chart.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "plot/palette.h"

namespace fes::plot {

namespace {

// mantissa x 10^exponent, computed so that 3 x 0.1 comes out as the double nearest 0.3
double tickValue(long long index, int mantissa, int exponent) {
  const auto scaled = static_cast<double>(index * mantissa);
  return exponent >= 0 ? scaled * std::pow(10.0, exponent) : scaled / std::pow(10.0, -exponent);
}

struct StepChoice {
  int mantissa = 1;
  int exponent = 0;
  long long first = 0;  // index of the first covering multiple
  long long last = 1;
};

// The finest {1,2,5} x 10^k step covering [lo, hi] in at most max_intervals intervals.
StepChoice chooseStep(double lo, double hi, int max_intervals) {
  constexpr std::array<int, 3> kMantissas = {1, 2, 5};
  constexpr double kSlack = 1e-9;  // in steps: 60.0000000001 still counts as 60
  const double span = hi - lo;
  const int k0 = static_cast<int>(std::floor(std::log10(span / max_intervals))) - 1;
  for (int k = k0; k <= k0 + 4; ++k) {
    for (const int m : kMantissas) {
      const double step = tickValue(1, m, k);
      const auto first = static_cast<long long>(std::floor(lo / step + kSlack));
      auto last = static_cast<long long>(std::ceil(hi / step - kSlack));
      if (last <= first) last = first + 1;
      if (last - first <= max_intervals) return {m, k, first, last};
    }
  }
  return {1, k0 + 5, static_cast<long long>(std::floor(lo / tickValue(1, 1, k0 + 5))),
          static_cast<long long>(std::floor(lo / tickValue(1, 1, k0 + 5))) + 1};
}

// Finite, ordered, and wide enough to divide: equal or nearly equal bounds are widened.
void sanitiseRange(double& lo, double& hi) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = 0.0;
    hi = 1.0;
    return;
  }
  if (lo > hi) std::swap(lo, hi);
  const double magnitude = std::max(std::abs(lo), std::abs(hi));
  if (hi - lo <= magnitude * 1e-9) {
    const double pad = magnitude > 0.0 ? 0.1 * magnitude : 1.0;
    lo -= pad;
    hi += pad;
  }
}

}  // namespace

NiceTicks niceTicks(double data_min, double data_max, int max_intervals) {
  sanitiseRange(data_min, data_max);
  max_intervals = std::clamp(max_intervals, 1, 50);
  const StepChoice c = chooseStep(data_min, data_max, max_intervals);
  NiceTicks ticks;
  ticks.step = tickValue(1, c.mantissa, c.exponent);
  ticks.decimals = std::max(0, -c.exponent);
  for (long long i = c.first; i <= c.last; ++i) {
    ticks.values.push_back(tickValue(i, c.mantissa, c.exponent));
  }
  ticks.lo = ticks.values.front();
  ticks.hi = ticks.values.back();
  return ticks;
}

NiceTicks ticksWithin(double axis_min, double axis_max, int max_intervals) {
  if (!std::isfinite(axis_min) || !std::isfinite(axis_max) || axis_min >= axis_max) {
    return niceTicks(axis_min, axis_max, max_intervals);
  }
  max_intervals = std::clamp(max_intervals, 1, 50);
  const StepChoice c = chooseStep(axis_min, axis_max, max_intervals);
  NiceTicks ticks;
  ticks.step = tickValue(1, c.mantissa, c.exponent);
  ticks.decimals = std::max(0, -c.exponent);
  const double slack = 1e-9 * ticks.step;
  for (long long i = c.first; i <= c.last; ++i) {
    const double v = tickValue(i, c.mantissa, c.exponent);
    if (v >= axis_min - slack && v <= axis_max + slack) ticks.values.push_back(v);
  }
  ticks.lo = axis_min;
  ticks.hi = axis_max;
  return ticks;
}

std::string axisTitle(const Axis& axis) {
  if (axis.unit.empty()) return axis.label;
  return axis.label + " (" + axis.unit + ")";
}

Point ChartFrame::toPixel(double x, double y) const {
  return {left + (x - x_min) / (x_max - x_min) * width,
          top + height - (y - y_min) / (y_max - y_min) * height};
}

namespace {

constexpr double kTitleSize = 19.0;
constexpr double kAxisTitleSize = 15.0;
constexpr double kTickSize = 13.0;
constexpr double kLegendSize = 14.0;
constexpr double kNoteSize = 12.0;
constexpr double kLegendRow = 22.0;
constexpr double kNoteRow = 16.0;
constexpr size_t kMaxNotes = 4;

// The notes as drawn: the first kMaxNotes, then a count of the rest, wrapped to the width.
std::vector<std::string> noteLines(const std::vector<std::string>& notes, double chart_width) {
  std::vector<std::string> lines;
  for (size_t i = 0; i < notes.size() && i < kMaxNotes; ++i) {
    for (std::string& l : wrapText(notes[i], chart_width - 16.0, kNoteSize)) {
      lines.push_back(std::move(l));
    }
  }
  if (notes.size() > kMaxNotes) {
    lines.push_back("note: " + std::to_string(notes.size() - kMaxNotes) + " more notes");
  }
  return lines;
}

size_t pointCount(const Series& s) { return std::min(s.x.size(), s.y.size()); }

bool finitePoint(const Series& s, size_t i) {
  return std::isfinite(s.x[i]) && std::isfinite(s.y[i]);
}

size_t finiteCount(const Series& s) {
  size_t n = 0;
  for (size_t i = 0; i < pointCount(s); ++i) n += finitePoint(s, i) ? 1 : 0;
  return n;
}

std::string seriesLabel(const Series& s, size_t index) {
  return s.name.empty() ? "series " + std::to_string(index + 1) : "'" + s.name + "'";
}

std::string tickLabel(double value, int decimals) { return formatNumber(value, decimals); }

// Liang-Barsky: clips segment a-b to the rectangle; false when nothing is left.
bool clipSegment(Point& a, Point& b, double x0, double y0, double x1, double y1) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  double t0 = 0.0, t1 = 1.0;
  const std::array<double, 4> p = {-dx, dx, -dy, dy};
  const std::array<double, 4> q = {a.x - x0, x1 - a.x, a.y - y0, y1 - a.y};
  for (size_t i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) return false;
  }
  const Point start = a;
  if (t1 < 1.0) b = {start.x + t1 * dx, start.y + t1 * dy};
  if (t0 > 0.0) a = {start.x + t0 * dx, start.y + t0 * dy};
  return true;
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  [[nodiscard]] bool empty() const { return lo > hi; }
};

void resolveAxis(const Axis& axis, Range data, double& out_min, double& out_max, NiceTicks& ticks) {
  if (axis.include_zero) data.add(0.0);
  if (data.empty()) {
    data.lo = 0.0;
    data.hi = 1.0;
  }
  const bool fixed_min = axis.min && std::isfinite(*axis.min);
  const bool fixed_max = axis.max && std::isfinite(*axis.max);
  const double lo = fixed_min ? *axis.min : data.lo;
  const double hi = fixed_max ? *axis.max : data.hi;
  ticks = niceTicks(lo, hi, axis.max_intervals);
  if (!fixed_min && !fixed_max) {
    out_min = ticks.lo;
    out_max = ticks.hi;
    return;
  }
  out_min = fixed_min ? lo : ticks.lo;
  out_max = fixed_max ? hi : ticks.hi;
  ticks = ticksWithin(out_min, out_max, axis.max_intervals);
  out_min = ticks.lo;
  out_max = ticks.hi;
}

struct LegendEntry {
  size_t series = 0;
  std::string text;
};

std::vector<LegendEntry> legendEntries(const LineChart& chart) {
  std::vector<LegendEntry> entries;
  for (size_t i = 0; i < chart.series.size(); ++i) {
    const Series& s = chart.series[i];
    if (!s.name.empty() && finiteCount(s) > 0) entries.push_back({i, s.name});
  }
  return entries;
}

std::string colourOf(const Series& s, size_t index) {
  return s.colour.empty() ? seriesColour(index) : s.colour;
}

}  // namespace

ChartFrame layoutChart(const LineChart& chart) {
  ChartFrame f;
  // data ranges and notes about what cannot be drawn
  Range xr, yr;
  for (size_t i = 0; i < chart.series.size(); ++i) {
    const Series& s = chart.series[i];
    const size_t n = pointCount(s);
    if (s.x.size() != s.y.size()) {
      f.notes.push_back("note: " + seriesLabel(s, i) + " has " + std::to_string(s.x.size()) +
                        " x and " + std::to_string(s.y.size()) + " y values; drew the first " +
                        std::to_string(n));
    }
    const size_t finite = finiteCount(s);
    if (finite == 0) {
      f.notes.push_back("note: " + seriesLabel(s, i) + " has no finite points; not drawn");
      continue;
    }
    if (finite < n) {
      f.notes.push_back("note: " + seriesLabel(s, i) + ": " + std::to_string(n - finite) + " of " +
                        std::to_string(n) + " points not finite; left as gaps");
    }
    for (size_t k = 0; k < n; ++k) {
      if (!finitePoint(s, k)) continue;
      xr.add(s.x[k]);
      yr.add(s.y[k]);
    }
  }
  for (const ReferenceLine& r : chart.reference_lines) {
    if (!std::isfinite(r.value)) {
      f.notes.push_back("note: reference line '" + r.label + "' is not finite; not drawn");
      continue;
    }
    (r.vertical ? xr : yr).add(r.value);
  }
  for (const Region& r : chart.regions) {
    if (!std::isfinite(r.x_from) || !std::isfinite(r.x_to)) {
      f.notes.push_back("note: region '" + r.label + "' has a non-finite edge; not drawn");
    }
  }
  if (xr.empty() && yr.empty()) f.notes.push_back("note: no data to plot");
  resolveAxis(chart.x, xr, f.x_min, f.x_max, f.x_ticks);
  resolveAxis(chart.y, yr, f.y_min, f.y_max, f.y_ticks);

  // margins: title on top, y tick labels and title left, legend right, notes at the bottom
  double widest_tick = 0.0;
  for (const double v : f.y_ticks.values) {
    widest_tick =
        std::max(widest_tick, estimateTextWidth(tickLabel(v, f.y_ticks.decimals), kTickSize));
  }
  const double top = chart.title.empty() ? 18.0 : 48.0;
  const double left = 34.0 + widest_tick + 12.0;
  const size_t note_lines = noteLines(f.notes, chart.width).size();
  const double bottom = 62.0 + kNoteRow * static_cast<double>(note_lines);
  double right = 28.0;
  const auto legend = legendEntries(chart);
  if (!legend.empty()) {
    double widest = 0.0;
    for (const LegendEntry& e : legend) {
      widest = std::max(widest, estimateTextWidth(e.text, kLegendSize));
    }
    right = std::min(18.0 + 32.0 + widest + 12.0, 0.38 * chart.width);
  }
  f.left = left;
  f.top = top;
  f.width = std::max(40.0, chart.width - left - right);
  f.height = std::max(40.0, chart.height - top - bottom);
  f.legend_left = legend.empty() ? 0.0 : f.left + f.width + 18.0;
  return f;
}

namespace {

void drawAxes(SvgDocument& doc, const LineChart& chart, const ChartFrame& f) {
  const double bottom = f.top + f.height, right = f.left + f.width;
  TextStyle tick_style;
  tick_style.size = kTickSize;
  tick_style.fill = kInkColour;
  // grid and tick labels
  doc.openGroup({{"id", "grid"}});
  for (const double v : f.x_ticks.values) {
    const double px = f.toPixel(v, f.y_min).x;
    doc.line({px, f.top}, {px, bottom}, kGridColour, 1.0);
  }
  for (const double v : f.y_ticks.values) {
    const double py = f.toPixel(f.x_min, v).y;
    doc.line({f.left, py}, {right, py}, kGridColour, 1.0);
  }
  doc.closeGroup();
  doc.openGroup({{"id", "axes"}});
  doc.rect(f.left, f.top, f.width, f.height, "none",
           {{"id", "plot-area"}, {"stroke", kInkColour}, {"stroke-width", "1"}});
  tick_style.anchor = "middle";
  for (const double v : f.x_ticks.values) {
    const double px = f.toPixel(v, f.y_min).x;
    doc.line({px, bottom}, {px, bottom + 5.0}, kInkColour, 1.0);
    doc.text({px, bottom + 20.0}, tickLabel(v, f.x_ticks.decimals), tick_style);
  }
  tick_style.anchor = "end";
  for (const double v : f.y_ticks.values) {
    const double py = f.toPixel(f.x_min, v).y;
    doc.line({f.left - 5.0, py}, {f.left, py}, kInkColour, 1.0);
    doc.text({f.left - 8.0, py + 4.5}, tickLabel(v, f.y_ticks.decimals), tick_style);
  }
  TextStyle axis_style;
  axis_style.size = kAxisTitleSize;
  axis_style.anchor = "middle";
  doc.text({f.left + f.width / 2.0, bottom + 44.0}, axisTitle(chart.x), axis_style,
           {{"id", "x-title"}});
  axis_style.rotate_deg = -90.0;
  doc.text({20.0, f.top + f.height / 2.0}, axisTitle(chart.y), axis_style, {{"id", "y-title"}});
  doc.closeGroup();
}

void drawRegions(SvgDocument& doc, const LineChart& chart, const ChartFrame& f) {
  if (chart.regions.empty()) return;
  doc.openGroup({{"id", "regions"}});
  TextStyle label_style;
  label_style.size = 12.0;
  label_style.fill = "#555555";
  for (const Region& r : chart.regions) {
    if (!std::isfinite(r.x_from) || !std::isfinite(r.x_to)) continue;
    const double a = std::clamp(std::min(r.x_from, r.x_to), f.x_min, f.x_max);
    const double b = std::clamp(std::max(r.x_from, r.x_to), f.x_min, f.x_max);
    if (b <= a) continue;
    const double pa = f.toPixel(a, f.y_min).x, pb = f.toPixel(b, f.y_min).x;
    doc.rect(pa, f.top, pb - pa, f.height, r.colour.empty() ? kRegionColour : r.colour,
             {{"fill-opacity", "0.18"}});
    if (!r.label.empty()) {
      doc.text({pa + 4.0, f.top + 15.0}, fitText(r.label, f.left + f.width - pa - 8.0, 12.0),
               label_style);
    }
  }
  doc.closeGroup();
}

void drawSeries(SvgDocument& doc, const Series& s, size_t index, const ChartFrame& f) {
  const size_t n = pointCount(s);
  if (finiteCount(s) == 0) return;
  const std::string colour = colourOf(s, index);
  const double x0 = f.left, y0 = f.top, x1 = f.left + f.width, y1 = f.top + f.height;
  Attributes line_extra;
  if (seriesDashed(index) && s.colour.empty()) line_extra.emplace_back("stroke-dasharray", "7 4");
  if (s.opacity < 1.0) line_extra.emplace_back("stroke-opacity", formatNumber(s.opacity));
  doc.openGroup({{"id", "series-" + std::to_string(index)}});
  if (s.line) {
    std::vector<Point> run;
    auto flush = [&]() {
      if (run.size() >= 2) doc.polyline(run, colour, s.stroke_width, line_extra);
      run.clear();
    };
    for (size_t i = 1; i < n; ++i) {
      if (!finitePoint(s, i - 1) || !finitePoint(s, i)) {
        flush();
        continue;
      }
      Point a = f.toPixel(s.x[i - 1], s.y[i - 1]), b = f.toPixel(s.x[i], s.y[i]);
      if (!clipSegment(a, b, x0, y0, x1, y1)) {
        flush();
        continue;
      }
      // an unclipped end is computed identically for both segments, so == is exact
      if (run.empty() || run.back().x != a.x || run.back().y != a.y) {
        flush();
        run.push_back(a);
      }
      run.push_back(b);
    }
    flush();
  }
  // dots: every point when asked, otherwise only points without a finite neighbour
  // (a line through them would be invisible)
  const double radius = s.markers ? 3.5 : std::max(1.5, s.stroke_width);
  for (size_t i = 0; i < n; ++i) {
    if (!finitePoint(s, i)) continue;
    const bool isolated =
        (i == 0 || !finitePoint(s, i - 1)) && (i + 1 >= n || !finitePoint(s, i + 1));
    if (!s.markers && s.line && !isolated) continue;
    const Point p = f.toPixel(s.x[i], s.y[i]);
    if (p.x < x0 - 0.01 || p.x > x1 + 0.01 || p.y < y0 - 0.01 || p.y > y1 + 0.01) continue;
    Attributes a = {{"fill", colour}};
    if (s.opacity < 1.0) a.emplace_back("fill-opacity", formatNumber(s.opacity));
    doc.circle(p, radius, a);
  }
  doc.closeGroup();
}

void drawReferenceLines(SvgDocument& doc, const LineChart& chart, const ChartFrame& f) {
  if (chart.reference_lines.empty()) return;
  doc.openGroup({{"id", "reference-lines"}});
  TextStyle label_style;
  label_style.size = 12.0;
  label_style.fill = "#444444";
  for (const ReferenceLine& r : chart.reference_lines) {
    if (!std::isfinite(r.value)) continue;
    const std::string colour = r.colour.empty() ? "#555555" : r.colour;
    const Attributes dash = {{"stroke-dasharray", "6 4"}};
    if (r.vertical) {
      if (r.value < f.x_min || r.value > f.x_max) continue;
      const double px = f.toPixel(r.value, f.y_min).x;
      doc.line({px, f.top}, {px, f.top + f.height}, colour, 1.5, dash);
      label_style.anchor = "end";
      label_style.rotate_deg = -90.0;
      if (!r.label.empty()) {
        // a light backing keeps the label readable over the series (it reads upwards,
        // ending at the top of the plot)
        const double w = estimateTextWidth(r.label, label_style.size);
        doc.rect(px - 16.0, f.top + 4.0, 14.0, w + 4.0, "#FFFFFF", {{"fill-opacity", "0.8"}});
        doc.text({px - 5.0, f.top + 6.0}, r.label, label_style);
      }
    } else {
      if (r.value < f.y_min || r.value > f.y_max) continue;
      const double py = f.toPixel(f.x_min, r.value).y;
      doc.line({f.left, py}, {f.left + f.width, py}, colour, 1.5, dash);
      label_style.anchor = "end";
      label_style.rotate_deg = 0.0;
      if (!r.label.empty()) {
        const double w = estimateTextWidth(r.label, label_style.size);
        doc.rect(f.left + f.width - 6.0 - w, py - 17.0, w + 4.0, 14.0, "#FFFFFF",
                 {{"fill-opacity", "0.8"}});
        doc.text({f.left + f.width - 4.0, py - 5.0}, r.label, label_style);
      }
    }
  }
  doc.closeGroup();
}

void drawLegend(SvgDocument& doc, const LineChart& chart, const ChartFrame& f) {
  const auto entries = legendEntries(chart);
  if (entries.empty()) return;
  doc.openGroup({{"id", "legend"}});
  const double text_width = chart.width - f.legend_left - 32.0 - 8.0;
  const auto rows = static_cast<size_t>(std::max(1.0, std::floor(f.height / kLegendRow)));
  TextStyle style;
  style.size = kLegendSize;
  for (size_t k = 0; k < entries.size(); ++k) {
    const double y = f.top + 10.0 + kLegendRow * static_cast<double>(k);
    if (k + 1 == rows && entries.size() > rows) {
      doc.text({f.legend_left, y + 5.0}, "+" + std::to_string(entries.size() - k) + " more", style);
      break;
    }
    const Series& s = chart.series[entries[k].series];
    const std::string colour = colourOf(s, entries[k].series);
    Attributes extra;
    if (seriesDashed(entries[k].series) && s.colour.empty()) {
      extra.emplace_back("stroke-dasharray", "7 4");
    }
    if (s.line) {
      doc.line({f.legend_left, y}, {f.legend_left + 24.0, y}, colour, std::max(2.0, s.stroke_width),
               extra);
    }
    if (s.markers || !s.line) doc.circle({f.legend_left + 12.0, y}, 3.5, {{"fill", colour}});
    doc.text({f.legend_left + 32.0, y + 5.0}, fitText(entries[k].text, text_width, kLegendSize),
             style);
  }
  doc.closeGroup();
}

void drawNotes(SvgDocument& doc, const LineChart& chart, const ChartFrame& f) {
  if (f.notes.empty()) return;
  doc.openGroup({{"id", "notes"}});
  TextStyle style;
  style.size = kNoteSize;
  style.fill = "#555555";
  const std::vector<std::string> lines = noteLines(f.notes, chart.width);
  const double first_y = f.top + f.height + 62.0 + 2.0;
  for (size_t i = 0; i < lines.size(); ++i) {
    doc.text({8.0, first_y + kNoteRow * static_cast<double>(i)}, lines[i], style);
  }
  doc.closeGroup();
}

}  // namespace

std::string renderSvg(const LineChart& chart) {
  const ChartFrame f = layoutChart(chart);
  SvgDocument doc(chart.width, chart.height);
  doc.rect(0.0, 0.0, chart.width, chart.height, "#FFFFFF");
  if (!chart.title.empty()) {
    TextStyle title_style;
    title_style.size = kTitleSize;
    title_style.bold = true;
    title_style.anchor = "middle";
    doc.text({chart.width / 2.0, 28.0}, chart.title, title_style, {{"id", "title"}});
  }
  drawRegions(doc, chart, f);
  drawAxes(doc, chart, f);
  bool any_drawn = false;
  for (size_t i = 0; i < chart.series.size(); ++i) {
    drawSeries(doc, chart.series[i], i, f);
    any_drawn = any_drawn || finiteCount(chart.series[i]) > 0;
  }
  if (!any_drawn) {
    TextStyle empty_style;
    empty_style.size = 16.0;
    empty_style.anchor = "middle";
    empty_style.fill = "#777777";
    doc.text({f.left + f.width / 2.0, f.top + f.height / 2.0}, "no data", empty_style);
  }
  drawReferenceLines(doc, chart, f);
  drawLegend(doc, chart, f);
  drawNotes(doc, chart, f);
  return doc.str();
}

}  // namespace fes::plot
