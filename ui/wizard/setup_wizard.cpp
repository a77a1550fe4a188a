#include "wizard/setup_wizard.h"

#include <QApplication>
#include <QCloseEvent>
#include <QDir>
#include <QKeyEvent>
#include <QMenu>
#include <QToolButton>
#include <QVBoxLayout>

#include "therapist/therapist_window.h"
#include "wizard/compare_page.h"
#include "wizard/finetune_page.h"
#include "wizard/measure_page.h"
#include "wizard/model_page.h"
#include "wizard/rig_page.h"
#include "wizard/sessions_page.h"
#include "wizard/train_page.h"
#include "wizard/welcome_page.h"

namespace fes::ui {

SetupWizard::SetupWizard(WizardConfig options, QWidget* parent) : QWizard(parent) {
  state_ = new WizardState(std::move(options), this);
  setWindowTitle(tr("FES Cycle"));
  setMinimumSize(1024, 640);
  resize(1180, 760);
  setWizardStyle(QWizard::ModernStyle);
  setOption(QWizard::NoCancelButton, true);
  setOption(QWizard::NoBackButtonOnStartPage, true);
  setOption(QWizard::HaveHelpButton, false);
  // the method only goes forward: each stage's results are stored; there is no Back
  setButtonLayout({QWizard::Stretch, QWizard::NextButton, QWizard::FinishButton});
  setButtonText(QWizard::NextButton, tr("&Next >"));
  setButtonText(QWizard::FinishButton, tr("&Finish"));
  button(QWizard::NextButton)->setAccessibleName(tr("Next step"));
  button(QWizard::FinishButton)->setAccessibleName(tr("Finish"));
  for (auto which : {QWizard::NextButton, QWizard::FinishButton}) {
    button(which)->setMinimumHeight(kMinControlHeight);
    button(which)->setMinimumWidth(120);
  }

  welcome_ = new WelcomePage(*state_);
  measure_ = new MeasurePage(*state_);
  model_ = new ModelPage(*state_);
  train_ = new TrainPage(*state_);
  rig_ = new RigPage(*state_);
  sessions_ = new SessionsPage(*state_);
  finetune_ = new FineTunePage(*state_);
  compare_ = new ComparePage(*state_);
  setPage(kWelcomePage, welcome_);
  setPage(kMeasurePage, measure_);
  setPage(kModelPage, model_);
  setPage(kTrainPage, train_);
  setPage(kRigPage, rig_);
  setPage(kSessionsPage, sessions_);
  setPage(kFineTunePage, finetune_);
  setPage(kComparePage, compare_);
  setStartId(kWelcomePage);

  // the side column: the steps, and the emergency stop
  auto* side = new QWidget(this);
  side->setMinimumWidth(230);
  auto* sl = new QVBoxLayout(side);
  const QStringList names = {tr("Welcome"), tr("Measure"),  tr("Build model"), tr("Learn"),
                             tr("Rig"),     tr("Sessions"), tr("Fine-tune"),   tr("Compare")};
  for (int k = 0; k < kPageCount; ++k) {
    steps_[static_cast<size_t>(k)] = new QLabel(QString("%1. %2").arg(k + 1).arg(names[k]), side);
    sl->addWidget(steps_[static_cast<size_t>(k)]);
  }
  sl->addStretch(1);
  // the menu: where the therapist's workspace opens from (the same binary, this project)
  menu_button_ = new QToolButton(side);
  menu_button_->setText(tr("&Menu"));
  menu_button_->setAccessibleName(tr("Menu"));
  menu_button_->setPopupMode(QToolButton::InstantPopup);
  menu_button_->setToolButtonStyle(Qt::ToolButtonTextOnly);
  menu_button_->setMinimumHeight(kMinControlHeight);
  menu_button_->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
  auto* menu = new QMenu(menu_button_);
  therapist_action_ = menu->addAction(tr("Open the &therapist's workspace…"));
  therapist_action_->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_T));
  therapist_action_->setShortcutContext(Qt::ApplicationShortcut);
  therapist_action_->setToolTip(
      tr("Review, adjust and approve this rider's patterns (a separate window; the wizard "
         "goes on)"));
  addAction(therapist_action_);
  menu_button_->setMenu(menu);
  connect(therapist_action_, &QAction::triggered, this, [this] { openTherapistWorkspace(); });
  sl->addWidget(menu_button_);
  estop_ = new QPushButton(tr("EMERGENCY\nSTOP"), side);
  estop_->setObjectName("emergencyStop");
  estop_->setAccessibleName(tr("Emergency stop"));
  estop_->setAccessibleDescription(
      tr("Stops all stimulation at once. Space and Esc do the same while stimulating."));
  estop_->setFocusPolicy(Qt::NoFocus);  // Space/Esc reach it from anywhere; Tab skips it
  estop_->setMinimumSize(210, 110);
  QFont f = estop_->font();
  f.setBold(true);
  f.setPointSizeF(f.pointSizeF() * 1.25);
  estop_->setFont(f);
  // red with white text reads on light and dark palettes alike
  estop_->setStyleSheet(
      "QPushButton#emergencyStop { background: #c62828; color: white; border: 3px solid "
      "#7f0000; border-radius: 10px; padding: 8px; }"
      "QPushButton#emergencyStop:pressed { background: #8e0000; }"
      "QPushButton#emergencyStop:disabled { background: #6d6d6d; color: #f0f0f0; border-color: "
      "#444444; }");
  estop_note_ = new QLabel(side);
  estop_note_->setWordWrap(true);
  release_ = new QPushButton(tr("Release s&top"), side);
  release_->setAccessibleName(tr("Release the emergency stop"));
  release_->setMinimumHeight(kMinControlHeight);
  sl->addWidget(estop_);
  sl->addWidget(estop_note_);
  sl->addWidget(release_);
  setSideWidget(side);

  connect(estop_, &QPushButton::pressed, this, [this] { state_->emergencyStop(); });
  connect(release_, &QPushButton::clicked, this, [this] { state_->releaseEmergencyStop(); });
  connect(state_, &WizardState::stimulatingChanged, this, [this] { updateEmergencyStop(); });
  connect(state_, &WizardState::emergencyStopChanged, this, [this] { updateEmergencyStop(); });
  connect(state_, &WizardState::busyChanged, this, [this](bool busy) {
    button(QWizard::NextButton)->setEnabled(!busy && currentPage() && currentPage()->isComplete());
    updateEmergencyStop();
  });
  connect(state_, &WizardState::projectChanged, this, [this] { updateEmergencyStop(); });
  connect(this, &QWizard::currentIdChanged, this, &SetupWizard::updateSteps);
  qApp->installEventFilter(this);
  updateSteps(kWelcomePage);
  updateEmergencyStop();
}

