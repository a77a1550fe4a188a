// Soft Actor-Critic: gradients of the actor and critic losses against finite differences
// (double agent), the targets and the Polyak step against their formulas, learning on
// tasks with known answers over several seeds (float agent, budgets and thresholds stated
// in each test), determinism, bit-exact save/load/continue, and allocation-free updates.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "../support/allocation_counter.h"
#include "rl/nn_serialize.h"
#include "rl/replay_buffer.h"
#include "rl/rng.h"
#include "rl/sac.h"

namespace fes::rl {
namespace {

// ---- helpers ----------------------------------------------------------------------------

template <class Scalar>
void fillRandomBatch(BasicBatch<Scalar>& batch, Eigen::Index size, std::mt19937_64& rng) {
  std::vector<float> s(batch.stateDim()), a(batch.actionDim()), s2(batch.stateDim());
  for (Eigen::Index k = 0; k < size; ++k) {
    fillStandardNormal(s.data(), static_cast<long>(s.size()), rng);
    fillStandardNormal(s2.data(), static_cast<long>(s2.size()), rng);
    for (float& v : a) v = static_cast<float>(uniform01(rng));
    batch.set(k, s.data(), a.data(), standardNormal(rng), s2.data(), k % 5 == 0);
  }
  batch.size = size;
}

void fillRandomBuffer(ReplayBuffer& buffer, int count, std::mt19937_64& rng) {
  std::vector<float> s(buffer.stateDim()), a(buffer.actionDim()), s2(buffer.stateDim());
  for (int k = 0; k < count; ++k) {
    fillStandardNormal(s.data(), static_cast<long>(s.size()), rng);
    fillStandardNormal(s2.data(), static_cast<long>(s2.size()), rng);
    for (float& v : a) v = static_cast<float>(uniform01(rng));
    buffer.add(s.data(), a.data(), static_cast<float>(standardNormal(rng)), s2.data(), k % 7 == 0);
  }
}

template <class Scalar>
bool sameBits(const VectorX<Scalar>& a, const VectorX<Scalar>& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(Scalar) * static_cast<std::size_t>(a.size())) == 0;
}

template <class Scalar>
bool sameAgentBits(const BasicSacAgent<Scalar>& a, const BasicSacAgent<Scalar>& b) {
  bool same = sameBits(a.actor().params(), b.actor().params()) && a.logAlpha() == b.logAlpha();
  for (int i = 0; i < 2; ++i) {
    same = same && sameBits(a.critic(i).params(), b.critic(i).params()) &&
           sameBits(a.targetCritic(i).params(), b.targetCritic(i).params()) &&
           sameBits(a.criticOptimizer(i).secondMoment(), b.criticOptimizer(i).secondMoment());
  }
  return same && sameBits(a.actorOptimizer().firstMoment(), b.actorOptimizer().firstMoment());
}

double relativeError(double analytic, double numeric) {
  return std::abs(analytic - numeric) / std::max(std::abs(analytic) + std::abs(numeric), 1e-10);
}

SacConfig smallDoubleConfig() {
  SacConfig c;
  c.state_dim = 5;
  c.action_dim = 2;
  c.hidden = 16;
  c.batch_size = 8;
  c.seed = 3;
  c.initial_alpha = 0.3;
  return c;
}

// ---- gradients -----------------------------------------------------------------------

TEST(SacGradient, ActorLossMatchesFiniteDifferences) {
  // actor loss mean(alpha log pi(a~|s) - min(Q1, Q2)(s, a~)), a~ = sigmoid(mu + sigma eps)
  // with eps fixed, through the squashed Gaussian and two fixed random critics, in double
  BasicSacAgent<double> agent(smallDoubleConfig());
  std::mt19937_64 rng(17);
  BasicBatch<double> batch(5, 2, 8);
  fillRandomBatch(batch, 8, rng);
  agent.drawNoise(8);
  const double loss = agent.actorGradients(batch);
  const VectorX<double> analytic = agent.actorGradient();
  ASSERT_TRUE(std::isfinite(loss));
  const double h = 1e-6;
  double worst = 0.0;
  for (Eigen::Index k = 0; k < agent.actor().numParams(); ++k) {
    const double saved = agent.actor().params()(k);
    agent.actor().params()(k) = saved + h;
    const double plus = agent.actorGradients(batch);
    agent.actor().params()(k) = saved - h;
    const double minus = agent.actorGradients(batch);
    agent.actor().params()(k) = saved;
    worst = std::max(worst, relativeError(analytic(k), (plus - minus) / (2 * h)));
  }
  EXPECT_LT(worst, 1e-4) << "over " << agent.actor().numParams() << " actor parameters";
  EXPECT_GT(analytic.cwiseAbs().maxCoeff(), 1e-3);  // not trivially zero
}

TEST(SacGradient, CriticLossMatchesFiniteDifferences) {
  // critic loss mean (Q1 - y)^2 + mean (Q2 - y)^2 with the targets y held fixed
  BasicSacAgent<double> agent(smallDoubleConfig());
  std::mt19937_64 rng(23);
  BasicBatch<double> batch(5, 2, 8);
  fillRandomBatch(batch, 8, rng);
  agent.drawNoise(8);
  agent.computeTargets(batch);
  agent.criticGradients(batch);
  const double h = 1e-6;
  for (int i = 0; i < 2; ++i) {
    const VectorX<double> analytic = agent.criticGradient(i);
    double worst = 0.0;
    for (Eigen::Index k = 0; k < agent.critic(i).numParams(); ++k) {
      const double saved = agent.critic(i).params()(k);
      agent.critic(i).params()(k) = saved + h;
      const double plus = agent.criticGradients(batch);
      agent.critic(i).params()(k) = saved - h;
      const double minus = agent.criticGradients(batch);
      agent.critic(i).params()(k) = saved;
      worst = std::max(worst, relativeError(analytic(k), (plus - minus) / (2 * h)));
    }
    EXPECT_LT(worst, 1e-4) << "critic " << i;
  }
}

// A stand-in for CQL through the documented hook: its own workspaces, accumulated
// critic gradients and an edited dLoss/dQ(s, a). The regulariser is
//   w mean_b [Q1(s, p) + Q2(s, p)] - w mean_b Q1(s, a)   with fixed probe actions p.
class ProbePenaltyAgent : public BasicSacAgent<double> {
 public:
  ProbePenaltyAgent(const SacConfig& config, MatrixX<double> probes)
      : BasicSacAgent(config),
        probes_(std::move(probes)),
        ws_{{makeCriticWorkspace(config.batch_size), makeCriticWorkspace(config.batch_size)}} {}
  double weight = 0.7;

