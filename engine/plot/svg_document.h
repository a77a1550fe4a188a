#pragma once
// A tiny SVG writer for the report's plots. The engine has no Qt, so plots are SVG text;
// the app turns them into PNG. Output is byte-deterministic: numbers are written with a
// fixed number of decimals by std::to_chars (no locale, no "-0", never "nan"), text is
// escaped, and elements come out in the order they were added.
// Only SVG Tiny 1.2 features are used (Qt SVG renders nothing else): no clipPath, no
// dominant-baseline, no CSS.
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace fes::plot {

struct Point {
  double x = 0.0;
  double y = 0.0;
};

// `value` with `decimals` digits after the point, trailing zeros trimmed ("12.5", "3").
// Non-finite values are written as "0": a plot must never contain "nan" or "inf", and the
// builders skip such data (with a note) before they get here.
std::string formatNumber(double value, int decimals = 2);

// Text for element content and attribute values (always quoted with "): & < > " escaped,
// control characters
// that XML 1.0 forbids replaced by '?'.
std::string escapeXml(std::string_view text);

// Rough width of `text` in a sans-serif font of `font_size` (layout only: legend widths,
// label clearance). Counts UTF-8 code points.
double estimateTextWidth(std::string_view text, double font_size);

// `text` cut to fit `width` (estimated), ending in "..." when cut; whole code points only.
std::string fitText(const std::string& text, double width, double font_size);

// `text` broken at spaces into lines that fit `width` (estimated); a word longer than a
// line is cut with fitText.
std::vector<std::string> wrapText(const std::string& text, double width, double font_size);

// Path data ("d" attribute) built from commands in absolute coordinates.
class PathData {
 public:
  PathData& moveTo(Point p);
  PathData& lineTo(Point p);
  // Elliptical arc with equal radii to `p`; `sweep_clockwise` is SVG's sweep-flag = 1,
  // which on screen (y down) turns clockwise.
  PathData& arcTo(double radius, bool large_arc, bool sweep_clockwise, Point p);
  PathData& close();
  [[nodiscard]] const std::string& str() const { return d_; }
  [[nodiscard]] bool empty() const { return d_.empty(); }

 private:
  void point(Point p);
  std::string d_;
};

using Attributes = std::vector<std::pair<std::string, std::string>>;

struct TextStyle {
  double size = 14.0;
  std::string anchor = "start";  // start | middle | end
  std::string fill = "#222222";
  bool bold = false;
  double rotate_deg = 0.0;  // about the anchor point
};

class SvgDocument {
 public:
  SvgDocument(double width, double height);

  // A generic empty element <name a="v" .../>; attribute values are escaped here.
  void element(const std::string& name, const Attributes& attributes);
  void openGroup(const Attributes& attributes = {});
  void closeGroup();

  void rect(double x, double y, double width, double height, const std::string& fill,
            const Attributes& extra = {});
  void line(Point from, Point to, const std::string& stroke, double stroke_width,
            const Attributes& extra = {});
  void polyline(const std::vector<Point>& points, const std::string& stroke, double stroke_width,
                const Attributes& extra = {});
  void path(const PathData& d, const Attributes& attributes);
  void circle(Point centre, double radius, const Attributes& attributes);
  void text(Point anchor, std::string_view content, const TextStyle& style,
            const Attributes& extra = {});
  void comment(std::string_view text);  // "--" in the text is broken up to stay well-formed

  [[nodiscard]] double width() const { return width_; }
  [[nodiscard]] double height() const { return height_; }
  // The finished document; closes any group left open.
  [[nodiscard]] std::string str() const;

 private:
  void indent();
  double width_;
  double height_;
  std::string body_;
  int depth_ = 1;
};

}  // namespace fes::plot