SetupWizard::~SetupWizard() { qApp->removeEventFilter(this); }

TherapistWindow* SetupWizard::openTherapistWorkspace() {
  if (therapist_ == nullptr) {
    therapist_ = new TherapistWindow;  // top level; deleted with the wizard or on close
    therapist_->setAttribute(Qt::WA_DeleteOnClose);
    connect(this, &QObject::destroyed, therapist_, &QObject::deleteLater);
    QStringList projects;
    const QDir folder(state_->options().projects_dir);
    for (const QString& name : folder.entryList({QStringLiteral("*.fescycle")}, QDir::Files)) {
      projects << folder.filePath(name);
    }
    therapist_->addProjects(projects);
    // the rider the wizard has open, on its own connection (WAL: neither blocks the other)
    if (state_->hasProject()) {
      therapist_->openProject(QString::fromStdString(state_->project().path()));
    }
  }
  therapist_->show();
  therapist_->raise();
  therapist_->activateWindow();
  return therapist_;
}

void SetupWizard::updateSteps(int id) {
  for (int k = 0; k < kPageCount; ++k) {
    QLabel* step = steps_[static_cast<size_t>(k)];
    QFont f = step->font();
    f.setBold(k == id);
    step->setFont(f);
    step->setEnabled(k <= id);
  }
}

void SetupWizard::updateEmergencyStop() {
  const bool rig = state_->rig() != nullptr;
  const bool latched = state_->emergencyStopLatched();
  // always visible; pressable whenever a rig exists (pressing it with nothing running is
  // harmless and latches the stop)
  estop_->setEnabled(rig);
  release_->setVisible(latched);
  release_->setEnabled(latched && !state_->busy());
  if (latched) {
    estop_note_->setText(
        tr("<b>Stopped.</b> Nothing is stimulated. Release when the rider "
           "is safe."));
  } else if (state_->stimulating()) {
    estop_note_->setText(tr("<b>Stimulating.</b> Space or Esc stops at once."));
  } else {
    estop_note_->setText(rig ? tr("Armed: stops every channel at once.")
                             : tr("Nothing can stimulate yet: the stop arms once the rig is "
                                  "chosen (step 5)."));
  }
}

bool SetupWizard::eventFilter(QObject* watched, QEvent* event) {
  if (state_->stimulating() &&
      (event->type() == QEvent::KeyPress || event->type() == QEvent::ShortcutOverride)) {
    const auto* key = static_cast<QKeyEvent*>(event);
    if (key->key() == Qt::Key_Space || key->key() == Qt::Key_Escape) {
      if (event->type() == QEvent::KeyPress && !key->isAutoRepeat()) state_->emergencyStop();
      event->accept();
      return true;  // no widget gets the key: it is the emergency stop now
    }
  }
  return QWizard::eventFilter(watched, event);
}

void SetupWizard::keyPressEvent(QKeyEvent* event) {
  if (event->key() == Qt::Key_Escape) {
    event->accept();  // never closes the window by accident
    return;
  }
  QWizard::keyPressEvent(event);
}

void SetupWizard::reject() {
  if (closing_) QWizard::reject();
}

void SetupWizard::closeEvent(QCloseEvent* event) {
  // every completed stage is already in the project; a stage in progress is cancelled
  // (and commits nothing) and any stimulation stopped
  if (state_->stimulating()) state_->emergencyStop();
  state_->cancel();
  closing_ = true;
  QWizard::closeEvent(event);
}

}  // namespace fes::ui
