// Report plots as SVG: number formatting and escaping, nice ticks on known ranges, the
// data-to-pixel mapping read back from the SVG, dial arc end points against trig done
// here, byte-identical output, XML well-formedness, and NaN / empty data.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "plot/line_chart.h"
#include "plot/pattern_dial.h"
#include "plot/report_plots.h"
#include "plot/svg_document.h"

namespace {

using fes::MuscleGroup;
using fes::Pattern;
using fes::StimulationWindow;
namespace plot = fes::plot;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPixelTolerance = 0.006;  // coordinates are written with 2 decimals

// --- a small XML checker: balanced tags, quoted attributes, escaped text ---------------

bool validEntity(const std::string& s, size_t amp) {
  const size_t semi = s.find(';', amp);
  if (semi == std::string::npos || semi - amp > 8) return false;
  const std::string name = s.substr(amp + 1, semi - amp - 1);
  if (name == "amp" || name == "lt" || name == "gt" || name == "quot" || name == "apos") {
    return true;
  }
  return name.size() >= 2 && name[0] == '#' &&
         std::all_of(name.begin() + 1, name.end(), [](char c) { return std::isdigit(c) != 0; });
}

// Text between tags or inside quotes: no '<', every '&' starts a known entity.
std::string checkText(const std::string& s, size_t from, size_t to) {
  for (size_t i = from; i < to; ++i) {
    if (s[i] == '<') return "raw '<' at " + std::to_string(i);
    if (s[i] == '&' && !validEntity(s, i)) return "bare '&' at " + std::to_string(i);
    const auto byte = static_cast<unsigned char>(s[i]);
    if (byte < 0x20 && s[i] != '\n' && s[i] != '\t' && s[i] != '\r') {
      return "control character at " + std::to_string(i);
    }
  }
  return {};
}

// Empty string = well-formed (for the subset an SVG writer produces).
std::string xmlProblem(const std::string& s) {
  std::vector<std::string> open;
  int roots = 0;
  size_t i = 0;
  if (s.rfind("<?xml", 0) == 0) {
    i = s.find("?>");
    if (i == std::string::npos) return "unterminated prolog";
    i += 2;
  }
  while (i < s.size()) {
    const size_t lt = s.find('<', i);
    const size_t text_end = lt == std::string::npos ? s.size() : lt;
    if (const std::string p = checkText(s, i, text_end); !p.empty()) return p;
    if (open.empty()) {
      for (size_t k = i; k < text_end; ++k) {
        if (!std::isspace(static_cast<unsigned char>(s[k]))) return "text outside the root";
      }
    }
    if (lt == std::string::npos) break;
    if (s.compare(lt, 4, "<!--") == 0) {
      const size_t end = s.find("-->", lt + 4);
      if (end == std::string::npos) return "unterminated comment";
      if (s.substr(lt + 4, end - lt - 4).find("--") != std::string::npos) return "-- in comment";
      i = end + 3;
      continue;
    }
    size_t k = lt + 1;
    const bool closing = k < s.size() && s[k] == '/';
    if (closing) ++k;
    const size_t name_start = k;
    while (k < s.size() && (std::isalnum(static_cast<unsigned char>(s[k])) || s[k] == '-' ||
                            s[k] == ':' || s[k] == '_')) {
      ++k;
    }
    const std::string name = s.substr(name_start, k - name_start);
    if (name.empty()) return "empty tag name at " + std::to_string(lt);
    // attributes: name="value"
    bool self_closing = false;
    while (true) {
      while (k < s.size() && std::isspace(static_cast<unsigned char>(s[k]))) ++k;
      if (k >= s.size()) return "unterminated tag " + name;
      if (s[k] == '>') {
        ++k;
        break;
      }
      if (s[k] == '/' && k + 1 < s.size() && s[k + 1] == '>') {
        self_closing = true;
        k += 2;
        break;
      }
      if (closing) return "attribute in closing tag " + name;
      const size_t attr_start = k;
      while (k < s.size() && s[k] != '=' && !std::isspace(static_cast<unsigned char>(s[k])) &&
             s[k] != '>') {
        ++k;
      }
      if (k == attr_start || k >= s.size() || s[k] != '=') return "attribute without value";
      ++k;
      if (k >= s.size() || s[k] != '"') return "unquoted attribute in " + name;
      const size_t close_quote = s.find('"', k + 1);
      if (close_quote == std::string::npos) return "unterminated attribute";
      if (const std::string p = checkText(s, k + 1, close_quote); !p.empty()) return p;
      k = close_quote + 1;
    }
    if (closing) {
      if (open.empty() || open.back() != name) return "unbalanced </" + name + ">";
      open.pop_back();
    } else if (!self_closing) {
      if (open.empty()) ++roots;
      open.push_back(name);
    } else if (open.empty()) {
      ++roots;
    }
    i = k;
  }
  if (!open.empty()) return "unclosed <" + open.back() + ">";
  if (roots != 1) return "expected one root element, found " + std::to_string(roots);
  return {};
}

// --- reading elements back ------------------------------------------------------------

using AttributeMap = std::map<std::string, std::string>;

AttributeMap attributesAt(const std::string& svg, size_t lt) {
  AttributeMap a;
  const size_t gt = svg.find('>', lt);
  size_t k = svg.find(' ', lt);
  while (k != std::string::npos && k < gt) {
    const size_t eq = svg.find("=\"", k);
    if (eq == std::string::npos || eq > gt) break;
    const size_t end = svg.find('"', eq + 2);
    a[svg.substr(k + 1, eq - k - 1)] = svg.substr(eq + 2, end - eq - 2);
    k = end + 1;
  }
  return a;
}

AttributeMap elementById(const std::string& svg, const std::string& id) {
  const size_t at = svg.find("id=\"" + id + "\"");
  if (at == std::string::npos) return {};
  return attributesAt(svg, svg.rfind('<', at));
}

// The elements named `name` between the start of group `group_id` and its </g>.
std::vector<AttributeMap> elementsInGroup(const std::string& svg, const std::string& group_id,
                                          const std::string& name) {
  std::vector<AttributeMap> out;
  const size_t start = svg.find("<g id=\"" + group_id + "\"");
  if (start == std::string::npos) return out;
  const size_t end = svg.find("</g>", start);
  for (size_t at = svg.find("<" + name + " ", start); at != std::string::npos && at < end;
       at = svg.find("<" + name + " ", at + 1)) {
    out.push_back(attributesAt(svg, at));
  }
  return out;
}

// The contents of the <text> elements of a group, joined by single spaces.
std::string textsInGroup(const std::string& svg, const std::string& group_id) {
  std::string joined;
  const size_t start = svg.find("<g id=\"" + group_id + "\"");
  if (start == std::string::npos) return joined;
  const size_t end = svg.find("</g>", start);
  for (size_t at = svg.find("<text ", start); at != std::string::npos && at < end;
       at = svg.find("<text ", at + 1)) {
    const size_t open_end = svg.find('>', at) + 1;
    if (!joined.empty()) joined += ' ';
    joined += svg.substr(open_end, svg.find("</text>", open_end) - open_end);
  }
  return joined;
}

int countOf(const std::string& haystack, const std::string& needle) {
  int n = 0;
  for (size_t at = haystack.find(needle); at != std::string::npos;
       at = haystack.find(needle, at + 1)) {
    ++n;
  }
  return n;
}

std::vector<std::string> tokens(const std::string& d) {
  std::istringstream in(d);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

double num(const AttributeMap& a, const std::string& key) {
  const auto it = a.find(key);
  return it == a.end() ? kNaN : std::stod(it->second);
}

// Every number-carrying attribute holds only digits, signs, points and path letters.
std::string nonNumericAttribute(const std::string& svg) {
  static const std::vector<std::string> kNumeric = {
      "x", "y",      "x1",    "y1",     "x2", "y2",           "cx",       "cy",
      "r", "points", "width", "height", "d",  "stroke-width", "font-size"};
  for (size_t lt = svg.find('<'); lt != std::string::npos; lt = svg.find('<', lt + 1)) {
    for (const auto& [key, value] : attributesAt(svg, lt)) {
      if (std::find(kNumeric.begin(), kNumeric.end(), key) == kNumeric.end()) continue;
      if (value.find_first_not_of("0123456789.-, MLAZ") != std::string::npos) {
        return key + "=\"" + value + "\"";
      }
    }
  }
  return {};
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](char c) {
    return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  });
  return s;
}

