// Learning the model-based pattern: determinism, learners, budgets and selection. The
// reduced robustness study is a study of its own: test_study_robustness.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "rl/trainer.h"
#include "search/direct_search.h"

namespace {

const fes::CyclingModel& model() {
  static const fes::CyclingModel m = fes::CyclingModel::build(fes::Setup{}).value();
  return m;
}

// Options for a run of exactly `episodes` episodes (the plateau rule cannot end it early).
fes::rl::TrainingOptions exactly(int episodes) {
  fes::rl::TrainingOptions o;
  o.max_episodes = episodes;
  o.min_episodes = episodes;
  return o;
}

// (one learner here; that several learners on any number of threads give the same
// result is the next test)
TEST(Trainer, SameSeedGivesAByteIdenticalPattern) {
  fes::rl::TrainingOptions o;
  o.seed = 7;
  o.max_episodes = 30;
  o.learners = 1;
  const auto a = fes::rl::trainModelBasedPattern(model(), o);
  const auto b = fes::rl::trainModelBasedPattern(model(), o);
  EXPECT_EQ(fes::toJson(a.extracted.pattern), fes::toJson(b.extracted.pattern));
  EXPECT_EQ(a.episode_returns, b.episode_returns);
  EXPECT_EQ(a.test_returns, b.test_returns);
  EXPECT_EQ(a.agent, b.agent);
  o.seed = 8;
  const auto c = fes::rl::trainModelBasedPattern(model(), o);
  EXPECT_NE(a.episode_returns, c.episode_returns);
}

// Three learners taking turns on two threads or on one give the same result (also when
// one is left alone and rides on both); the kept one is the best by (starts, cadence),
// and the first learner uses the given seed.
TEST(Trainer, LearnersAreKeptByTheirPatternAndIndependentOfThreads) {
  fes::rl::TrainingOptions o = exactly(25);
  o.seed = 5;
  o.learners = 3;
  o.cadence_input = fes::rl::CadenceInput::alternate;
  o.threads = 2;
  const auto parallel = fes::rl::trainModelBasedPattern(model(), o);
  o.threads = 1;
  const auto serial = fes::rl::trainModelBasedPattern(model(), o);
  EXPECT_EQ(fes::toJson(parallel.extracted.pattern), fes::toJson(serial.extracted.pattern));
  EXPECT_EQ(parallel.agent, serial.agent);
  EXPECT_EQ(parallel.kept_learner, serial.kept_learner);
  ASSERT_EQ(parallel.learners.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(parallel.learners[k].selected_score.mean_rpm,
              serial.learners[k].selected_score.mean_rpm)
        << k;
    EXPECT_EQ(parallel.learners[k].episodes, 25) << k;
  }
  // alternating the cadence input: scaled and rad/s on the given seed, then scaled on a
  // derived one
  EXPECT_EQ(parallel.learners[0].seed, 5u);
  EXPECT_EQ(parallel.learners[1].seed, 5u);
  EXPECT_NE(parallel.learners[2].seed, 5u);
  EXPECT_TRUE(parallel.learners[0].cadence_scaled);
  EXPECT_FALSE(parallel.learners[1].cadence_scaled);
  EXPECT_TRUE(parallel.learners[2].cadence_scaled);
  const auto& kept = parallel.learners[static_cast<size_t>(parallel.kept_learner)];
  for (const auto& l : parallel.learners) {
    EXPECT_TRUE(kept.selected_score.rides_cycling > l.selected_score.rides_cycling ||
                (kept.selected_score.rides_cycling == l.selected_score.rides_cycling &&
                 kept.selected_score.mean_rpm >= l.selected_score.mean_rpm));
  }
  EXPECT_DOUBLE_EQ(parallel.selected_score.mean_rpm, kept.selected_score.mean_rpm);
  // one learner is the plain run of the first learner's seed
  o.learners = 1;
  const auto single = fes::rl::trainModelBasedPattern(model(), o);
  EXPECT_DOUBLE_EQ(single.selected_score.mean_rpm, parallel.learners[0].selected_score.mean_rpm);
  o.learners = 0;
  EXPECT_THROW(fes::rl::trainModelBasedPattern(model(), o), std::invalid_argument);
}

// The cadence input: rad/s leaves the inputs in their own units, scaled gives the agent
// the env's input scale (cadence / 5 rad/s); alternate pairs learners on one seed.
TEST(Trainer, CadenceInputScalesOnlyTheCadenceInput) {
  fes::rl::TrainingOptions o = exactly(5);
  o.learners = 1;
  o.cadence_input = fes::rl::CadenceInput::rad_s;
  const auto plain = fes::rl::trainModelBasedPattern(model(), o);
  o.cadence_input = fes::rl::CadenceInput::scaled;
  const auto scaled = fes::rl::trainModelBasedPattern(model(), o);
  const auto plain_agent = fes::rl::SacAgent::deserialize(plain.agent);
  const auto scaled_agent = fes::rl::SacAgent::deserialize(scaled.agent);
  ASSERT_TRUE(plain_agent && scaled_agent);
  EXPECT_TRUE(plain_agent->config().state_scale.empty());
  EXPECT_EQ(scaled_agent->config().state_scale, (std::vector<double>{1.0, 1.0, 0.2, 1.0, 1.0}));
  EXPECT_NE(plain.episode_returns, scaled.episode_returns);

  o.seed = 9;
  for (const auto mode : {fes::rl::CadenceInput::rad_s, fes::rl::CadenceInput::scaled}) {
    o.cadence_input = mode;
    EXPECT_EQ(fes::rl::learnerSpec(o, 0).seed, 9u);
    EXPECT_NE(fes::rl::learnerSpec(o, 1).seed, 9u);
    EXPECT_EQ(fes::rl::learnerSpec(o, 1).cadence_scaled, mode == fes::rl::CadenceInput::scaled);
  }
  o.cadence_input = fes::rl::CadenceInput::alternate;
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(fes::rl::learnerSpec(o, k).cadence_scaled, k % 2 == 0) << k;
    o.cadence_input = fes::rl::CadenceInput::rad_s;
    const uint64_t paired = fes::rl::learnerSpec(o, k / 2).seed;
    o.cadence_input = fes::rl::CadenceInput::alternate;
    EXPECT_EQ(fes::rl::learnerSpec(o, k).seed, paired) << k;
  }
}

