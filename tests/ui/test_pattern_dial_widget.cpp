// PatternDialWidget, driven as a person would (mouse, keyboard) and read back from its
// pixels: geometry round trips, handle hit-testing, drags and key edits (also across 0°),
// the left leg at +180°, and agreement with the SVG dial of the report.
#include <QPainter>
#include <QSignalSpy>
#include <QSvgRenderer>
#include <QtTest>
#include <cmath>
#include <numbers>

#include "plot/dial_geometry.h"
#include "plot/palette.h"
#include "plot/pattern_dial.h"
#include "widget_test_support.h"
#include "widgets/pattern_dial_widget.h"
#include "widgets/widget_style.h"

using fes::MuscleGroup;
using fes::plot::DialEdge;
using fes::ui::PatternDialWidget;
using Handle = PatternDialWidget::Handle;

namespace {

fes::Pattern quadHam(double q_on, double q_off, double h_on, double h_off) {
  fes::Pattern p;
  p.name = "test";
  p.muscles = {{MuscleGroup::quadriceps, q_on, q_off, 1.0},
               {MuscleGroup::hamstrings, h_on, h_off, 1.0}};
  return p;
}

double circularError(double a, double b) { return std::abs(fes::plot::signedDegrees(a, b)); }

QColor quadColour() { return fes::ui::muscleQColor(MuscleGroup::quadriceps); }

double window(const PatternDialWidget& w, MuscleGroup m, DialEdge edge) {
  const fes::StimulationWindow* win = w.patterns().front().pattern.window(m);
  return edge == DialEdge::on ? win->on_deg : win->off_deg;
}

// mid radius of a ring's right (or left) track
double trackRadius(const fes::plot::DialFrame& f, MuscleGroup m, bool left = false) {
  const fes::plot::DialRing* r = fes::plot::findRing(f, m);
  return left ? (r->left_inner + r->left_outer) / 2.0 : (r->right_inner + r->right_outer) / 2.0;
}

}  // namespace

class TestPatternDialWidget : public QObject {
  Q_OBJECT

  PatternDialWidget* w_ = nullptr;

  void show(QSize size, std::vector<fes::plot::DialPattern> patterns, bool editable) {
    delete w_;
    w_ = new PatternDialWidget;
    w_->setPatterns(patterns);
    w_->setEditable(editable);
    w_->resize(size);
    w_->show();
    QVERIFY(QTest::qWaitForWindowExposed(w_));
  }
  void showDefault() { show({600, 600}, {{"model-based", quadHam(300, 40, 100, 200), {}}}, true); }

 private slots:
  void cleanup() {
    delete w_;
    w_ = nullptr;
  }

  void angleToPixelToAngleRoundTrip() {
    // angles -> whole pixels (as a mouse reports them) -> angles, on the outer right track
    for (const QSize size : {QSize(600, 600), QSize(900, 500), QSize(420, 800), QSize(1200, 700)}) {
      for (int n = 1; n <= 3; ++n) {
        std::vector<fes::plot::DialPattern> ps(static_cast<size_t>(n),
                                               {"p", quadHam(300, 40, 100, 200), {}});
        show(size, ps, false);
        QCOMPARE(w_->dialCount(), n);
        for (int d = 0; d < n; ++d) {
          const auto f = w_->dialFrame(d);
          const double r = trackRadius(f, MuscleGroup::quadriceps);
          if (r < 90.0) continue;  // a whole pixel is > 0.5° only on very small dials
          for (double a = 0.0; a < 360.0; a += 3.7) {
            const QPoint px = w_->pointAt(d, a, r).toPoint();
            const auto info = w_->infoAt(px);
            QVERIFY2(info.has_value(), qPrintable(QStringLiteral("no dial at %1°").arg(a)));
            QCOMPARE(info->dial, d);
            QVERIFY2(circularError(info->hit.angle_deg, a) <= 0.5,
                     qPrintable(QStringLiteral("%1° came back as %2°, size %3x%4")
                                    .arg(a)
                                    .arg(info->hit.angle_deg)
                                    .arg(size.width())
                                    .arg(size.height())));
            QCOMPARE(info->hit.muscle, std::optional(MuscleGroup::quadriceps));
            QCOMPARE(info->hit.left_leg, std::optional(false));
          }
        }
      }
    }
    // and the engine's inverse exactly, scale-free
    for (double a = 0.0; a < 360.0; a += 0.25) {
      const auto p = fes::plot::dialPoint({3.0, -7.0}, 0.01, a);
      QVERIFY(circularError(fes::plot::dialAngle({3.0, -7.0}, p), a) < 1e-9);
    }
  }

