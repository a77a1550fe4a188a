#pragma once
// What every wizard page shares: the wizard's state, and the helpers that keep the pages
// alike (touch-sized controls, text that wraps, the page a project resumes on).
#include <QLabel>
#include <QString>
#include <QWizardPage>

#include "project/rider_project.h"
#include "wizard/wizard_state.h"

namespace fes::ui {

// Page ids, in the wizard's order.
enum PageId : int {
  kWelcomePage = 0,
  kMeasurePage,
  kModelPage,
  kTrainPage,
  kRigPage,
  kSessionsPage,
  kFineTunePage,
  kComparePage,
  kPageCount
};

// The page a run resumes on: derived from the project (nextStage) and whether a rig has
// been chosen yet.
int pageFor(const project::NextStage& next, bool rig_chosen);

// Controls at least this tall (touch, tremor, low vision).
inline constexpr int kMinControlHeight = 44;
// Every button, field, spin box and combo box under `root` at least kMinControlHeight.
void applyControlSizes(QWidget* root);
// A label that wraps and can be read by a screen reader / selected with the keyboard.
QLabel* makeText(const QString& text, QWidget* parent = nullptr);
// "Muscle (right leg)" for a stimulation channel.
QString channelName(int channel);
QString muscleName(fes::MuscleGroup group);
// Gives `widget` the keyboard focus once the page is shown (QWizard moves the focus while
// it switches pages, after initializePage).
void focusLater(QWidget* widget);

class WizardPage : public QWizardPage {
  Q_OBJECT
 public:
  explicit WizardPage(WizardState& state, QWidget* parent = nullptr);

 protected:
  WizardState& state_;
};

}  // namespace fes::ui