plot::Series series(const std::string& name, std::vector<double> x, std::vector<double> y) {
  plot::Series s;
  s.name = name;
  s.x = std::move(x);
  s.y = std::move(y);
  return s;
}

Pattern quadHamPattern(double quad_on, double quad_off, double ham_on, double ham_off) {
  Pattern p;
  p.name = "test";
  p.muscles = {StimulationWindow{MuscleGroup::quadriceps, quad_on, quad_off, 1.0},
               StimulationWindow{MuscleGroup::hamstrings, ham_on, ham_off, 1.0}};
  return p;
}

// --- the writer -------------------------------------------------------------------------

TEST(SvgDocument, FormatsNumbersDeterministically) {
  EXPECT_EQ(plot::formatNumber(12.5), "12.5");
  EXPECT_EQ(plot::formatNumber(3.0), "3");
  EXPECT_EQ(plot::formatNumber(0.125, 2), "0.12");  // 0.125 is exact: ties to even
  EXPECT_EQ(plot::formatNumber(2.0 / 3.0, 3), "0.667");
  EXPECT_EQ(plot::formatNumber(-0.001), "0");  // no "-0"
  EXPECT_EQ(plot::formatNumber(-1.5), "-1.5");
  EXPECT_EQ(plot::formatNumber(1e20), "100000000000000000000");
  EXPECT_EQ(plot::formatNumber(kNaN), "0");
  EXPECT_EQ(plot::formatNumber(std::numeric_limits<double>::infinity()), "0");
}

TEST(SvgDocument, EscapesText) {
  EXPECT_EQ(plot::escapeXml("a<b & \"c\" 'd'>"), "a&lt;b &amp; &quot;c&quot; 'd'&gt;");
  EXPECT_EQ(plot::escapeXml(std::string("x\x01y\tz")), "x?y\tz");
  EXPECT_EQ(plot::escapeXml("90\u00B0"), "90\u00B0");  // UTF-8 passes through
  EXPECT_EQ(plot::fitText("abcdefghijklmnopqrstuvwxyz", 60.0, 10.0), "abcdefg...");
  EXPECT_EQ(plot::fitText("short", 100.0, 10.0), "short");
}

