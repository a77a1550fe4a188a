#include "widgets/chart_support.h"

#include <QChart>
#include <QChartView>
#include <QLegend>
#include <QVBoxLayout>
#include <QValueAxis>
#include <QXYSeries>
#include <algorithm>
#include <cmath>
#include <span>

#include "widgets/widget_style.h"

namespace fes::ui {

double niceCeil(double value, bool fine) {
  if (!(value > 0.0) || !std::isfinite(value)) return 1.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(value)));
  static constexpr double kCoarse[] = {1.0, 2.0, 2.5, 5.0, 10.0};
  static constexpr double kFine[] = {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0};
  for (const double step :
       fine ? std::span<const double>(kFine) : std::span<const double>(kCoarse)) {
    if (step * magnitude >= value * (1.0 - 1e-12)) return step * magnitude;
  }
  return 10.0 * magnitude;
}

void setAxisRange(QValueAxis* axis, double lo, double hi) {
  if (!(hi > lo)) hi = lo + 1.0;
  axis->setRange(lo, hi);
  axis->setTickType(QValueAxis::TicksDynamic);
  axis->setTickAnchor(0.0);
  axis->setTickInterval(niceCeil((hi - lo) / 7.0));
}

bool GrowingRange::include(double value) {
  if (!std::isfinite(value)) return false;
  bool grew = false;
  // 10 % headroom beyond the new extreme, rounded to a nice span
  if (value > hi_) {
    hi_ = lo_ + niceCeil((value - lo_) * 1.1, true);
    grew = true;
  }
  if (value < lo_) {
    lo_ = hi_ - niceCeil((hi_ - value) * 1.1, true);
    grew = true;
  }
  return grew;
}

SeriesBuffer::SeriesBuffer(int interval_ms) {
  timer_.setSingleShot(true);
  timer_.setInterval(interval_ms);
  QObject::connect(&timer_, &QTimer::timeout, [this] { flush(); });
}

void SeriesBuffer::append(QXYSeries* series, QPointF point) {
  auto it = std::find_if(pending_.begin(), pending_.end(),
                         [series](const Pending& p) { return p.series == series; });
  if (it == pending_.end()) {
    pending_.push_back({series, {}});
    it = pending_.end() - 1;
  }
  it->points.append(point);
  if (!timer_.isActive()) timer_.start();
}

void SeriesBuffer::flush() {
  timer_.stop();
  std::vector<Pending> pending;
  pending.swap(pending_);
  for (Pending& p : pending) {
    // replace() tells the chart once; append(QList) would add (and re-lay out) point by point
    if (!p.points.isEmpty()) p.series->replace(p.series->points() + p.points);
  }
}

void SeriesBuffer::drop(QXYSeries* series) {
  std::erase_if(pending_, [series](const Pending& p) { return p.series == series; });
}

void SeriesBuffer::dropAll() {
  pending_.clear();
  timer_.stop();
}

int SeriesBuffer::pending(const QXYSeries* series) const {
  for (const Pending& p : pending_) {
    if (p.series == series) return static_cast<int>(p.points.size());
  }
  return 0;
}

QChartView* makeChartView(QWidget* parent) {
  auto* layout = new QVBoxLayout(parent);
  layout->setContentsMargins(0, 0, 0, 0);
  auto* chart = new QChart();
  chart->setAnimationOptions(QChart::NoAnimation);
  chart->legend()->setAlignment(Qt::AlignBottom);
  chart->setMargins(QMargins(4, 4, 4, 4));
  auto* view = new QChartView(chart, parent);
  view->setRenderHint(QPainter::Antialiasing);
  view->setFocusPolicy(Qt::NoFocus);
  layout->addWidget(view);
  return view;
}

void applyChartPalette(QChart* chart, const QPalette& palette) {
  const QColor base = palette.color(QPalette::Base);
  const QColor ink = palette.color(QPalette::Text);
  chart->setBackgroundBrush(base);
  chart->setPlotAreaBackgroundVisible(false);
  chart->setTitleBrush(ink);
  chart->legend()->setLabelColor(ink);
  for (QAbstractAxis* axis : chart->axes()) {
    if (auto* v = qobject_cast<QValueAxis*>(axis)) styleAxis(v, v->titleText(), palette);
  }
}

void styleAxis(QValueAxis* axis, const QString& title, const QPalette& palette) {
  const QColor base = palette.color(QPalette::Base);
  const QColor ink = palette.color(QPalette::Text);
  axis->setTitleText(title);
  axis->setTitleBrush(ink);
  axis->setLabelsColor(ink);
  axis->setLinePenColor(mix(base, ink, 0.6));
  axis->setGridLineColor(mix(base, ink, 0.15));
  axis->setMinorGridLineColor(mix(base, ink, 0.07));
}

}  // namespace fes::ui

namespace fes::ui {

void applyChartFont(QChart* chart, const QFont& font) {
  QFont title = font;
  title.setBold(true);
  chart->setTitleFont(title);
  chart->legend()->setFont(font);
  const QFont small = smallFont(font);
  for (QAbstractAxis* axis : chart->axes()) {
    axis->setLabelsFont(small);
    axis->setTitleFont(font);
  }
}

}  // namespace fes::ui
