#include "learner_cli_options.h"

#include <optional>

#include "cli_input.h"

namespace fes::app {

LearnerCliOptions::LearnerCliOptions()
    : learners("learners", "Independent SAC learners; the best pattern is kept, 1-8.", "N",
               QString::number(rl::TrainingOptions{}.learners)),
      cadence_input("cadence-input",
                    "How the networks see the cadence: rad-s, scaled (/ 5 rad/s) or "
                    "alternate (by learner; see rl/TRAINING.md).",
                    "MODE", rl::cadenceInputName(rl::TrainingOptions{}.cadence_input)) {}

std::string LearnerCliOptions::apply(const QCommandLineParser& parser,
                                     rl::TrainingOptions* training) const {
  int n = 0;
  if (!parseBoundedInteger(parser.value(learners), 1, 8, &n)) {
    return "--learners = " + parser.value(learners).toStdString() +
           " is not a whole number in [1, 8]";
  }
  const QString mode = parser.value(cadence_input);
  const std::optional<rl::CadenceInput> input = rl::parseCadenceInput(mode.toStdString());
  if (!input) {
    return "--cadence-input = " + mode.toStdString() +
           " is not allowed; use rad-s, scaled or alternate";
  }
  training->learners = n;
  training->cadence_input = *input;
  return {};
}

}  // namespace fes::app