// The default's two learners are both scaled: the given seed, then a derived one (the
// same learners as 0 and 2 of the alternating three, so their results carry over).
TEST(Trainer, DefaultLearnersAreTwoScaledSeeds) {
  fes::rl::TrainingOptions o;
  o.seed = 5;
  ASSERT_EQ(o.learners, 2);
  fes::rl::TrainingOptions alternate = o;
  alternate.cadence_input = fes::rl::CadenceInput::alternate;
  for (int k = 0; k < 2; ++k) {
    EXPECT_TRUE(fes::rl::learnerSpec(o, k).cadence_scaled) << k;
    EXPECT_EQ(fes::rl::learnerSpec(o, k).seed, fes::rl::learnerSpec(alternate, 2 * k).seed) << k;
  }
  EXPECT_EQ(fes::rl::learnerSpec(o, 0).seed, 5u);
}

// Starts half a turn apart share one ride (tests and selection). Against riding every
// start, the test returns and the kept pattern's score agree to 1e-9 (only Bullet's
// summation order differs between the legs), and the kept pattern is the same.
TEST(Trainer, HalfTurnPairsRideOnceAndAgreeWithEveryStart) {
  // 40 episodes: the first budget of seed 3 whose kept policy stimulates (20 keep none)
  fes::rl::TrainingOptions o = exactly(40);
  o.learners = 1;
  o.seed = 3;
  const auto paired = fes::rl::trainModelBasedPattern(model(), o);
  o.half_turn_symmetric = false;
  const auto every = fes::rl::trainModelBasedPattern(model(), o);
  ASSERT_EQ(paired.test_returns.size(), 8u);
  ASSERT_EQ(every.test_returns.size(), 8u);
  for (size_t k = 0; k < 8; ++k) {
    EXPECT_NEAR(paired.test_returns[k], every.test_returns[k],
                1e-9 * std::abs(every.test_returns[k]))
        << k;
  }
  EXPECT_EQ(fes::toJson(paired.extracted.pattern), fes::toJson(every.extracted.pattern));
  EXPECT_EQ(paired.selected_episode, every.selected_episode);
  ASSERT_FALSE(paired.extracted.pattern.muscles.empty());
  ASSERT_EQ(paired.selected_score.per_start.size(), 8u);
  EXPECT_EQ(paired.selected_score.rides_cycling, every.selected_score.rides_cycling);
  EXPECT_NEAR(paired.selected_score.mean_rpm, every.selected_score.mean_rpm, 1e-9);
  for (size_t k = 0; k < 8; ++k) {
    EXPECT_NEAR(paired.selected_score.per_start[k].mean_rpm,
                every.selected_score.per_start[k].mean_rpm, 1e-9)
        << k;
  }
  // ridden once: start k + 4 is a copy of start k
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(paired.selected_score.per_start[k + 4].mean_rpm,
              paired.selected_score.per_start[k].mean_rpm)
        << k;
  }
}

