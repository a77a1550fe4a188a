#pragma once
// The command-line options that choose the SAC learners of the model-based training
// (rl::TrainingOptions::learners, cadence_input), shared by `fescycle train`, `study
// robustness`, `study sim-to-real` and `--headless`.
#include <QCommandLineOption>
#include <QCommandLineParser>
#include <QList>
#include <string>

#include "rl/trainer.h"

namespace fes::app {

struct LearnerCliOptions {
  LearnerCliOptions();

  QCommandLineOption learners, cadence_input;

  QList<QCommandLineOption> all() const { return {learners, cadence_input}; }
  // Sets `training` from the parsed values. Empty on success; otherwise the message for
  // the first invalid value (the option, the value, what is allowed), and `training` is
  // left unchanged.
  std::string apply(const QCommandLineParser& parser, rl::TrainingOptions* training) const;
};

}  // namespace fes::app