  void engineGeometryRules() {
    // the pure functions both dials share (engine/plot/dial_geometry.h)
    using namespace fes::plot;
    QCOMPARE(sweepDegrees(300, 40), 100.0);
    QCOMPARE(sweepDegrees(40, 40), 360.0);
    QCOMPARE(signedDegrees(350, 10), 20.0);
    QCOMPARE(signedDegrees(10, 350), -20.0);
    QCOMPARE(signedDegrees(0, 180), 180.0);
    QCOMPARE(midAngle(300, 40), 350.0);
    const fes::StimulationWindow w{MuscleGroup::quadriceps, 300, 40, 1.0};
    QCOMPARE(moveWindowEdge(w, DialEdge::on, 70).on_deg, 10.0);  // across 0°
    QCOMPARE(moveWindowEdge(w, DialEdge::off, -40).off_deg, 0.0);
    QCOMPARE(moveWindowEdge(w, DialEdge::off, -41).off_deg, 359.0);
    QCOMPARE(moveWindowEdge(w, DialEdge::on, 95).on_deg, 30.0);      // 10° minimum
    QCOMPARE(moveWindowEdge(w, DialEdge::off, 300).off_deg, 290.0);  // 350° maximum
    QCOMPARE(moveWindowEdge(w, DialEdge::on, -1e9).on_deg, 50.0);
    // a window already narrower than the limit is not narrowed further, but may widen
    const fes::StimulationWindow narrow{MuscleGroup::quadriceps, 100, 105, 1.0};
    QCOMPARE(moveWindowEdge(narrow, DialEdge::on, 1).on_deg, 100.0);
    QCOMPARE(moveWindowEdge(narrow, DialEdge::on, -1).on_deg, 99.0);
    // ties between overlapping hit areas go to the earlier handle
    const std::vector<DialHandle> hs = {{MuscleGroup::quadriceps, DialEdge::on, 0, {0, 0}},
                                        {MuscleGroup::quadriceps, DialEdge::off, 0, {10, 0}}};
    QCOMPARE(hitHandle(hs, {5, 0}, 22), std::optional<size_t>(0));
    QCOMPARE(hitHandle(hs, {9, 0}, 22), std::optional<size_t>(1));
    QVERIFY(!hitHandle(hs, {40, 0}, 22).has_value());
    const auto outline = sectorOutline({0, 0}, 10, 20, 350, 10, 1.0);
    QCOMPARE(outline.size(), size_t{42});
    QVERIFY(std::abs(outline.front().y + 20.0 * std::cos(350.0 * std::numbers::pi / 180)) < 1e-12);
    DialFrame f{
        {0, 0},
        100,
        layoutRings(100, 100 * kDialHubFraction, {true, true, false}, {false, false, false}, true)};
    QVERIFY(!hitDial(f, {0, -101}).has_value());
    QCOMPARE(hitDial(f, {0, -95})->muscle, std::optional(MuscleGroup::quadriceps));
    QVERIFY(!hitDial(f, {0, 0}, f.radius * kDialHubFraction).has_value());
  }

