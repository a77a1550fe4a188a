#include "wizard/wizard_page.h"

#include <QAbstractButton>
#include <QAbstractSpinBox>
#include <QComboBox>
#include <QLineEdit>
#include <QTimer>

#include "session/rig_ports.h"

namespace fes::ui {

int pageFor(const project::NextStage& next, bool rig_chosen) {
  switch (next.stage) {
    case project::StageId::measure:
      return kMeasurePage;
    case project::StageId::model:
      return kModelPage;
    case project::StageId::training:
      return kTrainPage;
    case project::StageId::session:
      return rig_chosen ? kSessionsPage : kRigPage;
    case project::StageId::finetuning:
      return kFineTunePage;
    case project::StageId::evaluation:
    case project::StageId::done:
      return kComparePage;
  }
  return kMeasurePage;
}

void applyControlSizes(QWidget* root) {
  const auto widgets = root->findChildren<QWidget*>();
  for (QWidget* w : widgets) {
    if (qobject_cast<QAbstractButton*>(w) || qobject_cast<QLineEdit*>(w) ||
        qobject_cast<QAbstractSpinBox*>(w) || qobject_cast<QComboBox*>(w)) {
      w->setMinimumHeight(std::max(w->minimumHeight(), kMinControlHeight));
    }
  }
}

QLabel* makeText(const QString& text, QWidget* parent) {
  auto* label = new QLabel(text, parent);
  label->setWordWrap(true);
  label->setTextInteractionFlags(Qt::TextSelectableByMouse | Qt::TextSelectableByKeyboard);
  label->setFocusPolicy(Qt::NoFocus);
  return label;
}

QString muscleName(fes::MuscleGroup group) {
  switch (group) {
    case fes::MuscleGroup::quadriceps:
      return QWizardPage::tr("Quadriceps");
    case fes::MuscleGroup::hamstrings:
      return QWizardPage::tr("Hamstrings");
    case fes::MuscleGroup::gluteus_maximus:
      return QWizardPage::tr("Gluteus maximus");
  }
  return {};
}

QString channelName(int channel) {
  const int leg = channel / fes::kMuscleGroupCount;
  const auto group = static_cast<fes::MuscleGroup>(channel % fes::kMuscleGroupCount);
  return leg == 0 ? QWizardPage::tr("%1, right leg").arg(muscleName(group))
                  : QWizardPage::tr("%1, left leg").arg(muscleName(group));
}

void focusLater(QWidget* widget) {
  QTimer::singleShot(0, widget, [widget] {
    if (widget->isVisible() && widget->isEnabled()) widget->setFocus(Qt::OtherFocusReason);
  });
}

WizardPage::WizardPage(WizardState& state, QWidget* parent) : QWizardPage(parent), state_(state) {}

}  // namespace fes::ui