TEST(SvgDocument, CheckerRejectsBrokenXml) {
  // the checker used below must itself catch what it is there to catch
  EXPECT_EQ(xmlProblem("<svg><g/></svg>"), "");
  EXPECT_NE(xmlProblem("<svg><g></svg>"), "");
  EXPECT_NE(xmlProblem("<svg><text>a < b</text></svg>"), "");
  EXPECT_NE(xmlProblem("<svg><text>a & b</text></svg>"), "");
  EXPECT_NE(xmlProblem("<svg a=1/>"), "");
  EXPECT_NE(xmlProblem("<svg/><svg/>"), "");
}

// --- nice ticks -------------------------------------------------------------------------

TEST(NiceTicks, KnownRanges) {
  const auto t = plot::niceTicks(0.0, 53.7);
  EXPECT_EQ(t.values, (std::vector<double>{0, 10, 20, 30, 40, 50, 60}));
  EXPECT_EQ(t.step, 10.0);
  EXPECT_EQ(t.decimals, 0);

  const auto unit = plot::niceTicks(0.0, 1.0);
  ASSERT_EQ(unit.values.size(), 6u);  // 0, 0.2, ..., 1
  for (size_t i = 0; i < unit.values.size(); ++i) {
    EXPECT_NEAR(unit.values[i], 0.2 * static_cast<double>(i), 1e-15);
  }
  EXPECT_EQ(unit.decimals, 1);

  const auto mixed = plot::niceTicks(-3.2, 7.9);  // step 1 needs 12 intervals, 2 needs 6
  EXPECT_EQ(mixed.values, (std::vector<double>{-4, -2, 0, 2, 4, 6, 8}));

  const auto big = plot::niceTicks(0.0, 15000.0);
  EXPECT_EQ(big.values, (std::vector<double>{0, 5000, 10000, 15000}));

  const auto small = plot::niceTicks(0.0012, 0.0047);
  EXPECT_EQ(small.decimals, 3);
  EXPECT_NEAR(small.lo, 0.001, 1e-18);
  EXPECT_NEAR(small.hi, 0.005, 1e-18);
  EXPECT_EQ(small.values.size(), 5u);

  const auto flat = plot::niceTicks(5.0, 5.0);  // widened around the value
  EXPECT_LT(flat.lo, 5.0);
  EXPECT_GT(flat.hi, 5.0);

  const auto none = plot::niceTicks(kNaN, 3.0);
  EXPECT_EQ(none.lo, 0.0);
  EXPECT_EQ(none.hi, 1.0);
}

TEST(NiceTicks, CoverTheRangeInFewIntervalsWithRoundSteps) {
  // for many ranges: covering, at most 6 intervals, step in {1,2,5} x 10^k, and no finer
  // round step would also fit (the choice is the finest)
  const std::vector<std::pair<double, double>> ranges = {
      {0, 53.7}, {-1, 1}, {12.3, 12.9}, {0, 360}, {-250, 40}, {0.001, 999}, {49.8, 52.4}};
  for (const auto& [lo, hi] : ranges) {
    const auto t = plot::niceTicks(lo, hi);
    EXPECT_LE(t.lo, lo) << lo << ".." << hi;
    EXPECT_GE(t.hi, hi) << lo << ".." << hi;
    const double intervals = (t.hi - t.lo) / t.step;
    EXPECT_LE(intervals, 6.0 + 1e-9) << lo << ".." << hi;
    const double mantissa = t.step / std::pow(10.0, std::floor(std::log10(t.step) + 1e-12));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-9 || std::abs(mantissa - 2) < 1e-9 ||
                std::abs(mantissa - 5) < 1e-9)
        << "step " << t.step;
    const double finer = mantissa < 1.5 ? t.step / 2.0 : mantissa < 3 ? t.step / 2.0 : t.step * 0.4;
    const double finer_intervals = std::ceil(hi / finer - 1e-9) - std::floor(lo / finer + 1e-9);
    EXPECT_GT(finer_intervals, 6.0) << lo << ".." << hi << " step " << t.step;
  }
}

TEST(NiceTicks, WithinFixedLimits) {
  const auto t = plot::ticksWithin(0.15, 0.95);
  EXPECT_EQ(t.lo, 0.15);
  EXPECT_EQ(t.hi, 0.95);
  ASSERT_EQ(t.values.size(), 4u);
  EXPECT_NEAR(t.values.front(), 0.2, 1e-15);
  EXPECT_NEAR(t.values.back(), 0.8, 1e-15);
}

// --- the line chart -------------------------------------------------------------------

