#include "rl/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <exception>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/parallel.h"
#include "rl/colored_noise.h"
#include "rl/replay_buffer.h"
#include "rl/sac.h"
#include "sim/simulate.h"

namespace fes::rl {
namespace {

// Never later than halfway through the budget, so that a short run (e.g. 10 episodes for
// a quick look) still chooses among its tests instead of keeping only its last one.
int firstCandidateEpisode(const TrainingOptions& o) {
  return std::min(o.first_candidate_episode, o.max_episodes / 2);
}

using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// CPU seconds of the calling thread so far
double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Which pattern the rider is better served by: the one that starts from more angles,
// then the faster one (ties keep the incumbent).
bool ridesBetter(const PatternScore& candidate, const PatternScore& incumbent) {
  return candidate.rides_cycling > incumbent.rides_cycling ||
         (candidate.rides_cycling == incumbent.rides_cycling &&
          candidate.mean_rpm > incumbent.mean_rpm);
}

// Whether starts theta and theta + 180 deg may share one ride: the pattern drives both
// legs half a turn apart on alike legs, so the second ride is the first with the legs
// swapped (the same cadence to ~1e-13 RPM: only Bullet's summation order differs).
bool halfTurnPairs(const TrainingOptions& options, int starts) {
  return options.half_turn_symmetric && starts % 2 == 0;
}

// Rides `starts` of `protocol` into score.per_start (sized to the protocol), each start k
// as evaluatePattern rides it; with half-turn pairs, only the first of each pair is ridden
// and copied to its partner. Then the score's mean and count, in start order.
void rideStarts(const CyclingModel& model, const Pattern& pattern,
                const EvaluationProtocol& protocol, const TrainingOptions& options,
                const std::vector<int>& starts, int threads, PatternScore& score) {
  const int n = protocol.start_angles;
  const bool paired = halfTurnPairs(options, n);
  std::vector<int> ridden;
  for (const int k : starts) {
    if (!paired || k < n / 2) ridden.push_back(k);
  }
  runParallel(static_cast<int>(ridden.size()), threads, [&](int i) {
    const int k = ridden[static_cast<size_t>(i)];
    SimulationOptions o;
    o.seconds = protocol.seconds;
    o.start_crank_deg = 360.0 * k / n;
    score.per_start[static_cast<size_t>(k)] = simulatePattern(model, pattern, o);
  });
  if (paired) {
    for (const int k : starts) {
      if (k >= n / 2) score.per_start[static_cast<size_t>(k)] = score.per_start[k - n / 2];
    }
  }
  double sum = 0.0;
  score.rides_cycling = 0;
  for (const int k : starts) {
    const SimulationSummary& r = score.per_start[static_cast<size_t>(k)];
    sum += r.mean_rpm;
    if (r.revolutions >= protocol.min_revolutions) ++score.rides_cycling;
  }
  score.rides = static_cast<int>(starts.size());
  score.mean_rpm = starts.empty() ? 0.0 : sum / static_cast<double>(starts.size());
}

// The candidate's score under the selection protocol, or nothing when a short screening
// ride shows that it cannot beat the kept pattern (see TrainingOptions::screen_starts;
// only when the kept one starts from every angle). A candidate that passes is ridden
// only from the starts the screening did not ride.
std::optional<PatternScore> scoreCandidate(const CyclingModel& model, const Pattern& pattern,
                                           const PatternScore& kept, const TrainingOptions& options,
                                           int ride_threads) {
  const EvaluationProtocol& full = options.selection;
  const int n = full.start_angles;
  PatternScore score;
  score.per_start.resize(static_cast<size_t>(std::max(0, n)));
  std::vector<int> screen, rest;
  const bool screened = options.screen_starts > 0 && options.screen_starts < n &&
                        n % options.screen_starts == 0 && kept.rides_cycling >= n;
  for (int k = 0; k < n; ++k) {
    (screened && k % (n / options.screen_starts) == 0 ? screen : rest).push_back(k);
  }
  if (screened) {
    rideStarts(model, pattern, full, options, screen, ride_threads, score);
    if (score.rides_cycling < score.rides ||
        score.mean_rpm < kept.mean_rpm - options.screen_margin_rpm) {
      return std::nullopt;
    }
    // the screening rides stay in per_start; the rest are added beside them
    rideStarts(model, pattern, full, options, rest, ride_threads, score);
  }
  std::vector<int> all(static_cast<size_t>(std::max(0, n)));
  for (int k = 0; k < n; ++k) all[static_cast<size_t>(k)] = k;
  if (!screened) {
    rideStarts(model, pattern, full, options, all, ride_threads, score);
    return score;
  }
  // summary over all starts, in start order (the rides are in place)
  double sum = 0.0;
  score.rides_cycling = 0;
  for (const SimulationSummary& r : score.per_start) {
    sum += r.mean_rpm;
    if (r.revolutions >= full.min_revolutions) ++score.rides_cycling;
  }
  score.rides = n;
  score.mean_rpm = n > 0 ? sum / n : 0.0;
  return score;
}

// One SAC learner, run an episode at a time (so that several can take turns on fewer
// threads): episodes, tests, candidate selection (rides on the threads the episode is
// given; the score does not depend on them); progress is reported only when `report` is set.
class LearnerRun {
 public:
  LearnerRun(const CyclingModel& model, const TrainingOptions& options, const LearnerSpec& spec,
             bool report)
      : model_(model),
        options_(options),
        env_config_(envConfig(options)),
        env_(model, env_config_),
        agent_(sacConfig(options, spec, env_)),
        buffer_(static_cast<size_t>(options.max_episodes) * env_config_.episode_steps * 2 + 16,
                env_.stateDim(), env_.actionDim()),
        env_rng_(spec.seed * 0x9E3779B97F4A7C15ull + 1),
        agent_rng_(spec.seed * 0x9E3779B97F4A7C15ull + 2),
        report_(report),
        t_start_(Clock::now()) {}

