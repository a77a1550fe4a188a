#pragma once
// PatternDial: stimulation patterns on dials, drawn with QPainter from the engine's dial
// geometry (engine/plot/dial_geometry.h) so this widget and the SVG dial of the report
// cannot drift apart. Crank angle 0° (right pedal at top dead centre) at the top,
// increasing clockwise (forward). One ring per muscle group: right leg solid, left leg
// lighter (its windows + 180°: linked legs show the right's, unlinked their own). Up to three
// patterns side by side; an optional crank marker. Editable mode (one pattern): drag the ON/OFF
// handles, arrow keys move the focused handle by 1° (Shift: 10°), Tab / Shift+Tab cycle handles,
// Ctrl+Z undoes; edits stay within the limits given. Tooltips tell the angle under the pointer.
#include <QWidget>
#include <optional>
#include <vector>

#include "plot/dial_geometry.h"
#include "plot/pattern_dial.h"

namespace fes::ui {

class PatternDialWidget : public QWidget {
  Q_OBJECT
 public:
  explicit PatternDialWidget(QWidget* parent = nullptr);

  // Shows these patterns (at most 3; more are ignored with a note in the widget).
  void setPatterns(const std::vector<plot::DialPattern>& patterns);
  [[nodiscard]] const std::vector<plot::DialPattern>& patterns() const;
  // The right crank's angle (deg) drawn as a marker on every dial; nothing hides it.
  void setCrankMarker(std::optional<double> right_crank_deg);
  // Editing the first pattern's ON/OFF angles.
  void setEditable(bool editable);
  [[nodiscard]] bool isEditable() const;

  QSize sizeHint() const override;
  QSize minimumSizeHint() const override;

  // --- additions to the first contract ---------------------------------------------
  static constexpr int kMaxPatterns = 3;
  // Half the side of a handle's hit target: 44 px across (limited hand function).
  static constexpr double kHandleHitRadius = 22.0;

  // The window width an edit may not leave (default 10°..350°).
  void setWindowLimits(const plot::WindowLimits& limits);
  [[nodiscard]] plot::WindowLimits windowLimits() const;

  // A window edge of the edited pattern; left-leg handles exist only when its legs are
  // unlinked (linked legs are edited on the right track, the left follows).
  struct Handle {
    MuscleGroup muscle = MuscleGroup::quadriceps;
    plot::DialEdge edge = plot::DialEdge::on;
    Leg leg = Leg::right;
    bool operator==(const Handle&) const = default;
  };
  // The handle keyboard edits move (editable mode), if any.
  [[nodiscard]] std::optional<Handle> selectedHandle() const;
  void selectHandle(std::optional<Handle> handle);
  // Where a handle of the first dial is drawn (widget pixels); nothing if not shown.
  [[nodiscard]] std::optional<QPointF> handlePosition(const Handle& handle) const;

  // The dials as laid out at the current size, in widget pixels (y down).
  [[nodiscard]] int dialCount() const;
  [[nodiscard]] plot::DialFrame dialFrame(int dial) const;
  [[nodiscard]] QPointF pointAt(int dial, double angle_deg, double radius_px) const;
  struct PointInfo {
    int dial = 0;
    plot::DialHit hit;
  };
  // What lies under `pos`: the dial, the crank angle and the ring (muscle, leg).
  [[nodiscard]] std::optional<PointInfo> infoAt(QPointF pos) const;
  // The tooltip shown at `pos` (empty off the dials).
  [[nodiscard]] QString toolTipTextAt(QPointF pos) const;

  [[nodiscard]] bool canUndo() const;
  void undo();

 signals:
  // After every edit (drag step, key press, undo): the edited pattern.
  void patternEdited(const fes::Pattern& pattern);

 protected:
  void paintEvent(QPaintEvent* event) override;
  bool event(QEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;
  void mousePressEvent(QMouseEvent* event) override;
  void mouseMoveEvent(QMouseEvent* event) override;
  void mouseReleaseEvent(QMouseEvent* event) override;
  void focusInEvent(QFocusEvent* event) override;
  void focusOutEvent(QFocusEvent* event) override;
  void resizeEvent(QResizeEvent* event) override;
  void changeEvent(QEvent* event) override;

 private:
  struct Layout {
    std::vector<plot::DialFrame> dials;
    std::vector<QRectF> cells;
    double hub_radius = 0.0;
    double label_height = 0.0, info_height = 0.0;
    double tick_space_x = 0.0, tick_space_y = 0.0;  // around a dial for its tick labels
    int tick_label_step = 30;
    bool any_band = false;  // a policy band on some ring: the legend explains it
    QRectF legend;
  };
  void relayout();
  [[nodiscard]] std::vector<plot::DialHandle> handles() const;
  [[nodiscard]] std::optional<size_t> selectedIndex() const;
  bool moveSelected(double delta_deg);
  void setWindow(Leg leg, const StimulationWindow& window);
  void pushUndo();
  void edited();
  void updateAccessibleText();
  // one leg's window in full, or (no leg) what the dial's line shows: the window, or both
  // legs' windows in short when they are unlinked
  [[nodiscard]] QString windowText(const Pattern& pattern, MuscleGroup muscle,
                                   std::optional<Leg> leg = std::nullopt) const;

  std::vector<plot::DialPattern> patterns_;
  size_t ignored_patterns_ = 0;
  std::optional<double> crank_deg_;
  bool editable_ = false;
  plot::WindowLimits limits_;
  std::optional<Handle> selected_;
  std::vector<Pattern> undo_;
  bool dragging_ = false;
  bool drag_undo_pushed_ = false;
  Pattern drag_start_;
  Layout layout_;
};

}  // namespace fes::ui
