// PNG export of the engine's SVG plots, offscreen: the size asked for, not blank, text
// drawn, chart data and a dial's ON arc at the pixels the SVG geometry says, clear
// errors, atomic replacement.
#include <gtest/gtest.h>
#include <unistd.h>

#include <QColor>
#include <QCoreApplication>
#include <QGuiApplication>
#include <QImage>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include "plot/line_chart.h"
#include "plot/pattern_dial.h"
#include "plot/report_plots.h"
#include "png_export.h"

namespace {

namespace fs = std::filesystem;
namespace plot = fes::plot;

fs::path tempDir() {
  const fs::path dir = fs::temp_directory_path() / ("fescycle_png_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// removes the test's folder when all tests have run
class TempDirCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(tempDir(), ignored);
  }
};
const auto* const kCleanup = ::testing::AddGlobalTestEnvironment(new TempDirCleanup);

struct Stats {
  double mean = 0.0;
  double variance = 0.0;
  double non_white_fraction = 0.0;
};

Stats greyStats(const QImage& image) {
  double sum = 0.0, sum2 = 0.0;
  long long non_white = 0;
  const long long n = static_cast<long long>(image.width()) * image.height();
  for (int y = 0; y < image.height(); ++y) {
    for (int x = 0; x < image.width(); ++x) {
      const int g = qGray(image.pixel(x, y));
      sum += g;
      sum2 += static_cast<double>(g) * g;
      non_white += g < 250 ? 1 : 0;
    }
  }
  const double mean = sum / static_cast<double>(n);
  return {mean, sum2 / static_cast<double>(n) - mean * mean,
          static_cast<double>(non_white) / static_cast<double>(n)};
}

// Largest channel difference between the pixel and `expected`.
int colourDistance(const QImage& image, double x, double y, QColor expected) {
  const QColor c =
      image.pixelColor(static_cast<int>(std::floor(x)), static_cast<int>(std::floor(y)));
  return std::max({std::abs(c.red() - expected.red()), std::abs(c.green() - expected.green()),
                   std::abs(c.blue() - expected.blue())});
}

QColor blend(QColor top, double opacity, QColor under) {
  auto mix = [&](int a, int b) {
    return static_cast<int>(std::lround(opacity * a + (1.0 - opacity) * b));
  };
  return {mix(top.red(), under.red()), mix(top.green(), under.green()),
          mix(top.blue(), under.blue())};
}

plot::LineChart probeChart() {
  plot::LineChart chart;
  chart.title = "PNG probe";
  chart.x = {"Time", "s", 0.0, 10.0, false};
  chart.y = {"Cadence", "RPM", 0.0, 100.0, false};
  plot::Series s;
  s.name = "flat 50 RPM";
  s.x = {0.0, 10.0};
  s.y = {50.0, 50.0};
  s.colour = "#D55E00";
  s.stroke_width = 8.0;
  chart.series = {s};
  return chart;
}

fes::Pattern quadPattern() {
  fes::Pattern p;
  p.name = "probe";
  p.muscles = {{fes::MuscleGroup::quadriceps, 300.0, 80.0, 1.0},
               {fes::MuscleGroup::hamstrings, 100.0, 200.0, 1.0}};
  return p;
}

TEST(PngExport, ChartAtTheAskedSizeWithDataWhereTheSvgPutsIt) {
  const plot::LineChart chart = probeChart();
  const std::string path = (tempDir() / "chart.png").string();
  ASSERT_EQ(fes::app::writePng(plot::renderSvg(chart), path, 800), "");
  QImage image;
  ASSERT_TRUE(image.load(QString::fromStdString(path)));
  EXPECT_EQ(image.width(), 800);
  EXPECT_EQ(image.height(), 480);
  const Stats stats = greyStats(image);
  EXPECT_GT(stats.variance, 100.0) << "mean " << stats.mean;
  EXPECT_GT(stats.non_white_fraction, 0.01);
  EXPECT_LT(stats.non_white_fraction, 0.5);
  // the 8-unit line at 50 RPM: vermillion at its centre, white 20 px above
  const auto frame = plot::layoutChart(chart);
  const auto p = frame.toPixel(5.0, 50.0);
  EXPECT_LE(colourDistance(image, p.x, p.y, QColor("#D55E00")), 8);
  EXPECT_LE(colourDistance(image, p.x + 3.0, p.y - 20.0, QColor("#FFFFFF")), 8);
  // text was drawn: dark pixels in the title band
  int dark = 0;
  for (int y = 8; y < 34; ++y) {
    for (int x = 300; x < 500; ++x) dark += qGray(image.pixel(x, y)) < 100 ? 1 : 0;
  }
  EXPECT_GT(dark, 100);
  EXPECT_EQ(fs::exists(fs::path(path).parent_path() / ".chart.png.partial"), false);
}

TEST(PngExport, ScalesToTheWidthKeepingTheAspectRatio) {
  const std::string path = (tempDir() / "small.png").string();
  ASSERT_EQ(fes::app::writePng(plot::renderSvg(probeChart()), path, 400), "");
  QImage image(QString::fromStdString(path));
  EXPECT_EQ(image.width(), 400);
  EXPECT_EQ(image.height(), 240);
  // the line is still at the scaled position
  const auto p = plot::layoutChart(probeChart()).toPixel(5.0, 50.0);
  EXPECT_LE(colourDistance(image, p.x / 2.0, p.y / 2.0, QColor("#D55E00")), 8);
}

TEST(PngExport, DialOnArcIsColouredWhereExpected) {
  const std::vector<plot::DialPattern> dials = {{"probe", quadPattern(), {}}};
  const auto layout = plot::layoutDials(dials);
  const std::string path = (tempDir() / "dial.png").string();
  ASSERT_EQ(fes::app::writePng(plot::patternDialSvg(dials), path, 800), "");
  QImage image(QString::fromStdString(path));
  ASSERT_FALSE(image.isNull());
  EXPECT_EQ(image.width(), 800);
  const double scale = 800.0 / layout.width;
  EXPECT_EQ(image.height(), static_cast<int>(std::lround(layout.height * scale)));
  EXPECT_GT(greyStats(image).variance, 100.0);

  const auto& f = layout.dials[0];
  const auto& quad = f.rings[0];
  // a pixel at crank angle `deg` and radius r (SVG units), computed here with trig
  auto at = [&](double deg, double r) {
    const double a = deg * std::numbers::pi / 180.0;
    return std::pair{(f.centre.x + r * std::sin(a)) * scale,
                     (f.centre.y - r * std::cos(a)) * scale};
  };
  const double right_mid = (quad.right_inner + quad.right_outer) / 2.0;
  const double left_mid = (quad.left_inner + quad.left_outer) / 2.0;
  const QColor blue("#0072B2"), track("#EDEDED");
  // inside ON 300 -> 80 deg (through 0 deg, forward): solid blue, including past the wrap
  for (const double deg : {310.0, 350.0, 10.0, 70.0}) {
    const auto [x, y] = at(deg, right_mid);
    EXPECT_LE(colourDistance(image, x, y, blue), 10) << deg << " deg";
  }
  // outside it (the direction matters: 90-290 deg is OFF): the grey track
  for (const double deg : {100.0, 190.0, 280.0}) {
    const auto [x, y] = at(deg, right_mid);
    EXPECT_LE(colourDistance(image, x, y, track), 10) << deg << " deg";
  }
  // the left leg (120 -> 260 deg) on the inner track, 40 % blue over the track
  const QColor light = blend(blue, 0.4, track);
  for (const double deg : {130.0, 190.0, 250.0}) {
    const auto [x, y] = at(deg, left_mid);
    EXPECT_LE(colourDistance(image, x, y, light), 12) << deg << " deg";
  }
  {
    const auto [x, y] = at(10.0, left_mid);
    EXPECT_LE(colourDistance(image, x, y, track), 10);
  }
  // hamstrings 100 -> 200 deg on the next ring: orange
  const auto& ham = f.rings[1];
  const auto [hx, hy] = at(150.0, (ham.right_inner + ham.right_outer) / 2.0);
  EXPECT_LE(colourDistance(image, hx, hy, QColor("#E69F00")), 10);
}

TEST(PngExport, ReportBuildersRender) {
  std::vector<double> returns;
  for (int i = 0; i < 30; ++i) returns.push_back(-40.0 + 2.0 * i);
  const std::string curve = plot::learningCurveSvg(returns, {5, 10, 15, 20, 25, 30},
                                                   {-30.0, -10.0, 0.0, 8.0, 12.0, 13.0});
  const std::string path = (tempDir() / "learning_curve.png").string();
  ASSERT_EQ(fes::app::writePng(curve, path, 800), "");
  EXPECT_GT(greyStats(QImage(QString::fromStdString(path))).variance, 100.0);
}

TEST(PngExport, RejectsBadInputAndKeepsTheOldFile) {
  const fs::path dir = tempDir();
  const std::string svg = plot::renderSvg(probeChart());
  const std::string zero = fes::app::writePng(svg, (dir / "zero.png").string(), 0);
  EXPECT_NE(zero.find("width_px = 0 is outside [16, 8192]"), std::string::npos) << zero;
  EXPECT_FALSE(fs::exists(dir / "zero.png"));
  const std::string broken = fes::app::writePng("<svg", (dir / "broken.png").string(), 100);
  EXPECT_NE(broken.find("could not be parsed"), std::string::npos) << broken;
  EXPECT_FALSE(fs::exists(dir / "broken.png"));
  const std::string nowhere = fes::app::writePng(svg, "/nonexistent-dir/x.png", 100);
  EXPECT_NE(nowhere.find("/nonexistent-dir/x.png: cannot write"), std::string::npos) << nowhere;
  // a second, smaller export replaces the first in one piece
  const std::string path = (dir / "replace.png").string();
  ASSERT_EQ(fes::app::writePng(svg, path, 800), "");
  ASSERT_EQ(fes::app::writePng(svg, path, 200), "");
  EXPECT_EQ(QImage(QString::fromStdString(path)).width(), 200);
  int leftovers = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    leftovers += name.find("replace.png") != std::string::npos && name != "replace.png" ? 1 : 0;
  }
  EXPECT_EQ(leftovers, 0);
}