TEST(LineChart, DataLandsAtTheComputedPixel) {
  plot::LineChart chart;
  chart.title = "mapping";
  chart.x = {"Time", "s", 0.0, 10.0, false};
  chart.y = {"Cadence", "RPM", 0.0, 100.0, false};
  plot::Series s;
  s.name = "probe";
  s.x = {5.0, 2.0, 10.0, 7.5};
  s.y = {50.0, 80.0, 0.0, 33.3};
  s.markers = true;
  chart.series = {s};
  const std::string svg = plot::renderSvg(chart);
  ASSERT_EQ(xmlProblem(svg), "");

  // the plot area as drawn, then the mapping done here
  const auto area = elementById(svg, "plot-area");
  const double left = num(area, "x"), top = num(area, "y"), w = num(area, "width"),
               h = num(area, "height");
  ASSERT_GT(w, 400.0);
  ASSERT_GT(h, 250.0);
  const auto dots = elementsInGroup(svg, "series-0", "circle");
  ASSERT_EQ(dots.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    const double px = left + (s.x[i] - 0.0) / (10.0 - 0.0) * w;
    const double py = top + h - (s.y[i] - 0.0) / (100.0 - 0.0) * h;
    EXPECT_NEAR(num(dots[i], "cx"), px, kPixelTolerance) << "point " << i;
    EXPECT_NEAR(num(dots[i], "cy"), py, kPixelTolerance) << "point " << i;
  }
  // the frame the library reports agrees with what it drew
  const auto frame = plot::layoutChart(chart);
  EXPECT_NEAR(frame.left, left, kPixelTolerance);
  EXPECT_NEAR(frame.width, w, kPixelTolerance);
  const auto centre = frame.toPixel(5.0, 50.0);
  EXPECT_NEAR(centre.x, left + w / 2.0, kPixelTolerance);
  EXPECT_NEAR(centre.y, top + h / 2.0, kPixelTolerance);
  // the polyline goes through the same points
  const auto lines = elementsInGroup(svg, "series-0", "polyline");
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].at("points").rfind(dots[0].at("cx") + "," + dots[0].at("cy"), 0), 0u);
  // titles with units
  EXPECT_NE(svg.find(">Time (s)</text>"), std::string::npos);
  EXPECT_NE(svg.find(">Cadence (RPM)</text>"), std::string::npos);
  EXPECT_NE(svg.find(">probe</text>"), std::string::npos);
}

TEST(LineChart, AutomaticRangeUsesNiceTicks) {
  plot::LineChart chart;
  chart.x = {"Episode", "", {}, {}, false};
  chart.y = {"Return", "", {}, {}, true};
  chart.series = {series("r", {1, 2, 3, 4}, {10.0, 53.7, 20.0, 5.0})};
  const auto frame = plot::layoutChart(chart);
  EXPECT_EQ(frame.y_min, 0.0);
  EXPECT_EQ(frame.y_max, 60.0);
  EXPECT_EQ(frame.y_ticks.values.size(), 7u);
  const std::string svg = plot::renderSvg(chart);
  for (const char* label : {">0</text>", ">10</text>", ">60</text>"}) {
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  }
  // the highest point touches 53.7 / 60 of the height
  const auto top_point = frame.toPixel(2.0, 53.7);
  EXPECT_NEAR(top_point.y, frame.top + frame.height * (1.0 - 53.7 / 60.0), 1e-9);
}

TEST(LineChart, LinesAreClippedToThePlotArea) {
  plot::LineChart chart;
  chart.y = {"y", "", 0.0, 10.0, false};
  chart.series = {series("overshoot", {0, 1, 2, 3}, {5.0, 20.0, 5.0, -8.0})};
  const std::string svg = plot::renderSvg(chart);
  const auto frame = plot::layoutChart(chart);
  const auto lines = elementsInGroup(svg, "series-0", "polyline");
  ASSERT_FALSE(lines.empty());
  for (const auto& l : lines) {
    std::string pts = l.at("points");
    std::replace(pts.begin(), pts.end(), ',', ' ');
    std::istringstream in(pts);
    for (double x = 0, y = 0; in >> x >> y;) {
      EXPECT_GE(y, frame.top - kPixelTolerance);
      EXPECT_LE(y, frame.top + frame.height + kPixelTolerance);
      EXPECT_GE(x, frame.left - kPixelTolerance);
    }
  }
  // the segment 0->1 leaves the top at y = 10: x = 1/3 of the way
  const double cross_x = frame.toPixel(1.0 / 3.0, 10.0).x;
  EXPECT_NE(
      lines[0].at("points").find(plot::formatNumber(cross_x) + "," + plot::formatNumber(frame.top)),
      std::string::npos);
}

TEST(LineChart, NaNAndEmptySeriesAreSkippedWithANote) {
  plot::LineChart chart;
  chart.title = "gaps";
  chart.x = {"Time", "s", {}, {}, false};
  chart.y = {"Cadence", "RPM", {}, {}, false};
  chart.series = {
      series("gappy", {0, 1, 2, 3, 4, 5}, {1.0, 2.0, kNaN, 4.0, 5.0, 6.0}),
      series("empty", {}, {}),
      series("all bad", {0, 1}, {kNaN, std::numeric_limits<double>::infinity()}),
      series("short", {0, 1, 2}, {3.0, 3.5}),
  };
  chart.regions = {{kNaN, 2.0, "bad region", ""}, {1.0, 2.0, "warm-up", ""}};
  chart.reference_lines = {{true, kNaN, "bad line", ""}};
  const std::string svg = plot::renderSvg(chart);
  EXPECT_EQ(xmlProblem(svg), "");
  EXPECT_EQ(lower(svg).find("nan"), std::string::npos);
  EXPECT_EQ(lower(svg).find("inf"), std::string::npos);
  EXPECT_EQ(nonNumericAttribute(svg), "");
  // the NaN splits "gappy" into two lines; skipped series draw nothing
  EXPECT_EQ(elementsInGroup(svg, "series-0", "polyline").size(), 2u);
  EXPECT_EQ(svg.find("id=\"series-1\""), std::string::npos);
  EXPECT_EQ(svg.find("id=\"series-2\""), std::string::npos);
  EXPECT_EQ(elementsInGroup(svg, "series-3", "polyline").size(), 1u);
  // notes say why
  EXPECT_NE(svg.find("'gappy': 1 of 6 points not finite"), std::string::npos);
  EXPECT_NE(svg.find("'empty' has no finite points; not drawn"), std::string::npos);
  EXPECT_NE(svg.find("'all bad' has no finite points; not drawn"), std::string::npos);
  EXPECT_NE(svg.find("'short' has 3 x and 2 y values"), std::string::npos);
  // skipped series stay out of the legend
  EXPECT_EQ(svg.find(">empty</text>"), std::string::npos);
  EXPECT_NE(svg.find(">gappy</text>"), std::string::npos);
  // five notes: four shown, then a count of the rest
  EXPECT_NE(svg.find("more notes"), std::string::npos);
}

