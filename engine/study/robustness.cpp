#include "study/robustness.h"

#include <chrono>

#include "model/cycling_model.h"
#include "rl/trainer.h"
#include "search/direct_search.h"

namespace fes::study {

std::vector<RobustnessCase> runRobustnessStudy(const std::vector<Setup>& setups,
                                               const RobustnessOptions& options) {
  std::vector<RobustnessCase> cases;
  const int total = static_cast<int>(setups.size() * options.muscle_settings.size());
  uint64_t seed = options.seed;
  for (const Setup& setup : setups) {
    const auto model = CyclingModel::build(setup, ModelOptions{}, setup.name);
    if (!model) continue;  // callers validate setups first; a bad one is skipped
    for (const int muscles : options.muscle_settings) {
      if (options.cancel && options.cancel->load()) return cases;
      RobustnessCase c;
      c.setup_name = setup.name;
      c.muscles = muscles;
      c.seed = seed++;
      rl::TrainingOptions train;
      train.muscles = muscles;
      train.seed = c.seed;
      train.beta = options.beta;
      train.max_episodes = options.max_episodes;
      train.learners = options.learners;
      train.cadence_input = options.cadence_input;
      train.cancel = options.cancel;
      const rl::TrainingResult trained = rl::trainModelBasedPattern(model.value(), train);
      c.learned = trained.extracted.pattern;
      c.episodes = trained.episodes;
      c.plateau_episode = trained.plateau_episode;
      c.train_wall_s = trained.wall_s;
      c.learned_score = trained.selected_score;  // ridden under the full protocol already
      DirectSearchOptions search;
      search.muscles = muscles;
      search.seed = c.seed;
      search.max_evaluations = options.search_evaluations;
      search.cancel = options.cancel;
      const DirectSearchResult found = directSearchPattern(model.value(), search);
      c.baseline = found.pattern;
      c.baseline_score = found.score;
      c.search_wall_s = found.wall_s;
      cases.push_back(c);
      if (options.progress) options.progress(cases.back(), static_cast<int>(cases.size()), total);
    }
  }
  return cases;
}

}  // namespace fes::study
