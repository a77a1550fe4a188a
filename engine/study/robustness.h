#pragma once
// The paper's model-based experiment, as one command: for every configuration and
// muscle setting, learn a pattern with SAC (fixed seed per case), find the direct-
// search baseline on the same model, and judge the learned pattern by the criteria of
// issue "Step 2": it sustains cycling from a standstill from 8 evenly spaced start
// angles (>= 5 revolutions in 10 s) and reaches >= 90 % of the baseline's cadence.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "pattern/pattern.h"
#include "rl/trainer.h"
#include "setup/setup.h"
#include "sim/evaluate.h"

namespace fes::study {

struct RobustnessCase {
  std::string setup_name;
  int muscles = 2;
  uint64_t seed = 1;
  Pattern learned, baseline;
  PatternScore learned_score, baseline_score;
  int episodes = 0, plateau_episode = 0;
  double train_wall_s = 0.0, search_wall_s = 0.0;
  [[nodiscard]] double ratio() const {
    return baseline_score.mean_rpm > 0 ? learned_score.mean_rpm / baseline_score.mean_rpm : 0.0;
  }
  [[nodiscard]] bool passes() const {
    return learned_score.rides_cycling == learned_score.rides && ratio() >= 0.9;
  }
};

struct RobustnessOptions {
  std::vector<int> muscle_settings{2, 3};
  uint64_t seed = 1;                         // case k uses seed + k
  double beta = rl::TrainingOptions{}.beta;  // the reward's action penalty weight
  int max_episodes = rl::TrainingOptions{}.max_episodes;
  int search_evaluations = 300;
  int learners = rl::TrainingOptions{}.learners;  // rl::TrainingOptions
  rl::CadenceInput cadence_input = rl::TrainingOptions{}.cadence_input;
  std::function<void(const RobustnessCase&, int done, int total)> progress;
  const std::atomic<bool>* cancel = nullptr;
};

std::vector<RobustnessCase> runRobustnessStudy(const std::vector<Setup>& setups,
                                               const RobustnessOptions& options);

}  // namespace fes::study