 protected:
  double criticRegularizer(CriticPass& pass) override {
    const Eigen::Index b = pass.size;
    const int sd = config().state_dim, n = config().action_dim;
    double value = 0.0;
    for (int i = 0; i < 2; ++i) {
      ws_[i].input().topLeftCorner(sd, b) = pass.batch.states.leftCols(b);
      ws_[i].input().bottomLeftCorner(n, b) = probes_.leftCols(b);
      critic(i).forward(ws_[i], b);
      value += weight * ws_[i].output(b).mean();
      ws_[i].outputGrad().leftCols(b).setConstant(weight / static_cast<double>(b));
      critic(i).backward(ws_[i], b, &criticGradientMutable(i), true, false);
    }
    pass.dq1.array() -= weight / static_cast<double>(b);
    return value - weight * pass.q1.mean();
  }

 private:
  MatrixX<double> probes_;
  std::array<MlpWorkspace<double>, 2> ws_;
};

TEST(SacHooks, CriticRegularizerGradientsAddUp) {
  std::mt19937_64 rng(37);
  MatrixX<double> probes(2, 8);
  for (Eigen::Index k = 0; k < probes.size(); ++k) probes.data()[k] = uniform01(rng);
  ProbePenaltyAgent agent(smallDoubleConfig(), probes);
  BasicBatch<double> batch(5, 2, 8);
  fillRandomBatch(batch, 8, rng);
  agent.drawNoise(8);
  agent.computeTargets(batch);
  const double with_penalty = agent.criticGradients(batch);
  const VectorX<double> analytic = agent.criticGradient(1);
  const double h = 1e-6;
  double worst = 0.0;
  for (Eigen::Index k = 0; k < agent.critic(1).numParams(); ++k) {
    const double saved = agent.critic(1).params()(k);
    agent.critic(1).params()(k) = saved + h;
    const double plus = agent.criticGradients(batch);
    agent.critic(1).params()(k) = saved - h;
    const double minus = agent.criticGradients(batch);
    agent.critic(1).params()(k) = saved;
    worst = std::max(worst, relativeError(analytic(k), (plus - minus) / (2 * h)));
  }
  EXPECT_LT(worst, 1e-4);
  // and critic 0 (with the edited dLoss/dQ1) too, on its first 200 parameters
  agent.criticGradients(batch);
  const VectorX<double> analytic0 = agent.criticGradient(0);
  worst = 0.0;
  for (Eigen::Index k = 0; k < 200; ++k) {
    const double saved = agent.critic(0).params()(k);
    agent.critic(0).params()(k) = saved + h;
    const double plus = agent.criticGradients(batch);
    agent.critic(0).params()(k) = saved - h;
    const double minus = agent.criticGradients(batch);
    agent.critic(0).params()(k) = saved;
    worst = std::max(worst, relativeError(analytic0(k), (plus - minus) / (2 * h)));
  }
  EXPECT_LT(worst, 1e-4);
  // the reported loss includes the regulariser
  agent.weight = 0.0;
  EXPECT_NE(agent.criticGradients(batch), with_penalty);
}

TEST(SacTargets, FollowTheBellmanFormula) {
  // y = r + gamma (1 - done) (min(Q1', Q2')(s', a') - alpha log pi(a'|s')), a' from eps'
  BasicSacAgent<double> agent(smallDoubleConfig());
  std::mt19937_64 rng(29);
  BasicBatch<double> batch(5, 2, 8);
  fillRandomBatch(batch, 8, rng);  // every 5th transition is terminal
  agent.drawNoise(8);
  agent.computeTargets(batch);
  auto scratch = agent.makePolicyScratch(8);
  MatrixX<double> a2(2, 8);
  VectorX<double> lp2(8);
  agent.samplePolicy(batch.next_states.leftCols(8), agent.targetNoise().leftCols(8), a2, lp2.data(),
                     scratch);
  MlpWorkspace<double> w1(agent.targetCritic(0), 1), w2(agent.targetCritic(1), 1);
  for (int k = 0; k < 8; ++k) {
    double q[2];
    MlpWorkspace<double>* ws[2] = {&w1, &w2};
    for (int i = 0; i < 2; ++i) {
      ws[i]->input().col(0) << batch.next_states.col(k), a2.col(k);
      agent.targetCritic(i).forward(*ws[i], 1);
      q[i] = ws[i]->output(1)(0, 0);
    }
    const double expected = batch.rewards(k) + 0.99 * (1.0 - batch.dones(k)) *
                                                   (std::min(q[0], q[1]) - agent.alpha() * lp2(k));
    EXPECT_NEAR(agent.targets()(k), expected, 1e-12) << k;
    if (batch.dones(k) == 1.0) {
      EXPECT_EQ(agent.targets()(k), batch.rewards(k));
    }
  }
}

TEST(SacUpdate, TemperatureAndPolyakSteps) {
  // log alpha: one Adam step on -mean(log pi + target entropy) (first Adam step = -lr sign);
  // targets: (1 - tau) old target + tau new critic
  SacConfig config;
  config.seed = 4;
  SacAgent agent(config);
  std::mt19937_64 rng(31);
  Batch batch(config.state_dim, config.action_dim, config.batch_size);
  fillRandomBatch(batch, config.batch_size, rng);
  const VectorX<float> old_target = agent.targetCritic(0).params();
  const double old_log_alpha = agent.logAlpha();
  const UpdateStats stats = agent.updateOnBatch(batch);
  const VectorX<float> expected =
      (1.0f - 0.005f) * old_target.array() + 0.005f * agent.critic(0).params().array();
  EXPECT_LT((agent.targetCritic(0).params() - expected).cwiseAbs().maxCoeff(), 1e-7f);
  const double grad = -(stats.mean_log_pi - 2.0);
  EXPECT_NEAR(agent.logAlpha(), old_log_alpha - 3e-4 * (grad > 0 ? 1.0 : -1.0), 1e-6);
  EXPECT_NEAR(stats.alpha, 0.2, 1e-6);  // the update used the initial temperature
  EXPECT_EQ(agent.updates(), 1);
}

TEST(SacPeer, MatchesThePyTorchReferenceUpdate) {
  // Five updates of a double agent (seed 5, batch 64, alpha0 = 1, log std clamped to
  // [-5, 2] and done = 0 as in peers/sac_update_torch.py) on one batch. The numbers below
  // came from that script's update run in torch 1.13 float64 on the same initial
  // weights, batch and noise (dumped from this agent), with the exact log sigmoid'
  // instead of log(a (1 - a) + 1e-6). They agree to ~1e-16 in every parameter.
  SacConfig c;
  c.batch_size = 64;
  c.log_std_min = -5.0;
  c.initial_alpha = 1.0;
  c.seed = 5;
  BasicSacAgent<double> agent(c);
  std::mt19937_64 rng(1);
  BasicBatch<double> batch(5, 2, 64);
  std::vector<float> s(5), a(2), s2(5);
  for (int k = 0; k < 64; ++k) {
    fillStandardNormal(s.data(), 5, rng);
    fillStandardNormal(s2.data(), 5, rng);
    for (float& v : a) v = static_cast<float>(uniform01(rng));
    batch.set(k, s.data(), a.data(), standardNormal(rng), s2.data(), false);
  }
  batch.size = 64;
  const double torch_losses[5][2] = {{3.8300200640579805, 0.36040345052754474},
                                     {3.3327405863761346, 0.31409158653229124},
                                     {3.4194576248025266, 0.41542730227431457},
                                     {3.781902532495739, 0.3414051093367424},
                                     {4.100527319474353, 0.2650012071001498}};
  for (const auto& losses : torch_losses) {
    const UpdateStats stats = agent.updateOnBatch(batch);
    EXPECT_NEAR(stats.critic_loss, losses[0], 1e-12);
    EXPECT_NEAR(stats.actor_loss, losses[1], 1e-12);
  }
  EXPECT_NEAR(agent.logAlpha(), -0.00150103236445566, 1e-14);
  EXPECT_NEAR(agent.actor().params().sum(), -2.385491396759167, 1e-11);
  EXPECT_NEAR(agent.actor().params().cwiseAbs().sum(), 361.1893564723421, 1e-10);
  EXPECT_NEAR(agent.critic(0).params().sum(), 5.9622160814838825, 1e-11);
  EXPECT_NEAR(agent.critic(0).params().cwiseAbs().sum(), 362.23747738389125, 1e-10);
  EXPECT_NEAR(agent.critic(1).params().sum(), -6.0262354823734166, 1e-11);
  EXPECT_NEAR(agent.targetCritic(0).params().sum(), 5.735617005418489, 1e-11);
}

// ---- learning on tasks with known answers ------------------------------------------------

// Online SAC on a one-step task: each step observes s, acts (uniform for the first
// `warmup` steps), stores (s, a, r, s, done = 1), then makes one update.
template <class StateFn, class RewardFn>
SacAgent trainBandit(const SacConfig& config, int updates, StateFn next_state, RewardFn reward,
                     std::mt19937_64& rng) {
  SacAgent agent(config);
  ReplayBuffer buffer(100000, config.state_dim, config.action_dim);
  const int warmup = 256;
  float s[kMaxReplayStateDim] = {}, a[kMaxReplayActionDim] = {};
  for (int t = 0; t < updates + warmup; ++t) {
    next_state(s, rng);
    if (t < warmup) {
      for (int i = 0; i < config.action_dim; ++i) a[i] = static_cast<float>(uniform01(rng));
    } else {
      agent.act(s, a, false, rng);
    }
    buffer.add(s, a, reward(s, a), s, true);
    if (t >= warmup) agent.update(buffer, rng);
  }
  return agent;
}

TEST(SacUpdate, ADelayedActorStepsOnEveryIntervalthUpdateOnly) {
  // actor_interval 2: the actor and the temperature step on updates 1, 3, 5 (updates() 0,
  // 2, 4 before them), the critics and the targets on every one; the first update is
  // SAC's to the bit
  SacConfig config;
  config.seed = 4;
  config.actor_interval = 2;
  SacAgent delayed(config);
  SacConfig every = config;
  every.actor_interval = 1;
  SacAgent sac(every);
  std::mt19937_64 rng(31);
  Batch batch(config.state_dim, config.action_dim, config.batch_size);
  fillRandomBatch(batch, config.batch_size, rng);
  for (int u = 0; u < 5; ++u) {
    const VectorX<float> actor = delayed.actor().params();
    const VectorX<float> critic = delayed.critic(1).params();
    const VectorX<float> target = delayed.targetCritic(0).params();
    const double log_alpha = delayed.logAlpha();
    delayed.updateOnBatch(batch);
    if (u == 0) {
      sac.updateOnBatch(batch);
      EXPECT_TRUE(sameAgentBits(delayed, sac)) << "the first update is SAC's";
    }
    const bool actor_step = u % 2 == 0;
    EXPECT_EQ(!sameBits(actor, delayed.actor().params()), actor_step) << "update " << u + 1;
    EXPECT_EQ(delayed.logAlpha() != log_alpha, actor_step) << "update " << u + 1;
    EXPECT_FALSE(sameBits(critic, delayed.critic(1).params())) << "update " << u + 1;
    EXPECT_FALSE(sameBits(target, delayed.targetCritic(0).params())) << "update " << u + 1;
  }
  EXPECT_EQ(delayed.updates(), 5);
  SacConfig bad = config;
  bad.actor_interval = 0;
  EXPECT_NE(validateSacConfig(bad).find("actor_interval"), std::string::npos);
}

TEST(SacLearning, OneDimensionalBanditFindsTheBestAction) {
  // reward -(a - 0.7)^2, constant state, episodes of one step: budget 3000 updates,
  // deterministic action within 0.05 of 0.7, for seeds 1..3
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SacConfig config;
    config.state_dim = 1;
    config.action_dim = 1;
    config.seed = seed;
    std::mt19937_64 rng(100 + seed);
    auto constant = [](float* s, std::mt19937_64&) { s[0] = 0.5f; };
    auto reward = [](const float*, const float* a) { return -(a[0] - 0.7f) * (a[0] - 0.7f); };
    const SacAgent agent = trainBandit(config, 3000, constant, reward, rng);
    float s = 0.5f, a = 0.0f;
    agent.act(&s, &a, true, rng);
    EXPECT_NEAR(a, 0.7f, 0.05f) << "seed " << seed;
  }
}

