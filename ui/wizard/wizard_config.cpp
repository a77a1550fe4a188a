#include "wizard/wizard_config.h"

#include <QStandardPaths>

namespace fes::ui {

bool testBudgetFromEnvironment() {
  const QByteArray value = qgetenv("FESCYCLE_TEST_BUDGET");
  return !value.isEmpty() && value != "0";
}

QString defaultProjectsDir() {
  return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/riders";
}

pipeline::PipelineOptions wizardPipelineOptions(const WizardConfig& options, int muscles,
                                                double beta) {
  pipeline::PipelineOptions o;
  o.muscles = muscles;
  o.beta = beta;
  o.seed = options.seed;
  if (options.test_budget) {
    o.training.max_episodes = 40;
    o.training.learners = 1;
    o.finetune.gradient_steps = 100;
    // 10 s, not the minimum 5: the mean cadence leaves out the first 5 s (start-up)
    o.evaluation_s = 10.0;
  }
  return o;
}

double betaFor(Purpose purpose) {
  // The reward is cadence(t+1) [rad/s] - beta * sum a^2 (DESIGN.md). Endurance keeps the
  // paper's beta = 1: the stimulation cost weighs enough that the learned windows are
  // economical (less charge per revolution, so the muscles tire later). Speed uses
  // beta = 0.25: engine/rl/TRAINING.md ("What limits the learned pattern") measured that
  // lowering beta widens the windows and rides faster (median 0.907 of the direct search
  // at 0.25 against 0.88 at 1), and engine/rl/CQL.md ("The effort penalty on slow
  // riders") that at beta 1 the penalty weighs two to four times as much on the slow
  // virtual riders (15-48 RPM), where fine-tuning then cuts stimulation until the rider
  // stalls; at 0.25 more riders gain from fine-tuning (8 of 10, +6.3 %).
  return purpose == Purpose::speed ? 0.25 : 1.0;
}

}  // namespace fes::ui