TEST(Trainer, RecordsEpisodesTestsAndStopsOnItsBudgetOrPlateau) {
  fes::rl::TrainingOptions o = exactly(20);
  int calls = 0;
  o.progress = [&](int, int, double, double, double) { ++calls; };
  const auto r = fes::rl::trainModelBasedPattern(model(), o);
  EXPECT_EQ(r.episodes, 20);
  EXPECT_EQ(calls, 20);
  EXPECT_EQ(r.episode_returns.size(), 20u);
  ASSERT_EQ(r.test_returns.size(), 4u);  // a test every 5 episodes
  EXPECT_EQ(r.test_episodes, (std::vector<int>{5, 10, 15, 20}));
  EXPECT_GT(r.update_s, 0.0);
  EXPECT_GT(r.simulation_s, 0.0);
  // thread CPU per phase: each phase ran, the updates cost the most (rl/TRAINING.md)
  for (const double phase :
       {r.cpu.episodes_s, r.cpu.updates_s, r.cpu.tests_s, r.cpu.extraction_s, r.cpu.selection_s}) {
    EXPECT_GT(phase, 0.0);
  }
  EXPECT_GT(r.cpu.updates_s, r.cpu.episodes_s);
  ASSERT_EQ(r.learners.size(), 2u);
  EXPECT_NEAR(r.learners[0].cpu.total() + r.learners[1].cpu.total(), r.cpu.total(), 1e-9);
  for (double v : r.episode_returns) EXPECT_TRUE(std::isfinite(v));
}

// The trainer's test, redone here: the deterministic policy's mean return over
// `test_starts` evenly spaced starts (TrainingOptions), both legs averaged.
double testReturn(const fes::rl::SacAgent& agent, const fes::rl::TrainingOptions& o) {
  fes::rl::CyclingEnvConfig c;
  c.muscles = o.muscles;
  c.beta = o.beta;
  fes::rl::CyclingEnv env(model(), c);
  std::mt19937_64 unused(0);
  float right[fes::rl::kMaxMuscles], left[fes::rl::kMaxMuscles];
  double total = 0.0;
  for (int k = 0; k < o.test_starts; ++k) {
    env.reset((k + 0.5) * 2.0 * std::numbers::pi / o.test_starts);
    for (bool over = false; !over;) {
      agent.act(env.rightState().values.data(), right, true, unused);
      agent.act(env.leftState().values.data(), left, true, unused);
      const auto step = env.step(right, left);
      total += 0.5 * (step.reward_right + step.reward_left);
      over = step.episode_over;
    }
  }
  return total / o.test_starts;
}