TEST(SacLearning, ContextualBanditFollowsTheOptimalActionMap) {
  // s ~ U[0, 1], reward -(a - a*(s))^2 with a*(s) = 0.2 + 0.6 s: budget 4000 updates;
  // the deterministic action within 0.06 of a* at s = 0, 0.25, 0.5, 0.75, 1, seeds 1..3,
  // with the actor stepping on every update (SAC) and on every second one (the trainer's
  // delayed actor) with the same 4000 actor steps, so 8000 updates (on 4000 updates the
  // delayed actor of seed 2 is 0.061 off at s = 1)
  for (const int actor_interval : {1, 2})
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      SacConfig config;
      config.state_dim = 1;
      config.action_dim = 1;
      config.seed = seed;
      config.actor_interval = actor_interval;
      std::mt19937_64 rng(200 + seed);
      auto uniform = [](float* s, std::mt19937_64& r) { s[0] = static_cast<float>(uniform01(r)); };
      auto reward = [](const float* s, const float* a) {
        const float best = 0.2f + 0.6f * s[0];
        return -(a[0] - best) * (a[0] - best);
      };
      const SacAgent agent = trainBandit(config, 4000 * actor_interval, uniform, reward, rng);
      for (const float s : {0.0f, 0.25f, 0.5f, 0.75f, 1.0f}) {
        float a = 0.0f;
        agent.act(&s, &a, true, rng);
        EXPECT_NEAR(a, 0.2f + 0.6f * s, 0.06f)
            << "actor interval " << actor_interval << " seed " << seed << " s " << s;
      }
    }
}