  void handleHitTargetsAre44Pixels() {
    showDefault();
    QVERIFY(2.0 * PatternDialWidget::kHandleHitRadius >= 44.0);
    const auto on = w_->handlePosition({MuscleGroup::quadriceps, DialEdge::on});
    QVERIFY(on.has_value());
    // the ON handle of the quadriceps sits on its right track at 300°
    const auto f = w_->dialFrame(0);
    const QPointF expected = w_->pointAt(0, 300.0, trackRadius(f, MuscleGroup::quadriceps));
    QVERIFY(QLineF(*on, expected).length() < 1e-9);

    QTest::mouseClick(w_, Qt::LeftButton, {}, on->toPoint());
    QCOMPARE(w_->selectedHandle(), std::optional(Handle{MuscleGroup::quadriceps, DialEdge::on}));
    // elsewhere (the hub, an empty part of the ring): nothing is selected
    QTest::mouseClick(w_, Qt::LeftButton, {}, QPointF(f.centre.x, f.centre.y).toPoint());
    QVERIFY(!w_->selectedHandle().has_value());
    QTest::mouseClick(w_, Qt::LeftButton, {},
                      w_->pointAt(0, 180.0, trackRadius(f, MuscleGroup::quadriceps)).toPoint());
    QVERIFY(!w_->selectedHandle().has_value());
    // 20 px off the handle's centre still hits it (a 44 px target)
    const QPointF off = w_->pointAt(0, 300.0, trackRadius(f, MuscleGroup::quadriceps) + 20.0);
    QTest::mouseClick(w_, Qt::LeftButton, {}, off.toPoint());
    QCOMPARE(w_->selectedHandle(), std::optional(Handle{MuscleGroup::quadriceps, DialEdge::on}));
    QVERIFY(w_->toolTipTextAt(*on).contains(QStringLiteral("ON at 300°")));
    // not editable: no handles, no selection
    w_->setEditable(false);
    QVERIFY(!w_->handlePosition({MuscleGroup::quadriceps, DialEdge::on}).has_value());
  }

  void dragMovesTheEdgeByTheDraggedAngle() {
    showDefault();
    QSignalSpy spy(w_, &PatternDialWidget::patternEdited);
    const auto f = w_->dialFrame(0);
    const double r = trackRadius(f, MuscleGroup::quadriceps);
    const auto off = w_->handlePosition({MuscleGroup::quadriceps, DialEdge::off});
    QTest::mousePress(w_, Qt::LeftButton, {}, off->toPoint());
    for (double a = 42.0; a <= 65.0; a += 3.0) QTest::mouseMove(w_, w_->pointAt(0, a, r).toPoint());
    QTest::mouseMove(w_, w_->pointAt(0, 65.0, r).toPoint());
    QTest::mouseRelease(w_, Qt::LeftButton, {}, w_->pointAt(0, 65.0, r).toPoint());
    QVERIFY(circularError(window(*w_, MuscleGroup::quadriceps, DialEdge::off), 65.0) <= 1.0);
    QCOMPARE(window(*w_, MuscleGroup::quadriceps, DialEdge::on), 300.0);
    QVERIFY(spy.count() >= 1);
    QCOMPARE(spy.last().at(0).value<fes::Pattern>().window(MuscleGroup::quadriceps)->off_deg,
             window(*w_, MuscleGroup::quadriceps, DialEdge::off));
    // snapped to whole degrees
    const double v = window(*w_, MuscleGroup::quadriceps, DialEdge::off);
    QCOMPARE(v, std::round(v));

    // the ON edge dragged forwards across 0°: 300 -> 350 -> 15
    const auto on = w_->handlePosition({MuscleGroup::quadriceps, DialEdge::on});
    QTest::mousePress(w_, Qt::LeftButton, {}, on->toPoint());
    for (double a = 305.0; a <= 375.0; a += 5.0) {
      QTest::mouseMove(w_, w_->pointAt(0, a, r).toPoint());
    }
    QTest::mouseRelease(w_, Qt::LeftButton, {}, w_->pointAt(0, 15.0, r).toPoint());
    QVERIFY(circularError(window(*w_, MuscleGroup::quadriceps, DialEdge::on), 15.0) <= 1.0);
    // a drag is one undo step
    QTest::keyClick(w_, Qt::Key_Z, Qt::ControlModifier);
    QCOMPARE(window(*w_, MuscleGroup::quadriceps, DialEdge::on), 300.0);
    QTest::keyClick(w_, Qt::Key_Z, Qt::ControlModifier);
    QCOMPARE(window(*w_, MuscleGroup::quadriceps, DialEdge::off), 40.0);
    QVERIFY(!w_->canUndo());
  }

