#pragma once
// The method on a reduced budget, for the tests that ride its rider stages or all of it on
// a virtual rider in seconds: an untrained agent with the shipped pattern (the rider
// stages without a training) and the reduced options (40 SAC episodes of one learner,
// 10 CQL steps, 5-s evaluations).
#include "pipeline/pipeline.h"
#include "rl/sac.h"
#include "shipped_resources.h"

namespace fes::testing {

// A training result whose agent is an untrained SAC (seed 7, 2 muscles) and whose
// extracted pattern is the shipped default: runRiderStages rides that pattern's variants.
inline rl::TrainingResult untrainedAgentWithShippedPattern() {
  rl::SacConfig config;
  config.state_dim = 5;
  config.action_dim = 2;
  config.seed = 7;
  rl::TrainingResult training;
  training.agent = rl::SacAgent(config).serialize();
  training.extracted.pattern = shippedDefaultPattern();
  return training;
}

// What the tests using reducedPipelineOptions vary.
struct ReducedMethod {
  int sessions = 10;  // planned sessions (the method's ten, or fewer for speed)
  // the shipped default pattern evaluated a third time, as "EMG-based"
  bool emg_pattern = false;
};

inline pipeline::PipelineOptions reducedPipelineOptions(const ReducedMethod& reduced = {}) {
  pipeline::PipelineOptions options;
  options.seed = 1;
  // a pattern that cycles after 40 episodes of one learner (the wizard's test budget;
  // seed 1: 46 RPM, all ten sessions cycle; 10 episodes keep both channels on, 0 RPM)
  options.beta = 0.1;
  options.training.max_episodes = 40;
  options.training.learners = 1;
  options.plan.sessions = reduced.sessions;
  options.finetune.gradient_steps = 10;
  options.evaluation_s = 5.0;
  if (reduced.emg_pattern) {
    options.emg_pattern = shippedDefaultPattern();
    options.emg_pattern->name = "EMG-based";
  }
  return options;
}

}  // namespace fes::testing
