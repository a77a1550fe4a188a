#pragma once
// Cadence traces (RPM over time, QtCharts): the live trace of a session and the
// evaluations of several patterns on one chart.
#include <QString>
#include <QWidget>
#include <vector>

#include "widgets/chart_support.h"

class QChart;
class QChartView;
class QLineSeries;
class QValueAxis;

namespace fes::ui {

class CadenceChart : public QWidget {
  Q_OBJECT
 public:
  explicit CadenceChart(QWidget* parent = nullptr);
  void clear();
  // A new trace; returns its index.
  int addTrace(const QString& name);
  void addPoint(int trace, double time_s, double cadence_rpm);
  void setTimeRange(double seconds);  // x axis 0..seconds
  [[nodiscard]] int traceCount() const;
  [[nodiscard]] int pointCount(int trace) const;

  // --- additions to the first contract ---------------------------------------------
  // Traces take the report's series colours (plot::seriesColour), dashed from the 8th.
  // A point past the time range widens the x axis; an invalid trace index or a
  // non-finite value is ignored.
  // Points reach the chart in batches (SeriesBuffer, every 40 ms); flush() draws them now.
  void flush();
  [[nodiscard]] QChart* chart() const;
  [[nodiscard]] QValueAxis* timeAxis() const;
  [[nodiscard]] QValueAxis* cadenceAxis() const;

 protected:
  void changeEvent(QEvent* event) override;

 private:
  QChartView* view_ = nullptr;
  std::vector<QLineSeries*> traces_;
  SeriesBuffer buffer_;
  QValueAxis* x_ = nullptr;
  QValueAxis* y_ = nullptr;
  double time_range_s_ = 30.0;
  GrowingRange x_range_{0.0, 30.0};
  GrowingRange y_range_{0.0, 60.0};
};

}  // namespace fes::ui