  bool done() const { return done_; }
  int episodesRun() const { return result_.episodes; }

  // One episode, its updates, and every 5th a test (and, when it is good enough, the
  // selection ride of its pattern). Sets done() at the budget, a plateau or cancellation.
  void runEpisode(int ride_threads) {
    ride_threads_ = ride_threads;
    const int episode = result_.episodes + 1;
    if (episode > options_.max_episodes) {
      markDone();
      return;
    }
    if (options_.cancel && options_.cancel->load()) {
      result_.cancelled = true;
      markDone();
      return;
    }
    const int na = env_.actionDim();
    const auto t_episode = Clock::now();
    double cpu = threadCpuSeconds();
    const auto lap = [&cpu](double& phase) {
      const double now = threadCpuSeconds();
      phase += now - cpu;
      cpu = now;
    };
    env_.reset(randomStartAngle(env_rng_));
    // per leg and muscle, one noise sequence over the episode (colored exploration)
    std::vector<std::vector<double>> noise;
    if (options_.noise_exponent > 0.0 && episode > options_.random_episodes) {
      for (int k = 0; k < 2 * na; ++k) {
        noise.push_back(
            coloredNoise(options_.noise_exponent, env_config_.episode_steps, agent_rng_));
      }
    }
    float a_right[kMaxMuscles], a_left[kMaxMuscles];
    double episode_return = 0.0;
    for (bool over = false; !over;) {
      if (episode <= options_.random_episodes) {
        for (int i = 0; i < na; ++i) {
          a_right[i] = uniform01_(agent_rng_);
          a_left[i] = uniform01_(agent_rng_);
        }
      } else if (!noise.empty()) {
        const int t = env_.stepsTaken();
        float eps_right[kMaxMuscles], eps_left[kMaxMuscles];
        for (int i = 0; i < na; ++i) {
          eps_right[i] = static_cast<float>(noise[i][t]);
          eps_left[i] = static_cast<float>(noise[na + i][t]);
        }
        agent_.actWithNoise(env_.rightState().values.data(), eps_right, a_right);
        agent_.actWithNoise(env_.leftState().values.data(), eps_left, a_left);
      } else {
        agent_.act(env_.rightState().values.data(), a_right, false, agent_rng_);
        agent_.act(env_.leftState().values.data(), a_left, false, agent_rng_);
      }
      const EnvStep r = env_.step(a_right, a_left);
      // both legs' tuples; the time limit truncates the episode but is not a terminal
      // state, so done = false and the critic keeps bootstrapping
      for (const LegTransition& t : r.transitions) {
        buffer_.add(t.state.values.data(), t.action.data(), t.reward, t.next_state.values.data(),
                    false);
      }
      episode_return += 0.5 * (r.reward_right + r.reward_left);
      over = r.episode_over;
    }
    const auto t_updates = Clock::now();
    sim_time_ += t_updates - t_episode;
    lap(result_.cpu.episodes_s);
    for (int u = 0; u < options_.updates_per_episode; ++u) agent_.update(buffer_, agent_rng_);
    update_time_ += Clock::now() - t_updates;
    lap(result_.cpu.updates_s);
    result_.episode_returns.push_back(episode_return);
    result_.episodes = episode;

    if (episode % options_.test_every == 0) {
      const auto t_test = Clock::now();
      const double test = runTest();
      sim_time_ += Clock::now() - t_test;
      lap(result_.cpu.tests_s);
      result_.test_returns.push_back(test);
      result_.test_episodes.push_back(episode);
      if (test > best_test_ + options_.plateau_tolerance * std::abs(best_test_)) {
        stale_tests_ = 0;
      } else {
        ++stale_tests_;
      }
      if (test > best_test_) best_test_ = test;
      // Candidates: from the first candidate episode on, the tests within the fraction of the
      // best, measured on |best| so that the best test is always one, also when returns
      // are negative (penalty above cadence). A run that would end with none (its budget
      // or plateau before a candidate) takes its last test, so some policy is kept.
      const bool stopping =
          stale_tests_ >= options_.plateau_tests && episode >= options_.min_episodes;
      const bool last = stopping || episode + options_.test_every > options_.max_episodes;
      const bool within =
          test >= best_test_ - (1.0 - options_.candidate_fraction) * std::abs(best_test_);
      if ((episode >= firstCandidateEpisode(options_) && within) ||
          (last && result_.agent.empty())) {
        const auto t_select = Clock::now();
        selectCandidate(episode);
        sim_time_ += Clock::now() - t_select;
        cpu = threadCpuSeconds();  // selectCandidate booked its own phases
      }
      if (stopping) markDone();
    }
    if (report_ && options_.progress) {
      options_.progress(episode, options_.max_episodes, episode_return, best_test_,
                        seconds(Clock::now() - t_start_));
    }
    if (episode == options_.max_episodes) markDone();
  }

