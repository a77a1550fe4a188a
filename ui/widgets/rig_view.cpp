#include "widgets/rig_view.h"

#include <QEvent>
#include <QPainter>
#include <QPainterPath>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "model/gait10dof18musc_parameters.h"
#include "widgets/widget_style.h"

namespace fes::ui {

namespace {

constexpr double kPi = std::numbers::pi;
double rad(double deg) { return deg * kPi / 180.0; }

struct V {
  double x, y;
};
V operator+(V a, V b) { return {a.x + b.x, a.y + b.y}; }
V operator-(V a, V b) { return {a.x - b.x, a.y - b.y}; }
V operator*(double k, V a) { return {k * a.x, k * a.y}; }
// R(phi) v (RIG.md: rotation about +z)
V rot(double phi, V v) {
  const double c = std::cos(phi), s = std::sin(phi);
  return {c * v.x - s * v.y, s * v.x + c * v.y};
}

// The posture of one leg in world coordinates (m), from the engine's solution.
struct LegDrawing {
  V hip, knee, ankle, foot_pedal, pedal, heel, toe, toe_top, ankle_back, ankle_front;
  double phi_femur = 0.0, phi_tibia = 0.0;
  bool reachable = true;
};

LegDrawing legDrawing(const model::LegGeometry& g, double crank_rad, bool left) {
  const model::LegPose pose = model::solveLegPose(g, crank_rad, left);
  const double k_s = g.shank_m / model::kNominalShank_m;
  LegDrawing d;
  d.hip = {g.hip_x_m, g.hip_y_m};
  d.knee = {pose.knee_x_m, pose.knee_y_m};
  d.phi_femur = g.seat_angle_rad + pose.hip_flexion_rad;
  d.phi_tibia = d.phi_femur + pose.knee_angle_rad;
  const auto tibia = [&](double x, double y) { return d.knee + rot(d.phi_tibia, k_s * V{x, y}); };
  d.ankle = tibia(0.0, -model::kNominalShank_m);
  d.foot_pedal = tibia(model::kPedalInTibiaX_m, model::kPedalInTibiaY_m);
  d.pedal = {pose.pedal_x_m, pose.pedal_y_m};
  // foot: the ankle locked at 90°, sole through the pedal point (RIG.md: spindle 6.4 cm
  // below and 7.3 cm in front of the ankle)
  d.ankle_back = tibia(-0.035, -0.43);
  d.ankle_front = tibia(0.04, -0.43);
  d.heel = tibia(-0.065, -0.43 - 0.07);
  d.toe = tibia(0.20, -0.43 - 0.075);
  d.toe_top = tibia(0.18, -0.43 - 0.035);
  d.reachable = pose.reachable;
  return d;
}

// Pelvis frame point (OpenSim, m) to world: the pelvis rotated by the seat angle, its hip
// point on H (RIG.md).
V pelvisToWorld(const model::LegGeometry& g, V p) {
  const V hip_in_pelvis{model::gait10dof18musc::kHipInPelvis_m[0],
                        model::gait10dof18musc::kHipInPelvis_m[1]};
  return V{g.hip_x_m, g.hip_y_m} + rot(g.seat_angle_rad, p - hip_in_pelvis);
}

// A moving path point (tibia frame) at knee angle q, as the engine's muscle paths place it
// (muscle_path.cpp, evaluateCurve): the splines scaled by k_s, plus OpenSim's tibia offset
// from the pin knee, R(-q) k_t (tx(q), ty(q) - knee_y).
V movingPoint(const model::KneeCurve& curve, double q, double k_t, double k_s) {
  double slope = 0.0;
  V p{k_s * model::evaluateSpline(curve.x, q, &slope),
      k_s * model::evaluateSpline(curve.y, q, &slope)};
  if (curve.tx != nullptr && curve.ty != nullptr) {
    const V t{k_t * model::evaluateSpline(*curve.tx, q, &slope),
              k_t * (model::evaluateSpline(*curve.ty, q, &slope) - curve.knee_y)};
    p = p + rot(-q, t);
  }
  return p;
}

// The world position of a muscle path point on the given leg posture.
V pathPointWorld(const model::LegGeometry& g, const LegDrawing& d, const model::PathPoint& p) {
  const double k_s = g.shank_m / model::kNominalShank_m;
  const double k_t = g.thigh_m / model::kNominalThigh_m;
  V local{p.x, p.y};
  if (p.curve != nullptr) local = movingPoint(*p.curve, d.phi_tibia - d.phi_femur, k_t, k_s);
  switch (p.segment) {
    case model::Segment::pelvis:
      return pelvisToWorld(g, local);
    case model::Segment::femur:
      return d.hip + rot(d.phi_femur, local);
    case model::Segment::tibia:
      return d.knee + rot(d.phi_tibia, local);
    case model::Segment::calcn: {
      const V offset{k_s * model::gait10dof18musc::kCalcnInTibia_m[0],
                     k_s * model::gait10dof18musc::kCalcnInTibia_m[1]};
      return d.knee + rot(d.phi_tibia, local + offset);
    }
  }
  return d.hip;
}

std::optional<MuscleGroup> groupOf(model::MuscleId id) {
  switch (id) {
    case model::MuscleId::rect_fem:
    case model::MuscleId::vasti:
      return MuscleGroup::quadriceps;
    case model::MuscleId::hamstrings:
      return MuscleGroup::hamstrings;
    case model::MuscleId::glut_max:
      return MuscleGroup::gluteus_maximus;
    default:
      return std::nullopt;
  }
}

// Trunk and head, scaled with the legs (OpenSim's lumbar joint in the pelvis frame).
struct Trunk {
  V lumbar, shoulder, head;
  double head_radius;
};
Trunk trunkOf(const model::LegGeometry& g) {
  const double k = (g.thigh_m / model::kNominalThigh_m + g.shank_m / model::kNominalShank_m) / 2.0;
  Trunk t;
  t.lumbar = pelvisToWorld(g, {-0.1007, 0.0815});
  const V up = rot(g.seat_angle_rad, {0.0, 1.0});
  t.shoulder = t.lumbar + (0.42 * k) * up;
  t.head = t.lumbar + (0.56 * k) * up;
  t.head_radius = 0.095 * k;
  return t;
}

// The seat: pan under the pelvis and a backrest along the trunk, in the pelvis frame.
struct Seat {
  V pan_back, pan_front, back_top;
};
Seat seatOf(const model::LegGeometry& g) {
  const double k = g.thigh_m / model::kNominalThigh_m;
  return {pelvisToWorld(g, {-0.19, -0.14}), pelvisToWorld(g, {0.02 + 0.06 * k, -0.14}),
          pelvisToWorld(g, {-0.19, 0.50})};
}

constexpr double kChainring_m = 0.09;
constexpr double kPedalHalf_m = 0.05;

QString cm(double metres) { return QString::number(metres * 100.0, 'f', 1); }

}  // namespace

QStringList flowItems(const QStringList& items, const QFontMetricsF& fm, double width) {
  QStringList lines;
  QString line;
  const QString sep = QStringLiteral("  ·  ");
  auto add = [&](const QString& piece, const QString& joint) {
    const QString candidate = line.isEmpty() ? piece : line + joint + piece;
    if (!line.isEmpty() && fm.horizontalAdvance(candidate) > width) {
      lines << line;
      line = piece;
    } else {
      line = candidate;
    }
  };
  for (const QString& item : items) {
    if (fm.horizontalAdvance(item) <= width) {
      add(item, sep);
      continue;
    }
    // too wide alone: its own lines, broken between words, so nothing is cut off
    if (!line.isEmpty()) lines << line;
    line.clear();
    for (const QString& word : item.split(u' ', Qt::SkipEmptyParts)) add(word, QStringLiteral(" "));
    lines << line;
    line.clear();
  }
  if (!line.isEmpty()) lines << line;
  return lines;
}

RigView::RigView(QWidget* parent) : QWidget(parent) {
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
  setAccessibleName(tr("Rider and rig, side view"));
  timer_.setInterval(kAnimationIntervalMs);
  timer_.setTimerType(Qt::CoarseTimer);
  connect(&timer_, &QTimer::timeout, this, &RigView::tick);
  setSetup(fes::Setup{});
}

void RigView::setSetup(const fes::Setup& setup) {
  setup_ = setup;
  geometry_ = model::legGeometryFrom(setup);
  muscles_.clear();
  if (setup.thigh_m > 0.0 && setup.shank_m > 0.0) {
    for (model::MusclePath& p :
         model::buildLegMuscles(model::Side::right, {setup.thigh_m, setup.shank_m})) {
      if (groupOf(p.id)) muscles_.push_back(std::move(p));
    }
  }
  computeBounds();
  relayout();
  setAccessibleDescription(
      tr("Side view drawn to scale: %1").arg(figures().join(QStringLiteral(", "))));
  update();
}

void RigView::setCrankAngle(double right_crank_deg) {
  if (!std::isfinite(right_crank_deg)) return;
  crank_deg_ = wrapDegrees(right_crank_deg);
  followPattern();
  update();
  emit crankAngleChanged(crank_deg_);
}

double RigView::crankAngle() const { return crank_deg_; }

void RigView::setActivations(const std::array<double, fes::kMuscleGroupCount>& right,
                             const std::array<double, fes::kMuscleGroupCount>& left) {
  const auto clamp01 = [](double v) { return std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0; };
  for (size_t m = 0; m < right_.size(); ++m) {
    right_[m] = clamp01(right[m]);
    left_[m] = clamp01(left[m]);
  }
  update();
}

void RigView::setPattern(std::optional<fes::Pattern> pattern) {
  pattern_ = std::move(pattern);
  if (!pattern_) right_ = left_ = {};  // nothing stimulates any more
  followPattern();
  update();
}

void RigView::setAnimating(bool animating, double cadence_rpm) {
  if (animating && std::isfinite(cadence_rpm)) cadence_rpm_ = cadence_rpm;
  if (animating) {
    clock_.start();
    if (!timer_.isActive()) timer_.start();
  } else {
    timer_.stop();
  }
}

void RigView::setFailure(std::optional<double> failing_crank_deg, const QString& remedy) {
  if (failing_crank_deg && !std::isfinite(*failing_crank_deg)) failing_crank_deg.reset();
  failure_deg_ = failing_crank_deg ? std::optional(wrapDegrees(*failing_crank_deg)) : std::nullopt;
  remedy_ = failure_deg_ ? remedy : QString();
  relayout();
  update();
}

QSize RigView::sizeHint() const { return {560, 560}; }

QSize RigView::minimumSizeHint() const { return {260, 260}; }

const std::array<double, fes::kMuscleGroupCount>& RigView::rightActivations() const {
  return right_;
}

const std::array<double, fes::kMuscleGroupCount>& RigView::leftActivations() const { return left_; }

bool RigView::isAnimating() const { return timer_.isActive(); }

double RigView::cadenceRpm() const { return cadence_rpm_; }

void RigView::advance(double seconds) {
  if (!std::isfinite(seconds) || seconds <= 0.0) return;
  setCrankAngle(crank_deg_ + cadence_rpm_ * 6.0 * seconds);  // 1 RPM = 6 deg/s
}

QPointF RigView::toWidget(double x_m, double y_m) const {
  return {frame_.origin.x() + x_m * frame_.scale, frame_.origin.y() - y_m * frame_.scale};
}

double RigView::pixelsPerMetre() const { return frame_.scale; }

QPointF RigView::pedalPixel(bool left_leg) const {
  const model::PlanarPoint p = model::pedalPoint(geometry_, rad(crank_deg_), left_leg);
  return toWidget(p.x_m, p.y_m);
}

std::optional<QPointF> RigView::failureMarkerPixel() const {
  if (!failure_deg_) return std::nullopt;
  const model::PlanarPoint p = model::pedalPoint(geometry_, rad(*failure_deg_), false);
  return toWidget(p.x_m, p.y_m);
}

std::optional<double> RigView::failureAngle() const { return failure_deg_; }

bool RigView::reachable(bool left_leg) const {
  return model::solveLegPose(geometry_, rad(crank_deg_), left_leg).reachable;
}

QString RigView::failureText() const {
  if (!failure_deg_) return {};
  return tr("Reach check fails at %1°").arg(QString::number(*failure_deg_, 'f', 0)) +
         (remedy_.isEmpty() ? QString() : QStringLiteral(": ") + remedy_);
}

QStringList RigView::figures() const {
  return {tr("thigh %1 cm").arg(cm(setup_.thigh_m)), tr("shank %1 cm").arg(cm(setup_.shank_m)),
          tr("crank %1 cm").arg(cm(setup_.crank_arm_m)),
          tr("seat %1°").arg(QString::number(setup_.seat_angle_deg, 'f', 0)),
          tr("hip %1 cm behind, %2 cm above the crank")
              .arg(cm(setup_.crank_to_hip_horizontal_m), cm(setup_.crank_to_hip_vertical_m))};
}

void RigView::tick() {
  const double dt = std::clamp(static_cast<double>(clock_.restart()) / 1000.0, 0.0, 0.2);
  advance(dt);
}

void RigView::followPattern() {
  if (!pattern_) return;
  for (int m = 0; m < kMuscleGroupCount; ++m) {
    const auto g = static_cast<MuscleGroup>(m);
    right_[static_cast<size_t>(m)] =
        std::clamp(pattern_->rightIntensity(g, rad(crank_deg_)), 0.0, 1.0);
    left_[static_cast<size_t>(m)] =
        std::clamp(pattern_->leftIntensity(g, rad(crank_deg_)), 0.0, 1.0);
  }
}

void RigView::computeBounds() {
  double x0 = -kChainring_m, x1 = kChainring_m, y0 = -kChainring_m, y1 = kChainring_m;
  const auto add = [&](V p) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return;
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  };
  ever_unreachable_ = false;
  for (int a = 0; a < 360; a += 5) {
    for (const bool left : {false, true}) {
      const LegDrawing d = legDrawing(geometry_, rad(a), left);
      ever_unreachable_ = ever_unreachable_ || !d.reachable;
      for (const V p : {d.hip, d.knee, d.ankle, d.heel, d.toe, d.toe_top, d.pedal,
                        d.pedal + V{kPedalHalf_m, 0.0}, d.pedal - V{kPedalHalf_m, 0.0}}) {
        add(p);
      }
    }
  }
  const Trunk t = trunkOf(geometry_);
  add(t.lumbar);
  add(t.head + V{t.head_radius, t.head_radius});
  add(t.head - V{t.head_radius, t.head_radius});
  const Seat s = seatOf(geometry_);
  add(s.pan_back);
  add(s.pan_front);
  add(s.back_top);
  const double pad = 0.04;
  min_x_ = x0 - pad;
  max_x_ = x1 + pad;
  min_y_ = y0 - pad;
  max_y_ = y1 + pad;
}