  void dragStopsAtTheMinimumWidth() {
    showDefault();
    const auto f = w_->dialFrame(0);
    const double r = trackRadius(f, MuscleGroup::hamstrings);
    const auto on = w_->handlePosition({MuscleGroup::hamstrings, DialEdge::on});  // 100°
    QTest::mousePress(w_, Qt::LeftButton, {}, on->toPoint());
    for (double a = 105.0; a <= 260.0; a += 5.0) {
      QTest::mouseMove(w_, w_->pointAt(0, a, r).toPoint());
    }
    QTest::mouseRelease(w_, Qt::LeftButton, {}, w_->pointAt(0, 260.0, r).toPoint());
    // OFF at 200°, minimum width 10°: ON stops at 190° however far the pointer goes
    QCOMPARE(window(*w_, MuscleGroup::hamstrings, DialEdge::on), 190.0);
    QCOMPARE(window(*w_, MuscleGroup::hamstrings, DialEdge::off), 200.0);
  }

  void keyboardEditsAndUndo() {
    showDefault();
    w_->setFocus();
    QSignalSpy spy(w_, &PatternDialWidget::patternEdited);
    w_->selectHandle(Handle{MuscleGroup::quadriceps, DialEdge::off});
    for (int i = 0; i < 5; ++i) QTest::keyClick(w_, Qt::Key_Right);
    QCOMPARE(window(*w_, MuscleGroup::quadriceps, DialEdge::off), 45.0);
    QTest::keyClick(w_, Qt::Key_Right, Qt::ShiftModifier);
    QCOMPARE(window(*w_, MuscleGroup::quadriceps, DialEdge::off), 55.0);
    QTest::keyClick(w_, Qt::Key_Down);
    QCOMPARE(window(*w_, MuscleGroup::quadriceps, DialEdge::off), 54.0);
    QTest::keyClick(w_, Qt::Key_Up);
    QCOMPARE(window(*w_, MuscleGroup::quadriceps, DialEdge::off), 55.0);
    QCOMPARE(spy.count(), 8);
    QTest::keyClick(w_, Qt::Key_Z, Qt::ControlModifier);
    QTest::keyClick(w_, Qt::Key_Z, Qt::ControlModifier);
    QTest::keyClick(w_, Qt::Key_Z, Qt::ControlModifier);
    QCOMPARE(window(*w_, MuscleGroup::quadriceps, DialEdge::off), 45.0);
    QCOMPARE(spy.count(), 11);
    for (int i = 0; i < 10; ++i) QTest::keyClick(w_, Qt::Key_Z, Qt::ControlModifier);
    QCOMPARE(window(*w_, MuscleGroup::quadriceps, DialEdge::off), 40.0);

    // Tab / Shift+Tab walk the handles in ring order, ON before OFF
    w_->selectHandle(Handle{MuscleGroup::quadriceps, DialEdge::on});
    QTest::keyClick(w_, Qt::Key_Tab);
    QCOMPARE(w_->selectedHandle(), std::optional(Handle{MuscleGroup::quadriceps, DialEdge::off}));
    QTest::keyClick(w_, Qt::Key_Tab);
    QCOMPARE(w_->selectedHandle(), std::optional(Handle{MuscleGroup::hamstrings, DialEdge::on}));
    QTest::keyClick(w_, Qt::Key_Tab);
    QCOMPARE(w_->selectedHandle(), std::optional(Handle{MuscleGroup::hamstrings, DialEdge::off}));
    QTest::keyClick(w_, Qt::Key_Backtab, Qt::ShiftModifier);
    QCOMPARE(w_->selectedHandle(), std::optional(Handle{MuscleGroup::hamstrings, DialEdge::on}));

    // the minimum width holds: hamstrings OFF 200° moved back 12 x 10° stops at ON + 10°
    w_->selectHandle(Handle{MuscleGroup::hamstrings, DialEdge::off});
    for (int i = 0; i < 12; ++i) QTest::keyClick(w_, Qt::Key_Left, Qt::ShiftModifier);
    QCOMPARE(window(*w_, MuscleGroup::hamstrings, DialEdge::off), 110.0);
    QCOMPARE(window(*w_, MuscleGroup::hamstrings, DialEdge::on), 100.0);
  }