  TrainingResult finish() {
    // plateau episode: the first test that came within tolerance of the best one
    for (size_t k = 0; k < result_.test_returns.size(); ++k) {
      if (result_.test_returns[k] >=
          best_test_ - options_.plateau_tolerance * std::abs(best_test_)) {
        result_.plateau_episode = result_.test_episodes[k];
        break;
      }
    }
    result_.simulation_s = seconds(sim_time_);
    result_.update_s = seconds(update_time_);
    result_.wall_s = seconds((done_ ? t_done_ : Clock::now()) - t_start_);
    return std::move(result_);
  }

 private:
  void markDone() {
    if (!done_) t_done_ = Clock::now();
    done_ = true;
  }

  static CyclingEnvConfig envConfig(const TrainingOptions& options) {
    CyclingEnvConfig c;
    c.muscles = options.muscles;
    c.beta = options.beta;
    return c;
  }

  static SacConfig sacConfig(const TrainingOptions& options, const LearnerSpec& spec,
                             const CyclingEnv& env) {
    SacConfig c = options.sac;
    c.state_dim = env.stateDim();
    c.action_dim = env.actionDim();
    c.seed = spec.seed;
    if (std::isnan(c.target_entropy)) {
      c.target_entropy = options.target_entropy_per_muscle * env.actionDim();
    }
    if (spec.cadence_scaled && c.state_scale.empty()) c.state_scale = env.networkInputScale();
    return c;
  }

