// LearningCurveChart and CadenceChart: counts after appends, axes that take in every
// point, titles with units, cheap appends.
#include <QChart>
#include <QElapsedTimer>
#include <QLegend>
#include <QLegendMarker>
#include <QSignalSpy>
#include <QValueAxis>
#include <QXYSeries>
#include <QtTest>
#include <cmath>

#include "widget_test_support.h"
#include "widgets/cadence_chart.h"
#include "widgets/learning_curve_chart.h"

using fes::ui::CadenceChart;
using fes::ui::LearningCurveChart;

class TestCharts : public QObject {
  Q_OBJECT

 private slots:
  void learningCurveCountsAndAxes() {
    LearningCurveChart chart;
    chart.resize(600, 400);
    QCOMPARE(chart.episodeCount(), 0);
    QCOMPARE(chart.testCount(), 0);
    for (int e = 1; e <= 40; ++e) chart.addEpisode(e, -30.0 + 2.0 * e + ((e % 3) - 1) * 5.0);
    for (int e = 5; e <= 40; e += 5) chart.addTest(e, -20.0 + 2.0 * e);
    chart.addEpisode(41, std::nan(""));  // ignored
    QCOMPARE(chart.episodeCount(), 40);
    QCOMPARE(chart.testCount(), 8);
    QCOMPARE(chart.bestTestReturn(), std::optional(60.0));
    const QValueAxis* x = chart.episodeAxis();
    const QValueAxis* y = chart.returnAxis();
    QVERIFY(x->min() <= 1.0 && x->max() >= 40.0);
    QVERIFY(y->min() <= -33.0 && y->max() >= 60.0);
    QVERIFY(x->max() <= 100.0);  // grown in nice steps, not wildly
    QVERIFY(x->titleText().contains(QStringLiteral("episode")));
    QVERIFY(y->titleText().contains(QStringLiteral("return")));
    chart.clear();
    QCOMPARE(chart.episodeCount(), 0);
    QCOMPARE(chart.testCount(), 0);
    QVERIFY(!chart.bestTestReturn().has_value());
    QVERIFY(!chart.grab().isNull());
  }

  void cadenceTracesCountsAndAxes() {
    CadenceChart chart;
    chart.resize(600, 400);
    chart.setTimeRange(30.0);
    const int a = chart.addTrace(QStringLiteral("model-based"));
    const int b = chart.addTrace(QStringLiteral("fine-tuned"));
    QCOMPARE(a, 0);
    QCOMPARE(b, 1);
    QCOMPARE(chart.traceCount(), 2);
    for (int i = 0; i <= 600; ++i) chart.addPoint(a, i * 0.05, 48.0 + 3.0 * std::sin(i * 0.1));
    for (int i = 0; i <= 300; ++i) chart.addPoint(b, i * 0.1, 51.0 + 2.0 * std::cos(i * 0.1));
    chart.addPoint(7, 1.0, 1.0);  // no such trace: ignored
    chart.addPoint(a, 1.0, NAN);  // ignored
    QCOMPARE(chart.pointCount(a), 601);
    QCOMPARE(chart.pointCount(b), 301);
    QCOMPARE(chart.pointCount(7), 0);
    QCOMPARE(chart.timeAxis()->min(), 0.0);
    QCOMPARE(chart.timeAxis()->max(), 30.0);
    QVERIFY(chart.cadenceAxis()->min() <= 45.0 && chart.cadenceAxis()->max() >= 53.0);
    QVERIFY(chart.timeAxis()->titleText().contains(QStringLiteral("(s)")));
    QVERIFY(chart.cadenceAxis()->titleText().contains(QStringLiteral("RPM")));
    // a point past the range widens it; a legend entry per trace
    chart.addPoint(b, 34.0, 50.0);
    QVERIFY(chart.timeAxis()->max() >= 34.0);
    QCOMPARE(chart.chart()->legend()->markers().size(), 2);
    chart.clear();
    QCOMPARE(chart.traceCount(), 0);
    QCOMPARE(chart.pointCount(0), 0);
    QCOMPARE(chart.timeAxis()->max(), 30.0);
  }

  void appendingIsCheap() {
    // QtCharts re-lays out a whole series for every point appended one by one; the charts
    // hand over their points in batches instead (a structural check: wall time on shared
    // cores belongs in benchmarks)
    CadenceChart chart;
    chart.resize(600, 400);
    chart.show();
    QVERIFY(QTest::qWaitForWindowExposed(&chart));
    const int t = chart.addTrace(QStringLiteral("live"));
    auto* series = qobject_cast<QXYSeries*>(chart.chart()->series().front());
    QVERIFY(series != nullptr);
    QSignalSpy added(series, &QXYSeries::pointAdded);
    QSignalSpy replaced(series, &QXYSeries::pointsReplaced);
    QElapsedTimer clock;
    clock.start();
    // a 10-min session at 20 Hz, the event loop turning every second of it
    int turns = 0;
    for (int i = 0; i < 12000; ++i) {
      chart.addPoint(t, i * 0.05, 50.0 + std::sin(i * 0.01));
      if (i % 20 == 0) {
        QCoreApplication::processEvents();
        ++turns;
      }
    }
    QCOMPARE(chart.pointCount(t), 12000);
    QTRY_COMPARE_WITH_TIMEOUT(series->count(), 12000, 2000);  // the batch timer hands them over
    QCOMPARE(series->at(11999).x(), 11999 * 0.05);
    QCOMPARE(added.count(), 0);
    QVERIFY(replaced.count() <= turns + 1);
    qInfo("12000 live points in %lld ms, %lld batches", static_cast<long long>(clock.elapsed()),
          static_cast<long long>(replaced.count()));
    LearningCurveChart curve;
    for (int e = 1; e <= 2000; ++e) curve.addEpisode(e, std::log(e));
    QCOMPARE(curve.episodeCount(), 2000);
    curve.flush();
    QCOMPARE(qobject_cast<QXYSeries*>(curve.chart()->series().front())->count(), 2000);
  }

  void screenshots() {
    if (fes::testing::screenshotDir().isEmpty()) QSKIP("FES_UI_SCREENSHOTS not set");
    LearningCurveChart curve;
    for (int e = 1; e <= 160; ++e) {
      curve.addEpisode(e, -40.0 + 90.0 * (1.0 - std::exp(-e / 40.0)) + ((e * 7) % 11 - 5) * 3.0);
      if (e % 5 == 0) curve.addTest(e, -30.0 + 95.0 * (1.0 - std::exp(-e / 35.0)));
    }
    curve.flush();
    fes::testing::saveScreenshots(curve, QStringLiteral("learning-curve"), [] {});
    CadenceChart cadence;
    cadence.setTimeRange(30.0);
    const QStringList names = {QStringLiteral("model-based"), QStringLiteral("fine-tuned"),
                               QStringLiteral("EMG-based")};
    for (int k = 0; k < 3; ++k) {
      const int t = cadence.addTrace(names[k]);
      for (int i = 0; i <= 600; ++i) {
        const double s = i * 0.05;
        cadence.addPoint(t, s, (48.0 + 2.0 * k) * (1.0 - std::exp(-s / 3.0)) + std::sin(s * 3 + k));
      }
    }
    cadence.flush();
    fes::testing::saveScreenshots(cadence, QStringLiteral("cadence"), [] {});
  }
};

QTEST_MAIN(TestCharts)
#include "test_charts.moc"