  void wrapAroundWindowAcrossTopDeadCentre() {
    showDefault();
    const auto f = w_->dialFrame(0);
    const double r = trackRadius(f, MuscleGroup::quadriceps);
    QImage img = w_->grab().toImage();
    const auto colourAt = [&](double angle, double radius) {
      const QPointF p = w_->pointAt(0, angle, radius);
      return img.pixelColor(p.toPoint());
    };
    // drawn across 0°: at 330°, 0° (off the TDC wedge: on the track, not the ticks) and 20°
    for (const double a : {310.0, 330.0, 350.0, 0.0, 10.0, 30.0}) {
      QVERIFY2(fes::testing::colourDistance(colourAt(a, r), quadColour()) < 12,
               qPrintable(QStringLiteral("no quadriceps colour at %1°").arg(a)));
    }
    for (const double a : {50.0, 100.0, 180.0, 290.0}) {
      QVERIFY2(fes::testing::colourDistance(colourAt(a, r), quadColour()) > 60,
               qPrintable(QStringLiteral("quadriceps colour at %1°").arg(a)));
    }
    // edited across 0° with the keyboard: ON 300° + 7 x 10° = 10°, OFF 40° -> 0°...
    w_->setFocus();
    w_->selectHandle(Handle{MuscleGroup::quadriceps, DialEdge::on});
    for (int i = 0; i < 7; ++i) QTest::keyClick(w_, Qt::Key_Right, Qt::ShiftModifier);
    QCOMPARE(window(*w_, MuscleGroup::quadriceps, DialEdge::on), 10.0);
    w_->selectHandle(Handle{MuscleGroup::quadriceps, DialEdge::off});
    for (int i = 0; i < 5; ++i) QTest::keyClick(w_, Qt::Key_Left, Qt::ShiftModifier);
    // ... stops at 20° (10° wide)
    QCOMPARE(window(*w_, MuscleGroup::quadriceps, DialEdge::off), 20.0);
    // and OFF back across 0° the other way: ON 10° -> 350° (Left x 20)
    w_->selectHandle(Handle{MuscleGroup::quadriceps, DialEdge::on});
    for (int i = 0; i < 20; ++i) QTest::keyClick(w_, Qt::Key_Left);
    QCOMPARE(window(*w_, MuscleGroup::quadriceps, DialEdge::on), 350.0);
    img = w_->grab().toImage();
    QVERIFY(fes::testing::colourDistance(colourAt(5.0, r), quadColour()) < 12);
    QVERIFY(fes::testing::colourDistance(colourAt(340.0, r), quadColour()) > 60);
  }

