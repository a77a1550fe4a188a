// RigView: drawn to the scale of the engine's kinematics (pedal where pedalPoint says),
// the failure marker, unreachable setups drawn without crashing, and the animation
// following a pattern's intensities.
#include <QtTest>
#include <cmath>
#include <numbers>

#include "model/leg_kinematics.h"
#include "plot/dial_geometry.h"
#include "widget_test_support.h"
#include "widgets/rig_view.h"

using fes::MuscleGroup;
using fes::ui::RigView;

namespace {

double rad(double deg) { return deg * std::numbers::pi / 180.0; }

fes::Pattern quadOnly(double on, double off) {
  fes::Pattern p;
  p.name = "quad";
  p.muscles = {{MuscleGroup::quadriceps, on, off, 1.0}};
  return p;
}

bool isRed(const QColor& c) { return c.red() > 150 && c.green() < 90 && c.blue() < 90; }

}  // namespace

class TestRigView : public QObject {
  Q_OBJECT

 private slots:
  void pedalIsDrawnWherePedalPointSays() {
    RigView view;
    const fes::Setup setup;
    view.setSetup(setup);
    view.resize(600, 600);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    const auto g = fes::model::legGeometryFrom(setup);
    const double scale = view.pixelsPerMetre();
    // the whole rider fits: a 1.5 m tall drawing in a 600 px view is > 200 px/m
    QVERIFY(scale > 200.0);
    QVERIFY(std::abs(QLineF(view.toWidget(0, 0), view.toWidget(1, 0)).length() - scale) < 1e-9);
    QVERIFY(std::abs(QLineF(view.toWidget(0, 0), view.toWidget(0, 1)).length() - scale) < 1e-9);
    QVERIFY(view.toWidget(0, 1).y() < view.toWidget(0, 0).y());  // y up
    const QColor ink = view.palette().color(QPalette::Text);
    for (const double deg : {0.0, 90.0, 200.0, 315.0}) {
      view.setCrankAngle(deg);
      QCOMPARE(view.crankAngle(), deg);
      for (const bool left : {false, true}) {
        const auto p = fes::model::pedalPoint(g, rad(deg), left);
        const QPointF expected = view.toWidget(p.x_m, p.y_m);
        QVERIFY(QLineF(view.pedalPixel(left), expected).length() < 1e-9);
        // to scale: crank arm length in pixels from the crank centre
        QVERIFY(std::abs(QLineF(view.toWidget(0, 0), expected).length() -
                         setup.crank_arm_m * scale) < 0.5);
      }
      // the right pedal's spindle dot, drawn in the text colour, is at that pixel
      const QImage img = view.grab().toImage();
      const QColor c = img.pixelColor(view.pedalPixel(false).toPoint());
      QVERIFY2(fes::testing::colourDistance(c, ink) < 60,
               qPrintable(QStringLiteral("at %1°: %2").arg(deg).arg(c.name())));
      QVERIFY(view.reachable(false) && view.reachable(true));
    }
    // the figures: segment lengths in cm
    const QString figures = view.figures().join(u' ');
    QVERIFY(figures.contains(QStringLiteral("thigh 39.7 cm")));
    QVERIFY(figures.contains(QStringLiteral("shank 43.0 cm")));
    QVERIFY(figures.contains(QStringLiteral("crank 15.3 cm")));
    QVERIFY(figures.contains(QStringLiteral("seat 30°")));
  }

  // The header's figures never run past its width: the hip's long figure was cut off at
  // "above the cran" on the Learn page; now it breaks between words, and no word is lost.
  void figuresWrapBetweenWordsWithinTheWidth() {
    const QFontMetricsF fm(QFont{});
    const QStringList items = {QStringLiteral("thigh 39.7 cm"), QStringLiteral("shank 43.0 cm"),
                               QStringLiteral("hip 70.0 cm behind, 15.0 cm above the crank")};
    const double width = fm.horizontalAdvance(QStringLiteral("thigh 39.7 cm  ·  shank 43.0 cm"));
    QVERIFY(fm.horizontalAdvance(items.last()) > width);
    const QStringList lines = fes::ui::flowItems(items, fm, width);
    QVERIFY2(lines.size() >= 3, qPrintable(lines.join(u'|')));
    for (const QString& line : lines) {
      QVERIFY2(fm.horizontalAdvance(line) <= width, qPrintable(line));
    }
    QCOMPARE(lines.first(), QStringLiteral("thigh 39.7 cm  ·  shank 43.0 cm"));
    auto words = [](const QString& text) {
      QStringList w = text.split(u' ', Qt::SkipEmptyParts);
      w.removeAll(QStringLiteral("·"));
      return w;
    };
    QCOMPARE(words(lines.join(u' ')), words(items.join(u' ')));
    // wide enough: one line, as before
    QCOMPARE(fes::ui::flowItems(items, fm, 1e6).size(), 1);
  }

