#include "widgets/pattern_dial_widget.h"

#include <QAccessible>
#include <QFocusEvent>
#include <QHelpEvent>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QToolTip>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "plot/palette.h"
#include "widgets/widget_style.h"

namespace fes::ui {

namespace {

using plot::DialEdge;
using plot::DialFrame;
using plot::DialRing;

QPointF toQ(plot::Point p) { return {p.x, p.y}; }
plot::Point fromQ(QPointF p) { return {p.x(), p.y()}; }

QPolygonF sectorPolygon(const DialFrame& f, double inner, double outer, double from_deg,
                        double to_deg) {
  QPolygonF poly;
  for (const plot::Point& p : plot::sectorOutline(f.centre, inner, outer, from_deg, to_deg)) {
    poly << toQ(p);
  }
  return poly;
}

QString degreesText(double deg) {
  // whole degrees as "40°", anything else with one decimal
  const double rounded = std::round(deg);
  if (std::abs(deg - rounded) < 0.05) return QString::number(static_cast<int>(rounded)) + u'°';
  return QString::number(deg, 'f', 1) + u'°';
}

constexpr int kTickStepDeg = 30;
constexpr double kLeftAlpha = 0.4;  // as the SVG dial's fill-opacity of the left leg

}  // namespace

PatternDialWidget::PatternDialWidget(QWidget* parent) : QWidget(parent) {
  setMouseTracking(false);
  setFocusPolicy(Qt::NoFocus);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
  setAccessibleName(tr("Stimulation pattern dial"));
  updateAccessibleText();
}

void PatternDialWidget::setPatterns(const std::vector<plot::DialPattern>& patterns) {
  const bool same_first = !patterns_.empty() && !patterns.empty() &&
                          patterns_.front().pattern == patterns.front().pattern;
  patterns_.assign(patterns.begin(),
                   patterns.begin() + static_cast<std::ptrdiff_t>(
                                          std::min<size_t>(patterns.size(), kMaxPatterns)));
  ignored_patterns_ = patterns.size() - patterns_.size();
  if (!same_first) {
    undo_.clear();
    dragging_ = false;
  }
  if (selected_ && !handlePosition(*selected_)) selected_.reset();
  relayout();
  updateAccessibleText();
  update();
}

const std::vector<plot::DialPattern>& PatternDialWidget::patterns() const { return patterns_; }

void PatternDialWidget::setCrankMarker(std::optional<double> right_crank_deg) {
  if (right_crank_deg && !std::isfinite(*right_crank_deg)) right_crank_deg.reset();
  if (right_crank_deg) right_crank_deg = wrapDegrees(*right_crank_deg);
  if (crank_deg_ == right_crank_deg) return;
  crank_deg_ = right_crank_deg;
  update();
}

void PatternDialWidget::setEditable(bool editable) {
  editable_ = editable;
  setFocusPolicy(editable ? Qt::StrongFocus : Qt::NoFocus);
  if (!editable) {
    selected_.reset();
    dragging_ = false;
  }
  updateAccessibleText();
  update();
}

bool PatternDialWidget::isEditable() const { return editable_; }

QSize PatternDialWidget::sizeHint() const {
  const int n = std::max<int>(1, static_cast<int>(patterns_.size()));
  const int em = fontMetrics().height();
  return {std::min(3, n) * 22 * em, 26 * em};
}

QSize PatternDialWidget::minimumSizeHint() const {
  const int em = fontMetrics().height();
  return {14 * em, 16 * em};
}

void PatternDialWidget::setWindowLimits(const plot::WindowLimits& limits) { limits_ = limits; }

plot::WindowLimits PatternDialWidget::windowLimits() const { return limits_; }

std::optional<PatternDialWidget::Handle> PatternDialWidget::selectedHandle() const {
  return selected_;
}

void PatternDialWidget::selectHandle(std::optional<Handle> handle) {
  if (handle && !handlePosition(*handle)) handle.reset();
  selected_ = handle;
  update();
}

std::optional<QPointF> PatternDialWidget::handlePosition(const Handle& handle) const {
  for (const plot::DialHandle& h : handles()) {
    if (h.muscle == handle.muscle && h.edge == handle.edge && h.leg == handle.leg) {
      return toQ(h.position);
    }
  }
  return std::nullopt;
}

int PatternDialWidget::dialCount() const { return static_cast<int>(layout_.dials.size()); }

plot::DialFrame PatternDialWidget::dialFrame(int dial) const {
  if (dial < 0 || dial >= dialCount()) return {};
  return layout_.dials[static_cast<size_t>(dial)];
}

QPointF PatternDialWidget::pointAt(int dial, double angle_deg, double radius_px) const {
  return toQ(plot::dialPoint(dialFrame(dial).centre, radius_px, angle_deg));
}

std::optional<PatternDialWidget::PointInfo> PatternDialWidget::infoAt(QPointF pos) const {
  for (size_t k = 0; k < layout_.dials.size(); ++k) {
    const auto hit = plot::hitDial(layout_.dials[k], fromQ(pos));
    if (hit) return PointInfo{static_cast<int>(k), *hit};
  }
  return std::nullopt;
}

QString PatternDialWidget::toolTipTextAt(QPointF pos) const {
  if (editable_) {
    const auto hs = handles();
    if (const auto i = plot::hitHandle(hs, fromQ(pos), kHandleHitRadius)) {
      const plot::DialHandle& h = hs[*i];
      const QString muscle =
          h.leg == Leg::left ? tr("%1 (left leg, right crank at)").arg(muscleDisplayName(h.muscle))
                             : muscleDisplayName(h.muscle);
      return (h.edge == DialEdge::on ? tr("%1: ON at %2") : tr("%1: OFF at %2"))
                 .arg(muscle, degreesText(h.angle_deg)) +
             u'\n' + tr("Drag, or use the arrow keys (Shift: 10°)");
    }
  }
  const auto info = infoAt(pos);
  if (!info) return {};
  const plot::DialPattern& p = patterns_[static_cast<size_t>(info->dial)];
  const double angle = std::round(info->hit.angle_deg);
  QString text = tr("Right crank %1").arg(degreesText(wrapDegrees(angle)));
  if (!p.label.empty()) text = QString::fromStdString(p.label) + u'\n' + text;
  if (info->hit.muscle) {
    const MuscleGroup m = *info->hit.muscle;
    const bool left = info->hit.left_leg.value_or(false);
    const double crank_rad = angle * std::numbers::pi / 180.0;
    // on the left track the angle shown is where the right crank is when the left leg's
    // window passes this point: the left leg's window is the right one + 180°
    const double on_here =
        left ? p.pattern.leftIntensity(m, crank_rad) : p.pattern.rightIntensity(m, crank_rad);
    QString leg = left ? tr("left leg") : tr("right leg");
    text += u'\n' + tr("%1, %2: %3")
                        .arg(muscleDisplayName(m), leg,
                             windowText(p.pattern, m, left ? Leg::left : Leg::right));
    text += u'\n' + (on_here > 0.0 ? tr("stimulated here") : tr("not stimulated here"));
  }
  return text;
}

bool PatternDialWidget::canUndo() const { return !undo_.empty(); }

void PatternDialWidget::undo() {
  if (undo_.empty() || patterns_.empty()) return;
  patterns_.front().pattern = undo_.back();
  undo_.pop_back();
  if (selected_ && !handlePosition(*selected_)) selected_.reset();
  edited();
}

// --- layout ---------------------------------------------------------------------------

void PatternDialWidget::relayout() {
  Layout l;
  const QFontMetricsF fm(font());
  const QFontMetricsF sfm(smallFont(font()));
  std::array<bool, kMuscleGroupCount> shown{}, band{};
  for (const plot::DialPattern& p : patterns_) {
    for (const StimulationWindow& w : p.pattern.muscles) {
      if (plot::drawableWindow(w)) shown[static_cast<size_t>(w.muscle)] = true;
    }
    for (size_t m = 0; m < kMuscleGroupCount; ++m) {
      if (p.policy_curve[m].size() >= 2) shown[m] = band[m] = true;
    }
  }
  const auto rings = static_cast<double>(std::count(shown.begin(), shown.end(), true));
  const bool labels = std::any_of(patterns_.begin(), patterns_.end(),
                                  [](const plot::DialPattern& p) { return !p.label.empty(); });
  l.label_height = labels ? fm.height() + 4.0 : 2.0;
  l.info_height = std::max(1.0, rings) * sfm.height() + 6.0;
  // room for the tick labels: their boxes sit just outside the ticks (see paintEvent)
  const double label_w = sfm.horizontalAdvance(QStringLiteral("270°"));
  l.tick_space_x = 14.0 + label_w + 4.0;
  l.tick_space_y = 14.0 + sfm.height() + 2.0;
  int notes = ignored_patterns_ > 0 ? 1 : 0;
  for (const plot::DialPattern& p : patterns_) {
    for (const StimulationWindow& w : p.pattern.muscles) notes += plot::drawableWindow(w) ? 0 : 1;
  }
  l.any_band = std::any_of(band.begin(), band.end(), [](bool b) { return b; });
  const double legend_h = sfm.height() * (2.0 + notes + (l.any_band ? 1 : 0)) + 8.0;
  const QRectF all = QRectF(rect()).adjusted(6.0, 4.0, -6.0, -4.0);
  const QRectF area(all.left(), all.top(), all.width(), std::max(0.0, all.height() - legend_h));
  l.legend = QRectF(all.left(), area.bottom() + 4.0, all.width(), legend_h - 4.0);
  // the widest line of numbers under a dial, so a layout that would cut it loses
  double info_w = 0.0;
  for (const plot::DialPattern& p : patterns_) {
    for (size_t m = 0; m < kMuscleGroupCount; ++m) {
      if (!shown[m]) continue;
      const auto g = static_cast<MuscleGroup>(m);
      info_w = std::max(info_w, sfm.horizontalAdvance(tr("%1: %2").arg(muscleDisplayName(g),
                                                                       windowText(p.pattern, g))));
    }
  }
  info_w += sfm.height() + 14.0;  // swatch and margins
  const int n = static_cast<int>(patterns_.size());
  int best_columns = 1;
  double best_score = -1e9;
  for (int c = 1; c <= std::max(1, n); ++c) {
    const int rows = (std::max(1, n) + c - 1) / c;
    const double cw = area.width() / c, ch = area.height() / rows;
    const double r = std::min(cw - 2.0 * l.tick_space_x,
                              ch - l.label_height - l.info_height - 2.0 * l.tick_space_y) /
                     2.0;
    const double score = cw >= info_w ? r : r * 0.6;
    if (score > best_score + 0.5) {
      best_score = score;
      best_columns = c;
    }
  }
  const int columns = best_columns;
  const int rows = (std::max(1, n) + columns - 1) / columns;
  const double cw = area.width() / columns, ch = area.height() / rows;
  const double radius =
      std::max(16.0, std::min(cw - 2.0 * l.tick_space_x,
                              ch - l.label_height - l.info_height - 2.0 * l.tick_space_y) /
                         2.0);
  // small dials are labelled every 90° only, so their labels do not collide
  l.tick_label_step = radius >= 75.0 ? 30 : 90;
  l.hub_radius = radius * plot::kDialHubFraction;
  const auto ring_layout = plot::layoutRings(radius, l.hub_radius, shown, band, true);
  for (int k = 0; k < n; ++k) {
    const int row = k / columns;
    // an incomplete last row is centred
    const int in_row = std::min(columns, n - row * columns);
    const double row_left = area.left() + (area.width() - cw * in_row) / 2.0;
    const QRectF cell(row_left + cw * (k % columns), area.top() + ch * row, cw, ch);
    const double content = l.label_height + 2.0 * (l.tick_space_y + radius) + l.info_height;
    const double top = cell.top() + std::max(0.0, (ch - content) / 2.0);
    DialFrame f;
    f.centre = {cell.center().x(), top + l.label_height + l.tick_space_y + radius};
    f.radius = radius;
    f.rings = ring_layout;
    l.dials.push_back(f);
    l.cells.push_back(cell);
  }
  layout_ = std::move(l);
}

std::vector<plot::DialHandle> PatternDialWidget::handles() const {
  if (!editable_ || patterns_.empty() || layout_.dials.empty()) return {};
  return plot::dialHandles(layout_.dials.front(), patterns_.front().pattern);
}

std::optional<size_t> PatternDialWidget::selectedIndex() const {
  if (!selected_) return std::nullopt;
  const auto hs = handles();
  for (size_t i = 0; i < hs.size(); ++i) {
    if (hs[i].muscle == selected_->muscle && hs[i].edge == selected_->edge &&
        hs[i].leg == selected_->leg) {
      return i;
    }
  }
  return std::nullopt;
}

// --- editing --------------------------------------------------------------------------

bool PatternDialWidget::moveSelected(double delta_deg) {
  if (!selected_ || patterns_.empty()) return false;
  const StimulationWindow* w = patterns_.front().pattern.window(selected_->leg, selected_->muscle);
  if (w == nullptr) return false;
  const StimulationWindow moved = plot::moveWindowEdge(*w, selected_->edge, delta_deg, limits_);
  if (moved == *w) return false;
  setWindow(selected_->leg, moved);
  return true;
}

void PatternDialWidget::setWindow(Leg leg, const StimulationWindow& window) {
  Pattern& pattern = patterns_.front().pattern;
  for (StimulationWindow& w :
       leg == Leg::left && !pattern.linked() ? pattern.left_muscles : pattern.muscles) {
    if (w.muscle == window.muscle) w = window;
  }
}

void PatternDialWidget::pushUndo() {
  if (!patterns_.empty()) undo_.push_back(patterns_.front().pattern);
}

void PatternDialWidget::edited() {
  updateAccessibleText();
  update();
  QAccessibleEvent ev(this, QAccessible::DescriptionChanged);
  QAccessible::updateAccessibility(&ev);
  emit patternEdited(patterns_.front().pattern);
}

QString PatternDialWidget::windowText(const Pattern& pattern, MuscleGroup muscle,
                                      std::optional<Leg> only_leg) const {
  const auto legText = [&](Leg leg) {
    const StimulationWindow* w = pattern.window(leg, muscle);
    if (w == nullptr || !plot::drawableWindow(*w)) return tr("not stimulated");
    QString s = tr("ON %1 → OFF %2")
                    .arg(degreesText(wrapDegrees(w->on_deg)), degreesText(wrapDegrees(w->off_deg)));
    if (w->intensity < 1.0) {
      s += QStringLiteral(" · ") + tr("%1 %").arg(std::round(w->intensity * 100.0), 0, 'f', 0);
    }
    if (w->ramp_deg > 0.0) s += QStringLiteral(" · ") + tr("ramp %1").arg(degreesText(w->ramp_deg));
    return s;
  };
  if (only_leg) return legText(*only_leg);
  if (pattern.linked()) return legText(Leg::right);
  // unlinked: both legs' windows, short (intensity and ramp are in the tooltip)
  const auto shortText = [&](Leg leg) {
    const StimulationWindow* w = pattern.window(leg, muscle);
    if (w == nullptr || !plot::drawableWindow(*w)) return tr("off");
    // whole degrees: two legs share one line
    const auto whole = [](double deg) {
      return QStringLiteral("%1°").arg(std::lround(wrapDegrees(deg)) % 360);
    };
    return tr("%1→%2").arg(whole(w->on_deg), whole(w->off_deg));
  };
  return tr("R %1 · L %2").arg(shortText(Leg::right), shortText(Leg::left));
}

void PatternDialWidget::updateAccessibleText() {
  QStringList parts;
  for (const plot::DialPattern& p : patterns_) {
    QStringList muscles;
    for (const StimulationWindow& w : p.pattern.muscles) {
      muscles << tr("%1 %2").arg(muscleDisplayName(w.muscle), windowText(p.pattern, w.muscle));
    }
    const QString label = p.label.empty() ? tr("pattern") : QString::fromStdString(p.label);
    parts << tr("%1: %2").arg(label, muscles.join(QStringLiteral("; ")));
  }
  QString text =
      tr("Right-leg crank-angle windows, 0° = right pedal at top, forward clockwise; "
         "left leg the same + 180°.");
  if (!parts.isEmpty()) text += u' ' + parts.join(QStringLiteral(". ")) + u'.';
  if (editable_) {
    text += u' ' + tr("Tab selects an ON or OFF handle, the arrow keys move it by 1° (Shift: "
                      "10°), Ctrl+Z undoes.");
  }
  setAccessibleDescription(text);
}

// --- events ---------------------------------------------------------------------------

bool PatternDialWidget::event(QEvent* event) {
  if (event->type() == QEvent::ToolTip) {
    auto* help = static_cast<QHelpEvent*>(event);
    const QString text = toolTipTextAt(help->pos());
    if (text.isEmpty()) {
      QToolTip::hideText();
      event->ignore();
    } else {
      QToolTip::showText(help->globalPos(), text, this);
    }
    return true;
  }
  if (event->type() == QEvent::KeyPress && editable_) {
    auto* key = static_cast<QKeyEvent*>(event);
    const bool tab = key->key() == Qt::Key_Tab && !(key->modifiers() & Qt::ShiftModifier);
    const bool backtab = key->key() == Qt::Key_Backtab ||
                         (key->key() == Qt::Key_Tab && (key->modifiers() & Qt::ShiftModifier));
    if (tab || backtab) {
      // Tab walks through the handles, then on to the next widget
      const auto hs = handles();
      const auto i = selectedIndex();
      std::optional<size_t> next;
      if (!hs.empty()) {
        if (!i) {
          next = tab ? 0 : hs.size() - 1;
        } else if (tab && *i + 1 < hs.size()) {
          next = *i + 1;
        } else if (backtab && *i > 0) {
          next = *i - 1;
        }
      }
      if (next) {
        selected_ = Handle{hs[*next].muscle, hs[*next].edge, hs[*next].leg};
        update();
        return true;
      }
      selected_.reset();
      update();
    }
  }
  return QWidget::event(event);
}

void PatternDialWidget::keyPressEvent(QKeyEvent* event) {
  if (!editable_) {
    QWidget::keyPressEvent(event);
    return;
  }
  if (event->matches(QKeySequence::Undo)) {
    undo();
    return;
  }
  if (event->key() == Qt::Key_Escape && dragging_) {
    dragging_ = false;
    if (drag_undo_pushed_) undo();
    return;
  }
  double delta = 0.0;
  switch (event->key()) {
    case Qt::Key_Right:
    case Qt::Key_Up:
      delta = 1.0;
      break;
    case Qt::Key_Left:
    case Qt::Key_Down:
      delta = -1.0;
      break;
    default:
      QWidget::keyPressEvent(event);
      return;
  }
  if (event->modifiers() & Qt::ShiftModifier) delta *= 10.0;
  if (!selected_) {
    const auto hs = handles();
    if (hs.empty()) return;
    selected_ = Handle{hs.front().muscle, hs.front().edge, hs.front().leg};
  }
  const Pattern before = patterns_.front().pattern;
  if (moveSelected(delta)) {
    undo_.push_back(before);
    edited();
  }
}

void PatternDialWidget::mousePressEvent(QMouseEvent* event) {
  if (!editable_ || event->button() != Qt::LeftButton) {
    QWidget::mousePressEvent(event);
    return;
  }
  const auto hs = handles();
  const auto i = plot::hitHandle(hs, fromQ(event->position()), kHandleHitRadius);
  if (i) {
    selected_ = Handle{hs[*i].muscle, hs[*i].edge, hs[*i].leg};
    dragging_ = true;
    drag_undo_pushed_ = false;
    drag_start_ = patterns_.front().pattern;
  } else {
    selected_.reset();
  }
  update();
  event->accept();
}

void PatternDialWidget::mouseMoveEvent(QMouseEvent* event) {
  if (!dragging_ || !selected_ || patterns_.empty()) {
    QWidget::mouseMoveEvent(event);
    return;
  }
  const auto pos = handlePosition(*selected_);
  const StimulationWindow* w = patterns_.front().pattern.window(selected_->leg, selected_->muscle);
  if (!pos || w == nullptr) return;
  const DialFrame& f = layout_.dials.front();
  if (plot::dialDistance(f.centre, fromQ(event->position())) < 4.0) return;  // no direction
  // snapped to whole degrees; the edge follows the pointer's shortest turn from where it is
  const double target =
      wrapDegrees(std::round(plot::dialAngle(f.centre, fromQ(event->position()))));
  // the left track shows a left edge where the right crank is then: + 180°
  const double shown = selected_->leg == Leg::left ? 180.0 : 0.0;
  const double current =
      wrapDegrees((selected_->edge == DialEdge::on ? w->on_deg : w->off_deg) + shown);
  const double delta = plot::signedDegrees(current, target);
  if (delta == 0.0) return;
  const Pattern before = patterns_.front().pattern;
  if (moveSelected(delta)) {
    if (!drag_undo_pushed_) {
      undo_.push_back(before);
      drag_undo_pushed_ = true;
    }
    edited();
    if (const auto p = handlePosition(*selected_)) {
      const StimulationWindow* now =
          patterns_.front().pattern.window(selected_->leg, selected_->muscle);
      QString muscle = muscleDisplayName(selected_->muscle);
      if (selected_->leg == Leg::left) muscle = tr("%1 (left leg)").arg(muscle);
      QToolTip::showText(
          mapToGlobal(p->toPoint()),
          (selected_->edge == DialEdge::on ? tr("%1: ON at %2") : tr("%1: OFF at %2"))
              .arg(muscle, degreesText(wrapDegrees(
                               selected_->edge == DialEdge::on ? now->on_deg : now->off_deg))),
          this);
    }
  }
}

void PatternDialWidget::mouseReleaseEvent(QMouseEvent* event) {
  if (dragging_ && event->button() == Qt::LeftButton) {
    dragging_ = false;
    event->accept();
    return;
  }
  QWidget::mouseReleaseEvent(event);
}

void PatternDialWidget::focusInEvent(QFocusEvent* event) {
  if (editable_ && !selected_) {
    const auto hs = handles();
    if (!hs.empty()) {
      const bool back = event->reason() == Qt::BacktabFocusReason;
      const auto& h = back ? hs.back() : hs.front();
      selected_ = Handle{h.muscle, h.edge, h.leg};
    }
  }
  QWidget::focusInEvent(event);
  update();
}

void PatternDialWidget::focusOutEvent(QFocusEvent* event) {
  dragging_ = false;
  QWidget::focusOutEvent(event);
  update();
}

void PatternDialWidget::resizeEvent(QResizeEvent* event) {
  relayout();
  QWidget::resizeEvent(event);
}

void PatternDialWidget::changeEvent(QEvent* event) {
  if (event->type() == QEvent::FontChange || event->type() == QEvent::StyleChange) relayout();
  QWidget::changeEvent(event);
}

// --- painting -------------------------------------------------------------------------

void PatternDialWidget::paintEvent(QPaintEvent* /*event*/) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  const QPalette pal = palette();
  const QColor base = pal.color(QPalette::Base);
  const QColor ink = pal.color(QPalette::Text);
  const QColor track = mix(base, ink, 0.09);
  const QColor grid = mix(base, ink, 0.22);
  const QColor muted = mix(base, ink, 0.62);
  const QColor highlight = pal.color(QPalette::Highlight);
  p.fillRect(rect(), base);
  const QFont normal = font();
  QFont bold = normal;
  bold.setBold(true);
  const QFont small = smallFont(normal);
  QFont small_bold = small;
  small_bold.setBold(true);
  const QFontMetricsF sfm(small);