// A point on a line must reach x* = 0.7 and stay: x' = x + 0.1 (2a - 1), reward
// -|x' - x*|, 30 steps, gamma 0.9, the time limit is a truncation (done = 0).
struct PointTask {
  static constexpr float kTarget = 0.7f;
  static constexpr int kHorizon = 30;
  static float step(float x, float a) { return x + 0.1f * (2.0f * a - 1.0f); }
  static float reward(float x_next) { return -std::abs(x_next - kTarget); }
  // The best return from x0: full speed towards x*, the last step lands on it.
  static double optimalReturn(double x0) {
    const double d = std::abs(x0 - kTarget);
    double total = 0.0;
    for (int k = 1; k <= kHorizon; ++k) total -= std::max(d - 0.1 * k, 0.0);
    return total;
  }
  static double greedyReturn(const SacAgent& agent, float x0, std::mt19937_64& rng) {
    float x = x0, a = 0.0f;
    double total = 0.0;
    for (int t = 0; t < kHorizon; ++t) {
      agent.act(&x, &a, true, rng);
      x = step(x, a);
      total += reward(x);
    }
    return total;
  }
};

TEST(SacLearning, PointReachesAndHoldsTheTarget) {
  // batch 128, budget 8000 updates (one per environment step, after 300 uniform-random
  // warm-up steps). From x0 = 0, 0.2, ..., 1 the deterministic policy's return must be
  // within 0.3 of the optimum in every episode and within 1.2 in total (the optimum
  // totals -3.7; standing still totals -60), seeds 1..3. (Seen: worst gap 0.15-0.20,
  // totals -4.18 to -4.54 over seeds 1..5; the rest is the entropy bonus, alpha ~0.03.)
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SacConfig config;
    config.state_dim = 1;
    config.action_dim = 1;
    config.gamma = 0.9;
    config.batch_size = 128;
    config.seed = seed;
    SacAgent agent(config);
    ReplayBuffer buffer(100000, 1, 1);
    std::mt19937_64 rng(300 + seed);
    const int warmup = 300, updates = 8000;
    float x = 0.0f, a = 0.0f;
    for (int t = 0; t < warmup + updates; ++t) {
      if (t % PointTask::kHorizon == 0) x = static_cast<float>(uniform01(rng));
      if (t < warmup) {
        a = static_cast<float>(uniform01(rng));
      } else {
        agent.act(&x, &a, false, rng);
      }
      const float x_next = PointTask::step(x, a);
      buffer.add(&x, &a, PointTask::reward(x_next), &x_next, false);
      x = x_next;
      if (t >= warmup) agent.update(buffer, rng);
    }
    double total = 0.0, optimal = 0.0;
    for (const float x0 : {0.0f, 0.2f, 0.4f, 0.6f, 0.8f, 1.0f}) {
      const double got = PointTask::greedyReturn(agent, x0, rng);
      const double best = PointTask::optimalReturn(x0);
      EXPECT_GT(got, best - 0.3) << "seed " << seed << " x0 " << x0;
      total += got;
      optimal += best;
    }
    EXPECT_NEAR(optimal, -3.7, 1e-6);
    EXPECT_GT(total, optimal - 1.2) << "seed " << seed;
  }
}