  void leftLegArcIsTheRightOnePlus180() {
    showDefault();
    const auto f = w_->dialFrame(0);
    const double rl = trackRadius(f, MuscleGroup::quadriceps, true);
    const double rr = trackRadius(f, MuscleGroup::quadriceps);
    const QImage img = w_->grab().toImage();
    const auto at = [&](double angle, double radius) {
      return img.pixelColor(w_->pointAt(0, angle, radius).toPoint());
    };
    // the left track shows the window at 120°..220°, 40 % of the colour over the track
    const QColor track = at(250.0, rl);
    const QColor expected = fes::ui::mix(track, quadColour(), 0.4);
    for (const double a : {125.0, 170.0, 215.0}) {
      QVERIFY2(fes::testing::colourDistance(at(a, rl), expected) < 20,
               qPrintable(QStringLiteral("left leg not light quadriceps at %1°").arg(a)));
      QVERIFY(fes::testing::colourDistance(at(a, rr), quadColour()) > 60);  // right: not here
    }
    for (const double a : {335.0, 350.0, 10.0}) {                   // (off the 30° grid lines)
      QVERIFY(fes::testing::colourDistance(at(a, rl), track) < 8);  // left: not here
    }
    // the tooltip names the leg under the pointer
    QVERIFY(w_->toolTipTextAt(w_->pointAt(0, 170.0, rl)).contains(QStringLiteral("left leg")));
    QVERIFY(w_->toolTipTextAt(w_->pointAt(0, 350.0, rr)).contains(QStringLiteral("right leg")));
    QVERIFY(w_->toolTipTextAt(w_->pointAt(0, 350.0, rr)).contains(QStringLiteral("quadriceps")));
    QVERIFY(w_->toolTipTextAt(w_->pointAt(0, 350.0, rr)).contains(QStringLiteral("350°")));
    QVERIFY(w_->toolTipTextAt(QPointF(1, 1)).isEmpty());
  }

  void agreesWithTheSvgDial() {
    // the same rings (relative radii) and the same arcs, pixel by pixel at many angles
    const std::vector<fes::plot::DialPattern> ps = {
        {"model-based", quadHam(300, 40, 100, 200), {}}};
    show({600, 600}, ps, false);
    const auto layout = fes::plot::layoutDials(ps);
    const auto& svg_f = layout.dials.front();
    const auto f = w_->dialFrame(0);
    QCOMPARE(f.rings.size(), svg_f.rings.size());
    for (size_t i = 0; i < f.rings.size(); ++i) {
      QCOMPARE(f.rings[i].muscle, svg_f.rings[i].muscle);
      QVERIFY(std::abs(f.rings[i].right_inner / f.radius - svg_f.rings[i].right_inner / 140.0) <
              1e-9);
      QVERIFY(std::abs(f.rings[i].left_outer / f.radius - svg_f.rings[i].left_outer / 140.0) <
              1e-9);
    }
    QSvgRenderer renderer(QByteArray::fromStdString(fes::plot::patternDialSvg(ps)));
    QVERIFY(renderer.isValid());
    QImage svg(static_cast<int>(layout.width), static_cast<int>(layout.height),
               QImage::Format_ARGB32);
    svg.fill(Qt::white);
    {
      QPainter p(&svg);
      renderer.render(&p, QRectF(0, 0, layout.width, layout.height));
    }
    const QImage img = w_->grab().toImage();
    int compared = 0;
    for (const auto& ring : f.rings) {
      const fes::StimulationWindow* win = ps[0].pattern.window(ring.muscle);
      const QColor colour = fes::ui::muscleQColor(ring.muscle);
      const double mid = fes::plot::midAngle(win->on_deg, win->off_deg);
      for (double a = 0.0; a < 360.0; a += 5.0) {
        // away from the edges, where antialiasing blends
        if (circularError(a, win->on_deg) < 2.0 || circularError(a, win->off_deg) < 2.0) continue;
        if (std::fmod(a, 30.0) == 0.0) continue;  // grid lines are drawn under the tracks
        const double fr = (ring.right_inner + ring.right_outer) / 2.0 / f.radius;
        const auto wp = w_->pointAt(0, a, fr * f.radius).toPoint();
        const auto sp = fes::plot::dialPoint(svg_f.centre, fr * svg_f.radius, a);
        const bool in_widget = fes::testing::colourDistance(img.pixelColor(wp), colour) < 12;
        const bool in_svg = fes::testing::colourDistance(
                                svg.pixelColor(QPointF(sp.x, sp.y).toPoint()), colour) < 12;
        QVERIFY2(in_widget == in_svg, qPrintable(QStringLiteral("%1 at %2°: widget %3, svg %4")
                                                     .arg(fes::ui::muscleDisplayName(ring.muscle))
                                                     .arg(a)
                                                     .arg(in_widget)
                                                     .arg(in_svg)));
        QCOMPARE(in_widget, fes::insideWindow(win->on_deg, win->off_deg, a));
        ++compared;
      }
      // and at the window's middle, for certain
      const auto wp = w_->pointAt(0, mid, (ring.right_inner + ring.right_outer) / 2.0).toPoint();
      QVERIFY(fes::testing::colourDistance(img.pixelColor(wp), colour) < 12);
    }
    QVERIFY(compared > 100);
  }

