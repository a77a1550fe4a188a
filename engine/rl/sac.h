#pragma once
// Soft Actor-Critic (Haarnoja et al. 2018) as the paper uses it: twin critics with Polyak
// target copies, a sigmoid-squashed Gaussian actor (actions in (0, 1)^n), and a learned
// entropy temperature. One update is exactly /work/shared/peers/sac_update_torch.py
// (equations and defaults: rl/SAC.md).
//
// The agent trains in float (SacAgent); BasicSacAgent<double> exists for gradient tests.
// All buffers are preallocated for config.batch_size at construction: act(), update()
// and updateOnBatch() never allocate. Same config (seed) + same data + same caller RNG =
// bit-identical networks on the same build; nothing runs on other threads.
#include <array>
#include <cmath>
#include <cstdint>
#include <istream>
#include <ostream>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"
#include "rl/nn.h"
#include "rl/nn_adam.h"
#include "rl/nn_squashed_gaussian.h"
#include "rl/replay_buffer.h"

namespace fes::rl {

struct SacConfig {
  int state_dim = 5, action_dim = 2, hidden = 64;  // actor and critics: 2 hidden ReLU layers
  double gamma = 0.99, tau = 0.005;                // Polyak: target = (1-tau) target + tau online
  double actor_lr = 3e-4, critic_lr = 3e-4, alpha_lr = 3e-4;
  int batch_size = 256;  // also the largest batch updateOnBatch takes
  // The actor and the temperature step on every `actor_interval`-th update only, the
  // critics on every one (TD3's delayed policy update, Fujimoto et al. 2018): 1 is SAC.
  int actor_interval = 1;
  double initial_alpha = 0.2;                     // entropy temperature, learned as log alpha
  double target_entropy = NAN;                    // NAN -> -action_dim (standard)
  std::uint64_t seed = 1;                         // initial weights and the policy noise
  double log_std_min = -20.0, log_std_max = 2.0;  // clamp of the actor's log sigma
  // Input normalisation: empty, or one positive factor per state dimension that every
  // network applies to the state before its first layer (states are stored and passed
  // in their own units; see Mlp::setInputScale).
  std::vector<double> state_scale;

  double targetEntropy() const {
    return std::isnan(target_entropy) ? -static_cast<double>(action_dim) : target_entropy;
  }
};

// Empty when the config is usable; otherwise what is wrong. The agent's constructor
// throws std::invalid_argument on an invalid config (a programming error).
std::string validateSacConfig(const SacConfig& config);

struct UpdateStats {
  double critic_loss = 0.0;  // mean (Q1 - y)^2 + mean (Q2 - y)^2 (+ a subclass's regulariser)
  double actor_loss = 0.0;   // mean (alpha log pi(a~|s) - min(Q1, Q2)(s, a~))
  double alpha = 0.0;        // the temperature this update used (before its own step)
  double mean_q = 0.0;       // mean of (Q1 + Q2) / 2 on the batch's (s, a)
  double mean_log_pi = 0.0;  // mean log pi(a~|s) of the actor step
};

template <class Scalar>
class BasicSacAgent {
 public:
  using Matrix = MatrixX<Scalar>;
  using Vector = VectorX<Scalar>;
  using RowVector = RowVectorX<Scalar>;
  using Network = Mlp<Scalar>;
  using Workspace = MlpWorkspace<Scalar>;
  using BatchType = BasicBatch<Scalar>;

  // Scratch for sampling the policy on a batch of states outside an update (e.g. CQL's
  // policy actions): the actor's activations and sigma * eps.
  struct PolicyScratch {
    Workspace net;
    Matrix noise, actions, sigma_noise, work;  // n x max_batch
  };

  explicit BasicSacAgent(const SacConfig& config);
  virtual ~BasicSacAgent() = default;
  BasicSacAgent(const BasicSacAgent&) = default;
  BasicSacAgent(BasicSacAgent&&) = default;
  BasicSacAgent& operator=(const BasicSacAgent&) = default;
  BasicSacAgent& operator=(BasicSacAgent&&) = default;

  const SacConfig& config() const { return config_; }

