#include "widgets/cadence_chart.h"

#include <QChart>
#include <QChartView>
#include <QEvent>
#include <QLegend>
#include <QLineSeries>
#include <QValueAxis>
#include <cmath>

#include "plot/palette.h"
#include "widgets/widget_style.h"

namespace fes::ui {

CadenceChart::CadenceChart(QWidget* parent) : QWidget(parent) {
  view_ = makeChartView(this);
  QChart* c = view_->chart();
  c->setTitle(tr("Cadence"));
  x_ = new QValueAxis(c);
  y_ = new QValueAxis(c);
  x_->setLabelFormat(QStringLiteral("%g"));
  y_->setLabelFormat(QStringLiteral("%g"));
  c->addAxis(x_, Qt::AlignBottom);
  c->addAxis(y_, Qt::AlignLeft);
  styleAxis(x_, tr("time (s)"), palette());
  styleAxis(y_, tr("cadence (RPM)"), palette());
  applyChartPalette(c, palette());
  applyChartFont(c, font());
  setAccessibleName(tr("Cadence over time"));
  clear();
}

void CadenceChart::clear() {
  QChart* c = view_->chart();
  buffer_.dropAll();
  for (QLineSeries* s : traces_) {
    c->removeSeries(s);
    delete s;
  }
  traces_.clear();
  x_range_ = GrowingRange(0.0, time_range_s_);
  y_range_.reset();
  setAxisRange(x_, x_range_.lo(), x_range_.hi());
  setAxisRange(y_, y_range_.lo(), y_range_.hi());
}

int CadenceChart::addTrace(const QString& name) {
  auto* s = new QLineSeries(view_->chart());
  const size_t i = traces_.size();
  s->setName(name);
  s->setPen(QPen(seriesQColor(i), 2.0, plot::seriesDashed(i) ? Qt::DashLine : Qt::SolidLine));
  view_->chart()->addSeries(s);
  s->attachAxis(x_);
  s->attachAxis(y_);
  traces_.push_back(s);
  return static_cast<int>(i);
}

void CadenceChart::addPoint(int trace, double time_s, double cadence_rpm) {
  if (trace < 0 || trace >= traceCount()) return;
  if (!std::isfinite(time_s) || !std::isfinite(cadence_rpm)) return;
  buffer_.append(traces_[static_cast<size_t>(trace)], {time_s, cadence_rpm});
  if (x_range_.include(time_s)) setAxisRange(x_, x_range_.lo(), x_range_.hi());
  if (y_range_.include(cadence_rpm)) setAxisRange(y_, y_range_.lo(), y_range_.hi());
}

void CadenceChart::setTimeRange(double seconds) {
  if (!std::isfinite(seconds) || seconds <= 0.0) return;
  time_range_s_ = seconds;
  x_range_ = GrowingRange(0.0, seconds);
  buffer_.flush();
  for (QLineSeries* s : traces_) {
    for (const QPointF& p : s->points()) x_range_.include(p.x());
  }
  setAxisRange(x_, x_range_.lo(), x_range_.hi());
}

int CadenceChart::traceCount() const { return static_cast<int>(traces_.size()); }

int CadenceChart::pointCount(int trace) const {
  if (trace < 0 || trace >= traceCount()) return 0;
  const QLineSeries* s = traces_[static_cast<size_t>(trace)];
  return static_cast<int>(s->count()) + buffer_.pending(s);
}

void CadenceChart::flush() { buffer_.flush(); }

QChart* CadenceChart::chart() const { return view_->chart(); }

QValueAxis* CadenceChart::timeAxis() const { return x_; }

QValueAxis* CadenceChart::cadenceAxis() const { return y_; }

void CadenceChart::changeEvent(QEvent* event) {
  if (event->type() == QEvent::PaletteChange) applyChartPalette(view_->chart(), palette());
  if (event->type() == QEvent::FontChange) applyChartFont(view_->chart(), font());
  QWidget::changeEvent(event);
}

}  // namespace fes::ui
