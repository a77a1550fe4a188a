#pragma once
// The setup wizard: one window, "FES Cycle", that takes a home cyclist from measuring the
// rig to a fine-tuned pattern on the same engine stages `fescycle --headless` runs.
//
// Beside every page: the steps (where you are) and the EMERGENCY STOP. While stimulation may
// be running (a session, an evaluation, a test ramp) Space and Esc anywhere in the window
// are the emergency stop too: an application-wide event filter sees the key before any
// widget and calls the rig's safety layer from the GUI thread directly. Outside stimulation
// Esc does nothing (it does not close the window by accident); closing the window at any
// point keeps all completed work, and the project reopens on the same page.
#include <QLabel>
#include <QPointer>
#include <QPushButton>
#include <QToolButton>
#include <QWizard>
#include <array>

#include "wizard/wizard_config.h"
#include "wizard/wizard_page.h"
#include "wizard/wizard_state.h"

namespace fes::ui {

class WelcomePage;
class MeasurePage;
class ModelPage;
class TrainPage;
class RigPage;
class SessionsPage;
class FineTunePage;
class ComparePage;
class TherapistWindow;

class SetupWizard final : public QWizard {
  Q_OBJECT
 public:
  explicit SetupWizard(WizardConfig options, QWidget* parent = nullptr);
  ~SetupWizard() override;

  WizardState& state() { return *state_; }
  QPushButton* emergencyStopButton() const { return estop_; }
  QPushButton* releaseButton() const { return release_; }
  WelcomePage* welcomePage() const { return welcome_; }
  MeasurePage* measurePage() const { return measure_; }
  ModelPage* modelPage() const { return model_; }
  TrainPage* trainPage() const { return train_; }
  RigPage* rigPage() const { return rig_; }
  SessionsPage* sessionsPage() const { return sessions_; }
  FineTunePage* fineTunePage() const { return finetune_; }
  ComparePage* comparePage() const { return compare_; }
  // Menu > Open the therapist's workspace (Ctrl+Shift+T): the workspace window with the
  // projects folder's riders and this project open; the same window again if it is open.
  TherapistWindow* openTherapistWorkspace();
  QAction* therapistAction() const { return therapist_action_; }

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;
  void keyPressEvent(QKeyEvent* event) override;
  void closeEvent(QCloseEvent* event) override;
  void reject() override;

 private:
  void updateSteps(int id);
  void updateEmergencyStop();

  WizardState* state_ = nullptr;
  QToolButton* menu_button_ = nullptr;
  QAction* therapist_action_ = nullptr;
  QPointer<TherapistWindow> therapist_;
  WelcomePage* welcome_ = nullptr;
  MeasurePage* measure_ = nullptr;
  ModelPage* model_ = nullptr;
  TrainPage* train_ = nullptr;
  RigPage* rig_ = nullptr;
  SessionsPage* sessions_ = nullptr;
  FineTunePage* finetune_ = nullptr;
  ComparePage* compare_ = nullptr;
  std::array<QLabel*, kPageCount> steps_{};
  QPushButton* estop_ = nullptr;
  QPushButton* release_ = nullptr;
  QLabel* estop_note_ = nullptr;
  bool closing_ = false;
};

}  // namespace fes::ui