TEST(LineChart, EmptyChartStillRenders) {
  plot::LineChart chart;
  chart.x.min = kNaN;  // a non-finite limit counts as unset
  const std::string svg = plot::renderSvg(chart);
  EXPECT_EQ(xmlProblem(svg), "");
  EXPECT_NE(svg.find(">no data</text>"), std::string::npos);
  EXPECT_NE(svg.find("note: no data to plot"), std::string::npos);
  EXPECT_EQ(nonNumericAttribute(svg), "");
}

TEST(LineChart, EscapesUserText) {
  plot::LineChart chart;
  chart.title = "<b>R&D</b> \"quoted\"";
  chart.x = {"x<y", "m/s", {}, {}, false};
  chart.series = {series(std::string("na\x02me & <co>"), {0, 1}, {0, 1})};
  const std::string svg = plot::renderSvg(chart);
  EXPECT_EQ(xmlProblem(svg), "");
  EXPECT_NE(svg.find("&lt;b&gt;R&amp;D&lt;/b&gt; &quot;quoted&quot;"), std::string::npos);
  EXPECT_EQ(svg.find("<b>"), std::string::npos);
  EXPECT_NE(svg.find("na?me &amp; &lt;co&gt;"), std::string::npos);
}

TEST(LineChart, IdenticalInputGivesIdenticalBytes) {
  auto make = [] {
    plot::LineChart chart;
    chart.title = "determinism";
    for (int k = 0; k < 9; ++k) {  // more series than palette colours: dashes appear
      plot::Series s;
      s.name = "session " + std::to_string(k + 1);
      for (int i = 0; i < 200; ++i) {
        s.x.push_back(0.05 * i);
        s.y.push_back(40.0 + 10.0 * std::sin(0.1 * i + k) + k);
      }
      chart.series.push_back(s);
    }
    chart.regions = {{0.0, 1.5, "warm-up", ""}};
    chart.reference_lines = {{false, 50.0, "target", ""}};
    return chart;
  };
  const std::string a = plot::renderSvg(make()), b = plot::renderSvg(make());
  EXPECT_EQ(a, b);
  EXPECT_EQ(xmlProblem(a), "");
  EXPECT_NE(a.find("stroke-dasharray=\"7 4\""), std::string::npos);  // series 8 and 9
}

// --- the pattern dial -----------------------------------------------------------------

struct ArcPath {
  double x0, y0, r_outer, x1, y1, x2, y2, r_inner, x3, y3;
  int outer_large, outer_sweep, inner_large, inner_sweep;
};

// "M x0 y0 A R R 0 l s x1 y1 L x2 y2 A r r 0 l s x3 y3 Z"
ArcPath parseSector(const std::string& d) {
  const auto t = tokens(d);
  EXPECT_EQ(t.size(), 23u) << d;
  if (t.size() != 23u) return {};
  EXPECT_EQ(t[0], "M");
  EXPECT_EQ(t[3], "A");
  EXPECT_EQ(t[11], "L");
  EXPECT_EQ(t[14], "A");
  EXPECT_EQ(t[22], "Z");
  auto n = [&](size_t i) { return std::stod(t[i]); };
  return {n(1),
          n(2),
          n(4),
          n(9),
          n(10),
          n(12),
          n(13),
          n(15),
          n(20),
          n(21),
          std::stoi(t[7]),
          std::stoi(t[8]),
          std::stoi(t[18]),
          std::stoi(t[19])};
}

// 0 deg at the top, clockwise, y down: written out here, independent of the library
double expectedX(double cx, double r, double deg) {
  return cx + r * std::sin(deg * std::numbers::pi / 180.0);
}
double expectedY(double cy, double r, double deg) {
  return cy - r * std::cos(deg * std::numbers::pi / 180.0);
}