// ---- determinism and persistence ----------------------------------------------------

TEST(SacDeterminism, SameSeedSameDataGivesBitIdenticalNetworks) {
  // 200 updates each; the data and the sampling RNG are the same
  SacConfig config;
  std::mt19937_64 data_rng(41);
  ReplayBuffer buffer(2000, config.state_dim, config.action_dim);
  fillRandomBuffer(buffer, 2000, data_rng);
  auto train = [&](std::uint64_t seed) {
    SacConfig c = config;
    c.seed = seed;
    SacAgent agent(c);
    std::mt19937_64 rng(7);
    for (int k = 0; k < 200; ++k) agent.update(buffer, rng);
    return agent;
  };
  const SacAgent a = train(1), b = train(1), c = train(2);
  EXPECT_TRUE(sameAgentBits(a, b));
  EXPECT_FALSE(sameBits(a.actor().params(), c.actor().params()));
  EXPECT_FALSE(sameBits(a.critic(0).params(), c.critic(0).params()));
  // and acting is reproducible too
  std::mt19937_64 r1(5), r2(5);
  float s[5] = {0.1f, 0.9f, 2.0f, 0.3f, 0.7f}, x[2], y[2];
  a.act(s, x, false, r1);
  b.act(s, y, false, r2);
  EXPECT_EQ(std::memcmp(x, y, sizeof x), 0);
}

