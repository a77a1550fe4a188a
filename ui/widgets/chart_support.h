#pragma once
// What the two QtCharts widgets share: their look from the widget's QPalette (light and
// dark), and axis ranges that grow in nice steps as points arrive (an axis is touched
// only when a point falls outside it, so appending stays cheap).
#include <QFont>
#include <QList>
#include <QPalette>
#include <QPointF>
#include <QString>
#include <QTimer>
#include <vector>

class QChart;
class QXYSeries;
class QChartView;
class QValueAxis;
class QWidget;

namespace fes::ui {

// The smallest "nice" number >= value, for value > 0: 1, 2, 2.5, 5 x 10^k, or with `fine`
// also 1.5, 3, 4, 6, 8 x 10^k (axis spans that do not leave half the plot empty).
double niceCeil(double value, bool fine = false);
// Sets the range and ticks at a nice interval (about 4 to 8 of them), anchored at 0.
void setAxisRange(QValueAxis* axis, double lo, double hi);

// A value axis that only grows: [lo, hi] is widened in nice steps to take in new values.
class GrowingRange {
 public:
  GrowingRange(double lo, double hi) : initial_lo_(lo), initial_hi_(hi), lo_(lo), hi_(hi) {}
  // True when the range had to grow for `value`.
  bool include(double value);
  void reset() { lo_ = initial_lo_, hi_ = initial_hi_; }
  [[nodiscard]] double lo() const { return lo_; }
  [[nodiscard]] double hi() const { return hi_; }
  void setHi(double hi) { hi_ = hi; }

 private:
  double initial_lo_, initial_hi_, lo_, hi_;
};

// Points appended to QtCharts series one by one cost O(points) each (the series item
// recomputes its geometry), O(n^2) over a session. The buffer collects them and hands
// each series its new points in one QXYSeries::replace per flush: at most every
// `interval_ms`, on the GUI thread's event loop.
class SeriesBuffer {
 public:
  explicit SeriesBuffer(int interval_ms = 40);
  void append(QXYSeries* series, QPointF point);
  // Hands every pending point to its series now.
  void flush();
  // Forgets the pending points of `series` (before it is removed), or of all series.
  void drop(QXYSeries* series);
  void dropAll();
  [[nodiscard]] int pending(const QXYSeries* series) const;

 private:
  struct Pending {
    QXYSeries* series;
    QList<QPointF> points;
  };
  std::vector<Pending> pending_;
  QTimer timer_;
};

// A QChartView in `parent`'s layout, antialiased, with a chart coloured from `palette`.
QChartView* makeChartView(QWidget* parent);
void applyChartPalette(QChart* chart, const QPalette& palette);
void styleAxis(QValueAxis* axis, const QString& title, const QPalette& palette);
// Title, legend and axes in `font` (the title bold), so a larger system font reaches them.
void applyChartFont(QChart* chart, const QFont& font);

}  // namespace fes::ui