  // The deterministic policy's mean return over evenly spaced starts. With half-turn
  // pairs (an even count), start k + n/2 is start k with the legs swapped, and the test's
  // return is the mean of both legs', so only the first half is ridden.
  double runTest() {
    float a_right[kMaxMuscles], a_left[kMaxMuscles];
    const int n = options_.test_starts;
    const int ridden = halfTurnPairs(options_, n) ? n / 2 : n;
    double total = 0.0;
    for (int k = 0; k < ridden; ++k) {
      env_.reset((k + 0.5) * 2.0 * std::numbers::pi / n);
      double ret = 0.0;
      for (bool over = false; !over;) {
        agent_.act(env_.rightState().values.data(), a_right, true, agent_rng_);
        agent_.act(env_.leftState().values.data(), a_left, true, agent_rng_);
        const EnvStep r = env_.step(a_right, a_left);
        ret += 0.5 * (r.reward_right + r.reward_left);
        over = r.episode_over;
      }
      total += ret;
    }
    return total / ridden;
  }

  // the tested policy's pattern, ridden; kept when it rides better than the kept one
  void selectCandidate(int episode) {
    const double cpu0 = threadCpuSeconds();
    ExtractedPattern candidate =
        extractPattern(model_, env_config_, deterministicPolicy(agent_), options_.extraction);
    const double cpu1 = threadCpuSeconds();
    result_.cpu.extraction_s += cpu1 - cpu0;
    PatternScore score;  // an empty or screened-out pattern rides nowhere
    if (!candidate.pattern.muscles.empty()) {
      score =
          scoreCandidate(model_, candidate.pattern, result_.selected_score, options_, ride_threads_)
              .value_or(PatternScore{});
    }
    result_.cpu.selection_s += threadCpuSeconds() - cpu1;
    if (result_.agent.empty() || ridesBetter(score, result_.selected_score)) {
      result_.agent = agent_.serialize();
      result_.extracted = std::move(candidate);
      result_.selected_episode = episode;
      result_.selected_score = std::move(score);
    }
  }