  // ---- acting -------------------------------------------------------------------------
  // One state (state_dim values) -> one action (action_dim values in (0, 1)). Stochastic
  // draws eps from `rng`; deterministic returns sigmoid(mu) and leaves `rng` untouched.
  // Allocation-free; uses scratch inside the agent, so do not call it concurrently.
  void act(const Scalar* state, Scalar* action_out, bool deterministic, std::mt19937_64& rng) const;
  // The stochastic action with given standard-normal noise (action_dim values): the same
  // squashed Gaussian, for behaviour noise drawn elsewhere (e.g. colored_noise.h).
  void actWithNoise(const Scalar* state, const Scalar* eps, Scalar* action_out) const;
  // Many states (state_dim x N) -> actions (action_dim x N), column by column as act().
  void actBatch(const Eigen::Ref<const Matrix>& states, Eigen::Ref<Matrix> actions,
                bool deterministic, std::mt19937_64& rng) const;
  // Policy sample on arbitrary states with given noise (n x B): actions and log pi.
  void samplePolicy(const Eigen::Ref<const Matrix>& states, const Eigen::Ref<const Matrix>& noise,
                    Eigen::Ref<Matrix> actions, Scalar* log_pi, PolicyScratch& scratch) const;
  PolicyScratch makePolicyScratch(Eigen::Index max_batch) const;

  // ---- critics ------------------------------------------------------------------------
  // min(Q1, Q2)(s, a) for one pair (a in [0, 1]^n). Uses scratch inside the agent.
  double q(const Scalar* state, const Scalar* action) const;
  // Q1 and Q2 (either output may be nullptr) on a batch, with caller-owned workspaces
  // of critic(0)/critic(1) shape (makeCriticWorkspace).
  void evaluateCritics(const Eigen::Ref<const Matrix>& states,
                       const Eigen::Ref<const Matrix>& actions, Scalar* q1, Scalar* q2,
                       Workspace& ws1, Workspace& ws2) const;
  Workspace makeCriticWorkspace(Eigen::Index max_batch) const { return {critics_[0], max_batch}; }

  // ---- learning -----------------------------------------------------------------------
  // One gradient step on config.batch_size transitions drawn uniformly from `buffer`
  // with `rng` (the policy noise comes from the agent's own seeded generator).
  // Returns zeros and does nothing when the buffer is empty.
  UpdateStats update(const ReplayBuffer& buffer, std::mt19937_64& rng);
  // The same step on a given batch (batch.size <= config.batch_size).
  UpdateStats updateOnBatch(const BatchType& batch);

  // The steps of updateOnBatch, in order, public for tests and for subclasses (CQL):
  //   drawNoise       eps' (next-state actions) and eps (actor loss) from the agent's RNG
  //   computeTargets  y = r + gamma (1 - done) (min(Q1', Q2')(s', a') - alpha log pi(a'|s'))
  //   criticGradients zeroes the critic gradients, then adds those of
  //                   mean (Q1 - y)^2 + mean (Q2 - y)^2 and of criticRegularizer()
  //   applyCriticStep Adam on both critics
  //   actorGradients  gradient of mean (alpha log pi - min(Q1, Q2)) with the updated critics
  //   applyActorStep  Adam on the actor
  //   updateTemperature  Adam on log alpha with -mean(log pi + target entropy)
  //   updateTargets   Polyak averaging of the target critics
  void drawNoise(Eigen::Index batch);
  void computeTargets(const BatchType& batch);
  double criticGradients(const BatchType& batch);
  void applyCriticStep();
  double actorGradients(const BatchType& batch);
  void applyActorStep();
  void updateTemperature();
  void updateTargets();

  // Buffers of those steps (the first batch.size columns are meaningful).
  Matrix& targetNoise() { return target_noise_; }  // n x batch_size, eps'
  Matrix& actorNoise() { return actor_noise_; }    // n x batch_size, eps
  const RowVector& targets() const { return targets_y_; }
  const RowVector& logPi() const { return log_pi_; }
  const Vector& criticGradient(int i) const { return critic_grads_[i]; }
  const Vector& actorGradient() const { return actor_grad_; }
  const UpdateStats& lastStats() const { return stats_; }