// With a penalty far above the cadence every return is negative; the best tested policy
// must still be a candidate (a relative "within 90 % of the best" once excluded it, and
// then no policy was kept). Expected, from the recorded test returns by the documented
// rule: the candidates are the tests within (1 - candidate_fraction) |best so far| of the
// best so far; the kept policy is one of them, and it is the policy that was tested then:
// ridden through the test again here, it scores that test's return.
TEST(Trainer, KeepsTheBestTestedPolicyWhenReturnsAreNegative) {
  fes::rl::TrainingOptions o = exactly(15);
  o.beta = 10.0;
  o.learners = 1;
  o.first_candidate_episode = 0;  // every test may be a candidate
  const auto r = fes::rl::trainModelBasedPattern(model(), o);
  ASSERT_EQ(r.test_returns.size(), 3u);
  std::vector<int> candidates;
  double best = -1e300;
  for (size_t k = 0; k < r.test_returns.size(); ++k) {
    const double t = r.test_returns[k];
    EXPECT_LT(t, 0.0) << "test " << k;
    best = std::max(best, t);
    if (t >= best - (1.0 - o.candidate_fraction) * std::abs(best)) {
      candidates.push_back(r.test_episodes[k]);
    }
    std::printf("test after episode %d: return %.2f%s\n", r.test_episodes[k], t,
                candidates.back() == r.test_episodes[k] ? " (candidate)" : "");
  }
  std::printf("kept: the policy tested after episode %d\n", r.selected_episode);
  ASSERT_FALSE(r.agent.empty());
  EXPECT_NE(std::find(candidates.begin(), candidates.end(), r.selected_episode), candidates.end())
      << "kept episode " << r.selected_episode;
  const auto kept = fes::rl::SacAgent::deserialize(r.agent);
  ASSERT_TRUE(kept) << kept.error();
  const auto at = std::find(r.test_episodes.begin(), r.test_episodes.end(), r.selected_episode);
  ASSERT_NE(at, r.test_episodes.end());
  const double recorded = r.test_returns[static_cast<size_t>(at - r.test_episodes.begin())];
  EXPECT_NEAR(testReturn(kept.value(), o), recorded, 1e-6 * std::abs(recorded));
}

// Tests before the first candidate episode are not candidates: first_candidate_episode,
// or halfway through a shorter budget (so a short run still chooses among its tests).
// 20 episodes, tests after 5, 10, 15, 20: with the default (40, beyond the budget)
// candidates start at episode 10, half the budget; with first_candidate_episode 5 every
// test within the fraction of the best so far may be kept.
TEST(Trainer, CandidatesStartAtTheirEpisodeOrHalfwayThroughAShortBudget) {
  fes::rl::TrainingOptions o = exactly(20);
  o.learners = 1;
  o.seed = 3;
  o.updates_per_episode = 10;  // the rule, not the learning, is under test
  const auto candidatesFrom = [](const fes::rl::TrainingResult& r, int first, double fraction) {
    std::vector<int> candidates;
    double best = -1e300;
    for (size_t k = 0; k < r.test_returns.size(); ++k) {
      const double t = r.test_returns[k];
      best = std::max(best, t);
      if (r.test_episodes[k] >= first && t >= best - (1.0 - fraction) * std::abs(best)) {
        candidates.push_back(r.test_episodes[k]);
      }
    }
    return candidates;
  };
  ASSERT_EQ(o.first_candidate_episode, 40);
  const auto halfway = fes::rl::trainModelBasedPattern(model(), o);
  ASSERT_EQ(halfway.test_returns.size(), 4u);
  const auto from10 = candidatesFrom(halfway, 10, o.candidate_fraction);
  ASSERT_FALSE(from10.empty());
  EXPECT_NE(std::find(from10.begin(), from10.end(), halfway.selected_episode), from10.end())
      << "kept episode " << halfway.selected_episode;
  EXPECT_GE(halfway.selected_episode, 10);
  o.first_candidate_episode = 5;
  const auto late = fes::rl::trainModelBasedPattern(model(), o);
  // the same learner up to its selection: identical tests
  EXPECT_EQ(late.test_returns, halfway.test_returns);
  const auto from5 = candidatesFrom(late, 5, o.candidate_fraction);
  EXPECT_NE(std::find(from5.begin(), from5.end(), late.selected_episode), from5.end())
      << "kept episode " << late.selected_episode;
}

