#include "pipeline_cli_options.h"

#include "cli_input.h"

namespace fes::app {
namespace {

// "--beta = 11 is outside the allowed range [0, 10]"
std::string invalidValue(const QCommandLineParser& parser, const QCommandLineOption& option,
                         const char* why) {
  return "--" + option.names().first().toStdString() + " = " + parser.value(option).toStdString() +
         " " + why;
}

}  // namespace

PipelineCliOptions::PipelineCliOptions()
    : beta("beta", "Action penalty weight of the reward, 0-10.", "B", "1"),
      finetune_beta("finetune-beta",
                    "Penalty weight of the sessions' reward only, 0-10 (default: --beta).", "B"),
      max_episodes("max-episodes", "SAC episode budget, 10-2000.", "N",
                   QString::number(rl::TrainingOptions{}.max_episodes)),
      finetune_steps("finetune-steps", "CQL gradient steps, 10-100000.", "N",
                     QString::number(rl::OfflineFineTuneOptions{}.gradient_steps)),
      cql_weight("cql-weight", "Weight of CQL's conservative term, 0-100 (0 = SAC).", "W",
                 QString::number(rl::OfflineFineTuneOptions{}.cql.weight)),
      return_steps("return-steps", "Steps of the fine-tuning's multi-step returns, 1-200.", "M",
                   QString::number(rl::OfflineFineTuneOptions{}.return_steps)),
      assisted_start("assisted-start",
                     "Start every session and evaluation with an assisting push (discarded)."),
      discard_start_up(
          "discard-start-up",
          "Leave the start-up samples (before the first revolution) out of the fine-tuning data.") {
}

QList<QCommandLineOption> PipelineCliOptions::all() const {
  return QList<QCommandLineOption>{beta,       finetune_beta, max_episodes,   finetune_steps,
                                   cql_weight, return_steps,  assisted_start, discard_start_up} +
         learners.all();
}

std::string PipelineCliOptions::apply(const QCommandLineParser& parser,
                                      pipeline::PipelineOptions* options) const {
  double beta_value = 1.0, finetune_beta_value = 1.0, weight = 0.0;
  int episodes = 0, steps = 0, returns = 0;
  if (!parseBoundedNumber(parser.value(beta), 0.0, 10.0, &beta_value)) {
    return invalidValue(parser, beta, "is outside the allowed range [0, 10]");
  }
  if (parser.isSet(finetune_beta) &&
      !parseBoundedNumber(parser.value(finetune_beta), 0.0, 10.0, &finetune_beta_value)) {
    return invalidValue(parser, finetune_beta, "is outside the allowed range [0, 10]");
  }
  if (!parseBoundedInteger(parser.value(max_episodes), 10, 2000, &episodes)) {
    return invalidValue(parser, max_episodes, "is not a whole number in [10, 2000]");
  }
  if (!parseBoundedInteger(parser.value(finetune_steps), 10, 100000, &steps)) {
    return invalidValue(parser, finetune_steps, "is not a whole number in [10, 100000]");
  }
  if (!parseBoundedNumber(parser.value(cql_weight), 0.0, 100.0, &weight)) {
    return invalidValue(parser, cql_weight, "is outside the allowed range [0, 100]");
  }
  if (!parseBoundedInteger(parser.value(return_steps), 1, 200, &returns)) {
    return invalidValue(parser, return_steps, "is not a whole number in [1, 200]");
  }
  rl::TrainingOptions training = options->training;
  if (auto e = learners.apply(parser, &training); !e.empty()) return e;
  options->training = training;
  options->beta = beta_value;
  if (parser.isSet(finetune_beta)) options->finetune_beta = finetune_beta_value;
  options->training.max_episodes = episodes;
  options->finetune.gradient_steps = steps;
  options->finetune.cql.weight = weight;
  options->finetune.return_steps = returns;
  options->session.assisted_start = parser.isSet(assisted_start);
  options->transitions.discard_start_up = parser.isSet(discard_start_up);
  return {};
}

}  // namespace fes::app
