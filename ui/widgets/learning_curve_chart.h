#pragma once
// The learning curve of model-based training (QtCharts), fed live from the trainer's
// progress: each episode's return, the deterministic test returns and the best so far.
#include <QWidget>
#include <optional>

#include "widgets/chart_support.h"

class QChart;
class QChartView;
class QLineSeries;
class QScatterSeries;
class QValueAxis;

namespace fes::ui {

class LearningCurveChart : public QWidget {
  Q_OBJECT
 public:
  explicit LearningCurveChart(QWidget* parent = nullptr);
  void clear();
  void addEpisode(int episode, double episode_return);
  void addTest(int episode, double test_return);
  [[nodiscard]] int episodeCount() const;
  [[nodiscard]] int testCount() const;

  // --- additions to the first contract ---------------------------------------------
  // The best test return so far (the stop rule watches it), if any test arrived.
  [[nodiscard]] std::optional<double> bestTestReturn() const;
  // Points reach the chart in batches (SeriesBuffer, every 40 ms); flush() draws them now.
  void flush();
  [[nodiscard]] QChart* chart() const;
  [[nodiscard]] QValueAxis* episodeAxis() const;
  [[nodiscard]] QValueAxis* returnAxis() const;

 protected:
  void changeEvent(QEvent* event) override;

 private:
  void include(double episode, double value);
  QChartView* view_ = nullptr;
  QLineSeries* episodes_ = nullptr;
  QLineSeries* tests_ = nullptr;
  QScatterSeries* test_markers_ = nullptr;
  QLineSeries* best_ = nullptr;
  QValueAxis* x_ = nullptr;
  QValueAxis* y_ = nullptr;
  GrowingRange x_range_{0.0, 10.0};
  GrowingRange y_range_{0.0, 1.0};
  bool y_empty_ = true;
  std::optional<double> best_test_;
  int episode_count_ = 0, test_count_ = 0;
  SeriesBuffer buffer_;
};

}  // namespace fes::ui