  // ---- state --------------------------------------------------------------------------
  double alpha() const { return std::exp(static_cast<double>(log_alpha_(0))); }
  double logAlpha() const { return static_cast<double>(log_alpha_(0)); }
  std::int64_t updates() const { return updates_; }
  Network& actor() { return actor_; }
  const Network& actor() const { return actor_; }
  Network& critic(int i) { return critics_[i]; }
  const Network& critic(int i) const { return critics_[i]; }
  Network& targetCritic(int i) { return target_critics_[i]; }
  const Network& targetCritic(int i) const { return target_critics_[i]; }
  const Adam<Scalar>& actorOptimizer() const { return actor_opt_; }
  const Adam<Scalar>& criticOptimizer(int i) const { return critic_opts_[i]; }
  const Adam<Scalar>& temperatureOptimizer() const { return alpha_opt_; }

  // ---- serialisation ("fescycle.rl.sac-agent" blob, see nn_serialize.h) ---------------
  // Everything that affects later training: config, networks, targets, the three
  // optimisers, log alpha, update count and the policy-noise generator.
  std::string serialize() const;
  static Result<BasicSacAgent> deserialize(std::string_view blob);
  // Replaces this agent's state (hyper-parameters included) from a blob of the same
  // shapes (state_dim, action_dim, hidden, batch_size), so a subclass's buffers stay
  // valid; empty on success, else the reason (the agent is then unchanged).
  std::string load(std::string_view blob);
  bool save(std::ostream& out) const;
  std::string load(std::istream& in);

 protected:
  // What criticRegularizer() sees: the critics' values on the batch's (s, a) and the
  // gradient of the loss with respect to them so far (2 (Q_i - y) / B), which it may
  // change (e.g. scale the Bellman term, or subtract CQL's data term 1/B per sample).
  struct CriticPass {
    const BatchType& batch;
    Eigen::Index size;
    Eigen::Map<const RowVector> q1, q2;
    Eigen::Map<RowVector> dq1, dq2;
  };
  // Hook for regularised critics (CQL). Runs inside criticGradients() after the Bellman
  // terms and before their back-propagation. It may run its own forward/backward passes
  // of critic(i) on other (s, a) with its OWN workspaces (the agent's are in use) and add
  // the parameter gradients with backward(ws, B, &criticGradientMutable(i), true, ...).
  // Returns the regulariser's loss value (added to UpdateStats::critic_loss).
  virtual double criticRegularizer(CriticPass& pass) {
    (void)pass;
    return 0.0;
  }
  Vector& criticGradientMutable(int i) { return critic_grads_[i]; }
  std::mt19937_64& noiseRng() { return noise_rng_; }

  // The agent's payload inside a blob, for subclasses that add their own fields.
  void writeState(ByteWriter& out) const;
  // replaces *this on success; `version` is the blob's (1: no state_scale)
  std::string readState(ByteReader& in, std::uint32_t version);

 private:
  Eigen::Index checkedBatch(const BatchType& batch) const;
  void fillCriticInputs(const Matrix& states, const Matrix& actions, Eigen::Index batch);

  SacConfig config_;
  LogStdRange range_;
  Network actor_;
  std::array<Network, 2> critics_, target_critics_;
  Vector actor_grad_;
  std::array<Vector, 2> critic_grads_;
  Adam<Scalar> actor_opt_;
  std::array<Adam<Scalar>, 2> critic_opts_;
  Adam<Scalar> alpha_opt_;
  Vector log_alpha_, log_alpha_grad_;  // one element each
  std::mt19937_64 noise_rng_;
  std::int64_t updates_ = 0;
  UpdateStats stats_;

  // update buffers, batch_size columns
  Workspace actor_ws_;
  std::array<Workspace, 2> critic_ws_;
  Matrix target_noise_, actor_noise_, sigma_noise_, actions_, d_actions_;
  RowVector targets_y_, log_pi_, next_log_pi_, d_log_pi_;
  BatchType batch_;

  // acting scratch, one column
  mutable Workspace act_ws_;
  mutable std::array<Workspace, 2> q_ws_;
};

using SacAgent = BasicSacAgent<float>;

extern template class BasicSacAgent<float>;
extern template class BasicSacAgent<double>;

}  // namespace fes::rl
