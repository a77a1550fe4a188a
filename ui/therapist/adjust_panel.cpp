#include "therapist/adjust_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDateTime>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QScrollArea>
#include <QVBoxLayout>
#include <cmath>

#include "approval/pattern_edits.h"
#include "therapist/project_snapshot.h"
#include "widgets/cadence_chart.h"
#include "widgets/pattern_dial_widget.h"
#include "widgets/widget_style.h"

namespace fes::ui {

namespace {

QDoubleSpinBox* spin(QWidget* parent, double lo, double hi, double step, int decimals,
                     const QString& suffix, const QString& name) {
  auto* s = new QDoubleSpinBox(parent);
  s->setRange(lo, hi);
  s->setSingleStep(step);
  s->setDecimals(decimals);
  s->setSuffix(suffix);
  s->setAccessibleName(name);
  s->setMinimumHeight(44);
  s->setKeyboardTracking(false);
  return s;
}

QString channelName(int channel) {
  const auto group = static_cast<MuscleGroup>(channel % kMuscleGroupCount);
  return channel < kMuscleGroupCount ? QObject::tr("%1, right").arg(muscleDisplayName(group))
                                     : QObject::tr("%1, left").arg(muscleDisplayName(group));
}

}  // namespace

AdjustPanel::AdjustPanel(QWidget* parent) : QWidget(parent) {
  auto* outer = new QHBoxLayout(this);
  auto* left = new QVBoxLayout;
  parent_label_ = new QLabel(tr("Choose a pattern on the Patterns tab and press “Adjust”."), this);
  parent_label_->setWordWrap(true);
  left->addWidget(parent_label_);
  dial_ = new PatternDialWidget(this);
  dial_->setEditable(true);
  dial_->setAccessibleName(tr("Edited pattern dial"));
  dial_->setMinimumSize(320, 320);
  left->addWidget(dial_, 3);
  parent_difference_ = new QLabel(this);
  parent_difference_->setWordWrap(true);
  parent_difference_->setAccessibleName(tr("Difference from the parent pattern"));
  left->addWidget(parent_difference_);
  outer->addLayout(left, 2);

  auto* controls = new QWidget(this);
  auto* right = new QVBoxLayout(controls);
  auto* name_row = new QFormLayout;
  name_ = new QLineEdit(controls);
  name_->setAccessibleName(tr("Name of the edited pattern"));
  name_->setMinimumHeight(44);
  name_row->addRow(tr("&Name:"), name_);
  right->addLayout(name_row);

  auto* windows =
      new QGroupBox(tr("Stimulation windows (degrees of the leg's crank angle)"), controls);
  auto* grid = new QGridLayout(windows);
  auto* legs = new QHBoxLayout;
  linked_ = new QCheckBox(tr("&Legs linked (left = right + 180°)"), windows);
  linked_->setChecked(true);
  linked_->setMinimumHeight(44);
  linked_->setToolTip(
      tr("Linked: every change applies to both legs, the left leg half a crank turn after the "
         "right. Untick to give the left leg its own windows; tick again to link both legs to "
         "the leg shown in the fields."));
  leg_ = new QComboBox(windows);
  leg_->addItem(tr("Fields: right leg"));
  leg_->addItem(tr("Fields: left leg"));
  leg_->setAccessibleName(tr("Leg shown in the window fields"));
  leg_->setMinimumHeight(44);
  legs->addWidget(linked_);
  legs->addWidget(leg_);
  grid->addLayout(legs, 0, 0, 1, 5);
  auto* mirrors = new QHBoxLayout;
  mirror_left_ = new QPushButton(tr("Mirror left leg → right"), windows);
  mirror_right_ = new QPushButton(tr("Mirror right leg → left"), windows);
  mirror_left_->setToolTip(
      tr("The right leg gets the left leg's windows, half a turn earlier; "
         "the legs are then linked"));
  mirror_right_->setToolTip(
      tr("The left leg gets the right leg's windows, half a turn later; "
         "the legs are then linked"));
  for (QPushButton* b : {mirror_left_, mirror_right_}) {
    b->setMinimumHeight(44);
    mirrors->addWidget(b);
  }
  grid->addLayout(mirrors, 1, 0, 1, 5);
  constexpr int kHeaderRow = 2;
  grid->addWidget(new QLabel(tr("Muscle"), windows), kHeaderRow, 0);
  grid->addWidget(new QLabel(tr("ON"), windows), kHeaderRow, 1);
  grid->addWidget(new QLabel(tr("OFF"), windows), kHeaderRow, 2);
  grid->addWidget(new QLabel(tr("Intensity"), windows), kHeaderRow, 3);
  grid->addWidget(new QLabel(tr("Edge ramp"), windows), kHeaderRow, 4);
  for (int m = 0; m < kMuscleGroupCount; ++m) {
    const auto group = static_cast<MuscleGroup>(m);
    const QString muscle = muscleDisplayName(group);
    stimulated_[m] = new QCheckBox(muscle, windows);
    stimulated_[m]->setAccessibleName(tr("Stimulate %1").arg(muscle));
    stimulated_[m]->setMinimumHeight(44);
    on_[m] = spin(windows, 0, 359, 1, 0, tr("°"), tr("%1 ON angle").arg(muscle));
    off_[m] = spin(windows, 0, 359, 1, 0, tr("°"), tr("%1 OFF angle").arg(muscle));
    on_[m]->setWrapping(true);
    off_[m]->setWrapping(true);
    intensity_[m] = spin(windows, approval::kMinIntensity * 100, 100, 5, 0, tr(" %"),
                         tr("%1 intensity").arg(muscle));
    ramp_[m] =
        spin(windows, 0, kMaxRampDeg, 1, 0, tr("°"), tr("%1 ramp at the window edges").arg(muscle));
    ramp_[m]->setToolTip(
        tr("Stimulation rises from zero over these degrees after ON and falls to zero over "
           "the same before OFF (at most half the window). Every ride applies it."));
    const int row = kHeaderRow + 1 + m;
    grid->addWidget(stimulated_[m], row, 0);
    grid->addWidget(on_[m], row, 1);
    grid->addWidget(off_[m], row, 2);
    grid->addWidget(intensity_[m], row, 3);
    grid->addWidget(ramp_[m], row, 4);
    for (QDoubleSpinBox* s : {on_[m], off_[m], intensity_[m], ramp_[m]}) {
      connect(s, &QDoubleSpinBox::valueChanged, this, [this] { fromFields(); });
    }
    connect(stimulated_[m], &QCheckBox::toggled, this, [this] { fromFields(); });
  }
  connect(linked_, &QCheckBox::toggled, this, [this](bool linked) {
    if (!updating_) setLinked(linked);
  });
  connect(leg_, &QComboBox::currentIndexChanged, this, [this] {
    if (!updating_) refreshFields();
  });
  connect(mirror_left_, &QPushButton::clicked, this, [this] { mirror(Leg::left); });
  connect(mirror_right_, &QPushButton::clicked, this, [this] { mirror(Leg::right); });
  right->addWidget(windows);

  auto* stim = new QGroupBox(tr("Stimulation (bounded by the safety limits)"), controls);
  auto* stim_grid = new QGridLayout(stim);
  stim_grid->addWidget(new QLabel(tr("Current"), stim), 0, 0);
  stim_grid->addWidget(new QLabel(tr("right leg"), stim), 0, 1);
  stim_grid->addWidget(new QLabel(tr("left leg"), stim), 0, 2);
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    const int row = 1 + c % kMuscleGroupCount;
    current_[c] = spin(stim, 0, 126, 1, 0, tr(" mA"), tr("Current, %1").arg(channelName(c)));
    if (c < kMuscleGroupCount) {
      stim_grid->addWidget(new QLabel(muscleDisplayName(static_cast<MuscleGroup>(c)), stim), row,
                           0);
    }
    stim_grid->addWidget(current_[c], row, c < kMuscleGroupCount ? 1 : 2);
    connect(current_[c], &QDoubleSpinBox::valueChanged, this, [this] { fromFields(); });
  }
  pulse_width_ = spin(stim, 0, 500, 10, 0, tr(" µs"), tr("Pulse width"));
  frequency_ = spin(stim, 10, 50, 1, 0, tr(" Hz"), tr("Frequency"));
  stim_grid->addWidget(new QLabel(tr("Pulse width, frequency"), stim), kMuscleGroupCount + 1, 0);
  stim_grid->addWidget(pulse_width_, kMuscleGroupCount + 1, 1);
  stim_grid->addWidget(frequency_, kMuscleGroupCount + 1, 2);
  connect(pulse_width_, &QDoubleSpinBox::valueChanged, this, [this] { fromFields(); });
  connect(frequency_, &QDoubleSpinBox::valueChanged, this, [this] { fromFields(); });
  limits_label_ = new QLabel(stim);
  limits_label_->setWordWrap(true);
  stim_grid->addWidget(limits_label_, kMuscleGroupCount + 2, 0, 1, 3);
  right->addWidget(stim);