TEST(SacPersistence, SaveLoadContinueEqualsUninterruptedTraining) {
  SacConfig config;
  config.seed = 12;
  std::mt19937_64 data_rng(43);
  ReplayBuffer buffer(3000, config.state_dim, config.action_dim);
  fillRandomBuffer(buffer, 3000, data_rng);
  SacAgent uninterrupted(config);
  std::mt19937_64 rng(9);
  for (int k = 0; k < 60; ++k) uninterrupted.update(buffer, rng);
  // snapshot after 60 updates, through a byte string and through a stream
  const std::string blob = uninterrupted.serialize();
  std::mt19937_64 rng_at_snapshot = rng;
  auto restored = SacAgent::deserialize(blob);
  ASSERT_TRUE(restored) << restored.error();
  EXPECT_TRUE(sameAgentBits(restored.value(), uninterrupted));
  EXPECT_EQ(restored->updates(), 60);
  EXPECT_EQ(restored->serialize(), blob);
  std::stringstream stream;
  ASSERT_TRUE(uninterrupted.save(stream));
  SacAgent via_stream(config);
  ASSERT_EQ(via_stream.load(stream), "");
  // same outputs after load
  float s[5] = {0.3f, -0.2f, 1.5f, 0.0f, 1.0f}, a1[2], a2[2];
  std::mt19937_64 unused(0);
  uninterrupted.act(s, a1, true, unused);
  restored->act(s, a2, true, unused);
  EXPECT_EQ(std::memcmp(a1, a2, sizeof a1), 0);
  EXPECT_EQ(uninterrupted.q(s, a1), restored->q(s, a1));
  // 60 more updates on both: identical to the bit
  SacAgent continued = std::move(restored).value();
  std::mt19937_64 rng_b = rng_at_snapshot, rng_c = rng_at_snapshot;
  for (int k = 0; k < 60; ++k) {
    uninterrupted.update(buffer, rng);
    continued.update(buffer, rng_b);
    via_stream.update(buffer, rng_c);
  }
  EXPECT_TRUE(sameAgentBits(continued, uninterrupted));
  EXPECT_TRUE(sameAgentBits(via_stream, uninterrupted));
  EXPECT_EQ(continued.serialize(), uninterrupted.serialize());
}

