#include "rl/trainer.h"

#include <chrono>
#include <cmath>
#include <exception>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <thread>

#include "core/parallel.h"
#include "rl/colored_noise.h"
#include "rl/replay_buffer.h"
#include "rl/sac.h"

namespace fes::rl {
namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// Which pattern the rider is better served by: the one that starts from more angles,
// then the faster one (ties keep the incumbent).
bool ridesBetter(const PatternScore& candidate, const PatternScore& incumbent) {
  return candidate.rides_cycling > incumbent.rides_cycling ||
         (candidate.rides_cycling == incumbent.rides_cycling &&
          candidate.mean_rpm > incumbent.mean_rpm);
}

// The candidate's score under the selection protocol, or nothing when a short screening
// ride shows that it cannot beat the kept pattern (see TrainingOptions::screen_starts;
// only when the kept one starts from every angle). A candidate that passes is ridden
// only from the starts the screening did not ride.
std::optional<PatternScore> scoreCandidate(const CyclingModel& model, const Pattern& pattern,
                                           const PatternScore& kept,
                                           const TrainingOptions& options, int ride_threads) {
  const EvaluationProtocol& full = options.selection;
  if (options.screen_starts <= 0 || options.screen_starts >= full.start_angles ||
      full.start_angles % options.screen_starts != 0 || kept.rides_cycling < full.start_angles) {
    return evaluatePattern(model, pattern, full, ride_threads);
  }
  EvaluationProtocol screen = full;  // every (full / screen)-th start angle of the full protocol
  screen.start_angles = options.screen_starts;
  const PatternScore s = evaluatePattern(model, pattern, screen, ride_threads);
  if (s.rides_cycling < s.rides || s.mean_rpm < kept.mean_rpm - options.screen_margin_rpm) {
    return std::nullopt;
  }
  return completeEvaluation(model, pattern, full, s, ride_threads);
}

// One SAC learner from `seed`: episodes, tests, candidate selection (rides on
// `ride_threads`); progress is reported only when `report` is set.
TrainingResult trainLearner(const CyclingModel& model, const TrainingOptions& options,
                            uint64_t seed, int ride_threads, bool report) {
  const auto t_start = Clock::now();
  CyclingEnvConfig env_config;
  env_config.muscles = options.muscles;
  env_config.beta = options.beta;
  CyclingEnv env(model, env_config);
  const int ns = env.stateDim(), na = env.actionDim();

  SacConfig sac_config = options.sac;
  sac_config.state_dim = ns;
  sac_config.action_dim = na;
  sac_config.seed = seed;
  if (std::isnan(sac_config.target_entropy)) {
    sac_config.target_entropy = options.target_entropy_per_muscle * na;
  }
  if (options.normalise_cadence && sac_config.state_scale.empty()) {
    sac_config.state_scale = env.networkInputScale();
  }
  SacAgent agent(sac_config);
  ReplayBuffer buffer(static_cast<size_t>(options.max_episodes) * env_config.episode_steps * 2 + 16,
                      ns, na);
  std::mt19937_64 env_rng(seed * 0x9E3779B97F4A7C15ull + 1);
  std::mt19937_64 agent_rng(seed * 0x9E3779B97F4A7C15ull + 2);
  std::uniform_real_distribution<float> uniform01(0.0f, 1.0f);

  TrainingResult result;
  double best_test = -1e300;
  int stale_tests = 0;
  float a_right[kMaxMuscles], a_left[kMaxMuscles];
  Clock::duration sim_time{}, update_time{};

  const auto run_test = [&]() {
    double total = 0.0;
    for (int k = 0; k < options.test_starts; ++k) {
      env.reset((k + 0.5) * 2.0 * std::numbers::pi / options.test_starts);
      double ret = 0.0;
      for (bool over = false; !over;) {
        agent.act(env.rightState().values.data(), a_right, true, agent_rng);
        agent.act(env.leftState().values.data(), a_left, true, agent_rng);
        const EnvStep r = env.step(a_right, a_left);
        ret += 0.5 * (r.reward_right + r.reward_left);
        over = r.episode_over;
      }
      total += ret;
    }
    return total / options.test_starts;
  };

  for (int episode = 1; episode <= options.max_episodes; ++episode) {
    if (options.cancel && options.cancel->load()) {
      result.cancelled = true;
      break;
    }
    const auto t_episode = Clock::now();
    env.reset(randomStartAngle(env_rng));
    // per leg and muscle, one noise sequence over the episode (colored exploration)
    std::vector<std::vector<double>> noise;
    if (options.noise_exponent > 0.0 && episode > options.random_episodes) {
      for (int k = 0; k < 2 * na; ++k) {
        noise.push_back(coloredNoise(options.noise_exponent, env_config.episode_steps, agent_rng));
      }
    }
    double episode_return = 0.0;
    for (bool over = false; !over;) {
      if (episode <= options.random_episodes) {
        for (int i = 0; i < na; ++i) {
          a_right[i] = uniform01(agent_rng);
          a_left[i] = uniform01(agent_rng);
        }
      } else if (!noise.empty()) {
        const int t = env.stepsTaken();
        float eps_right[kMaxMuscles], eps_left[kMaxMuscles];
        for (int i = 0; i < na; ++i) {
          eps_right[i] = static_cast<float>(noise[i][t]);
          eps_left[i] = static_cast<float>(noise[na + i][t]);
        }
        agent.actWithNoise(env.rightState().values.data(), eps_right, a_right);
        agent.actWithNoise(env.leftState().values.data(), eps_left, a_left);
      } else {
        agent.act(env.rightState().values.data(), a_right, false, agent_rng);
        agent.act(env.leftState().values.data(), a_left, false, agent_rng);
      }
      const EnvStep r = env.step(a_right, a_left);
      // both legs' tuples; the time limit truncates the episode but is not a terminal
      // state, so done = false and the critic keeps bootstrapping
      for (const LegTransition& t : r.transitions) {
        buffer.add(t.state.values.data(), t.action.data(), t.reward, t.next_state.values.data(),
                   false);
      }
      episode_return += 0.5 * (r.reward_right + r.reward_left);
      over = r.episode_over;
    }
    const auto t_updates = Clock::now();
    sim_time += t_updates - t_episode;
    for (int u = 0; u < options.updates_per_episode; ++u) agent.update(buffer, agent_rng);
    update_time += Clock::now() - t_updates;
    result.episode_returns.push_back(episode_return);
    result.episodes = episode;

    if (episode % options.test_every == 0) {
      const auto t_test = Clock::now();
      const double test = run_test();
      sim_time += Clock::now() - t_test;
      result.test_returns.push_back(test);
      result.test_episodes.push_back(episode);
      if (test > best_test + options.plateau_tolerance * std::abs(best_test)) {
        stale_tests = 0;
      } else {
        ++stale_tests;
      }
      if (test > best_test) best_test = test;
      // within the fraction of the best, measured on |best| so that the best test is
      // always a candidate, also when returns are negative (penalty above cadence)
      if (test >= best_test - (1.0 - options.candidate_fraction) * std::abs(best_test)) {
        const auto t_select = Clock::now();
        ExtractedPattern candidate = extractPattern(model, env_config, deterministicPolicy(agent));
        PatternScore score;  // an empty or screened-out pattern rides nowhere
        if (!candidate.pattern.muscles.empty()) {
          score = scoreCandidate(model, candidate.pattern, result.selected_score, options,
                                 ride_threads)
                      .value_or(PatternScore{});
        }
        if (result.agent.empty() || ridesBetter(score, result.selected_score)) {
          result.agent = agent.serialize();
          result.extracted = std::move(candidate);
          result.selected_episode = episode;
          result.selected_score = std::move(score);
        }
        sim_time += Clock::now() - t_select;
      }
      if (stale_tests >= options.plateau_tests && episode >= options.min_episodes) break;
    }
    if (report && options.progress) {
      options.progress(episode, options.max_episodes, episode_return, best_test,
                       seconds(Clock::now() - t_start));
    }
  }
  // plateau episode: the first test that came within tolerance of the best one
  for (size_t k = 0; k < result.test_returns.size(); ++k) {
    if (result.test_returns[k] >= best_test - options.plateau_tolerance * std::abs(best_test)) {
      result.plateau_episode = result.test_episodes[k];
      break;
    }
  }
  result.simulation_s = seconds(sim_time);
  result.update_s = seconds(update_time);
  result.wall_s = seconds(Clock::now() - t_start);
  return result;
}

// Learner k's seed: the given seed for the first (one learner is the plain SAC run),
// a splitmix64 step away for the others.
uint64_t learnerSeed(uint64_t seed, int k) {
  if (k == 0) return seed;
  uint64_t z = seed + static_cast<uint64_t>(k) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace

TrainingResult trainModelBasedPattern(const CyclingModel& model, const TrainingOptions& options) {
  if (options.learners < 1) throw std::invalid_argument("TrainingOptions: learners must be >= 1");
  const auto t_start = Clock::now();
  const int n = options.learners;
  std::vector<TrainingResult> runs(static_cast<size_t>(n));
  // learners side by side, one thread each; the first on the calling thread so that
  // progress is reported there. With fewer threads than learners they take turns.
  const int concurrent = std::max(1, std::min(n, options.threads));
  const int ride_threads = std::max(1, options.threads / concurrent);
  const auto run = [&](int k) {
    runs[static_cast<size_t>(k)] =
        trainLearner(model, options, learnerSeed(options.seed, k), ride_threads, k == 0);
  };
  if (concurrent == 1 || n == 1) {
    for (int k = 0; k < n; ++k) run(k);
  } else {
    std::exception_ptr error;
    std::thread others([&] {
      try {
        runParallel(n - 1, concurrent - 1, [&](int k) { run(k + 1); });
      } catch (...) {
        error = std::current_exception();
      }
    });
    try {
      run(0);
    } catch (...) {
      others.join();
      throw;
    }
    others.join();
    if (error) std::rethrow_exception(error);
  }
  // the learner whose pattern starts from the most angles, then rides fastest; ties go
  // to the earlier learner, so the result does not depend on the thread count
  size_t best = 0;
  for (size_t k = 1; k < runs.size(); ++k) {
    if (ridesBetter(runs[k].selected_score, runs[best].selected_score)) best = k;
  }
  TrainingResult result = runs[best];
  result.kept_learner = static_cast<int>(best);
  result.simulation_s = result.update_s = 0.0;
  for (size_t k = 0; k < runs.size(); ++k) {
    const TrainingResult& r = runs[k];
    result.learners.push_back({learnerSeed(options.seed, static_cast<int>(k)), r.episodes,
                               r.selected_episode, r.selected_score, r.wall_s});
    result.simulation_s += r.simulation_s;
    result.update_s += r.update_s;
    result.cancelled = result.cancelled || r.cancelled;
  }
  result.wall_s = seconds(Clock::now() - t_start);
  return result;
}

}  // namespace fes::rl
