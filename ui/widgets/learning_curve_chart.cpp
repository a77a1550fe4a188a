#include "widgets/learning_curve_chart.h"

#include <QChart>
#include <QChartView>
#include <QEvent>
#include <QLegend>
#include <QLegendMarker>
#include <QLineSeries>
#include <QScatterSeries>
#include <QValueAxis>
#include <cmath>

#include "widgets/widget_style.h"

namespace fes::ui {

LearningCurveChart::LearningCurveChart(QWidget* parent) : QWidget(parent) {
  view_ = makeChartView(this);
  QChart* c = view_->chart();
  c->setTitle(tr("Learning curve (SAC)"));
  episodes_ = new QLineSeries(c);
  episodes_->setName(tr("training episode"));
  episodes_->setPen(QPen(seriesQColor(5), 1.5));  // sky blue: the noisy background
  tests_ = new QLineSeries(c);
  tests_->setName(tr("deterministic test"));
  tests_->setPen(QPen(seriesQColor(0), 2.5));  // blue: what the stop rule watches
  test_markers_ = new QScatterSeries(c);
  test_markers_->setName(tr("test"));
  test_markers_->setMarkerSize(8.0);
  test_markers_->setColor(seriesQColor(0));
  test_markers_->setBorderColor(seriesQColor(0));
  best_ = new QLineSeries(c);
  best_->setName(tr("best test so far"));
  best_->setPen(QPen(seriesQColor(3), 1.5, Qt::DashLine));
  for (QAbstractSeries* s :
       std::initializer_list<QAbstractSeries*>{episodes_, tests_, test_markers_, best_}) {
    c->addSeries(s);
  }
  // the markers repeat the test line; one legend entry is enough
  c->legend()->markers(test_markers_).front()->setVisible(false);
  x_ = new QValueAxis(c);
  y_ = new QValueAxis(c);
  x_->setLabelFormat(QStringLiteral("%d"));
  y_->setLabelFormat(QStringLiteral("%g"));
  c->addAxis(x_, Qt::AlignBottom);
  c->addAxis(y_, Qt::AlignLeft);
  for (QAbstractSeries* s : c->series()) {
    s->attachAxis(x_);
    s->attachAxis(y_);
  }
  styleAxis(x_, tr("episode"), palette());
  styleAxis(y_, tr("return (sum of rewards per episode)"), palette());
  applyChartPalette(c, palette());
  applyChartFont(c, font());
  setAccessibleName(tr("Learning curve"));
  clear();
}

void LearningCurveChart::clear() {
  buffer_.dropAll();
  episode_count_ = test_count_ = 0;
  episodes_->clear();
  tests_->clear();
  test_markers_->clear();
  best_->clear();
  best_test_.reset();
  x_range_.reset();
  y_range_.reset();
  y_empty_ = true;
  setAxisRange(x_, x_range_.lo(), x_range_.hi());
  setAxisRange(y_, y_range_.lo(), y_range_.hi());
}

void LearningCurveChart::include(double episode, double value) {
  if (x_range_.include(episode)) setAxisRange(x_, x_range_.lo(), x_range_.hi());
  if (y_empty_) {
    // the first value sets the scale: a span around it, not around 0..1
    const double span = niceCeil(std::max(1.0, std::abs(value) * 0.2));
    y_range_ = GrowingRange(std::floor((value - span) / span) * span,
                            std::ceil((value + span) / span) * span);
    y_empty_ = false;
    setAxisRange(y_, y_range_.lo(), y_range_.hi());
  } else if (y_range_.include(value)) {
    setAxisRange(y_, y_range_.lo(), y_range_.hi());
  }
}

void LearningCurveChart::addEpisode(int episode, double episode_return) {
  if (!std::isfinite(episode_return)) return;
  buffer_.append(episodes_, QPointF(episode, episode_return));
  ++episode_count_;
  include(episode, episode_return);
}

void LearningCurveChart::addTest(int episode, double test_return) {
  if (!std::isfinite(test_return)) return;
  buffer_.append(tests_, QPointF(episode, test_return));
  buffer_.append(test_markers_, QPointF(episode, test_return));
  ++test_count_;
  // a step line: the best so far holds until the next test
  if (best_test_) buffer_.append(best_, QPointF(episode, *best_test_));
  best_test_ = best_test_ ? std::max(*best_test_, test_return) : test_return;
  buffer_.append(best_, QPointF(episode, *best_test_));
  include(episode, test_return);
}

int LearningCurveChart::episodeCount() const { return episode_count_; }

int LearningCurveChart::testCount() const { return test_count_; }

void LearningCurveChart::flush() { buffer_.flush(); }

std::optional<double> LearningCurveChart::bestTestReturn() const { return best_test_; }

QChart* LearningCurveChart::chart() const { return view_->chart(); }

QValueAxis* LearningCurveChart::episodeAxis() const { return x_; }

QValueAxis* LearningCurveChart::returnAxis() const { return y_; }

void LearningCurveChart::changeEvent(QEvent* event) {
  if (event->type() == QEvent::PaletteChange) applyChartPalette(view_->chart(), palette());
  if (event->type() == QEvent::FontChange) applyChartFont(view_->chart(), font());
  QWidget::changeEvent(event);
}

}  // namespace fes::ui
