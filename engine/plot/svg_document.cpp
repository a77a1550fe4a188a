#include "plot/svg_document.h"

#include <array>
#include <charconv>
#include <cmath>

namespace fes::plot {

std::string formatNumber(double value, int decimals) {
  if (!std::isfinite(value)) return "0";
  if (decimals < 0) decimals = 0;
  if (decimals > 9) decimals = 9;
  std::array<char, 400> buffer{};  // fixed notation of the largest double fits
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value,
                                       std::chars_format::fixed, decimals);
  if (ec != std::errc()) return "0";
  std::string text(buffer.data(), end);
  // trim trailing zeros after the point, then the point itself
  if (text.find('.') != std::string::npos) {
    while (text.back() == '0') text.pop_back();
    if (text.back() == '.') text.pop_back();
  }
  if (text == "-0") return "0";
  return text;
}

std::string escapeXml(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default: {
        const auto byte = static_cast<unsigned char>(c);
        // XML 1.0 allows only tab, newline and carriage return below 0x20
        if (byte < 0x20 && c != '\t' && c != '\n' && c != '\r') {
          out += '?';
        } else {
          out += c;
        }
      }
    }
  }
  return out;
}

double estimateTextWidth(std::string_view text, double font_size) {
  int code_points = 0;
  for (const char c : text) {
    // continuation bytes 10xxxxxx do not start a code point
    if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) ++code_points;
  }
  return 0.58 * font_size * code_points;  // DejaVu Sans averages a little over half an em
}

std::string fitText(const std::string& text, double width, double font_size) {
  if (estimateTextWidth(text, font_size) <= width) return text;
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    size_t next = i + 1;  // the whole UTF-8 code point starting at i
    while (next < text.size() && (static_cast<unsigned char>(text[next]) & 0xC0) == 0x80) ++next;
    const std::string candidate = out + text.substr(i, next - i);
    if (estimateTextWidth(candidate + "...", font_size) > width) break;
    out = candidate;
    i = next;
  }
  return out + "...";
}

std::vector<std::string> wrapText(const std::string& text, double width, double font_size) {
  std::vector<std::string> lines;
  std::string line;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(' ', start);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(start, end - start);
    const std::string joined = line.empty() ? word : line + " " + word;
    if (line.empty() || estimateTextWidth(joined, font_size) <= width) {
      line = joined;
    } else {
      lines.push_back(fitText(line, width, font_size));
      line = word;
    }
    start = end + 1;
  }
  if (!line.empty() || lines.empty()) lines.push_back(fitText(line, width, font_size));
  return lines;
}

void PathData::point(Point p) {
  d_ += formatNumber(p.x);
  d_ += ' ';
  d_ += formatNumber(p.y);
}

PathData& PathData::moveTo(Point p) {
  if (!d_.empty()) d_ += ' ';
  d_ += "M ";
  point(p);
  return *this;
}

PathData& PathData::lineTo(Point p) {
  d_ += " L ";
  point(p);
  return *this;
}

PathData& PathData::arcTo(double radius, bool large_arc, bool sweep_clockwise, Point p) {
  d_ += " A ";
  d_ += formatNumber(radius);
  d_ += ' ';
  d_ += formatNumber(radius);
  d_ += " 0 ";
  d_ += large_arc ? '1' : '0';
  d_ += ' ';
  d_ += sweep_clockwise ? '1' : '0';
  d_ += ' ';
  point(p);
  return *this;
}

PathData& PathData::close() {
  d_ += " Z";
  return *this;
}

SvgDocument::SvgDocument(double width, double height) : width_(width), height_(height) {}

void SvgDocument::indent() { body_.append(static_cast<size_t>(2 * depth_), ' '); }

namespace {

void appendAttributes(std::string& out, const Attributes& attributes) {
  for (const auto& [name, value] : attributes) {
    out += ' ';
    out += name;
    out += "=\"";
    out += escapeXml(value);
    out += '"';
  }
}

}  // namespace

void SvgDocument::element(const std::string& name, const Attributes& attributes) {
  indent();
  body_ += '<';
  body_ += name;
  appendAttributes(body_, attributes);
  body_ += "/>\n";
}

void SvgDocument::openGroup(const Attributes& attributes) {
  indent();
  body_ += "<g";
  appendAttributes(body_, attributes);
  body_ += ">\n";
  ++depth_;
}

