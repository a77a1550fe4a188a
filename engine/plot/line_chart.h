#pragma once
// A line chart as SVG: x/y axes with "nice" ticks, several named series, shaded x-regions
// and reference lines, a legend, a title and axis labels with units. Non-finite points
// break a line into pieces; a series without finite points is skipped; either way a note
// under the chart says so. Lines are clipped to the plot area here (Qt SVG 6.4 ignores
// clipPath), so fixed axis limits never let a line run over the labels.
#include <optional>
#include <string>
#include <vector>

#include "plot/svg_document.h"

namespace fes::plot {

// Tick values for one axis: multiples of step = {1, 2, 5} x 10^k.
struct NiceTicks {
  double lo = 0.0;    // first tick (and, on an automatic axis, the axis minimum)
  double hi = 1.0;    // last tick
  double step = 0.2;  // distance between ticks
  int decimals = 1;   // digits after the point that show every tick exactly
  std::vector<double> values;
};

// The finest {1,2,5} x 10^k step whose ticks cover [data_min, data_max]
// in at most `max_intervals` intervals; lo/hi are the covering multiples of the step
// (0-53.7 -> 0, 10, ..., 60). Equal bounds are widened; non-finite bounds give 0-1.
NiceTicks niceTicks(double data_min, double data_max, int max_intervals = 6);
// Ticks inside a fixed range [axis_min, axis_max] (the range itself is kept).
NiceTicks ticksWithin(double axis_min, double axis_max, int max_intervals = 6);

struct Axis {
  std::string label;          // "Cadence"
  std::string unit;           // "RPM"; empty: no parentheses
  std::optional<double> min;  // fixed limits; automatic (nice, from the data) when unset
  std::optional<double> max;
  bool include_zero = false;  // automatic range reaches 0
  int max_intervals = 6;
};

struct Series {
  std::string name;  // legend text; empty: not in the legend
  std::vector<double> x;
  std::vector<double> y;
  std::string colour;  // empty: palette colour by position
  double stroke_width = 2.0;
  bool line = true;
  bool markers = false;  // a dot at every point
  double opacity = 1.0;
};

// A shaded band over an x-interval, e.g. a discarded warm-up or assisted period.
struct Region {
  double x_from = 0.0;
  double x_to = 0.0;
  std::string label;
  std::string colour;  // empty: grey
};

// A dashed line at a fixed x (vertical) or y (horizontal), e.g. "plateau", "target".
struct ReferenceLine {
  bool vertical = true;
  double value = 0.0;
  std::string label;
  std::string colour;  // empty: dark grey
};

struct LineChart {
  std::string title;
  Axis x;
  Axis y;
  std::vector<Series> series;
  std::vector<Region> regions;
  std::vector<ReferenceLine> reference_lines;
  double width = 800.0;  // SVG user units; the PNG export scales
  double height = 480.0;
};

// Where things go: the plot area in SVG units, the axis ranges and ticks, the notes.
struct ChartFrame {
  double left = 0.0, top = 0.0, width = 0.0, height = 0.0;  // plot area
  double x_min = 0.0, x_max = 1.0, y_min = 0.0, y_max = 1.0;
  NiceTicks x_ticks, y_ticks;
  std::vector<std::string> notes;  // skipped or repaired data, shown under the chart
  double legend_left = 0.0;        // 0: no legend
  [[nodiscard]] Point toPixel(double x, double y) const;
};

ChartFrame layoutChart(const LineChart& chart);
std::string renderSvg(const LineChart& chart);

// "Cadence (RPM)", or just the label without a unit.
std::string axisTitle(const Axis& axis);

}  // namespace fes::plot
