#pragma once
// The command-line options that set the method's PipelineOptions, shared by
// `fescycle --headless` and `fescycle study sim-to-real` so both accept, check and
// describe them the same way.
#include <QCommandLineOption>
#include <QCommandLineParser>
#include <QList>
#include <string>

#include "learner_cli_options.h"
#include "pipeline/pipeline.h"

namespace fes::app {

struct PipelineCliOptions {
  PipelineCliOptions();

  QCommandLineOption beta, finetune_beta, max_episodes, finetune_steps, cql_weight, return_steps,
      assisted_start, discard_start_up;
  LearnerCliOptions learners;

  QList<QCommandLineOption> all() const;
  // Sets `options` from the parsed values. Empty on success; otherwise the message for
  // the first invalid value (the option, the value, the allowed range), and `options`
  // is left unchanged.
  std::string apply(const QCommandLineParser& parser, pipeline::PipelineOptions* options) const;
};

}  // namespace fes::app