double RigView::headerHeight(double width) const {
  const QFontMetricsF fm(smallFont(font()));
  QStringList legend;
  for (int m = 0; m < kMuscleGroupCount; ++m) {
    legend << QStringLiteral("■ ") + muscleDisplayName(static_cast<MuscleGroup>(m));
  }
  legend << tr("grey: not stimulated");
  return fm.height() * static_cast<double>(flowItems(figures(), fm, width).size() +
                                           flowItems(legend, fm, width).size()) +
         8.0;
}

double RigView::footerHeight(double width) const {
  const QFontMetricsF fm(smallFont(font()));
  double h = fm.height() + 14.0;                  // scale bar and angle
  if (ever_unreachable_) h += fm.height() + 4.0;  // the line that says where the foot misses
  if (failure_deg_) {
    const QString text = failureText();
    h += fm.boundingRect(QRectF(0, 0, width - 16.0, 1e6), Qt::TextWordWrap, text).height() + 14.0;
  }
  return h;
}

void RigView::relayout() {
  Frame f;
  const QRectF all = QRectF(rect()).adjusted(8.0, 6.0, -8.0, -6.0);
  const double header = headerHeight(all.width());
  const double footer = footerHeight(all.width());
  f.header = QRectF(all.left(), all.top(), all.width(), header);
  f.footer = QRectF(all.left(), all.bottom() - footer, all.width(), footer);
  f.drawing = QRectF(all.left(), f.header.bottom(), all.width(),
                     std::max(10.0, f.footer.top() - f.header.bottom()));
  const double w = max_x_ - min_x_, h = max_y_ - min_y_;
  f.scale = std::max(1.0, std::min(f.drawing.width() / w, f.drawing.height() / h));
  // centre the bounding box in the drawing area
  const double cx = f.drawing.center().x(), cy = f.drawing.center().y();
  f.origin = QPointF(cx - (min_x_ + w / 2.0) * f.scale, cy + (min_y_ + h / 2.0) * f.scale);
  frame_ = f;
}