TEST(PatternDial, WrappedArcEndsAtTheExactAngles) {
  const std::vector<plot::DialPattern> dials = {
      {"model-based", quadHamPattern(300.0, 80.0, 100.0, 320.0), {}}};
  const auto layout = plot::layoutDials(dials);
  ASSERT_EQ(layout.dials.size(), 1u);
  const auto& f = layout.dials[0];
  ASSERT_EQ(f.rings.size(), 2u);
  EXPECT_EQ(f.rings[0].muscle, MuscleGroup::quadriceps);  // outermost
  const double cx = f.centre.x, cy = f.centre.y;
  const std::string svg = plot::patternDialSvg(dials);
  ASSERT_EQ(xmlProblem(svg), "");

  // right quadriceps: 300 deg -> 80 deg clockwise through 0 deg, 140 deg: small arc
  const auto& q = f.rings[0];
  const ArcPath right = parseSector(elementById(svg, "dial0-quadriceps-right").at("d"));
  EXPECT_NEAR(right.x0, expectedX(cx, q.right_outer, 300.0), kPixelTolerance);
  EXPECT_NEAR(right.y0, expectedY(cy, q.right_outer, 300.0), kPixelTolerance);
  EXPECT_NEAR(right.x1, expectedX(cx, q.right_outer, 80.0), kPixelTolerance);
  EXPECT_NEAR(right.y1, expectedY(cy, q.right_outer, 80.0), kPixelTolerance);
  EXPECT_NEAR(right.x2, expectedX(cx, q.right_inner, 80.0), kPixelTolerance);
  EXPECT_NEAR(right.y2, expectedY(cy, q.right_inner, 80.0), kPixelTolerance);
  EXPECT_NEAR(right.x3, expectedX(cx, q.right_inner, 300.0), kPixelTolerance);
  EXPECT_NEAR(right.y3, expectedY(cy, q.right_inner, 300.0), kPixelTolerance);
  EXPECT_NEAR(right.r_outer, q.right_outer, kPixelTolerance);
  EXPECT_NEAR(right.r_inner, q.right_inner, kPixelTolerance);
  EXPECT_EQ(right.outer_large, 0);
  EXPECT_EQ(right.outer_sweep, 1);  // clockwise on screen = forward
  EXPECT_EQ(right.inner_large, 0);
  EXPECT_EQ(right.inner_sweep, 0);  // back again
  // the picture: ON is up-left of the centre, OFF right and a little up
  EXPECT_LT(right.x0, cx);
  EXPECT_LT(right.y0, cy);
  EXPECT_GT(right.x1, cx);
  EXPECT_LT(right.y1, cy);

  // left quadriceps: 120 -> 260 deg, on the inner track
  const ArcPath left = parseSector(elementById(svg, "dial0-quadriceps-left").at("d"));
  EXPECT_NEAR(left.x0, expectedX(cx, q.left_outer, 120.0), kPixelTolerance);
  EXPECT_NEAR(left.y0, expectedY(cy, q.left_outer, 120.0), kPixelTolerance);
  EXPECT_NEAR(left.x1, expectedX(cx, q.left_outer, 260.0), kPixelTolerance);
  EXPECT_NEAR(left.y1, expectedY(cy, q.left_outer, 260.0), kPixelTolerance);
  EXPECT_LT(q.left_outer, q.right_inner + 1e-9);
  EXPECT_EQ(elementById(svg, "dial0-quadriceps-left").at("fill-opacity"), "0.4");

  // hamstrings 100 -> 320 deg spans 220 deg: the large arc
  const auto& hm = f.rings[1];
  const ArcPath ham = parseSector(elementById(svg, "dial0-hamstrings-right").at("d"));
  EXPECT_NEAR(ham.x0, expectedX(cx, hm.right_outer, 100.0), kPixelTolerance);
  EXPECT_NEAR(ham.y1, expectedY(cy, hm.right_outer, 320.0), kPixelTolerance);
  EXPECT_EQ(ham.outer_large, 1);
  EXPECT_EQ(ham.outer_sweep, 1);
  EXPECT_LT(hm.right_outer, q.left_inner + 1e-9);  // rings do not overlap

  // the numbers under the dial and twelve tick labels
  EXPECT_NE(svg.find("quadriceps: 300\u00B0 \u2192 80\u00B0"), std::string::npos);
  for (int a = 0; a < 360; a += 30) {
    EXPECT_NE(svg.find(">" + std::to_string(a) + "\u00B0</text>"), std::string::npos) << a;
  }
}

TEST(PatternDial, TickStepAndLeftLegOptions) {
  const std::vector<plot::DialPattern> dials = {{"p", quadHamPattern(300, 80, 100, 320), {}}};
  plot::DialOptions options;
  options.tick_step_deg = 45;
  options.show_left = false;
  std::string svg = plot::patternDialSvg(dials, options);
  EXPECT_NE(svg.find(">45\u00B0</text>"), std::string::npos);
  EXPECT_EQ(svg.find(">30\u00B0</text>"), std::string::npos);
  EXPECT_EQ(svg.find("dial0-quadriceps-left"), std::string::npos);
  options.tick_step_deg = 7;  // does not divide 360
  svg = plot::patternDialSvg(dials, options);
  EXPECT_NE(svg.find(">30\u00B0</text>"), std::string::npos);
  EXPECT_NE(svg.find("tick_step_deg = 7 must divide 360"), std::string::npos);
}

