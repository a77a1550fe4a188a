#include "pipeline/run_settings.h"

#include <nlohmann/json.hpp>

namespace fes::pipeline {

using Json = nlohmann::ordered_json;

std::string runSettingsJson(const PipelineOptions& o) {
  const Json j = {{"muscles", o.muscles},
                  {"beta", o.beta},
                  {"finetune_beta", sessionRewardBeta(o)},
                  {"seed", o.seed},
                  {"sessions", o.plan.sessions},
                  {"session_s", o.plan.seconds},
                  {"rest_between_sessions_s", o.plan.rest_s},
                  {"assisted_start", o.session.assisted_start},
                  {"discard_start_up", o.transitions.discard_start_up},
                  {"evaluation_s", o.evaluation_s},
                  {"evaluation_rest_s", o.evaluation_rest_s},
                  {"finetune_steps", o.finetune.gradient_steps},
                  {"cql_weight", o.finetune.cql.weight},
                  {"return_steps", o.finetune.return_steps}};
  return j.dump();
}

std::string sacSettingsJson(const PipelineOptions& o) {
  const rl::TrainingOptions& t = o.training;
  const Json j = {{"muscles", o.muscles},
                  {"beta", o.beta},
                  {"seed", o.seed},
                  {"min_episodes", t.min_episodes},
                  {"max_episodes", t.max_episodes},
                  {"updates_per_episode", t.updates_per_episode},
                  {"learners", t.learners},
                  {"cadence_input", rl::cadenceInputName(t.cadence_input)},
                  {"gamma", t.sac.gamma},
                  {"tau", t.sac.tau},
                  {"batch_size", t.sac.batch_size},
                  {"actor_lr", t.sac.actor_lr},
                  {"critic_lr", t.sac.critic_lr},
                  {"actor_interval", t.sac.actor_interval}};
  return j.dump();
}

std::string cqlSettingsJson(const PipelineOptions& o) {
  const Json j = {{"muscles", o.muscles},
                  {"finetune_beta", sessionRewardBeta(o)},
                  {"seed", o.seed},
                  {"gradient_steps", o.finetune.gradient_steps},
                  {"cql_weight", o.finetune.cql.weight},
                  {"return_steps", o.finetune.return_steps},
                  {"discard_assisted", o.transitions.discard_assisted},
                  {"discard_start_up", o.transitions.discard_start_up}};
  return j.dump();
}

}  // namespace fes::pipeline