  const CyclingModel& model_;
  const TrainingOptions& options_;
  const CyclingEnvConfig env_config_;
  CyclingEnv env_;
  SacAgent agent_;
  ReplayBuffer buffer_;
  std::mt19937_64 env_rng_, agent_rng_;
  std::uniform_real_distribution<float> uniform01_{0.0f, 1.0f};
  int ride_threads_ = 1;  // for this episode's selection rides
  const bool report_;
  const Clock::time_point t_start_;
  TrainingResult result_;
  double best_test_ = -1e300;
  int stale_tests_ = 0;
  bool done_ = false;
  Clock::time_point t_done_{};
  Clock::duration sim_time_{}, update_time_{};
};

// splitmix64 step `k` from `seed` (k = 0: the seed itself)
uint64_t derivedSeed(uint64_t seed, int k) {
  if (k == 0) return seed;
  uint64_t z = seed + static_cast<uint64_t>(k) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Runs every learner to its end on up to `threads` threads, the calling thread among
// them. Each turn runs one episode of the free learner with the fewest episodes (ties:
// the lower index), so the learners advance together; a learner's result depends only
// on its own state, never on the order of turns. An episode's selection rides get the
// threads no other unfinished learner can use (a learner left alone rides on all).
void runInTurns(std::vector<std::unique_ptr<LearnerRun>>& runs, int threads) {
  std::mutex mutex;
  std::vector<char> busy(runs.size(), 0);
  std::exception_ptr error;
  const auto work = [&] {
    for (;;) {
      size_t pick = runs.size();
      int ride_threads = 1;
      {
        std::lock_guard lock(mutex);
        if (error) return;
        int unfinished = 0;
        for (size_t k = 0; k < runs.size(); ++k) {
          if (runs[k]->done()) continue;
          ++unfinished;
          if (busy[k]) continue;
          if (pick == runs.size() || runs[k]->episodesRun() < runs[pick]->episodesRun()) pick = k;
        }
        if (pick == runs.size()) return;  // the rest are finished or on other threads
        busy[pick] = 1;
        ride_threads = std::max(1, threads / std::max(1, unfinished));
      }
      try {
        runs[pick]->runEpisode(ride_threads);
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
      }
      std::lock_guard lock(mutex);
      busy[pick] = 0;
    }
  };
  const int workers = std::max(1, std::min(threads, static_cast<int>(runs.size())));
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace

const char* cadenceInputName(CadenceInput input) {
  switch (input) {
    case CadenceInput::rad_s:
      return "rad-s";
    case CadenceInput::scaled:
      return "scaled";
    case CadenceInput::alternate:
      break;
  }
  return "alternate";
}

std::optional<CadenceInput> parseCadenceInput(std::string_view name) {
  for (const CadenceInput c :
       {CadenceInput::rad_s, CadenceInput::scaled, CadenceInput::alternate}) {
    if (name == cadenceInputName(c)) return c;
  }
  return std::nullopt;
}

LearnerSpec learnerSpec(const TrainingOptions& options, int k) {
  switch (options.cadence_input) {
    case CadenceInput::rad_s:
      return {derivedSeed(options.seed, k), false};
    case CadenceInput::scaled:
      return {derivedSeed(options.seed, k), true};
    case CadenceInput::alternate:
      break;
  }
  return {derivedSeed(options.seed, k / 2), k % 2 == 0};
}

TrainingResult trainModelBasedPattern(const CyclingModel& model, const TrainingOptions& options) {
  if (options.learners < 1) throw std::invalid_argument("TrainingOptions: learners must be >= 1");
  const auto t_start = Clock::now();
  const int n = options.learners;
  std::vector<std::unique_ptr<LearnerRun>> learners;
  for (int k = 0; k < n; ++k) {
    learners.push_back(
        std::make_unique<LearnerRun>(model, options, learnerSpec(options, k), k == 0));
  }
  runInTurns(learners, options.threads);
  std::vector<TrainingResult> runs;
  for (auto& l : learners) runs.push_back(l->finish());
  // the learner whose pattern starts from the most angles, then rides fastest; ties go
  // to the earlier learner, so the result does not depend on the thread count
  size_t best = 0;
  for (size_t k = 1; k < runs.size(); ++k) {
    if (ridesBetter(runs[k].selected_score, runs[best].selected_score)) best = k;
  }
  TrainingResult result = runs[best];
  result.kept_learner = static_cast<int>(best);
  result.simulation_s = result.update_s = 0.0;
  result.cpu = {};
  for (size_t k = 0; k < runs.size(); ++k) {
    const TrainingResult& r = runs[k];
    const LearnerSpec spec = learnerSpec(options, static_cast<int>(k));
    result.learners.push_back({spec.seed, spec.cadence_scaled, r.episodes, r.selected_episode,
                               r.selected_score, r.wall_s, r.cpu});
    result.simulation_s += r.simulation_s;
    result.cpu += r.cpu;
    result.update_s += r.update_s;
    result.cancelled = result.cancelled || r.cancelled;
  }
  result.wall_s = seconds(Clock::now() - t_start);
  return result;
}

}  // namespace fes::rl
