#pragma once
// RigView: the rider and rig drawn to scale in the sagittal plane from the engine's
// kinematics (engine/model/leg_kinematics.h): seat and trunk at the seat angle, thigh,
// shank and foot of both legs (left lighter), crank and pedals, and the stimulated
// muscles as lines coloured by activation. Animates through a revolution on request; can
// mark a crank angle where the setup fails its reach check, with the remedy text.
#include <QElapsedTimer>
#include <QFontMetricsF>
#include <QStringList>
#include <QTimer>
#include <QWidget>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "model/leg_kinematics.h"
#include "model/muscle_path.h"
#include "pattern/pattern.h"
#include "setup/setup.h"

namespace fes::ui {

// The header's lines: `items` flowed into lines no wider than `width`, separated by " · ";
// an item too wide alone is broken between its words (a single word wider than `width`
// stays whole).
QStringList flowItems(const QStringList& items, const QFontMetricsF& fm, double width);

class RigView : public QWidget {
  Q_OBJECT
 public:
  explicit RigView(QWidget* parent = nullptr);

  void setSetup(const fes::Setup& setup);
  void setCrankAngle(double right_crank_deg);
  [[nodiscard]] double crankAngle() const;
  // Activation in [0, 1] per muscle group, right and left leg.
  void setActivations(const std::array<double, fes::kMuscleGroupCount>& right,
                      const std::array<double, fes::kMuscleGroupCount>& left);
  // While animating, the crank turns at this cadence and, when a pattern is set, the
  // muscles light up as the pattern stimulates them at each angle.
  void setPattern(std::optional<fes::Pattern> pattern);
  void setAnimating(bool animating, double cadence_rpm = 30.0);
  // The crank angle where a leg cannot reach (the reach check), and what to do.
  void setFailure(std::optional<double> failing_crank_deg, const QString& remedy = {});

  QSize sizeHint() const override;
  QSize minimumSizeHint() const override;

  // --- additions to the first contract ---------------------------------------------
  // With a pattern set, every change of the crank angle (setCrankAngle or the animation)
  // sets the activations to the pattern's intensities there; setActivations overrides
  // them until the next change. Removing the pattern sets them to 0. setAnimating(false, ...)
  // stops the crank and keeps the cadence it turned at.
  [[nodiscard]] const std::array<double, fes::kMuscleGroupCount>& rightActivations() const;
  [[nodiscard]] const std::array<double, fes::kMuscleGroupCount>& leftActivations() const;
  [[nodiscard]] bool isAnimating() const;
  [[nodiscard]] double cadenceRpm() const;
  static constexpr int kAnimationIntervalMs = 33;
  // Turns the crank as the animation would over `seconds` (at the animation's cadence).
  void advance(double seconds);

  // World (metres, crank centre = origin, x forward, y up) to widget pixels, at the
  // current size; the scale stays fixed through a revolution.
  [[nodiscard]] QPointF toWidget(double x_m, double y_m) const;
  [[nodiscard]] double pixelsPerMetre() const;
  // The pedal spindle of a leg at the current crank angle, in widget pixels.
  [[nodiscard]] QPointF pedalPixel(bool left_leg) const;
  // Where the failure marker is drawn, if a failure is set.
  [[nodiscard]] std::optional<QPointF> failureMarkerPixel() const;
  [[nodiscard]] std::optional<double> failureAngle() const;
  // Whether each leg's foot reaches its pedal at the current angle.
  [[nodiscard]] bool reachable(bool left_leg) const;
  // The figures shown above the drawing ("thigh 39.7 cm", ...).
  [[nodiscard]] QStringList figures() const;

 signals:
  void crankAngleChanged(double right_crank_deg);

 protected:
  void paintEvent(QPaintEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void changeEvent(QEvent* event) override;

 private:
  struct Frame {
    QRectF header, drawing, footer;
    double scale = 1.0;  // pixels per metre
    QPointF origin;      // crank centre in pixels
  };
  void relayout();
  void tick();
  void followPattern();
  void computeBounds();
  [[nodiscard]] double headerHeight(double width) const;
  [[nodiscard]] double footerHeight(double width) const;
  [[nodiscard]] QString failureText() const;

  fes::Setup setup_;
  model::LegGeometry geometry_{};
  std::vector<model::MusclePath> muscles_;  // right leg's paths (both legs are planar alike)
  double crank_deg_ = 0.0;
  std::array<double, fes::kMuscleGroupCount> right_{}, left_{};
  std::optional<fes::Pattern> pattern_;
  std::optional<double> failure_deg_;
  QString remedy_;
  bool ever_unreachable_ = false;  // a foot misses its pedal somewhere in the revolution
  double cadence_rpm_ = 30.0;
  QTimer timer_;
  QElapsedTimer clock_;
  double min_x_ = -1, max_x_ = 0.4, min_y_ = -0.4, max_y_ = 1.2;  // world bounds, m
  Frame frame_;
};

}  // namespace fes::ui
