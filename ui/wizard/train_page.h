#pragma once
// 4. Learn a pattern: 2 or 3 muscles, the purpose (speed or endurance sets the reward's
// beta), then SAC on the model (trainingStage on the worker) with a live learning curve,
// progress with the time left, and Cancel. At the end the learned pattern on a dial and
// the rider riding it.
#include <QElapsedTimer>
#include <QLabel>
#include <QProgressBar>
#include <QPushButton>
#include <QRadioButton>

#include "widgets/learning_curve_chart.h"
#include "widgets/pattern_dial_widget.h"
#include "widgets/rig_view.h"
#include "wizard/wizard_page.h"

namespace fes::ui {

class TrainPage final : public WizardPage {
  Q_OBJECT
 public:
  explicit TrainPage(WizardState& state, QWidget* parent = nullptr);
  void initializePage() override;
  void cleanupPage() override;
  bool isComplete() const override;

  QPushButton* startButton() const { return start_; }
  QPushButton* cancelButton() const { return cancel_; }
  // after training: a new run that learns again (the current one stays in the history)
  QPushButton* startOverButton() const { return again_; }
  QRadioButton* threeMusclesButton() const { return three_; }
  QRadioButton* speedButton() const { return speed_; }
  LearningCurveChart* chart() const { return chart_; }
  PatternDialWidget* dial() const { return dial_; }

 private:
  void start();
  void showResult();
  void setRunning(bool running);

  QRadioButton* two_ = nullptr;
  QRadioButton* three_ = nullptr;
  QRadioButton* speed_ = nullptr;
  QRadioButton* endurance_ = nullptr;
  QPushButton* start_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QPushButton* again_ = nullptr;
  bool starting_over_ = false;
  QProgressBar* bar_ = nullptr;
  QLabel* eta_ = nullptr;
  QLabel* status_ = nullptr;
  LearningCurveChart* chart_ = nullptr;
  PatternDialWidget* dial_ = nullptr;
  RigView* rig_ = nullptr;
  QWidget* choices_ = nullptr;
  QElapsedTimer clock_;
  double best_shown_ = -1e300;
};

}  // namespace fes::ui