  auto* buttons = new QHBoxLayout;
  undo_button_ = new QPushButton(tr("&Undo"), controls);
  save_ = new QPushButton(tr("&Save as new pattern"), controls);
  ride_ = new QPushButton(tr("&Ride on the model (30 s)"), controls);
  for (QPushButton* b : {undo_button_, save_, ride_}) {
    b->setMinimumHeight(44);
    buttons->addWidget(b);
  }
  undo_button_->setShortcut(QKeySequence::Undo);
  right->addLayout(buttons);
  ride_rider_ = new QPushButton(tr("Ride on the &virtual cyclist (30 s)"), controls);
  ride_rider_->setMinimumHeight(44);
  ride_rider_->setToolTip(tr("A fresh virtual cyclist of the run, with the stimulation above"));
  right->addWidget(ride_rider_);
  connect(ride_rider_, &QPushButton::clicked, this, &AdjustPanel::riderRideRequested);
  ride_label_ = new QLabel(controls);
  ride_label_->setWordWrap(true);
  right->addWidget(ride_label_);
  chart_ = new CadenceChart(controls);
  chart_->setMinimumHeight(240);
  chart_->setAccessibleName(tr("Cadence of the ride on the model"));
  right->addWidget(chart_);
  comparison_ = new QLabel(controls);
  comparison_->setWordWrap(true);
  right->addWidget(comparison_);
  right->addStretch(1);
  auto* scroll = new QScrollArea(this);
  scroll->setWidget(controls);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  outer->addWidget(scroll, 3);