  void failureMarkerAtThePedalOfTheFailingAngle() {
    RigView view;
    view.setSetup(fes::Setup{});
    view.resize(600, 600);
    view.setCrankAngle(0.0);
    QVERIFY(!view.failureMarkerPixel().has_value());
    const QImage before = view.grab().toImage();
    view.setFailure(95.0, QStringLiteral("Move the seat 3 cm closer to the crank."));
    QCOMPARE(view.failureAngle(), std::optional(95.0));
    const auto at = view.failureMarkerPixel();
    QVERIFY(at.has_value());
    const auto p =
        fes::model::pedalPoint(fes::model::legGeometryFrom(fes::Setup{}), rad(95.0), false);
    QVERIFY(QLineF(*at, view.toWidget(p.x_m, p.y_m)).length() < 1e-9);
    const QImage img = view.grab().toImage();
    // the red ring (radius 11 px) around it
    int red = 0, red_before = 0;
    for (int a = 0; a < 360; a += 15) {
      const QPoint q = (*at + QPointF(11.0 * std::cos(rad(a)), 11.0 * std::sin(rad(a)))).toPoint();
      red += isRed(img.pixelColor(q)) ? 1 : 0;
      red_before += isRed(before.pixelColor(q)) ? 1 : 0;
    }
    QVERIFY2(red >= 20, qPrintable(QString::number(red)));
    QCOMPARE(red_before, 0);
    view.setFailure(std::nullopt);
    QVERIFY(!view.failureMarkerPixel().has_value());
  }

  void unreachableSetupIsDrawnAndMarked() {
    RigView view;
    fes::Setup far;
    far.crank_to_hip_horizontal_m = 1.05;  // beyond thigh + foot: never reaches
    view.setSetup(far);
    view.resize(500, 400);
    for (const double deg : {0.0, 120.0, 240.0}) {
      view.setCrankAngle(deg);
      QVERIFY(!view.reachable(false));
      const QImage img = view.grab().toImage();
      QVERIFY(!img.isNull());
      // the pedal is still drawn to scale and marked by a red ring (radius 9 px)
      int red = 0;
      const QPointF at = view.pedalPixel(false);
      for (int a = 0; a < 360; a += 30) {
        red += isRed(img.pixelColor(
                   (at + QPointF(9.0 * std::cos(rad(a)), 9.0 * std::sin(rad(a)))).toPoint()))
                   ? 1
                   : 0;
      }
      QVERIFY(red >= 6);
    }
    // degenerate numbers do not crash either
    fes::Setup odd;
    odd.thigh_m = 0.0;
    odd.crank_arm_m = 0.0;
    view.setSetup(odd);
    QVERIFY(!view.grab().toImage().isNull());
  }

  void animationFollowsThePattern() {
    RigView view;
    view.setSetup(fes::Setup{});
    view.setPattern(quadOnly(300.0, 40.0));
    view.setCrankAngle(0.0);
    QCOMPARE(view.rightActivations()[0], 1.0);
    QCOMPARE(view.leftActivations()[0], 0.0);  // left quadriceps: 120°..220°
    QCOMPARE(view.rightActivations()[1], 0.0);
    view.setAnimating(false, 30.0);
    view.advance(1.0);  // 30 RPM = 180°/s
    QVERIFY(std::abs(view.crankAngle() - 180.0) < 1e-9);
    QCOMPARE(view.rightActivations()[0], 0.0);
    QCOMPARE(view.leftActivations()[0], 1.0);
    // explicit activations hold until the angle changes
    view.setActivations({0.5, 0.25, 0.0}, {0.0, 0.0, 0.75});
    QCOMPARE(view.rightActivations()[1], 0.25);
    QCOMPARE(view.leftActivations()[2], 0.75);
    // the timer turns the crank on the GUI thread
    view.resize(400, 400);
    view.show();
    QVERIFY(QTest::qWaitForWindowExposed(&view));
    view.setAnimating(true, 60.0);
    QVERIFY(view.isAnimating());
    const double start = view.crankAngle();
    QTRY_VERIFY_WITH_TIMEOUT(std::abs(fes::plot::signedDegrees(start, view.crankAngle())) > 5.0,
                             2000);
    view.setAnimating(false);
    QVERIFY(!view.isAnimating());
    const double stopped = view.crankAngle();
    QTest::qWait(100);
    QCOMPARE(view.crankAngle(), stopped);
    QCOMPARE(view.cadenceRpm(), 60.0);  // stopping keeps the cadence
    view.setPattern(std::nullopt);
    QCOMPARE(view.rightActivations()[0], 0.0);
  }

  void screenshots() {
    if (fes::testing::screenshotDir().isEmpty()) QSKIP("FES_UI_SCREENSHOTS not set");
    RigView view;
    view.setSetup(fes::Setup{});
    view.setPattern(quadOnly(300.0, 40.0));
    view.setCrankAngle(20.0);
    fes::testing::saveScreenshots(view, QStringLiteral("rig"), [] {});
    view.setFailure(95.0, QStringLiteral("The right foot cannot reach the pedal at 95°: move the "
                                         "seat 3 cm closer to the crank or raise it."));
    view.setCrankAngle(95.0);
    fes::testing::saveScreenshots(view, QStringLiteral("rig-failure"), [] {});
    fes::Setup far;
    far.crank_to_hip_horizontal_m = 0.95;
    view.setFailure(std::nullopt);
    view.setSetup(far);
    view.setCrankAngle(90.0);
    fes::testing::saveScreenshots(view, QStringLiteral("rig-unreachable"), [] {});
  }
};

QTEST_MAIN(TestRigView)
#include "test_rig_view.moc"
