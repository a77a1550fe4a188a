#include "rl/offline_finetune.h"

#include <chrono>
#include <cmath>
#include <random>

#include "rl/multi_step_returns.h"
#include "rl/replay_buffer.h"

namespace fes::rl {
namespace {

using Clock = std::chrono::steady_clock;

// the minibatch stream differs from the agent's streams for the same seed
constexpr std::uint64_t kBatchSeedSalt = 0x94d049bb133111ebull;

std::string checkTransitions(const std::vector<LegTransition>& transitions, int state_dim,
                             int action_dim) {
  if (transitions.empty()) return "fineTuneOffline: no transitions (the sessions gave no data)";
  for (std::size_t k = 0; k < transitions.size(); ++k) {
    const LegTransition& t = transitions[k];
    bool finite = std::isfinite(t.reward);
    for (int i = 0; i < state_dim; ++i) {
      finite = finite && std::isfinite(t.state.values[i]) && std::isfinite(t.next_state.values[i]);
    }
    for (int i = 0; i < action_dim; ++i) finite = finite && std::isfinite(t.action[i]);
    if (!finite) {
      return "fineTuneOffline: transition " + std::to_string(k) + " holds a non-finite value";
    }
  }
  return {};
}

void accumulate(OfflineStepStats& sum, const UpdateStats& sac, const CqlStats& cql) {
  sum.critic_loss += sac.critic_loss;
  sum.actor_loss += sac.actor_loss;
  sum.alpha += sac.alpha;
  sum.q_data += cql.q_data;
  sum.q_uniform += cql.q_uniform;
  sum.q_policy += cql.q_policy;
  sum.gap += 0.5 * (cql.gap[0] + cql.gap[1]);
}

OfflineStepStats averaged(OfflineStepStats sum, int count, int step) {
  const double inv = 1.0 / count;
  for (double* v : {&sum.critic_loss, &sum.actor_loss, &sum.alpha, &sum.q_data, &sum.q_uniform,
                    &sum.q_policy, &sum.gap}) {
    *v *= inv;
  }
  sum.step = step;
  return sum;
}

}  // namespace

Result<OfflineFineTuneResult> fineTuneOffline(const std::string& sac_agent_blob,
                                              const std::vector<LegTransition>& transitions,
                                              int state_dim, int action_dim,
                                              const OfflineFineTuneOptions& options) {
  const auto t_start = Clock::now();
  if (options.gradient_steps < 1 || options.gradient_steps > 10'000'000) {
    return Error{"fineTuneOffline: gradient_steps = " + std::to_string(options.gradient_steps) +
                 " is outside [1, 10000000]"};
  }
  if (options.return_steps < 1 || options.return_steps > 200) {
    return Error{"fineTuneOffline: return_steps = " + std::to_string(options.return_steps) +
                 " is outside [1, 200]"};
  }
  if (options.stats_every < 1) {
    return Error{"fineTuneOffline: stats_every = " + std::to_string(options.stats_every) +
                 " must be at least 1"};
  }
  if (state_dim < 1 || state_dim > kMaxStateDim || action_dim < 1 || action_dim > kMaxMuscles) {
    return Error{"fineTuneOffline: state_dim " + std::to_string(state_dim) + " / action_dim " +
                 std::to_string(action_dim) + " outside [1, " + std::to_string(kMaxStateDim) +
                 "] / [1, " + std::to_string(kMaxMuscles) + "]"};
  }
  CqlConfig cql = options.cql;
  cql.seed = options.seed;
  auto loaded = CqlAgent::fromSac(sac_agent_blob, cql);
  if (!loaded) return Error{"fineTuneOffline: " + loaded.error()};
  CqlAgent agent = std::move(loaded).value();
  const SacConfig& config = agent.config();
  if (config.state_dim != state_dim || config.action_dim != action_dim) {
    return Error{"fineTuneOffline: the transitions have state_dim " + std::to_string(state_dim) +
                 " and action_dim " + std::to_string(action_dim) + ", the agent " +
                 std::to_string(config.state_dim) + " and " + std::to_string(config.action_dim)};
  }
  if (const std::string problem = checkTransitions(transitions, state_dim, action_dim);
      !problem.empty()) {
    return Error{problem};
  }
  // the session data as a replay buffer of m-step returns; sessions end by time limit,
  // not in a terminal state, so every return bootstraps, as in training
  ReplayBuffer data(static_cast<Eigen::Index>(transitions.size()), state_dim, action_dim);
  for (const MultiStepTransition& m :
       multiStepReturns(transitions, options.return_steps, config.gamma)) {
    const LegTransition& t = m.transition;
    data.addMultiStep(t.state.values.data(), t.action.data(), t.reward, t.next_state.values.data(),
                      m.bootstrap_discount, config.gamma);
  }

  OfflineFineTuneResult result;
  std::mt19937_64 batch_rng(options.seed ^ kBatchSeedSalt);
  OfflineStepStats block;
  int in_block = 0;
  for (int step = 1; step <= options.gradient_steps; ++step) {
    if (options.cancel != nullptr && options.cancel->load()) {
      result.cancelled = true;
      break;
    }
    const UpdateStats stats = agent.update(data, batch_rng);
    accumulate(block, stats, agent.lastCqlStats());
    result.steps = step;
    if (++in_block == options.stats_every || step == options.gradient_steps) {
      result.stats.push_back(averaged(block, in_block, step));
      block = OfflineStepStats{};
      in_block = 0;
      if (options.progress) options.progress(step, options.gradient_steps, result.stats.back());
    }
  }
  if (in_block > 0) result.stats.push_back(averaged(block, in_block, result.steps));
  result.agent = agent.sacBlob();
  result.cql_agent = agent.serialize();
  result.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  return result;
}

namespace {

// The fine-tuned agent of a blob, checked to drive `muscles` muscles.
Result<SacAgent> loadFineTunedAgent(std::string_view agent_blob, int muscles) {
  auto loaded = SacAgent::deserialize(agent_blob);
  if (!loaded) return Error{"fine-tuned agent: " + loaded.error()};
  if (loaded->config().action_dim != muscles || loaded->config().state_dim != 3 + muscles) {
    return Error{"fine-tuned agent: drives " + std::to_string(loaded->config().action_dim) +
                 " muscles, the environment " + std::to_string(muscles)};
  }
  return loaded;
}

}  // namespace

Result<ExtractedPattern> fineTunedPattern(std::string_view agent_blob, const CyclingModel& model,
                                          const CyclingEnvConfig& env_config,
                                          const ExtractionOptions& options) {
  auto loaded = loadFineTunedAgent(agent_blob, env_config.muscles);
  if (!loaded) return Error{loaded.error()};
  const SacAgent agent = std::move(loaded).value();
  const Policy policy = deterministicPolicy(agent);
  ExtractedPattern extracted = extractPattern(model, env_config, policy, options);
  extracted.pattern.name = "fine-tuned";
  return extracted;
}

Result<ExtractedPattern> fineTunedPatternOnStates(std::string_view agent_blob, int muscles,
                                                  const std::vector<LegTransition>& transitions,
                                                  const ExtractionOptions& options) {
  auto loaded = loadFineTunedAgent(agent_blob, muscles);
  if (!loaded) return Error{loaded.error()};
  const SacAgent agent = std::move(loaded).value();
  const Policy policy = deterministicPolicy(agent);
  ExtractedPattern extracted = extractPatternOnStates(policy, muscles, transitions, options);
  extracted.pattern.name = "fine-tuned";
  return extracted;
}

}  // namespace fes::rl
