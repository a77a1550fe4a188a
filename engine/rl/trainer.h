#pragma once
// Learning the model-based pattern (paper, "RL problem formulation"): SAC on the
// customised model, episodes of 100 steps from a random crank angle at zero cadence,
// updates at the end of each episode, a deterministic test every 5 episodes, and a
// plateau rule to stop. The best tested policy is turned into an ON/OFF pattern
// (rules, measurements and what limits the result: rl/TRAINING.md).
// Learners take turns episode by episode on `threads` (the calling thread is one of
// them); progress is reported for the first learner, from whichever thread runs it. The
// result does not depend on the thread count. Honours cancellation.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "rl/cycling_env.h"
#include "rl/pattern_extraction.h"
#include "rl/sac.h"
#include "sim/evaluate.h"

namespace fes::rl {

enum class CadenceInput { rad_s, scaled, alternate };
// "rad-s", "scaled", "alternate" (as on the command line and in stored settings)
const char* cadenceInputName(CadenceInput input);
std::optional<CadenceInput> parseCadenceInput(std::string_view name);

// The extraction ride of the trainer's candidates (see TrainingOptions::extraction).
inline ExtractionOptions trainingExtraction() {
  ExtractionOptions e;
  e.record_s = 5.0;
  return e;
}

// The trainer's SAC: the actor and the temperature step on every second update (TD3's
// delayed policy update, Fujimoto et al. 2018), the critics on every one (see
// TrainingOptions::sac).
inline SacConfig trainingSac() {
  SacConfig c;
  c.actor_interval = 2;
  return c;
}

struct TrainingOptions {
  int muscles = 2;
  double beta = 1.0;
  uint64_t seed = 1;
  int max_episodes = 250;
  // plateau rule: stop once `plateau_tests` consecutive tests (every `test_every`
  // episodes) have not raised the best test return by more than `plateau_tolerance`
  // (relative), and at least `min_episodes` have run. The test return plateaus after
  // 50-110 episodes, but the thresholded pattern the rider gets keeps improving until
  // about 150 (20 study cases, beta 1: median cadence ratio to the direct search 0.81
  // with at least 25 episodes, 0.88 with 150, 0.88 with 300), hence the floor of 150.
  int min_episodes = 150;
  int test_every = 5;
  int plateau_tests = 4;
  double plateau_tolerance = 0.02;
  int test_starts = 4;            // deterministic test episodes from evenly spaced angles
  int random_episodes = 2;        // warm-up with uniform random actions
  int updates_per_episode = 100;  // gradient steps at the end of each episode
  // Behaviour noise: 0 draws SAC's eps independently every step (white); > 0 draws, per
  // leg and muscle, one sequence per episode with spectrum 1 / f^exponent (1: pink, 2:
  // red), so exploration shifts a stimulation window coherently for a while instead of
  // flickering it step by step (colored_noise.h; measured in rl/TRAINING.md).
  double noise_exponent = 2.0;
  // SAC's entropy target per muscle when sac.target_entropy is unset (the usual choice
  // is -1 per action dimension); with red noise, -0.5 keeps exploring longer.
  double target_entropy_per_muscle = -0.5;
  // How the networks see the cadence: in rad/s (it reaches ~10 rad/s beside inputs
  // within [-1, 1]), divided by a typical 5 rad/s (CyclingEnv::networkInputScale), or
  // alternately by learner: even learners scaled, odd ones in rad/s, two learners per
  // seed (learnerSpec). sac.state_scale, when set, overrides it for every learner.
  CadenceInput cadence_input = CadenceInput::scaled;
  // hyper-parameters; dims and seed are set from the env. The delayed actor (trainingSac)
  // saves ~22 % of the update arithmetic (default training 15.4 -> 13.6 s wall), and the
  // robustness study passes 20 and 19 of 20 cases against 19 and 19 with every update
  // (rl/TRAINING.md, "Training time").
  SacConfig sac = trainingSac();
  // Which tested policy becomes the pattern: each test whose return is within
  // `candidate_fraction` of the best so far has its thresholded pattern ridden on the
  // model (`selection` protocol); the policy whose pattern starts from the most angles,
  // then rides fastest, is kept. What the rider gets is the pattern, not the continuous
  // policy, so that is what is compared.
  // Tests before `first_candidate_episode` are never candidates: their policies are far
  // from the plateau (50-110 episodes), and in the measured cases no pattern before
  // episode 50 was kept, while their extraction and selection rides cost ~10 % of the CPU
  // (rl/TRAINING.md, "Training time"). A budget shorter than twice this starts its
  // candidates halfway through it instead (max_episodes / 2).
  double candidate_fraction = 0.9;
  int first_candidate_episode = 40;
  // The candidate's extraction ride: 5 s to settle, then 5 s recorded (ExtractionOptions'
  // 15 s recorded average the same steady cycle three times over; rl/TRAINING.md).
  ExtractionOptions extraction = trainingExtraction();
  EvaluationProtocol selection{};
  // Screening before the full selection ride: a candidate is first ridden from
  // `screen_starts` evenly spaced angles of the selection protocol; when the kept
  // pattern already starts from every angle and the candidate either fails a screening
  // start or rides more than `screen_margin_rpm` slower, it is not ridden further.
  // Every pattern that starts rides into the same steady cycle, so its mean cadence
  // hardly depends on the start (measured in rl/TRAINING.md). 0 rides every candidate fully.
  int screen_starts = 2;
  double screen_margin_rpm = 1.0;
  // Independent SAC learners (seeds derived from `seed`, cadence input by
  // `cadence_input`: learnerSpec); the one whose pattern starts from the most angles,
  // then rides fastest, is kept. SAC's outcome depends on its seed (paper: "the success
  // may depend on the initialisation or happen by chance"): the default's two scaled
  // learners (the given seed and a derived one) run side by side on the two cores and
  // pass 19 and 20 of the 20 robustness cases on seeds 1 + k and 101 + k, in about two
  // thirds of the time of the three learners before (rl/TRAINING.md, "Training time").
  int learners = 2;
  int threads = 2;  // learners side by side; a learner running alone rides on the rest
  // Starts theta and theta + 180 deg of the tests and the selection rides share one ride:
  // the pattern (and the policy, leg by leg) drives alike legs half a turn apart, so the
  // second ride is the first with the legs swapped, equal to ~1e-13 RPM (rl/TRAINING.md).
  // false rides every start (for a model whose legs differ).
  bool half_turn_symmetric = true;
  std::function<void(int episode, int max_episodes, double episode_return, double best_test_return,
                     double elapsed_s)>
      progress;
  const std::atomic<bool>* cancel = nullptr;
};

// Thread CPU seconds of a learner's phases (CLOCK_THREAD_CPUTIME_ID on the thread that ran
// them; selection rides spread over extra threads when a learner runs alone count only
// the calling thread's share).
struct TrainingPhaseCpu {
  double episodes_s = 0.0, updates_s = 0.0, tests_s = 0.0, extraction_s = 0.0, selection_s = 0.0;
  double total() const { return episodes_s + updates_s + tests_s + extraction_s + selection_s; }
  TrainingPhaseCpu& operator+=(const TrainingPhaseCpu& o) {
    episodes_s += o.episodes_s;
    updates_s += o.updates_s;
    tests_s += o.tests_s;
    extraction_s += o.extraction_s;
    selection_s += o.selection_s;
    return *this;
  }
};

struct TrainingResult {
  std::vector<double> episode_returns;  // undiscounted, mean of the two legs
  std::vector<double> test_returns;     // mean over the test episodes
  std::vector<int> test_episodes;       // episode after which each test ran
  int episodes = 0;
  int plateau_episode = 0;  // first episode whose test return came within tolerance of the best
  bool cancelled = false;
  double wall_s = 0.0, simulation_s = 0.0, update_s = 0.0;
  TrainingPhaseCpu cpu;        // summed over the learners, like simulation_s
  ExtractedPattern extracted;  // from the kept policy
  int selected_episode = 0;    // the episode after which the kept policy was tested
  // the kept pattern ridden under options.selection (with the default protocol this is
  // the full 8-start evaluation, so callers need not ride it again)
  PatternScore selected_score;
  std::string agent;  // serialised best agent
  // every learner, in order; the fields above are the kept one's, except wall_s (the
  // whole call) and simulation_s / update_s (summed over the learners)
  struct Learner {
    uint64_t seed = 0;
    bool cadence_scaled = false;  // the networks saw the cadence / 5 rad/s
    int episodes = 0, selected_episode = 0;
    PatternScore selected_score;
    double wall_s = 0.0;
    TrainingPhaseCpu cpu;
  };
  std::vector<Learner> learners;
  int kept_learner = 0;
};

// Learner k of `options`: its seed (the given seed for k = 0; then splitmix64 steps) and
// whether its networks see the cadence scaled. With CadenceInput::alternate, learners
// 2j and 2j + 1 share seed index j, the first of the two scaled.
struct LearnerSpec {
  uint64_t seed = 0;
  bool cadence_scaled = false;
};
LearnerSpec learnerSpec(const TrainingOptions& options, int k);

// Throws std::invalid_argument when options.learners < 1.
TrainingResult trainModelBasedPattern(const CyclingModel& model, const TrainingOptions& options);

}  // namespace fes::rl