TEST(PatternDial, ThreePatternsSideBySideShareRings) {
  Pattern with_glute = quadHamPattern(290, 70, 110, 240);
  with_glute.muscles.push_back({MuscleGroup::gluteus_maximus, 20.0, 130.0, 0.8});
  const std::vector<plot::DialPattern> dials = {
      {"model-based", quadHamPattern(300, 80, 100, 320), {}},
      {"fine-tuned", with_glute, {}},
      {"EMG-based", quadHamPattern(310, 60, 120, 300), {}}};
  const auto layout = plot::layoutDials(dials);
  ASSERT_EQ(layout.dials.size(), 3u);
  EXPECT_EQ(layout.width, 1200.0);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(layout.dials[k].centre.x, 200.0 + 400.0 * static_cast<double>(k));
    EXPECT_EQ(layout.dials[k].centre.y, layout.dials[0].centre.y);
    ASSERT_EQ(layout.dials[k].rings.size(), 3u);  // glute ring on every dial
  }
  const std::string svg = plot::patternDialSvg(dials);
  EXPECT_EQ(xmlProblem(svg), "");
  EXPECT_NE(svg.find("dial1-gluteus_maximus-right"), std::string::npos);
  EXPECT_EQ(svg.find("dial0-gluteus_maximus-right"), std::string::npos);
  EXPECT_NE(svg.find("gluteus maximus: 20\u00B0 \u2192 130\u00B0, intensity 0.8"),
            std::string::npos);
  EXPECT_NE(svg.find("gluteus maximus: not stimulated"), std::string::npos);
  EXPECT_EQ(svg, plot::patternDialSvg(dials));  // byte-identical
}

TEST(PatternDial, PolicyBandPeaksAtItsBin) {
  plot::DialPattern d{"learned", quadHamPattern(300, 80, 100, 320), {}};
  std::vector<double> curve(72, 0.0);
  curve[10] = 1.0;  // bin 10 covers [50, 55) deg: the peak sits at 52.5 deg
  d.policy_curve[0] = curve;
  const auto layout = plot::layoutDials({d});
  const auto& f = layout.dials[0];
  const auto& ring = f.rings[0];
  ASSERT_GT(ring.band_outer, ring.band_inner);
  EXPECT_GE(ring.band_inner, ring.right_outer - 1e-9);
  const std::string svg = plot::patternDialSvg({d});
  const auto t = tokens(elementById(svg, "dial0-quadriceps-policy").at("d"));
  // vertices "M x y L x y ... Z": find the farthest from the centre
  double best_r = 0.0, best_deg = -1.0;
  int vertices = 0;
  for (size_t i = 0; i + 2 < t.size(); ++i) {
    if (t[i] != "M" && t[i] != "L") continue;
    const double x = std::stod(t[i + 1]) - f.centre.x, y = std::stod(t[i + 2]) - f.centre.y;
    ++vertices;
    const double r = std::hypot(x, y);
    if (r > best_r) {
      best_r = r;
      best_deg = std::atan2(x, -y) * 180.0 / std::numbers::pi;
    }
    // no vertex below the band's base circle
    EXPECT_GE(r, ring.band_inner - 0.01);
  }
  EXPECT_EQ(vertices, 2 * 73);
  EXPECT_NEAR(best_deg, 52.5, 0.01);
  EXPECT_GT(best_r, ring.band_inner + 0.5 * (ring.band_outer - ring.band_inner));
  EXPECT_LE(best_r, ring.band_outer + 0.01);
  EXPECT_NE(svg.find("band: policy intensity"), std::string::npos);
}

TEST(PatternDial, BadWindowsAndCurvesAreNotedNotDrawn) {
  Pattern p = quadHamPattern(kNaN, 80, 100, 100);  // NaN edge, and ON == OFF
  plot::DialPattern d{"broken", p, {}};
  d.policy_curve[0] = {0.2, kNaN, 1.7, 0.4};
  const std::string svg = plot::patternDialSvg({d});
  EXPECT_EQ(xmlProblem(svg), "");
  EXPECT_EQ(lower(svg).find("nan"), std::string::npos);
  EXPECT_EQ(nonNumericAttribute(svg), "");
  EXPECT_EQ(svg.find("dial0-quadriceps-right"), std::string::npos);
  EXPECT_EQ(svg.find("dial0-hamstrings-right"), std::string::npos);
  EXPECT_NE(svg.find("dial0-quadriceps-policy"), std::string::npos);
  // the notes in full, and wrapped into the dial's width in the SVG
  const auto notes = plot::layoutDials({d}).notes;
  ASSERT_EQ(notes.size(), 3u);
  EXPECT_EQ(notes[0],
            "note: 'broken': quadriceps window ON not a number, OFF 80 deg is empty or not "
            "finite; not drawn");
  EXPECT_EQ(notes[1],
            "note: 'broken': hamstrings window ON 100, OFF 100 deg is empty or not "
            "finite; not drawn");
  EXPECT_EQ(notes[2].rfind("note: 'broken': 2 policy intensities of quadriceps outside [0, 1]", 0),
            0u);
  EXPECT_EQ(textsInGroup(svg, "notes"), notes[0] + " " + notes[1] + " " + notes[2]);
  // nothing at all
  const std::string none = plot::patternDialSvg({});
  EXPECT_EQ(xmlProblem(none), "");
  EXPECT_NE(none.find("note: no pattern to show"), std::string::npos);
}

TEST(PatternDial, FullCircleSectorIsTwoHalves) {
  // a sector of 360 deg cannot be one arc: the library draws two halves each way
  const auto d = plot::annularSector({0, 0}, 10, 20, 90.0, 90.0).str();
  EXPECT_EQ(countOf(d, "A "), 4);
  const auto p = plot::dialPoint({100, 100}, 50, 90.0);
  EXPECT_NEAR(p.x, 150.0, 1e-12);
  EXPECT_NEAR(p.y, 100.0, 1e-12);
}