  connect(dial_, &PatternDialWidget::patternEdited, this, [this](const Pattern& p) {
    apply({p, stim_}, true);
  });
  connect(undo_button_, &QPushButton::clicked, this, &AdjustPanel::undo);
  connect(save_, &QPushButton::clicked, this, &AdjustPanel::saveRequested);
  connect(ride_, &QPushButton::clicked, this, &AdjustPanel::rideRequested);
  connect(name_, &QLineEdit::textEdited, this, [this] { emit modifiedChanged(isModified()); });
  setBounds(bounds_);
  setEnabled(false);
  refreshFields();
}

QDoubleSpinBox* AdjustPanel::onField(MuscleGroup m) const { return on_[static_cast<int>(m)]; }
QDoubleSpinBox* AdjustPanel::offField(MuscleGroup m) const { return off_[static_cast<int>(m)]; }
QDoubleSpinBox* AdjustPanel::intensityField(MuscleGroup m) const {
  return intensity_[static_cast<int>(m)];
}
QCheckBox* AdjustPanel::stimulatedField(MuscleGroup m) const {
  return stimulated_[static_cast<int>(m)];
}
QDoubleSpinBox* AdjustPanel::rampField(MuscleGroup m) const { return ramp_[static_cast<int>(m)]; }
Leg AdjustPanel::fieldLeg() const {
  return !pattern_.linked() && leg_->currentIndex() == 1 ? Leg::left : Leg::right;
}

void AdjustPanel::setLinked(bool linked) {
  if (!parent_ || linked == pattern_.linked()) return;
  apply(
      {linked ? approval::mirrorLeg(pattern_, fieldLeg()) : approval::unlinkLegs(pattern_), stim_},
      false);
}

void AdjustPanel::mirror(Leg from) {
  if (!parent_) return;
  apply({approval::mirrorLeg(pattern_, from), stim_}, false);
}

QDoubleSpinBox* AdjustPanel::currentField(int channel) const {
  return current_[static_cast<std::size_t>(channel)];
}

void AdjustPanel::setBounds(const approval::StimulationBounds& bounds) {
  bounds_ = bounds;
  updating_ = true;
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    current_[c]->setRange(0, bounds.max_current_mA[static_cast<std::size_t>(c)]);
  }
  pulse_width_->setRange(0, bounds.max_pulse_width_us);
  frequency_->setRange(bounds.min_frequency_Hz, bounds.max_frequency_Hz);
  updating_ = false;
  limits_label_->setText(
      tr("Safety limits: current up to %1 mA per channel, pulse width up to "
         "%2 µs, frequency %3–%4 Hz.")
          .arg(*std::max_element(bounds.max_current_mA.begin(), bounds.max_current_mA.end()))
          .arg(bounds.max_pulse_width_us)
          .arg(bounds.min_frequency_Hz)
          .arg(bounds.max_frequency_Hz));
  stim_ = approval::clampSettings(stim_, bounds_);
  refreshFields();
}