TEST(Trainer, CancellationStopsPromptly) {
  std::atomic<bool> cancel{false};
  fes::rl::TrainingOptions o;
  o.cancel = &cancel;
  o.progress = [&](int episode, int, double, double, double) {
    if (episode == 3) cancel = true;
  };
  const auto r = fes::rl::trainModelBasedPattern(model(), o);
  EXPECT_TRUE(r.cancelled);
  EXPECT_EQ(r.episodes, 3);
}

// Screening (TrainingOptions::screen_starts) rides a candidate from 2 of the 8 angles
// first and drops it if it is more than screen_margin_rpm slower than the kept pattern.
// That is exact when a pattern's mean cadence hardly depends on its start: every start
// rides into the same steady cycle. Checked on learned and direct-search patterns.
TEST(Trainer, ScreeningRidesPredictTheFullSelectionRide) {
  using fes::MuscleGroup;
  const fes::rl::TrainingOptions o;
  ASSERT_EQ(o.screen_starts, 2);
  const std::vector<std::vector<fes::StimulationWindow>> windows = {
      {{MuscleGroup::quadriceps, 277, 90, 1}, {MuscleGroup::hamstrings, 77, 189, 1}},
      {{MuscleGroup::quadriceps, 243, 79, 1}, {MuscleGroup::hamstrings, 49, 204, 1}},
      {{MuscleGroup::quadriceps, 263, 87, 1},
       {MuscleGroup::hamstrings, 84, 196, 1},
       {MuscleGroup::gluteus_maximus, 318, 84, 1}},
      {{MuscleGroup::quadriceps, 236, 70, 1},
       {MuscleGroup::hamstrings, 34, 212, 1},
       {MuscleGroup::gluteus_maximus, 279, 89, 1}}};
  for (const auto& w : windows) {
    fes::Pattern pattern;
    pattern.muscles = w;
    const fes::PatternScore full = fes::evaluatePattern(model(), pattern, o.selection, 2);
    fes::EvaluationProtocol screen = o.selection;
    screen.start_angles = o.screen_starts;
    const fes::PatternScore screened = fes::evaluatePattern(model(), pattern, screen, 2);
    ASSERT_EQ(full.rides_cycling, 8) << w.size();
    // the screening starts are the full protocol's 0 and 180 deg rides
    EXPECT_EQ(screened.per_start[1].mean_rpm, full.per_start[4].mean_rpm);
    EXPECT_LT(std::abs(screened.mean_rpm - full.mean_rpm), o.screen_margin_rpm)
        << w.size() << " muscles: " << screened.mean_rpm << " vs " << full.mean_rpm;
    // a candidate that passes is ridden only from the other 6 starts, to the same score
    const fes::PatternScore completed =
        fes::completeEvaluation(model(), pattern, o.selection, screened, 1);
    EXPECT_EQ(completed.mean_rpm, full.mean_rpm);
    EXPECT_EQ(completed.rides_cycling, full.rides_cycling);
    ASSERT_EQ(completed.per_start.size(), full.per_start.size());
    for (size_t k = 0; k < full.per_start.size(); ++k) {
      EXPECT_EQ(completed.per_start[k].mean_rpm, full.per_start[k].mean_rpm) << k;
      EXPECT_EQ(completed.per_start[k].revolutions, full.per_start[k].revolutions) << k;
    }
  }
  fes::EvaluationProtocol three = o.selection;
  three.start_angles = 3;  // 3 starts are not every k-th of 8
  fes::Pattern pattern;
  pattern.muscles = windows[0];
  const fes::PatternScore partial = fes::evaluatePattern(model(), pattern, three, 2);
  EXPECT_THROW(fes::completeEvaluation(model(), pattern, o.selection, partial),
               std::invalid_argument);
}

}  // namespace
