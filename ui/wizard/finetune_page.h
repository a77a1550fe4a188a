#pragma once
// 7. Fine-tune: offline learning from the ten sessions' recordings (fineTuneStage on the
// worker): progress, Cancel, and the fine-tuned pattern beside the model-based one.
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>

#include "widgets/pattern_dial_widget.h"
#include "wizard/wizard_page.h"

namespace fes::ui {

class FineTunePage final : public WizardPage {
  Q_OBJECT
 public:
  explicit FineTunePage(WizardState& state, QWidget* parent = nullptr);
  void initializePage() override;
  bool isComplete() const override;

  QPushButton* startButton() const { return start_; }
  PatternDialWidget* dial() const { return dial_; }

 private:
  void start();
  void showResult();

  QPushButton* start_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QProgressBar* bar_ = nullptr;
  QLabel* status_ = nullptr;
  PatternDialWidget* dial_ = nullptr;
};

}  // namespace fes::ui