void AdjustPanel::setParentPattern(const approval::PatternEntry& parent,
                                   const approval::StimulationSettingsEdit& run_stimulation) {
  parent_ = parent;
  pattern_ = parent.stored.record.pattern;
  stim_ = approval::clampSettings(parent.stimulation.value_or(run_stimulation), bounds_);
  saved_ = {pattern_, stim_};
  undo_.clear();
  // an edit of an edit keeps its name; any other pattern's edit is named after it
  name_->setText(parent.origin == "therapist"
                     ? QString::fromStdString(pattern_.name)
                     : tr("%1, adjusted").arg(QString::fromStdString(pattern_.name)));
  parent_label_->setText(tr("Adjusting pattern %1 (%2, %3). Saving keeps it and stores the "
                            "edit as a new pattern.")
                             .arg(parent.stored.id)
                             .arg(patternOriginText(parent), shortTime(parent.stored.created_at)));
  ride_label_->clear();
  chart_->clear();
  setEnabled(true);
  refreshFields();
  refreshDial();
  emit modifiedChanged(false);
}

store::RowId AdjustPanel::parentId() const { return parent_ ? parent_->stored.id : 0; }
QString AdjustPanel::patternName() const { return name_->text().trimmed(); }

bool AdjustPanel::isModified() const { return parent_ && !(State{pattern_, stim_} == saved_); }

void AdjustPanel::pushUndo() { undo_.push_back({pattern_, stim_}); }

void AdjustPanel::apply(const State& next, bool from_dial) {
  if (State{pattern_, stim_} == next) return;
  const qint64 now = QDateTime::currentMSecsSinceEpoch();
  // one drag = one undo step: dial edits in quick succession share one
  if (!from_dial || last_dial_push_ms_ < 0 || now - last_dial_push_ms_ > 400) pushUndo();
  last_dial_push_ms_ = from_dial ? now : -1;
  pattern_ = next.pattern;
  stim_ = approval::clampSettings(next.stim, bounds_);
  refreshFields();
  if (!from_dial) refreshDial();
  updateParentDifference();
  emit modifiedChanged(isModified());
}

void AdjustPanel::undo() {
  if (undo_.empty()) return;
  const State previous = undo_.back();
  undo_.pop_back();
  pattern_ = previous.pattern;
  stim_ = previous.stim;
  last_dial_push_ms_ = -1;
  refreshFields();
  refreshDial();
  emit modifiedChanged(isModified());
}

void AdjustPanel::markSaved() {
  saved_ = {pattern_, stim_};
  undo_.clear();
  emit modifiedChanged(false);
  undo_button_->setEnabled(false);
}

void AdjustPanel::fromFields() {
  if (updating_ || !parent_) return;
  const Leg leg = fieldLeg();
  Pattern p = pattern_;
  for (int m = 0; m < kMuscleGroupCount; ++m) {
    const auto group = static_cast<MuscleGroup>(m);
    if (!stimulated_[m]->isChecked()) {
      p = approval::removeWindow(p, leg, group);
      continue;
    }
    // the fields show whole degrees: a field still showing the rounded angle keeps the
    // pattern's own (an intensity change must not round the windows)
    double on = on_[m]->value(), off = off_[m]->value();
    if (const StimulationWindow* w = p.window(leg, group)) {
      if (std::abs(on - std::round(w->on_deg)) < 0.5) on = w->on_deg;
      if (std::abs(off - std::round(w->off_deg)) < 0.5) off = w->off_deg;
      if (on != w->on_deg || off != w->off_deg) {
        p = approval::setWindow(p, leg, group, on, off, dial_->windowLimits());
      }
    } else {
      p = approval::setWindow(p, leg, group, on, off, dial_->windowLimits());
    }
    p = approval::setIntensity(p, leg, group, intensity_[m]->value() / 100.0);
    if (const StimulationWindow* w = p.window(leg, group);
        w != nullptr && std::abs(ramp_[m]->value() - std::round(w->ramp_deg)) >= 0.5) {
      p = approval::setRamp(p, leg, group, ramp_[m]->value());
    }
  }
  approval::StimulationSettingsEdit s = stim_;
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    s.current_mA[static_cast<std::size_t>(c)] = current_[c]->value();
  }
  s.pulse_width_us = pulse_width_->value();
  s.frequency_Hz = frequency_->value();
  apply({p, s}, false);
}