TEST(PngExport, UsesARunningGuiApplication) {
  int argc = 3;
  char arg0[] = "test", arg1[] = "-platform", arg2[] = "offscreen";
  char* argv[] = {arg0, arg1, arg2, nullptr};
  QGuiApplication app(argc, argv);
  const std::string path = (tempDir() / "under_app.png").string();
  ASSERT_EQ(fes::app::writePng(plot::renderSvg(probeChart()), path, 320), "");
  EXPECT_EQ(QImage(QString::fromStdString(path)).width(), 320);
}

TEST(PngExport, PlainCoreApplicationIsAClearError) {
  int argc = 1;
  char arg0[] = "test";
  char* argv[] = {arg0, nullptr};
  QCoreApplication app(argc, argv);
  const std::string message =
      fes::app::writePng(plot::renderSvg(probeChart()), (tempDir() / "core.png").string(), 320);
  EXPECT_NE(message.find("needs a QGuiApplication"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(tempDir() / "core.png"));
}

TEST(PngExport, CreateApplicationPicksTheKind) {
  int argc = 1;
  char arg0[] = "fescycle";
  char* argv[] = {arg0, nullptr};
  {
    const auto core = fes::app::createApplication(argc, argv, false);
    EXPECT_EQ(qobject_cast<QGuiApplication*>(core.get()), nullptr);
  }
  {
    const auto gui = fes::app::createApplication(argc, argv, true);
    EXPECT_NE(qobject_cast<QGuiApplication*>(gui.get()), nullptr);
    const std::string path = (tempDir() / "created.png").string();
    EXPECT_EQ(fes::app::writePng(plot::renderSvg(probeChart()), path, 160), "");
  }
}

}  // namespace