void RigView::resizeEvent(QResizeEvent* event) {
  relayout();
  QWidget::resizeEvent(event);
}

void RigView::changeEvent(QEvent* event) {
  if (event->type() == QEvent::FontChange) relayout();
  QWidget::changeEvent(event);
}

void RigView::paintEvent(QPaintEvent* /*event*/) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  const QPalette pal = palette();
  const QColor base = pal.color(QPalette::Base);
  const QColor ink = pal.color(QPalette::Text);
  const QColor muted = mix(base, ink, 0.6);
  const QColor frame_colour = mix(base, ink, 0.45);
  const QColor off_grey = mix(base, ink, 0.4);
  const QColor body = mix(base, ink, 0.14);
  // red, brighter on a dark background
  const QColor red = base.lightnessF() < 0.5 ? QColor(0xFF, 0x4D, 0x40) : QColor(0xD5, 0x00, 0x00);
  p.fillRect(rect(), base);
  const auto W = [this](V v) { return toWidget(v.x, v.y); };
  const double px = frame_.scale;  // pixels per metre
  const double theta = rad(crank_deg_);

  // seat and frame
  const Seat seat = seatOf(geometry_);
  p.setPen(QPen(frame_colour, std::max(2.0, 0.012 * px), Qt::SolidLine, Qt::RoundCap));
  p.drawLine(W(0.5 * (seat.pan_back + seat.pan_front)), W({0.0, 0.0}));
  p.setPen(QPen(frame_colour, std::max(4.0, 0.03 * px), Qt::SolidLine, Qt::RoundCap));
  p.drawLine(W(seat.pan_back), W(seat.pan_front));
  p.drawLine(W(seat.pan_back), W(seat.back_top));

  // trunk, pelvis and head
  const Trunk trunk = trunkOf(geometry_);
  p.setPen(QPen(body, std::max(6.0, 0.11 * px), Qt::SolidLine, Qt::RoundCap));
  p.drawLine(W(trunk.lumbar), W(trunk.shoulder));
  p.setPen(QPen(body, std::max(3.0, 0.05 * px), Qt::SolidLine, Qt::RoundCap));
  p.drawLine(W(trunk.shoulder), W(trunk.head));
  p.setPen(QPen(mix(base, ink, 0.5), 1.5));
  p.setBrush(body);
  p.drawEllipse(W(trunk.head), trunk.head_radius * px, trunk.head_radius * px);
  {
    QPolygonF pelvis;
    for (const V q : {V{0.02, 0.02}, V{-0.02, 0.09}, V{-0.13, 0.07}, V{-0.17, -0.02},
                      V{-0.12, -0.11}, V{-0.05, -0.10}, V{0.0, -0.04}}) {
      pelvis << W(pelvisToWorld(geometry_, q));
    }
    p.setPen(QPen(mix(base, ink, 0.5), 1.2));
    p.setBrush(body);
    p.drawPolygon(pelvis);
  }

  // the legs: left behind and lighter, right in front
  const auto drawLeg = [&](bool left) {
    const LegDrawing d = legDrawing(geometry_, theta, left);
    const double alpha = left ? 0.45 : 1.0;
    const auto fade = [&](QColor c) {
      c.setAlphaF(static_cast<float>(c.alphaF() * alpha));
      return c;
    };
    const QColor bone = fade(mix(base, ink, left ? 0.35 : 0.6));
    // crank arm and pedal of this leg
    p.setPen(QPen(fade(ink), std::max(3.0, 0.018 * px), Qt::SolidLine, Qt::RoundCap));
    p.drawLine(W({0.0, 0.0}), W(d.pedal));
    p.setPen(
        QPen(fade(mix(base, ink, 0.7)), std::max(4.0, 0.022 * px), Qt::SolidLine, Qt::FlatCap));
    p.drawLine(W(d.pedal - V{kPedalHalf_m, 0.0}), W(d.pedal + V{kPedalHalf_m, 0.0}));
    // segments
    p.setBrush(Qt::NoBrush);
    p.setPen(QPen(bone, std::max(3.0, 0.02 * px), Qt::SolidLine, Qt::RoundCap));
    p.drawLine(W(d.hip), W(d.knee));
    p.drawLine(W(d.knee), W(d.ankle));
    QPolygonF foot;
    for (const V q : {d.ankle_back, d.heel, d.toe, d.toe_top, d.ankle_front}) foot << W(q);
    p.setPen(QPen(bone, 1.5));
    QColor foot_fill = bone;
    foot_fill.setAlphaF(static_cast<float>(0.6 * alpha));
    p.setBrush(foot_fill);
    p.drawPolygon(foot);
    // joints
    p.setPen(QPen(base, 1.5));
    p.setBrush(bone);
    for (const V j : {d.hip, d.knee, d.ankle}) {
      p.drawEllipse(W(j), std::max(3.0, 0.01 * px), std::max(3.0, 0.01 * px));
    }
    // muscles, by activation: grey (0) to the muscle's colour (1), thicker when active
    const auto& act = left ? left_ : right_;
    for (const model::MusclePath& m : muscles_) {
      const auto g = groupOf(m.id);
      if (!g) continue;
      const double a = act[static_cast<size_t>(*g)];
      QPolygonF line;
      for (const model::PathPoint& q : m.points) line << W(pathPointWorld(geometry_, d, q));
      const QColor c = fade(mix(off_grey, muscleQColor(*g), a));
      p.setBrush(Qt::NoBrush);
      p.setPen(QPen(c, 2.5 + 4.5 * a, Qt::SolidLine, Qt::RoundCap, Qt::RoundJoin));
      p.drawPolyline(line);
    }
    // the pedal spindle; a foot that misses it is marked
    p.setPen(Qt::NoPen);
    p.setBrush(fade(ink));
    p.drawEllipse(W(d.pedal), 3.5, 3.5);
    if (!d.reachable) {
      p.setPen(QPen(red, 2.0, Qt::DashLine));
      p.drawLine(W(d.foot_pedal), W(d.pedal));
      p.setBrush(Qt::NoBrush);
      p.setPen(QPen(red, 2.5));
      p.drawEllipse(W(d.pedal), 9.0, 9.0);
    }
  };
  // chainring behind everything of the legs
  p.setPen(QPen(frame_colour, 2.0));
  p.setBrush(Qt::NoBrush);
  p.drawEllipse(W({0.0, 0.0}), kChainring_m * px, kChainring_m * px);
  drawLeg(true);
  drawLeg(false);
  p.setPen(QPen(base, 1.5));
  p.setBrush(ink);
  p.drawEllipse(W({0.0, 0.0}), 4.0, 4.0);

  const QFont small = smallFont(font());
  QFont small_bold = small;
  small_bold.setBold(true);
  const QFontMetricsF fm(small);

  // the failing angle: a red marker where the right pedal is then
  if (const auto at = failureMarkerPixel()) {
    p.setBrush(Qt::NoBrush);
    p.setPen(QPen(red, 3.0));
    p.drawEllipse(*at, 11.0, 11.0);
    p.drawLine(*at + QPointF(-7, -7), *at + QPointF(7, 7));
    p.drawLine(*at + QPointF(-7, 7), *at + QPointF(7, -7));
    p.setFont(small_bold);
    const QString label = tr("fails at %1°").arg(QString::number(*failure_deg_, 'f', 0));
    const double lw = QFontMetricsF(small_bold).horizontalAdvance(label) + 10.0;
    QPointF text_at = *at + QPointF(16.0, -14.0);
    if (text_at.x() + lw > width() - 4.0) text_at.setX(at->x() - 16.0 - lw);
    // on a pill of the background colour, readable over the drawing
    const QRectF pill(text_at.x(), text_at.y() - fm.height(), lw, fm.height());
    p.setPen(QPen(red, 1.2));
    p.setBrush(base);
    p.drawRoundedRect(pill, 4.0, 4.0);
    p.setPen(red);
    p.drawText(pill, Qt::AlignCenter, label);
  }

  // header: the figures and the muscle legend
  p.setFont(small);
  double y = frame_.header.top();
  for (const QString& line : flowItems(figures(), fm, frame_.header.width())) {
    p.setPen(ink);
    p.drawText(QRectF(frame_.header.left(), y, frame_.header.width(), fm.height()),
               Qt::AlignLeft | Qt::AlignVCenter, line);
    y += fm.height();
  }
  {
    double x = frame_.header.left();
    const double sw = std::round(fm.height() * 0.65);
    const auto item = [&](const QColor& colour, const QString& text) {
      const double w = sw + 5.0 + fm.horizontalAdvance(text) + 14.0;
      if (x + w > frame_.header.right() && x > frame_.header.left()) {
        x = frame_.header.left();
        y += fm.height();
      }
      p.setPen(Qt::NoPen);
      p.setBrush(colour);
      p.drawRect(QRectF(x, y + (fm.height() - sw) / 2.0, sw, sw));
      p.setPen(ink);
      p.drawText(QRectF(x + sw + 5.0, y, w, fm.height()), Qt::AlignLeft | Qt::AlignVCenter, text);
      x += w;
    };
    for (int m = 0; m < kMuscleGroupCount; ++m) {
      item(muscleQColor(static_cast<MuscleGroup>(m)),
           muscleDisplayName(static_cast<MuscleGroup>(m)));
    }
    item(off_grey, tr("grey: not stimulated"));
  }

  // footer: scale bar, crank angle, reach problems
  double fy = frame_.footer.top() + 4.0;
  {
    double bar_m = 0.1;
    for (const double candidate : {0.05, 0.1, 0.2, 0.5}) {
      bar_m = candidate;
      if (candidate * px >= 50.0) break;
    }
    const double bar_px = bar_m * px;
    const double x0 = frame_.footer.left() + 2.0, yb = fy + fm.height() / 2.0 + 2.0;
    p.setPen(QPen(ink, 2.0, Qt::SolidLine, Qt::FlatCap));
    p.drawLine(QPointF(x0, yb), QPointF(x0 + bar_px, yb));
    p.drawLine(QPointF(x0, yb - 5.0), QPointF(x0, yb + 5.0));
    p.drawLine(QPointF(x0 + bar_px, yb - 5.0), QPointF(x0 + bar_px, yb + 5.0));
    p.setFont(small);
    p.drawText(QRectF(x0 + bar_px + 8.0, fy, 200.0, fm.height() + 4.0),
               Qt::AlignLeft | Qt::AlignVCenter,
               tr("%1 cm").arg(QString::number(bar_m * 100.0, 'f', 0)));
    const double aw = frame_.footer.width() - bar_px - 70.0;
    QString angle = tr("right crank %1°").arg(QString::number(crank_deg_, 'f', 0));
    const QString convention = tr("0° = pedal at top, forward clockwise");
    // the convention only where it fits whole
    if (fm.horizontalAdvance(angle + QStringLiteral("  ·  ") + convention) <= aw) {
      angle += QStringLiteral("  ·  ") + convention;
    }
    p.setPen(muted);
    p.drawText(QRectF(frame_.footer.right() - aw, fy, aw, fm.height() + 4.0),
               Qt::AlignRight | Qt::AlignVCenter, fm.elidedText(angle, Qt::ElideRight, aw));
    fy += fm.height() + 14.0;
    if (ever_unreachable_) {
      const bool miss = !reachable(false) || !reachable(true);
      const QString text = miss ? tr("Here a foot cannot reach its pedal (dashed red): the leg is "
                                     "drawn as close as it gets.")
                                : tr("Over part of the revolution a foot cannot reach its pedal.");
      p.setPen(miss ? red : muted);
      p.drawText(QRectF(frame_.footer.left(), fy - 8.0, frame_.footer.width(), fm.height()),
                 Qt::AlignLeft | Qt::AlignVCenter,
                 fm.elidedText(text, Qt::ElideRight, frame_.footer.width()));
      fy += fm.height() + 4.0;
    }
  }
  if (failure_deg_) {
    const QString text = failureText();
    const QRectF box(frame_.footer.left(), fy - 4.0, frame_.footer.width(),
                     frame_.footer.bottom() - fy + 4.0);
    QColor fill = red;
    fill.setAlphaF(0.10f);
    p.setPen(QPen(red, 1.5));
    p.setBrush(fill);
    p.drawRoundedRect(box, 4.0, 4.0);
    p.setPen(ink);
    p.setFont(small);
    p.drawText(box.adjusted(8.0, 4.0, -8.0, -4.0),
               Qt::TextWordWrap | Qt::AlignLeft | Qt::AlignVCenter, text);
  }
}

}  // namespace fes::ui
