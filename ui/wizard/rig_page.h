#pragma once
// 5. Rig and stimulation: which rig the sessions ride on (the virtual cyclist for a
// rehearsal; real devices are listed, not yet available), and per channel the maximum
// current, with the pulse width and frequency, all inside the safety limits (the spin
// boxes cannot go beyond them). A test ramp per channel on the rig, with the emergency
// stop armed.
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QPushButton>
#include <QRadioButton>
#include <QSpinBox>
#include <array>

#include "wizard/wizard_page.h"

namespace fes::ui {

class RigPage final : public WizardPage {
  Q_OBJECT
 public:
  explicit RigPage(WizardState& state, QWidget* parent = nullptr);
  void initializePage() override;
  bool isComplete() const override;
  bool validatePage() override;

  [[nodiscard]] RigChoice choice() const;
  QComboBox* cyclistBox() const { return cyclist_; }
  QCheckBox* realTimeBox() const { return real_time_; }
  QDoubleSpinBox* currentBox(int channel) const { return current_[static_cast<size_t>(channel)]; }
  QPushButton* rampButton(int channel) const { return ramp_[static_cast<size_t>(channel)]; }
  QLabel* statusLabel() const { return status_; }

 private:
  void testRamp(int channel);
  void enableChannels();

  std::vector<QRadioButton*> backends_;
  QComboBox* cyclist_ = nullptr;
  QSpinBox* seed_ = nullptr;
  QCheckBox* real_time_ = nullptr;
  std::array<QDoubleSpinBox*, session::kStimulationChannels> current_{};
  std::array<QPushButton*, session::kStimulationChannels> ramp_{};
  QDoubleSpinBox* pulse_width_ = nullptr;
  QDoubleSpinBox* frequency_ = nullptr;
  QLabel* limits_ = nullptr;
  QLabel* status_ = nullptr;
};

}  // namespace fes::ui
