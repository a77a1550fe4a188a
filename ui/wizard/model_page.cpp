#include "wizard/model_page.h"

#include <QHBoxLayout>
#include <QVBoxLayout>

namespace fes::ui {

ModelPage::ModelPage(WizardState& state, QWidget* parent) : WizardPage(state, parent) {
  setTitle(tr("Build your model"));
  setSubTitle(
      tr("A model of your legs and the trike is made from your measurements: "
         "bones, joints and the 18 leg muscles, scaled to you."));
  auto* layout = new QHBoxLayout(this);
  rig_ = new RigView(this);
  rig_->setAccessibleName(tr("Your model pedalling through a revolution"));
  auto* side = new QVBoxLayout();
  status_ = makeText({}, this);
  status_->setAccessibleName(tr("Model status"));
  bar_ = new QProgressBar(this);
  bar_->setRange(0, 0);
  bar_->setAccessibleName(tr("Building the model"));
  figures_ = makeText({}, this);
  figures_->setAccessibleName(tr("Model figures"));
  side->addWidget(status_);
  side->addWidget(bar_);
  side->addWidget(figures_);
  side->addStretch(1);
  layout->addWidget(rig_, 3);
  layout->addLayout(side, 2);
  connect(&state_, &WizardState::workFinished, this,
          [this](WorkKind kind, bool ok, bool, const QString& message) {
            if (kind != WorkKind::model) return;
            bar_->setVisible(false);
            if (!ok) {
              status_->setText(tr("The model could not be built: %1").arg(message));
              return;
            }
            showFigures();
            emit completeChanged();
          });
}

void ModelPage::initializePage() {
  if (const auto setup = state_.setup()) rig_->setSetup(*setup);
  rig_->setAnimating(true, 30.0);
  if (state_.next().stage == project::StageId::model) {
    status_->setText(tr("Building the model..."));
    bar_->setVisible(true);
    const auto run = *state_.run();
    state_.runOnWorker(WorkKind::model, [run](StageWorker& w) { w.runModel(run); });
  } else {
    bar_->setVisible(false);
    showFigures();
  }
}

void ModelPage::cleanupPage() { rig_->setAnimating(false); }

void ModelPage::showFigures() {
  const auto run = state_.run();
  if (!run) return;
  const auto model = project::runModel(state_.project(), *run);
  if (!model) {
    status_->setText(QString::fromStdString(model.error()));
    return;
  }
  const Setup& s = model->setup();
  const auto& mass = model->legMass();
  status_->setText("<b>" + tr("Your model is ready.") + "</b>");
  const auto cm = [](double m) { return QString::number(m * 100.0, 'f', 1); };
  const auto kg = [](double k) { return QString::number(k, 'f', 2); };
  figures_->setText(
      tr("<p>Body mass: %1 kg</p>"
         "<p>Thigh: %2 cm, %3 kg per leg<br>"
         "Shank and foot: %4 cm, %5 kg per leg<br>"
         "Crank arm: %6 cm</p>"
         "<p>Seat recline: %7°<br>Hip %8 cm behind and %9 cm above the crank</p>"
         "<p>Stimulated muscles: quadriceps, hamstrings and gluteus maximus of each leg; the "
         "other muscles move passively.</p>")
          .arg(QString::number(s.body_mass_kg, 'f', 1), cm(s.thigh_m), kg(mass.femur.mass_kg),
               cm(s.shank_m), kg(mass.shank_foot.mass_kg), cm(s.crank_arm_m),
               QString::number(s.seat_angle_deg, 'f', 0), cm(s.crank_to_hip_horizontal_m),
               cm(s.crank_to_hip_vertical_m)));
}

bool ModelPage::isComplete() const {
  if (state_.busy()) return false;
  const auto stage = state_.next().stage;
  return stage != project::StageId::measure && stage != project::StageId::model;
}

}  // namespace fes::ui