  void threePatternsSideBySideAndMoreAreNoted() {
    std::vector<fes::plot::DialPattern> ps = {{"model-based", quadHam(300, 40, 100, 200), {}},
                                              {"fine-tuned", quadHam(310, 50, 110, 210), {}},
                                              {"EMG", quadHam(290, 30, 90, 190), {}},
                                              {"extra", quadHam(0, 90, 180, 270), {}}};
    show({900, 500}, ps, false);
    QCOMPARE(w_->dialCount(), 3);
    QCOMPARE(w_->patterns().size(), size_t{3});
    // same radius, same rings, left to right
    for (int d = 1; d < 3; ++d) {
      QCOMPARE(w_->dialFrame(d).radius, w_->dialFrame(0).radius);
      QVERIFY(w_->dialFrame(d).centre.x > w_->dialFrame(d - 1).centre.x);
    }
    QVERIFY(w_->accessibleDescription().contains(QStringLiteral("fine-tuned")));
    QVERIFY(w_->accessibleDescription().contains(QStringLiteral("300°")));
    QVERIFY(!w_->accessibleName().isEmpty());
    // the crank marker is drawn on every dial: at 90° past the rings' outer edge
    w_->setCrankMarker(90.0);
    const QImage img = w_->grab().toImage();
    const QColor ink = w_->palette().color(QPalette::Text);
    for (int d = 0; d < 3; ++d) {
      const auto f = w_->dialFrame(d);
      const QPoint p = w_->pointAt(d, 90.0, f.radius * 0.7).toPoint();
      QVERIFY(fes::testing::colourDistance(img.pixelColor(p), ink) < 40);
    }
  }

  void screenshots() {
    if (fes::testing::screenshotDir().isEmpty()) QSKIP("FES_UI_SCREENSHOTS not set");
    show({600, 600}, {{"model-based", quadHam(300, 40, 100, 200), {}}}, true);
    w_->setFocus();
    w_->selectHandle(Handle{MuscleGroup::quadriceps, DialEdge::off});
    w_->setCrankMarker(75.0);
    fes::testing::saveScreenshots(*w_, QStringLiteral("dial-edit"), [] {});
    fes::Pattern three = quadHam(290, 30, 100, 200);
    three.muscles.push_back({MuscleGroup::gluteus_maximus, 20, 110, 0.8});
    show({600, 600},
         {{"model-based", three, {}},
          {"fine-tuned", quadHam(310, 50, 110, 210), {}},
          {"EMG-based", quadHam(280, 25, 95, 185), {}}},
         false);
    fes::testing::saveScreenshots(*w_, QStringLiteral("dial-compare"), [] {});
    fes::plot::DialPattern learned{"learned policy", quadHam(300, 40, 100, 200), {}};
    for (int b = 0; b < 72; ++b) {
      const double a = b * 5.0 + 2.5;
      learned.policy_curve[0].push_back(fes::insideWindow(290, 50, a) ? 0.9 : 0.1);
      learned.policy_curve[1].push_back(0.5 + 0.45 * std::sin((a - 60.0) * std::numbers::pi / 180));
    }
    show({600, 600}, {learned}, false);
    w_->setCrankMarker(200.0);
    fes::testing::saveScreenshots(*w_, QStringLiteral("dial-policy"), [] {});
  }
};

QTEST_MAIN(TestPatternDialWidget)
#include "test_pattern_dial_widget.moc"
