#pragma once
// Adjusting a pattern: the edited pattern on an editable dial beside its parent (drag the
// handles, or Tab / arrows), numeric ON / OFF / intensity / edge-ramp fields per muscle,
// and the stimulation (current per channel, pulse width, frequency) in spin boxes bounded
// by the safety limits. Every change is one undo step until the edit is saved; saving
// makes a NEW pattern (origin therapist, the parent kept). Legs: linked (left = right +
// 180°) an edit changes both; "Unlink legs" gives the left leg its own windows (edited on
// the dial's inner track, or in the fields after choosing the left leg), and the mirror
// buttons link them again from one leg. The edge ramp is the pattern's (every ride
// applies it).
#include <QWidget>
#include <array>
#include <optional>
#include <vector>

#include "approval/approval.h"
#include "approval/stimulation_settings.h"
#include "pattern/pattern.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QPushButton;

namespace fes::ui {

class PatternDialWidget;
class CadenceChart;

class AdjustPanel : public QWidget {
  Q_OBJECT
 public:
  explicit AdjustPanel(QWidget* parent = nullptr);

  // Starts editing `parent` (its stimulation: the edit's own, else `run_stimulation`).
  void setParentPattern(const approval::PatternEntry& parent,
                        const approval::StimulationSettingsEdit& run_stimulation);
  void setBounds(const approval::StimulationBounds& bounds);
  [[nodiscard]] const approval::StimulationBounds& bounds() const { return bounds_; }
  [[nodiscard]] bool hasParent() const { return parent_.has_value(); }
  [[nodiscard]] store::RowId parentId() const;
  [[nodiscard]] const Pattern& pattern() const { return pattern_; }
  [[nodiscard]] const approval::StimulationSettingsEdit& stimulation() const { return stim_; }
  [[nodiscard]] QString patternName() const;
  [[nodiscard]] bool isModified() const;  // changes not saved yet
  [[nodiscard]] bool canUndo() const { return !undo_.empty(); }
  void undo();
  void markSaved();  // after the workspace stored the edit
  // The ride of the edited pattern on the model (and the cadence beside the others).
  void showRide(const QString& text, const std::vector<std::pair<double, double>>& trace,
                bool on_rider = false);
  void setRideRunning(bool running, bool on_rider = false);
  // Other patterns' 30-s cadences for the comparison line
  void setComparison(const QString& text);

  [[nodiscard]] PatternDialWidget* dial() const { return dial_; }
  [[nodiscard]] QDoubleSpinBox* onField(MuscleGroup m) const;
  [[nodiscard]] QDoubleSpinBox* offField(MuscleGroup m) const;
  [[nodiscard]] QDoubleSpinBox* intensityField(MuscleGroup m) const;
  [[nodiscard]] QDoubleSpinBox* currentField(int channel) const;
  [[nodiscard]] QDoubleSpinBox* pulseWidthField() const { return pulse_width_; }
  [[nodiscard]] QDoubleSpinBox* frequencyField() const { return frequency_; }
  [[nodiscard]] QCheckBox* stimulatedField(MuscleGroup m) const;
  [[nodiscard]] QDoubleSpinBox* rampField(MuscleGroup m) const;
  // checked = linked legs; unchecking unlinks, checking links from the fields' leg
  [[nodiscard]] QCheckBox* linkedField() const { return linked_; }
  // the leg the window fields show and edit (enabled while the legs are unlinked)
  [[nodiscard]] QComboBox* legField() const { return leg_; }
  [[nodiscard]] QPushButton* mirrorLeftToRightButton() const { return mirror_left_; }
  [[nodiscard]] QPushButton* mirrorRightToLeftButton() const { return mirror_right_; }
  [[nodiscard]] Leg fieldLeg() const;
  [[nodiscard]] QPushButton* saveButton() const { return save_; }
  [[nodiscard]] QPushButton* rideButton() const { return ride_; }
  [[nodiscard]] QPushButton* riderRideButton() const { return ride_rider_; }

 signals:
  void saveRequested();
  void rideRequested();
  void riderRideRequested();
  void modifiedChanged(bool modified);

 private:
  struct State {
    Pattern pattern;
    approval::StimulationSettingsEdit stim;
    bool operator==(const State&) const = default;
  };
  void apply(const State& next, bool from_dial);
  void pushUndo();
  void fromFields();
  void setLinked(bool linked);
  void mirror(Leg from);
  void refreshFields();
  void refreshDial();
  void updateParentDifference();

  std::optional<approval::PatternEntry> parent_;
  Pattern pattern_;
  approval::StimulationSettingsEdit stim_;
  State saved_;
  std::vector<State> undo_;
  qint64 last_dial_push_ms_ = -1;
  approval::StimulationBounds bounds_;
  bool updating_ = false;

  PatternDialWidget* dial_ = nullptr;
  QLineEdit* name_ = nullptr;
  std::array<QDoubleSpinBox*, kMuscleGroupCount> on_{}, off_{}, intensity_{}, ramp_{};
  std::array<QCheckBox*, kMuscleGroupCount> stimulated_{};
  std::array<QDoubleSpinBox*, session::kStimulationChannels> current_{};
  QDoubleSpinBox* pulse_width_ = nullptr;
  QDoubleSpinBox* frequency_ = nullptr;
  QCheckBox* linked_ = nullptr;
  QComboBox* leg_ = nullptr;
  QPushButton* mirror_left_ = nullptr;
  QPushButton* mirror_right_ = nullptr;
  QPushButton* undo_button_ = nullptr;
  QPushButton* save_ = nullptr;
  QPushButton* ride_ = nullptr;
  QPushButton* ride_rider_ = nullptr;
  QLabel* parent_label_ = nullptr;
  QLabel* limits_label_ = nullptr;
  QLabel* ride_label_ = nullptr;
  QLabel* comparison_ = nullptr;
  QLabel* parent_difference_ = nullptr;
  CadenceChart* chart_ = nullptr;
};

}  // namespace fes::ui
