#pragma once
// 3. Build the model: the customised model is built from the measurements (modelStage on
// the worker); the rider is shown pedalling through a revolution, with the body mass and
// the segment lengths and masses the model uses.
#include <QLabel>
#include <QProgressBar>

#include "widgets/rig_view.h"
#include "wizard/wizard_page.h"

namespace fes::ui {

class ModelPage final : public WizardPage {
  Q_OBJECT
 public:
  explicit ModelPage(WizardState& state, QWidget* parent = nullptr);
  void initializePage() override;
  void cleanupPage() override;
  bool isComplete() const override;

  RigView* rigView() const { return rig_; }

 private:
  void showFigures();

  RigView* rig_ = nullptr;
  QLabel* figures_ = nullptr;
  QLabel* status_ = nullptr;
  QProgressBar* bar_ = nullptr;
};

}  // namespace fes::ui