  if (patterns_.empty()) {
    p.setPen(muted);
    p.drawText(rect(), Qt::AlignCenter, tr("No pattern to show"));
  }
  const auto hs = handles();
  const auto sel = selectedIndex();
  for (size_t k = 0; k < layout_.dials.size(); ++k) {
    const DialFrame& f = layout_.dials[k];
    const plot::DialPattern& dp = patterns_[k];
    const QPointF c = toQ(f.centre);
    // label
    if (!dp.label.empty()) {
      p.setFont(bold);
      p.setPen(ink);
      const QRectF label_rect(layout_.cells[k].left(),
                              f.centre.y - f.radius - layout_.tick_space_y - layout_.label_height,
                              layout_.cells[k].width(), layout_.label_height);
      p.drawText(label_rect, Qt::AlignHCenter | Qt::AlignBottom,
                 QFontMetricsF(bold).elidedText(QString::fromStdString(dp.label), Qt::ElideRight,
                                                label_rect.width() - 4.0));
    }
    // tracks and the angle grid under the arcs
    p.setBrush(Qt::NoBrush);
    for (const DialRing& r : f.rings) {
      for (const auto& [inner, outer] :
           {std::pair{r.right_inner, r.right_outer}, std::pair{r.left_inner, r.left_outer}}) {
        if (outer <= inner) continue;
        p.setPen(QPen(track, outer - inner, Qt::SolidLine, Qt::FlatCap));
        p.drawEllipse(c, (inner + outer) / 2.0, (inner + outer) / 2.0);
      }
    }
    const double grid_inner = f.rings.empty() ? layout_.hub_radius : f.rings.back().right_inner;
    p.setPen(QPen(grid, 1.0));
    for (int a = 0; a < 360; a += kTickStepDeg) {
      p.drawLine(toQ(plot::dialPoint(f.centre, grid_inner, a)),
                 toQ(plot::dialPoint(f.centre, f.radius, a)));
    }
    // policy bands and ON arcs
    for (const DialRing& r : f.rings) {
      const auto m = static_cast<size_t>(r.muscle);
      const QColor colour = muscleQColor(r.muscle);
      const auto& curve = dp.policy_curve[m];
      if (r.band_outer > r.band_inner && curve.size() >= 2) {
        const double width = r.band_outer - r.band_inner - 2.0;
        const double bin_deg = 360.0 / static_cast<double>(curve.size());
        QPolygonF band;
        for (size_t b = 0; b <= curve.size(); ++b) {
          const size_t i = b % curve.size();
          const double v = std::isfinite(curve[i]) ? std::clamp(curve[i], 0.0, 1.0) : 0.0;
          band << toQ(plot::dialPoint(f.centre, r.band_inner + v * width,
                                      (static_cast<double>(i) + 0.5) * bin_deg));
        }
        for (size_t b = 0; b <= curve.size(); ++b) {
          const size_t i = (curve.size() - b) % curve.size();
          band << toQ(
              plot::dialPoint(f.centre, r.band_inner, (static_cast<double>(i) + 0.5) * bin_deg));
        }
        QColor fill = colour;
        fill.setAlphaF(0.55f);
        p.setPen(QPen(colour, 1.0));
        p.setBrush(fill);
        p.drawPolygon(band);
        p.setBrush(Qt::NoBrush);
        p.setPen(QPen(muted, 1.0, Qt::DashLine));
        const double half = r.band_inner + 0.5 * width;
        p.drawEllipse(c, half, half);
      }
      p.setPen(Qt::NoPen);
      const StimulationWindow* w = dp.pattern.window(r.muscle);
      if (w != nullptr && plot::drawableWindow(*w)) {
        p.setBrush(colour);
        p.drawPolygon(sectorPolygon(f, r.right_inner, r.right_outer, wrapDegrees(w->on_deg),
                                    wrapDegrees(w->off_deg)));
      }
      const StimulationWindow* left = dp.pattern.window(Leg::left, r.muscle);
      if (r.left_outer > r.left_inner && left != nullptr && plot::drawableWindow(*left)) {
        // the left leg's window, in its own crank angle, drawn where the right crank is
        QColor light = colour;
        light.setAlphaF(static_cast<float>(kLeftAlpha));
        p.setBrush(light);
        p.drawPolygon(sectorPolygon(f, r.left_inner, r.left_outer,
                                    wrapDegrees(wrapDegrees(left->on_deg) + 180.0),
                                    wrapDegrees(wrapDegrees(left->off_deg) + 180.0)));
      }
    }
    // ticks, labels and top dead centre
    p.setBrush(Qt::NoBrush);
    for (int a = 0; a < 360; a += 10) {
      const bool major = a % kTickStepDeg == 0;
      p.setPen(QPen(ink, major ? 1.5 : 1.0));
      p.drawLine(toQ(plot::dialPoint(f.centre, f.radius + 3.0, a)),
                 toQ(plot::dialPoint(f.centre, f.radius + (major ? 11.0 : 7.0), a)));
    }
    p.setFont(small);
    for (int a = 0; a < 360; a += layout_.tick_label_step) {
      const QString text = a == 0 ? tr("0° TDC") : degreesText(a);
      p.setFont(a == 0 ? small_bold : small);
      const QFontMetricsF tfm(a == 0 ? small_bold : small);
      const double w = tfm.horizontalAdvance(text), h = tfm.height();
      const double rad = a * std::numbers::pi / 180.0;
      // far enough out that the label's box clears the ticks at any angle
      const double out =
          f.radius + 14.0 + std::abs(std::sin(rad)) * w / 2.0 + std::abs(std::cos(rad)) * h / 2.0;
      const QPointF at = toQ(plot::dialPoint(f.centre, out, a));
      p.setPen(ink);
      p.drawText(QRectF(at.x() - w / 2.0 - 2.0, at.y() - h / 2.0, w + 4.0, h), Qt::AlignCenter,
                 text);
    }
    {
      // top dead centre: a wedge pointing at 0°
      const QPointF tip = toQ(plot::dialPoint(f.centre, f.radius + 1.0, 0.0));
      QPolygonF wedge;
      wedge << tip << QPointF(tip.x() - 6.0, tip.y() - 10.0)
            << QPointF(tip.x() + 6.0, tip.y() - 10.0);
      p.setPen(Qt::NoPen);
      p.setBrush(ink);
      p.drawPolygon(wedge);
    }
    // the pedalling direction: a clockwise arrow in the hub
    {
      const double r = layout_.hub_radius * 0.6;
      QPainterPath arc;
      arc.moveTo(toQ(plot::dialPoint(f.centre, r, -50.0)));
      for (int a = -48; a <= 38; a += 2) arc.lineTo(toQ(plot::dialPoint(f.centre, r, a)));
      p.setBrush(Qt::NoBrush);
      p.setPen(QPen(muted, 2.0));
      p.drawPath(arc);
      QPolygonF head;
      const double hw = std::max(3.0, r * 0.22);
      head << toQ(plot::dialPoint(f.centre, r, 62.0))
           << toQ(plot::dialPoint(f.centre, r - hw, 38.0))
           << toQ(plot::dialPoint(f.centre, r + hw, 38.0));
      p.setPen(Qt::NoPen);
      p.setBrush(muted);
      p.drawPolygon(head);
    }
    // the numbers under the dial
    {
      double y = f.centre.y + f.radius + layout_.tick_space_y + 2.0;
      const double sw = std::round(sfm.height() * 0.7);
      double text_w = 0.0;
      for (const DialRing& r : f.rings) {
        text_w =
            std::max(text_w, sfm.horizontalAdvance(tr("%1: %2").arg(
                                 muscleDisplayName(r.muscle), windowText(dp.pattern, r.muscle))));
      }
      const double max_w = layout_.cells[k].width() - 8.0;
      const double x = std::max(layout_.cells[k].left() + 4.0,
                                f.centre.x - (std::min(text_w, max_w - sw - 6.0) + sw + 6.0) / 2.0);
      if (f.rings.empty()) {
        p.setFont(small);
        p.setPen(muted);
        p.drawText(QRectF(layout_.cells[k].left(), y, layout_.cells[k].width(), sfm.height()),
                   Qt::AlignHCenter, tr("no stimulated muscle"));
      }
      for (const DialRing& r : f.rings) {
        const bool selected_muscle = k == 0 && sel && hs[*sel].muscle == r.muscle;
        p.setPen(Qt::NoPen);
        p.setBrush(muscleQColor(r.muscle));
        p.drawRect(QRectF(x, y + (sfm.height() - sw) / 2.0, sw, sw));
        p.setFont(selected_muscle ? small_bold : small);
        p.setPen(ink);
        const QString line =
            tr("%1: %2").arg(muscleDisplayName(r.muscle), windowText(dp.pattern, r.muscle));
        p.drawText(QRectF(x + sw + 6.0, y, max_w - sw - 6.0, sfm.height()),
                   Qt::AlignLeft | Qt::AlignVCenter,
                   sfm.elidedText(line, Qt::ElideRight, max_w - sw - 6.0));
        y += sfm.height();
      }
    }
    // the crank marker on top of everything drawn so far
    if (crank_deg_) {
      const QPointF from = toQ(plot::dialPoint(f.centre, layout_.hub_radius * 0.35, *crank_deg_));
      const QPointF to = toQ(plot::dialPoint(f.centre, f.radius + 6.0, *crank_deg_));
      const QPointF left_to =
          toQ(plot::dialPoint(f.centre, f.radius * 0.85, wrapDegrees(*crank_deg_ + 180.0)));
      p.setBrush(Qt::NoBrush);
      p.setPen(QPen(base, 7.0, Qt::SolidLine, Qt::RoundCap));
      p.drawLine(from, to);
      p.setPen(QPen(ink, 3.0, Qt::SolidLine, Qt::RoundCap));
      p.drawLine(from, to);
      p.setPen(QPen(muted, 2.0, Qt::DashLine, Qt::RoundCap));
      p.drawLine(c, left_to);
      p.setPen(QPen(base, 2.0));
      p.setBrush(ink);
      p.drawEllipse(to, 6.0, 6.0);
    }
  }
  // handles of the edited dial
  if (!hs.empty()) {
    const DialFrame& f = layout_.dials.front();
    for (size_t i = 0; i < hs.size(); ++i) {
      const plot::DialHandle& h = hs[i];
      const DialRing* r = plot::findRing(f, h.muscle);
      const double track_w = r == nullptr         ? 10.0
                             : h.leg == Leg::left ? r->left_outer - r->left_inner
                                                  : r->right_outer - r->right_inner;
      const double rv = std::clamp(track_w / 2.0 + 3.0, 8.0, 14.0);
      const QPointF at = toQ(h.position);
      const QColor colour = muscleQColor(h.muscle);
      if (sel && *sel == i) {
        // the selected handle: a ring in the text colour (dashed while the dial has no focus)
        p.setBrush(Qt::NoBrush);
        p.setPen(QPen(base, 6.0));
        p.drawEllipse(at, rv + 5.0, rv + 5.0);
        p.setPen(QPen(ink, 3.0, hasFocus() ? Qt::SolidLine : Qt::DashLine));
        p.drawEllipse(at, rv + 5.0, rv + 5.0);
      }
      // ON: a filled knob; OFF: a ring (also told apart by their glyphs and tooltips)
      QColor glyph = ink;
      if (h.edge == DialEdge::on) {
        p.setPen(QPen(ink, 1.5));
        p.setBrush(colour);
        // black on light muscle colours (orange), white on dark ones (blue, green)
        const double luma =
            0.2126 * colour.redF() + 0.7152 * colour.greenF() + 0.0722 * colour.blueF();
        glyph = luma > 0.5 ? QColor(Qt::black) : QColor(Qt::white);
      } else {
        p.setPen(QPen(colour, 3.5));
        p.setBrush(base);
      }
      p.drawEllipse(at, rv, rv);
      p.setPen(glyph);
      p.setFont(small_bold);
      const QString letter =
          h.edge == DialEdge::on ? tr("I", "ON handle glyph") : tr("O", "OFF handle glyph");
      if (rv >= 10.0) {
        p.drawText(QRectF(at.x() - rv, at.y() - rv, 2 * rv, 2 * rv), Qt::AlignCenter, letter);
      }
    }
  }
  // legend and notes
  p.setFont(small);
  p.setPen(ink);
  double y = layout_.legend.top();
  const double lh = sfm.height();
  const auto line = [&](const QString& text, const QColor& colour) {
    p.setPen(colour);
    p.drawText(QRectF(layout_.legend.left(), y, layout_.legend.width(), lh), Qt::AlignHCenter,
               sfm.elidedText(text, Qt::ElideRight, layout_.legend.width()));
    y += lh;
  };
  line(tr("Solid: right leg · light, inner: left leg (+180°)") +
           (crank_deg_ ? tr(" · line: right crank") : QString()),
       ink);
  if (layout_.any_band) line(tr("Band: learned policy intensity; dashed circle = 0.5"), ink);
  line(tr("0° = right pedal at top, forward clockwise"), muted);
  if (ignored_patterns_ > 0) {
    line(tr("Note: only the first %1 patterns are shown; %2 more ignored")
             .arg(kMaxPatterns)
             .arg(ignored_patterns_),
         muted);
  }
  for (const plot::DialPattern& dp : patterns_) {
    for (const StimulationWindow& w : dp.pattern.muscles) {
      if (!plot::drawableWindow(w)) {
        line(tr("Note: %1 window of %2 is empty or not finite; not drawn")
                 .arg(muscleDisplayName(w.muscle),
                      dp.label.empty() ? tr("a pattern") : QString::fromStdString(dp.label)),
             muted);
      }
    }
  }
  if (hasFocus() && !sel) {
    p.setBrush(Qt::NoBrush);
    p.setPen(QPen(highlight, 2.0));
    p.drawRoundedRect(QRectF(rect()).adjusted(1.5, 1.5, -1.5, -1.5), 4.0, 4.0);
  }
}

}  // namespace fes::ui