void SvgDocument::closeGroup() {
  if (depth_ <= 1) return;
  --depth_;
  indent();
  body_ += "</g>\n";
}

void SvgDocument::rect(double x, double y, double width, double height, const std::string& fill,
                       const Attributes& extra) {
  Attributes a = {{"x", formatNumber(x)},
                  {"y", formatNumber(y)},
                  {"width", formatNumber(width)},
                  {"height", formatNumber(height)},
                  {"fill", fill}};
  a.insert(a.end(), extra.begin(), extra.end());
  element("rect", a);
}

void SvgDocument::line(Point from, Point to, const std::string& stroke, double stroke_width,
                       const Attributes& extra) {
  Attributes a = {{"x1", formatNumber(from.x)}, {"y1", formatNumber(from.y)},
                  {"x2", formatNumber(to.x)},   {"y2", formatNumber(to.y)},
                  {"stroke", stroke},           {"stroke-width", formatNumber(stroke_width)}};
  a.insert(a.end(), extra.begin(), extra.end());
  element("line", a);
}

void SvgDocument::polyline(const std::vector<Point>& points, const std::string& stroke,
                           double stroke_width, const Attributes& extra) {
  std::string list;
  for (const Point& p : points) {
    if (!list.empty()) list += ' ';
    list += formatNumber(p.x);
    list += ',';
    list += formatNumber(p.y);
  }
  Attributes a = {{"points", list},
                  {"fill", "none"},
                  {"stroke", stroke},
                  {"stroke-width", formatNumber(stroke_width)},
                  {"stroke-linejoin", "round"},
                  {"stroke-linecap", "round"}};
  a.insert(a.end(), extra.begin(), extra.end());
  element("polyline", a);
}

void SvgDocument::path(const PathData& d, const Attributes& attributes) {
  Attributes a = {{"d", d.str()}};
  a.insert(a.end(), attributes.begin(), attributes.end());
  element("path", a);
}

void SvgDocument::circle(Point centre, double radius, const Attributes& attributes) {
  Attributes a = {
      {"cx", formatNumber(centre.x)}, {"cy", formatNumber(centre.y)}, {"r", formatNumber(radius)}};
  a.insert(a.end(), attributes.begin(), attributes.end());
  element("circle", a);
}

void SvgDocument::text(Point anchor, std::string_view content, const TextStyle& style,
                       const Attributes& extra) {
  Attributes a = {{"x", formatNumber(anchor.x)},
                  {"y", formatNumber(anchor.y)},
                  {"font-size", formatNumber(style.size)},
                  {"text-anchor", style.anchor},
                  {"fill", style.fill}};
  if (style.bold) a.emplace_back("font-weight", "bold");
  if (style.rotate_deg != 0.0) {
    a.emplace_back("transform", "rotate(" + formatNumber(style.rotate_deg) + " " +
                                    formatNumber(anchor.x) + " " + formatNumber(anchor.y) + ")");
  }
  a.insert(a.end(), extra.begin(), extra.end());
  indent();
  body_ += "<text";
  appendAttributes(body_, a);
  body_ += '>';
  body_ += escapeXml(content);
  body_ += "</text>\n";
}

void SvgDocument::comment(std::string_view text) {
  std::string safe(text);
  for (size_t i = safe.find("--"); i != std::string::npos; i = safe.find("--", i)) {
    safe.replace(i, 2, "- -");
  }
  if (!safe.empty() && safe.back() == '-') safe += ' ';
  indent();
  body_ += "<!-- ";
  body_ += safe;
  body_ += " -->\n";
}

std::string SvgDocument::str() const {
  const std::string w = formatNumber(width_), h = formatNumber(height_);
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.2\" baseProfile=\"tiny\" width=\"" +
         w + "\" height=\"" + h + "\" viewBox=\"0 0 " + w + " " + h +
         "\" font-family=\"DejaVu Sans, Verdana, sans-serif\">\n";
  out += body_;
  for (int d = depth_; d > 1; --d) {
    out.append(static_cast<size_t>(2 * (d - 1)), ' ');
    out += "</g>\n";
  }
  out += "</svg>\n";
  return out;
}

}  // namespace fes::plot