// state_scale (input normalisation) is exactly an agent without it on pre-scaled
// states: acting, the critics and every update path, to the bit; it survives a blob.
TEST(SacInputScale, IsTheSameAgentOnPrescaledStatesAndSurvivesABlob) {
  SacConfig plain_config;
  plain_config.seed = 21;
  SacConfig scaled_config = plain_config;
  scaled_config.state_scale = {1.0, 1.0, 0.2, 1.0, 0.5};
  const auto prescale = [&](const float* s, float* out) {
    for (int i = 0; i < 5; ++i) out[i] = static_cast<float>(scaled_config.state_scale[i]) * s[i];
  };
  std::mt19937_64 data_rng(47);
  ReplayBuffer raw(1500, 5, 2), prescaled(1500, 5, 2);
  for (int k = 0; k < 1500; ++k) {
    float s[5], s2[5], a[2], ps[5], ps2[5];
    fillStandardNormal(s, 5, data_rng);
    fillStandardNormal(s2, 5, data_rng);
    for (float& v : a) v = static_cast<float>(uniform01(data_rng));
    const auto r = static_cast<float>(standardNormal(data_rng));
    prescale(s, ps);
    prescale(s2, ps2);
    raw.add(s, a, r, s2, false);
    prescaled.add(ps, a, r, ps2, false);
  }
  SacAgent scaled(scaled_config), plain(plain_config);
  std::mt19937_64 rng_a(3), rng_b(3);
  for (int k = 0; k < 40; ++k) {
    scaled.update(raw, rng_a);
    plain.update(prescaled, rng_b);
  }
  EXPECT_TRUE(sameAgentBits(scaled, plain));
  float s[5] = {0.3f, -0.9f, 7.5f, 0.2f, 1.0f}, ps[5], a1[2], a2[2];
  prescale(s, ps);
  std::mt19937_64 unused(0);
  scaled.act(s, a1, true, unused);
  plain.act(ps, a2, true, unused);
  EXPECT_EQ(std::memcmp(a1, a2, sizeof a1), 0);
  EXPECT_EQ(scaled.q(s, a1), plain.q(ps, a1));

  auto restored = SacAgent::deserialize(scaled.serialize());
  ASSERT_TRUE(restored) << restored.error();
  EXPECT_EQ(restored->config().state_scale, scaled_config.state_scale);
  restored->act(s, a2, true, unused);
  EXPECT_EQ(std::memcmp(a1, a2, sizeof a1), 0);

  // a version-1 blob (written before state_scale: the same bytes without its count)
  // still loads, as an agent without a scale
  const std::string v2 = plain.serialize();
  auto opened = openBlob(v2, "fescycle.rl.sac-agent", 2);
  ASSERT_TRUE(opened) << opened.error();
  std::string payload(opened->payload);
  const std::size_t count_at = 4 + 4 * 4 + 9 * 8 + 8;  // after scalar size, ints, doubles, seed
  ASSERT_EQ(payload.substr(count_at, 4), std::string(4, '\0'));
  payload.erase(count_at, 4);
  auto v1 = SacAgent::deserialize(sealBlob("fescycle.rl.sac-agent", 1, payload));
  ASSERT_TRUE(v1) << v1.error();
  EXPECT_TRUE(v1->config().state_scale.empty());
  EXPECT_TRUE(sameAgentBits(v1.value(), plain));
  EXPECT_EQ(v1->serialize(), v2);

  SacConfig bad = scaled_config;
  bad.state_scale = {1.0, 1.0, 0.2};
  EXPECT_NE(validateSacConfig(bad), "");
  bad.state_scale = {1.0, 1.0, 0.0, 1.0, 1.0};
  EXPECT_NE(validateSacConfig(bad), "");
}