void AdjustPanel::refreshFields() {
  updating_ = true;
  const Leg leg = fieldLeg();
  linked_->setChecked(pattern_.linked());
  leg_->setEnabled(!pattern_.linked());
  if (pattern_.linked()) leg_->setCurrentIndex(0);
  mirror_left_->setEnabled(parent_.has_value() && !pattern_.linked());
  mirror_right_->setEnabled(parent_.has_value() && !pattern_.linked());
  const std::size_t leg_windows = pattern_.windows(leg).size();
  for (int m = 0; m < kMuscleGroupCount; ++m) {
    const StimulationWindow* w = pattern_.window(leg, static_cast<MuscleGroup>(m));
    stimulated_[m]->setChecked(w != nullptr);
    // the last stimulated muscle of a leg cannot be switched off (a leg stimulates something)
    stimulated_[m]->setEnabled(w == nullptr || leg_windows > 1);
    for (QDoubleSpinBox* s : {on_[m], off_[m], intensity_[m], ramp_[m]})
      s->setEnabled(w != nullptr);
    if (w != nullptr) {
      on_[m]->setValue(w->on_deg);
      off_[m]->setValue(w->off_deg);
      intensity_[m]->setValue(w->intensity * 100.0);
      ramp_[m]->setValue(w->ramp_deg);
    }
  }
  for (int c = 0; c < session::kStimulationChannels; ++c) {
    current_[c]->setValue(stim_.current_mA[static_cast<std::size_t>(c)]);
  }
  pulse_width_->setValue(stim_.pulse_width_us);
  frequency_->setValue(stim_.frequency_Hz);
  updating_ = false;
  undo_button_->setEnabled(!undo_.empty());
}

void AdjustPanel::refreshDial() {
  dial_->setPatterns({{tr("edited (from #%1)").arg(parentId()).toStdString(), pattern_, {}}});
  updateParentDifference();
}

void AdjustPanel::updateParentDifference() {
  QStringList parts;
  if (parent_) {
    for (const auto& d : approval::difference(parent_->stored.record.pattern, pattern_)) {
      const QString muscle = differenceMuscleText(d);
      const bool same = d.in_base && d.in_other && d.on_shift_deg == 0.0 &&
                        d.off_shift_deg == 0.0 && d.intensity_change == 0.0 &&
                        d.ramp_change_deg == 0.0;
      if (same) continue;  // only what changed
      if (!d.in_other) {
        parts << tr("%1 switched off").arg(muscle);
      } else if (!d.in_base) {
        parts << tr("%1 added").arg(muscle);
      } else {
        QString text = tr("%1 ON %2°, OFF %3°")
                           .arg(muscle, QString::asprintf("%+.0f", d.on_shift_deg),
                                QString::asprintf("%+.0f", d.off_shift_deg));
        if (std::abs(d.intensity_change) > 1e-9) {
          text += tr(", intensity %1 %").arg(QString::asprintf("%+.0f", d.intensity_change * 100));
        }
        if (d.ramp_change_deg != 0.0) {
          text += tr(", ramp %1°").arg(QString::asprintf("%+.0f", d.ramp_change_deg));
        }
        parts << text;
      }
    }
  }
  bool changed = false;
  if (parent_) {
    for (const auto& d : approval::difference(parent_->stored.record.pattern, pattern_)) {
      changed = changed || !d.in_base || !d.in_other || d.on_shift_deg != 0.0 ||
                d.off_shift_deg != 0.0 || d.intensity_change != 0.0 || d.ramp_change_deg != 0.0;
    }
    if (parent_->stored.record.pattern.linked() != pattern_.linked()) {
      changed = true;
      parts << (pattern_.linked() ? tr("legs linked") : tr("legs unlinked"));
    }
  }
  if (!parent_) {
    parent_difference_->clear();
  } else if (!changed) {
    parent_difference_->setText(tr("No change against the parent #%1 yet.").arg(parentId()));
  } else {
    parent_difference_->setText(
        tr("Against the parent #%1: %2").arg(parentId()).arg(parts.join(QStringLiteral("; "))));
  }
}

void AdjustPanel::showRide(const QString& text, const std::vector<std::pair<double, double>>& trace,
                           bool on_rider) {
  ride_label_->setText(text);
  chart_->clear();
  const int t = chart_->addTrace(on_rider ? tr("edited pattern on the virtual cyclist")
                                          : tr("edited pattern on the model"));
  double end = 1.0;
  for (const auto& [time, rpm] : trace) {
    chart_->addPoint(t, time, rpm);
    end = std::max(end, time);
  }
  chart_->setTimeRange(end);
  chart_->flush();
}

void AdjustPanel::setRideRunning(bool running, bool on_rider) {
  ride_->setEnabled(!running);
  ride_rider_->setEnabled(!running);
  if (running) {
    ride_label_->setText(on_rider ? tr("Riding the edited pattern on the virtual cyclist…")
                                  : tr("Riding the edited pattern on the model…"));
  }
}

void AdjustPanel::setComparison(const QString& text) { comparison_->setText(text); }

}  // namespace fes::ui
