#pragma once
// 5. Rig and stimulation: which rig the sessions ride on (the virtual cyclist for a
// rehearsal, or the devices on the Fast DDS bus: domain, optional profile file, and their
// discovery polled on a QTimer every 250 ms while the page is shown; Next only once the
// crank sensor and the stimulator answer), and per channel the maximum current, with the
// pulse width and frequency, all inside the safety limits (the spin boxes cannot go beyond
// them). A test ramp per channel on the rig, with the emergency stop armed.
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRadioButton>
#include <QSpinBox>
#include <QTimer>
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
  QRadioButton* backendButton(const QString& id) const;
  QSpinBox* ddsDomainBox() const { return dds_domain_; }
  QLineEdit* ddsProfileEdit() const { return dds_profile_; }
  QLabel* ddsStatusLabel() const { return dds_status_; }
  QLabel* ddsMissingLabel() const { return dds_missing_; }
  // the discovery poll's period while the page is shown
  static constexpr int kDiscoveryPoll_ms = 250;
  // one poll now (the timer's slot)
  void pollDiscovery();

 protected:
  void showEvent(QShowEvent* event) override;
  void hideEvent(QHideEvent* event) override;

 private:
  void testRamp(int channel);
  void enableChannels();
  void backendChanged();
  [[nodiscard]] bool ddsChosen() const;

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
  QWidget* virtual_settings_ = nullptr;  // the cyclist, its seed, the pace
  QWidget* dds_box_ = nullptr;           // the bus's domain, profile and discovery
  QSpinBox* dds_domain_ = nullptr;
  QLineEdit* dds_profile_ = nullptr;
  QPushButton* dds_browse_ = nullptr;
  QLabel* dds_status_ = nullptr;
  QLabel* dds_missing_ = nullptr;
  QTimer discovery_timer_;
  bool dds_ready_ = false;
};

}  // namespace fes::ui