TEST(SacPersistence, DamagedOrMismatchedBlobsAreRejected) {
  SacConfig config;
  SacAgent agent(config);
  const std::string blob = agent.serialize();
  for (const std::size_t keep :
       {std::size_t{0}, std::size_t{16}, blob.size() / 3, blob.size() - 8, blob.size() - 1}) {
    EXPECT_FALSE(SacAgent::deserialize(blob.substr(0, keep))) << "kept " << keep;
  }
  std::string flipped = blob;
  flipped[blob.size() / 2] = static_cast<char>(flipped[blob.size() / 2] ^ 0x01);
  EXPECT_FALSE(SacAgent::deserialize(flipped));
  // load() keeps the agent unchanged on failure, and refuses another architecture
  SacConfig other = config;
  other.action_dim = 3;
  other.state_dim = 6;
  SacAgent three(other);
  const std::string before = three.serialize();
  EXPECT_NE(three.load(blob), "");
  EXPECT_NE(three.load(blob.substr(0, blob.size() - 1)), "");
  EXPECT_EQ(three.serialize(), before);
  // a float agent is not a double agent
  EXPECT_FALSE(BasicSacAgent<double>::deserialize(blob));
}

// ---- replay buffer -------------------------------------------------------------------

TEST(SacReplayBuffer, RingOverwritesOldestAndSamplesUniformly) {
  ReplayBuffer buffer(4, 2, 1);
  for (int k = 0; k < 6; ++k) {
    const float s[2] = {static_cast<float>(k), 0.0f}, a = 0.5f, s2[2] = {0.0f, 1.0f};
    buffer.add(s, &a, static_cast<float>(k), s2, k == 5);
  }
  EXPECT_EQ(buffer.size(), 4);
  // rewards 2, 3, 4, 5 remain (0 and 1 were overwritten)
  std::vector<int> seen(6, 0);
  Batch batch(2, 1, 4000);
  std::mt19937_64 rng(1);
  buffer.sample(4000, rng, batch);
  EXPECT_EQ(batch.size, 4000);
  for (Eigen::Index k = 0; k < 4000; ++k) {
    const int r = static_cast<int>(batch.rewards(k));
    ASSERT_GE(r, 2);
    ASSERT_LE(r, 5);
    ++seen[r];
    EXPECT_EQ(batch.states(0, k), static_cast<float>(r));
    EXPECT_EQ(batch.dones(k), r == 5 ? 1.0f : 0.0f);
  }
  for (int r = 2; r <= 5; ++r) EXPECT_NEAR(seen[r], 1000, 120) << r;  // ~4 sigma
  EXPECT_THROW(ReplayBuffer(10, 9, 1), std::invalid_argument);
  EXPECT_THROW(ReplayBuffer(10, 8, 5), std::invalid_argument);
}

// ---- allocation-free acting and updating ---------------------------------------------

#if defined(FES_COUNT_ALLOCATIONS)
TEST(SacAllocation, UpdateActAndQDoNotAllocate) {
  for (const int n : {2, 3}) {
    SacConfig config;
    config.state_dim = 3 + n;
    config.action_dim = n;
    SacAgent agent(config);
    ReplayBuffer buffer(1000, config.state_dim, n);
    std::mt19937_64 rng(3);
    fillRandomBuffer(buffer, 1000, rng);
    agent.update(buffer, rng);  // warm (first-call paths, e.g. Eigen's cache-size query)
    float s[6] = {0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f}, a[3];
    agent.act(s, a, false, rng);
    g_allocations = 0;
    g_counting = true;
    for (int k = 0; k < 5; ++k) agent.update(buffer, rng);
    agent.act(s, a, false, rng);
    agent.act(s, a, true, rng);
    const double q = agent.q(s, a);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << "n = " << n;
    EXPECT_TRUE(std::isfinite(q));
    // the counter works: a vector allocates
    g_counting = true;
    std::vector<float>* v = new std::vector<float>(100);
    g_counting = false;
    delete v;
    EXPECT_GE(g_allocations.load(), 2);
  }
}
#endif

}  // namespace
}  // namespace fes::rl