// --- the builders the pipeline calls --------------------------------------------------

TEST(ReportPlots, LearningCurve) {
  std::vector<double> episodes;
  for (int i = 0; i < 20; ++i) episodes.push_back(-50.0 + 5.0 * i + ((i % 3) - 1) * 4.0);
  const std::vector<int> test_episodes = {5, 10, 15, 20};
  const std::vector<double> test_returns = {-20.0, 10.0, 35.0, 36.0};
  plot::LearningCurveOptions options;
  options.plateau_episode = 15;
  options.selected_episode = 20;
  const std::string svg = plot::learningCurveSvg(episodes, test_episodes, test_returns, options);
  EXPECT_EQ(xmlProblem(svg), "");
  EXPECT_EQ(elementsInGroup(svg, "series-0", "polyline").size(), 1u);
  const auto dots = elementsInGroup(svg, "series-1", "circle");
  ASSERT_EQ(dots.size(), 4u);
  // tests every 5 episodes: equally spaced in x; higher return = higher on screen
  const double dx = num(dots[1], "cx") - num(dots[0], "cx");
  EXPECT_GT(dx, 0.0);
  EXPECT_NEAR(num(dots[2], "cx") - num(dots[1], "cx"), dx, 0.02);
  EXPECT_NEAR(num(dots[3], "cx") - num(dots[2], "cx"), dx, 0.02);
  // y in pixels is linear in the return: (y1 - y0) / (y2 - y1) = (10 + 20) / (35 - 10)
  const double y0 = num(dots[0], "cy"), y1 = num(dots[1], "cy"), y2 = num(dots[2], "cy");
  EXPECT_NEAR((y1 - y0) / (y2 - y1), 30.0 / 25.0, 1e-3);
  EXPECT_LT(y1, y0);
  EXPECT_NE(svg.find(">deterministic test</text>"), std::string::npos);
  EXPECT_NE(svg.find(">plateau</text>"), std::string::npos);
  EXPECT_NE(svg.find(">kept policy</text>"), std::string::npos);
  EXPECT_NE(svg.find(">Learning curve (SAC)</text>"), std::string::npos);
}

TEST(ReportPlots, CadenceTraces) {
  std::vector<plot::CadenceTrace> traces(2);
  traces[0].name = "model-based";
  traces[1].name = "fine-tuned";
  for (int i = 0; i <= 600; ++i) {
    const double t = 0.05 * i;
    traces[0].times_s.push_back(t);
    traces[0].cadence_rpm.push_back(49.8 * (1.0 - std::exp(-t / 3.0)));
    traces[1].times_s.push_back(t);
    traces[1].cadence_rpm.push_back(52.4 * (1.0 - std::exp(-t / 3.0)));
  }
  plot::CadenceChartOptions options;
  options.regions = {{0.0, 5.0, "warm-up (discarded)", ""}};
  options.target_rpm = 50.0;
  const std::string svg = plot::cadenceTracesSvg(traces, options);
  EXPECT_EQ(xmlProblem(svg), "");
  EXPECT_NE(svg.find(">Time (s)</text>"), std::string::npos);
  EXPECT_NE(svg.find(">Cadence (RPM)</text>"), std::string::npos);
  EXPECT_NE(svg.find(">target 50 RPM</text>"), std::string::npos);
  EXPECT_NE(svg.find(">warm-up (discarded)</text>"), std::string::npos);
  EXPECT_EQ(elementsInGroup(svg, "series-0", "polyline").size(), 1u);
  EXPECT_EQ(elementsInGroup(svg, "series-1", "polyline").size(), 1u);
  // 0-52.4 RPM and 0-30 s on nice axes
  EXPECT_NE(svg.find(">60</text>"), std::string::npos);
  EXPECT_NE(svg.find(">30</text>"), std::string::npos);
  // series 0 starts at the origin: the bottom-left corner of the plot area
  const auto area = elementById(svg, "plot-area");
  const std::string first = elementsInGroup(svg, "series-0", "polyline")[0].at("points");
  EXPECT_EQ(
      first.rfind(area.at("x") + "," + plot::formatNumber(num(area, "y") + num(area, "height"))),
      0u);
}

TEST(ReportPlots, DialWithPolicyCurve) {
  fes::rl::PolicyCurve curve;
  curve.intensity[0] = std::vector<double>(72, 0.3);
  curve.intensity[1] = std::vector<double>(72, 0.7);
  const auto d = plot::dialPatternWithPolicy("learned", quadHamPattern(300, 80, 100, 320), curve);
  EXPECT_EQ(d.label, "learned");
  EXPECT_EQ(d.policy_curve[0].size(), 72u);
  EXPECT_EQ(d.policy_curve[1][5], 0.7);
  EXPECT_TRUE(d.policy_curve[2].empty());
  const std::string svg = plot::patternDialSvg({d});
  EXPECT_NE(svg.find("dial0-quadriceps-policy"), std::string::npos);
  EXPECT_NE(svg.find("dial0-hamstrings-policy"), std::string::npos);
  EXPECT_EQ(svg.find("dial0-gluteus_maximus"), std::string::npos);
}

}  // namespace
