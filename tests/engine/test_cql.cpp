// Conservative Q-Learning on top of SAC: weight 0 is SAC to the bit; the conservative
// term's value against an independent recomputation from its samples, and its gradient
// against central finite differences (double); on a synthetic offline dataset with a
// known answer CQL keeps out-of-data actions below the data's while plain SAC
// overestimates them; determinism, fromSac, blob round trips; the offline loop's
// options, errors, cancellation and statistics; allocation-free updates.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "../support/allocation_counter.h"
#include "model/cycling_model.h"
#include "rl/cql.h"
#include "rl/nn_squashed_gaussian.h"
#include "rl/offline_finetune.h"
#include "rl/rng.h"
#include "setup/setup.h"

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
    batch.set(k, s.data(), a.data(), standardNormal(rng), s2.data(), false);
  }
  batch.size = size;
}

std::vector<LegTransition> randomTransitions(int count, int state_dim, int action_dim,
                                             std::mt19937_64& rng) {
  std::vector<LegTransition> out(count);
  for (LegTransition& t : out) {
    fillStandardNormal(t.state.values.data(), state_dim, rng);
    fillStandardNormal(t.next_state.values.data(), state_dim, rng);
    for (int i = 0; i < action_dim; ++i) t.action[i] = static_cast<float>(uniform01(rng));
    t.reward = static_cast<float>(standardNormal(rng));
  }
  return out;
}

void fillBuffer(ReplayBuffer& buffer, const std::vector<LegTransition>& data) {
  for (const LegTransition& t : data) {
    buffer.add(t.state.values.data(), t.action.data(), t.reward, t.next_state.values.data(), false);
  }
}

template <class Scalar>
bool sameBits(const VectorX<Scalar>& a, const VectorX<Scalar>& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(Scalar) * static_cast<std::size_t>(a.size())) == 0;
}

double relativeError(double analytic, double numeric, double floor) {
  return std::abs(analytic - numeric) / std::max(std::abs(analytic) + std::abs(numeric), floor);
}

SacConfig smallConfig() {
  SacConfig c;
  c.state_dim = 3;
  c.action_dim = 2;
  c.hidden = 16;
  c.batch_size = 8;
  c.seed = 3;
  c.initial_alpha = 0.3;
  return c;
}

// ---- weight 0 is SAC ---------------------------------------------------------------------

TEST(CqlReducesToSac, WeightZeroGivesBitIdenticalAgents) {
  // the full conservative computation runs (samples, critic passes, zero-weighted
  // gradients), but its samples come from the CQL agent's own generator: 30 updates in
  // float (default shapes) and 30 in double leave every SAC bit as plain SAC's
  {
    SacConfig config;
    config.seed = 21;
    std::mt19937_64 data_rng(5);
    ReplayBuffer buffer(3000, config.state_dim, config.action_dim);
    fillBuffer(buffer, randomTransitions(3000, config.state_dim, config.action_dim, data_rng));
    SacAgent sac(config);
    CqlConfig cql;
    cql.weight = 0.0;
    CqlAgent zero(config, cql);
    std::mt19937_64 rng_a(9), rng_b(9);
    for (int k = 0; k < 30; ++k) {
      const UpdateStats a = sac.update(buffer, rng_a);
      const UpdateStats b = zero.update(buffer, rng_b);
      ASSERT_EQ(a.critic_loss, b.critic_loss) << k;
      ASSERT_EQ(a.actor_loss, b.actor_loss) << k;
    }
    EXPECT_NE(zero.lastCqlStats().gap[0], 0.0);  // the term was evaluated
    EXPECT_EQ(zero.lastCqlStats().penalty, 0.0);
    EXPECT_EQ(zero.sacBlob(), sac.serialize());  // every SAC field, to the bit
  }
  {
    const SacConfig config = smallConfig();
    BasicSacAgent<double> sac(config);
    CqlConfig cql;
    cql.weight = 0.0;
    cql.samples = 3;
    BasicCqlAgent<double> zero(config, cql);
    std::mt19937_64 rng(13);
    BasicBatch<double> batch(config.state_dim, config.action_dim, config.batch_size);
    for (int k = 0; k < 30; ++k) {
      fillRandomBatch(batch, config.batch_size, rng);
      sac.updateOnBatch(batch);
      zero.updateOnBatch(batch);
    }
    EXPECT_TRUE(sameBits(sac.actor().params(), zero.actor().params()));
    EXPECT_TRUE(sameBits(sac.critic(0).params(), zero.critic(0).params()));
    EXPECT_TRUE(sameBits(sac.critic(1).params(), zero.critic(1).params()));
    EXPECT_EQ(zero.sacBlob(), sac.serialize());
  }
}

// ---- the conservative term: value and gradient ---------------------------------------------

// Q_i(s, a) of one column, on its own workspace.
double criticValue(const Mlp<double>& critic, const VectorX<double>& input) {
  MlpWorkspace<double> ws(critic, 1);
  ws.input().col(0) = input;
  critic.forward(ws, 1);
  return ws.output(1)(0, 0);
}

// log pi(a|s) recomputed from the action alone: u = logit(a), eps = (u - mu) / sigma.
double logPolicyDensity(const BasicSacAgent<double>& agent, const VectorX<double>& state,
                        const VectorX<double>& action) {
  const int n = agent.config().action_dim;
  MlpWorkspace<double> ws(agent.actor(), 1);
  ws.input().col(0) = state;
  agent.actor().forward(ws, 1);
  double log_pi = 0.0;
  for (int i = 0; i < n; ++i) {
    const double mu = ws.output(1)(i, 0);
    const double log_sigma =
        std::clamp(ws.output(1)(n + i, 0), agent.config().log_std_min, agent.config().log_std_max);
    const double u = std::log(action(i) / (1.0 - action(i)));
    const double eps = (u - mu) / std::exp(log_sigma);
    // Gaussian in u, times |du/da| = 1 / (a (1 - a))
    log_pi += -0.5 * eps * eps - log_sigma - 0.5 * std::log(2.0 * std::numbers::pi) -
              std::log(action(i) * (1.0 - action(i)));
  }
  return log_pi;
}

TEST(CqlTerm, ValueMatchesAnIndependentRecomputationFromItsSamples) {
  // T (log sum_k exp((Q(s, a_k) - log q_k) / T) - log 3N) - Q(s, a_data), per state and
  // critic, recomputed column by column in long double; the log densities recomputed
  // from the sampled actions (uniform: 0; policy: log pi(a|s) or log pi(a|s'))
  const SacConfig config = smallConfig();
  for (const double temperature : {1.0, 0.5}) {
    CqlConfig cql;
    cql.weight = 1.3;
    cql.samples = 3;
    cql.temperature = temperature;
    BasicCqlAgent<double> agent(config, cql);
    std::mt19937_64 rng(17);
    BasicBatch<double> batch(3, 2, 8);
    fillRandomBatch(batch, 8, rng);
    agent.drawNoise(8);
    agent.computeTargets(batch);
    agent.criticGradients(batch);
    const CqlStats stats = agent.lastCqlStats();
    const Eigen::Index b = agent.sampledStates(), k_count = 3 * cql.samples;
    ASSERT_EQ(b, 8);
    const MatrixX<double>& inputs = agent.sampleInputs();
    const RowVectorX<double>& log_q = agent.sampleLogDensity();
    double worst_log_q = 0.0;
    for (Eigen::Index k = 0; k < k_count; ++k) {
      for (Eigen::Index s = 0; s < b; ++s) {
        const Eigen::Index col = k * b + s;
        const VectorX<double> action = inputs.col(col).tail(2);
        EXPECT_EQ(inputs.col(col).head(3), batch.states.col(s)) << col;
        ASSERT_TRUE(action.minCoeff() >= 0.0 && action.maxCoeff() < 1.0);
        double expected = 0.0;  // uniform on [0, 1]^2
        if (k >= cql.samples) {
          const VectorX<double> from =
              k < 2 * cql.samples ? batch.states.col(s) : batch.next_states.col(s);
          expected = logPolicyDensity(agent, from, action);
        }
        worst_log_q = std::max(worst_log_q, std::abs(log_q(col) - expected));
      }
    }
    EXPECT_LT(worst_log_q, 1e-9);
    double penalty = 0.0;
    for (int i = 0; i < 2; ++i) {
      long double gap = 0.0L;
      for (Eigen::Index s = 0; s < b; ++s) {
        long double sum = 0.0L;
        for (Eigen::Index k = 0; k < k_count; ++k) {
          const Eigen::Index col = k * b + s;
          sum += std::exp(static_cast<long double>(
              (criticValue(agent.critic(i), inputs.col(col)) - log_q(col)) / temperature));
        }
        VectorX<double> data_input(5);
        data_input << batch.states.col(s), batch.actions.col(s);
        gap += temperature * (std::log(sum) - std::log(static_cast<long double>(k_count))) -
               criticValue(agent.critic(i), data_input);
      }
      EXPECT_NEAR(stats.gap[i], static_cast<double>(gap / b), 1e-12) << "T " << temperature;
      penalty += cql.weight * static_cast<double>(gap / b);
    }
    EXPECT_NEAR(stats.penalty, penalty, 1e-12);
    std::printf("T %.1f: gaps %.6f %.6f, penalty %.6f\n", temperature, stats.gap[0], stats.gap[1],
                stats.penalty);
  }
}

TEST(CqlTerm, GradientMatchesCentralFiniteDifferences) {
  // the conservative term alone: the critic loss of a weight-w agent minus that of a
  // weight-0 twin (same weights, targets and Bellman terms) is the term's gradient; its
  // value is CqlStats::penalty (which the critic loss includes). With the samples frozen,
  // against central differences of the penalty (h = 1e-5), every parameter of both
  // critics, for T = 1 and T = 0.5
  const SacConfig config = smallConfig();
  for (const double temperature : {1.0, 0.5}) {
    CqlConfig cql;
    cql.weight = 1.3;
    cql.samples = 3;
    cql.temperature = temperature;
    BasicCqlAgent<double> agent(config, cql);
    CqlConfig none = cql;
    none.weight = 0.0;
    BasicCqlAgent<double> twin(config, none);
    std::mt19937_64 rng(19);
    BasicBatch<double> batch(3, 2, 8);
    fillRandomBatch(batch, 8, rng);
    for (BasicCqlAgent<double>* a : {&agent, &twin}) {
      a->drawNoise(8);
      a->computeTargets(batch);
      a->criticGradients(batch);  // draws the samples, which stay frozen from here on
      a->freezeSamples(true);
    }
    auto penalty = [&]() {
      agent.criticGradients(batch);
      return agent.lastCqlStats().penalty;
    };
    const double loss_difference = agent.criticGradients(batch) - twin.criticGradients(batch);
    EXPECT_NEAR(loss_difference, agent.lastCqlStats().penalty, 1e-12);
    const double h = 1e-5;
    for (int i = 0; i < 2; ++i) {
      const VectorX<double> analytic = agent.criticGradient(i) - twin.criticGradient(i);
      double worst = 0.0;
      for (Eigen::Index k = 0; k < agent.critic(i).numParams(); ++k) {
        const double saved = agent.critic(i).params()(k);
        agent.critic(i).params()(k) = saved + h;
        const double plus = penalty();
        agent.critic(i).params()(k) = saved - h;
        const double minus = penalty();
        agent.critic(i).params()(k) = saved;
        // the differences carry ~1e-11 of rounding: gradients below 1e-6 (1e-4 of the
        // largest) compare absolutely
        worst = std::max(worst, relativeError(analytic(k), (plus - minus) / (2 * h), 1e-6));
      }
      EXPECT_LT(worst, 1e-4) << "critic " << i << ", T " << temperature;
      EXPECT_GT(analytic.cwiseAbs().maxCoeff(), 1e-2);  // not trivially zero
      // shifting Q by a constant moves the soft maximum and the data term alike: no
      // gradient reaches the output bias
      EXPECT_LT(std::abs(analytic(analytic.size() - 1)), 1e-12);
      std::printf("T %.1f critic %d: worst relative error %.2e over %ld parameters\n", temperature,
                  i, worst, static_cast<long>(agent.critic(i).numParams()));
    }
  }
}

// ---- a synthetic offline dataset with a known answer ----------------------------------------

// One-dimensional contexts s ~ U[0, 1] (s' drawn afresh, done = 0, gamma 0.9) and
// reward sin(pi a), whatever s: the best action is 0.5, r(0.3) = 0.81, r(0.9) = 0.31.
// The data only holds actions in [0.2, 0.4], where the reward rises (0.59 .. 0.95): a
// critic that extrapolates that rise beyond the data overestimates the far actions.
struct NarrowData {
  static constexpr double kGamma = 0.9;
  static float reward(float a) { return static_cast<float>(std::sin(std::numbers::pi * a)); }
  static std::vector<LegTransition> make(int count, std::mt19937_64& rng) {
    std::vector<LegTransition> out(count);
    for (LegTransition& t : out) {
      t.state.values[0] = static_cast<float>(uniform01(rng));
      t.next_state.values[0] = static_cast<float>(uniform01(rng));
      t.action[0] = static_cast<float>(0.3 + 0.1 * (2.0 * uniform01(rng) - 1.0));
      t.reward = reward(t.action[0]);
    }
    return out;
  }
};

struct QProfile {
  double q_data = 0.0;  // mean min(Q1, Q2) over s in {0.25, 0.5, 0.75}, a in {0.25, 0.3, 0.35}
  double q_far_max = -1e300;  // max over the same s and a in {0.7, 0.8, 0.9, 1.0}
  double q_low_max = -1e300;  // ... a in {0, 0.05, 0.1}
  double action = 0.0;        // mean deterministic action over those s
};

QProfile profile(const SacAgent& agent) {
  QProfile p;
  std::mt19937_64 unused(0);
  const float states[3] = {0.25f, 0.5f, 0.75f};
  for (const float s : states) {
    for (const float a : {0.25f, 0.3f, 0.35f}) p.q_data += agent.q(&s, &a) / 9.0;
    for (const float a : {0.7f, 0.8f, 0.9f, 1.0f})
      p.q_far_max = std::max(p.q_far_max, agent.q(&s, &a));
    for (const float a : {0.0f, 0.05f, 0.1f}) p.q_low_max = std::max(p.q_low_max, agent.q(&s, &a));
    float a = 0.0f;
    agent.act(&s, &a, true, unused);
    p.action += a / 3.0;
  }
  return p;
}

TEST(CqlOffline, KeepsOutOfDataActionsBelowTheDataWhereSacOverestimatesThem) {
  // 2,000 transitions, 2 x 32 ReLU, batch 64, 2,000 gradient steps from the same fresh
  // agent, seeds 1..3. The truth orders Q(s, 0.9) = Q(s, 0.3) - 0.5 (same continuation).
  // CQL (the default CqlConfig) keeps every far action (0.7..1) at least 3 below the
  // data's mean Q and the low ones (0..0.1) at least 0.5 below; its policy stays at the
  // data's action. SAC (weight 0) puts a far action more than 0.75 above the data, the
  // wrong order, and its policy leaves the data. Measured (seeds 1..3): CQL far - data
  // -4.9 / -5.4 / -5.9, low - data -0.86 / -1.37 / -1.15, action 0.304 / 0.307 / 0.311;
  // SAC far - data +1.46 / +1.76 / +1.51, action 0.94. (CQL picks the data's centre, not
  // its best edge 0.4: it stays close to the data's own actions, see CQL.md.)
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SacConfig config;
    config.state_dim = 1;
    config.action_dim = 1;
    config.hidden = 32;
    config.batch_size = 64;
    config.gamma = NarrowData::kGamma;
    config.seed = seed;
    std::mt19937_64 data_rng(100 + seed);
    const std::vector<LegTransition> data = NarrowData::make(2000, data_rng);
    const std::string fresh = SacAgent(config).serialize();
    QProfile got[2];
    for (const int with_cql : {0, 1}) {
      OfflineFineTuneOptions options;
      options.gradient_steps = 2000;
      options.seed = seed;
      options.cql.weight = with_cql ? CqlConfig{}.weight : 0.0;  // else the defaults
      auto result = fineTuneOffline(fresh, data, 1, 1, options);
      ASSERT_TRUE(result) << result.error();
      const SacAgent agent = SacAgent::deserialize(result->agent).value();
      got[with_cql] = profile(agent);
      const QProfile& p = got[with_cql];
      std::printf("seed %d %s: Q data %.3f, far max %.3f, low max %.3f, action %.3f, gap %.3f\n",
                  static_cast<int>(seed), with_cql ? "CQL" : "SAC", p.q_data, p.q_far_max,
                  p.q_low_max, p.action, result->stats.back().gap);
    }
    const QProfile& sac = got[0];
    const QProfile& cql = got[1];
    EXPECT_LT(cql.q_far_max, cql.q_data - 3.0) << "seed " << seed;
    EXPECT_LT(cql.q_low_max, cql.q_data - 0.5) << "seed " << seed;
    EXPECT_GT(cql.action, 0.25) << "seed " << seed;
    EXPECT_LT(cql.action, 0.4) << "seed " << seed;
    EXPECT_GT(sac.q_far_max, sac.q_data + 0.75) << "seed " << seed;
    EXPECT_GT(sac.action, 0.8) << "seed " << seed;
  }
}

// ---- serialisation and determinism ---------------------------------------------------------

TEST(CqlPersistence, FromSacPreservesTheModelBasedAgentExactly) {
  SacConfig config;
  config.seed = 8;
  SacAgent sac(config);
  std::mt19937_64 rng(3);
  ReplayBuffer buffer(1000, config.state_dim, config.action_dim);
  fillBuffer(buffer, randomTransitions(1000, config.state_dim, config.action_dim, rng));
  for (int k = 0; k < 25; ++k) sac.update(buffer, rng);  // non-trivial optimiser states
  const std::string blob = sac.serialize();
  auto cql = CqlAgent::fromSac(blob, CqlConfig{});
  ASSERT_TRUE(cql) << cql.error();
  EXPECT_EQ(cql->sacBlob(), blob);  // config, networks, targets, Adam, log alpha, RNG
  EXPECT_TRUE(sameBits(cql->actor().params(), sac.actor().params()));
  EXPECT_TRUE(sameBits(cql->critic(1).params(), sac.critic(1).params()));
  EXPECT_TRUE(sameBits(cql->targetCritic(0).params(), sac.targetCritic(0).params()));
  EXPECT_EQ(cql->updates(), 25);
  EXPECT_EQ(cql->logAlpha(), sac.logAlpha());
  // errors name what is wrong
  auto damaged = CqlAgent::fromSac(blob.substr(0, blob.size() - 3), CqlConfig{});
  ASSERT_FALSE(damaged);
  EXPECT_NE(damaged.error().find("model-based agent"), std::string::npos) << damaged.error();
  CqlConfig bad;
  bad.samples = 0;
  auto invalid = CqlAgent::fromSac(blob, bad);
  ASSERT_FALSE(invalid);
  EXPECT_NE(invalid.error().find("samples"), std::string::npos) << invalid.error();
  EXPECT_FALSE(CqlAgent::fromSac(cql->serialize(), CqlConfig{}));  // a CQL blob is not SAC's
}

// A model-based agent with state_scale keeps it through fine-tuning: CQL on raw states
// is CQL of the plain agent on pre-scaled states (its own sampling paths included).
TEST(CqlInputScale, FineTuningKeepsTheModelBasedAgentsInputScale) {
  SacConfig plain_config;
  plain_config.seed = 9;
  SacConfig scaled_config = plain_config;
  scaled_config.state_scale = {1.0, 1.0, 0.2, 1.0, 1.0};
  std::mt19937_64 rng(5);
  std::vector<LegTransition> raw = randomTransitions(600, 5, 2, rng), prescaled = raw;
  for (LegTransition& t : prescaled) {
    t.state.values[2] *= 0.2f;
    t.next_state.values[2] *= 0.2f;
  }
  ReplayBuffer raw_buffer(600, 5, 2), prescaled_buffer(600, 5, 2);
  fillBuffer(raw_buffer, raw);
  fillBuffer(prescaled_buffer, prescaled);
  auto scaled_blob = CqlAgent::fromSac(SacAgent(scaled_config).serialize(), CqlConfig{});
  auto plain_blob = CqlAgent::fromSac(SacAgent(plain_config).serialize(), CqlConfig{});
  ASSERT_TRUE(scaled_blob && plain_blob);
  CqlAgent scaled = std::move(scaled_blob).value(), plain = std::move(plain_blob).value();
  std::mt19937_64 rng_a(4), rng_b(4);
  for (int k = 0; k < 15; ++k) {
    scaled.update(raw_buffer, rng_a);
    plain.update(prescaled_buffer, rng_b);
  }
  EXPECT_TRUE(sameBits(scaled.actor().params(), plain.actor().params()));
  EXPECT_TRUE(sameBits(scaled.critic(0).params(), plain.critic(0).params()));
  EXPECT_TRUE(sameBits(scaled.critic(1).params(), plain.critic(1).params()));
  auto restored = CqlAgent::deserialize(scaled.serialize());
  ASSERT_TRUE(restored) << restored.error();
  EXPECT_EQ(restored->config().state_scale, scaled_config.state_scale);
}

TEST(CqlPersistence, BlobRoundTripsAndContinuesToTheBit) {
  SacConfig config;
  config.state_dim = 6;
  config.action_dim = 3;
  config.batch_size = 64;
  CqlConfig cql;
  cql.weight = 3.0;
  cql.samples = 5;
  cql.temperature = 0.7;
  cql.seed = 44;
  CqlAgent agent(config, cql);
  std::mt19937_64 rng(2);
  ReplayBuffer buffer(800, 6, 3);
  fillBuffer(buffer, randomTransitions(800, 6, 3, rng));
  for (int k = 0; k < 20; ++k) agent.update(buffer, rng);
  const std::string blob = agent.serialize();
  auto restored = CqlAgent::deserialize(blob);
  ASSERT_TRUE(restored) << restored.error();
  EXPECT_EQ(restored->serialize(), blob);
  EXPECT_EQ(restored->cqlConfig().samples, 5);
  EXPECT_EQ(restored->cqlConfig().temperature, 0.7);
  EXPECT_EQ(restored->config().action_dim, 3);
  CqlAgent continued = std::move(restored).value();
  std::mt19937_64 rng_b = rng;
  for (int k = 0; k < 20; ++k) {
    agent.update(buffer, rng);
    continued.update(buffer, rng_b);
  }
  EXPECT_EQ(continued.serialize(), agent.serialize());
  // damaged blobs and SAC blobs are refused
  EXPECT_FALSE(CqlAgent::deserialize(blob.substr(0, blob.size() / 2)));
  std::string flipped = blob;
  flipped[blob.size() / 3] = static_cast<char>(flipped[blob.size() / 3] ^ 0x10);
  EXPECT_FALSE(CqlAgent::deserialize(flipped));
  EXPECT_FALSE(CqlAgent::deserialize(agent.sacBlob()));
  EXPECT_FALSE(BasicCqlAgent<double>::deserialize(blob));
}

TEST(CqlDeterminism, SameSeedGivesAnIdenticalBlobAndAnotherSeedDoesNot) {
  SacConfig config;
  config.batch_size = 64;
  std::mt19937_64 rng(6);
  const std::vector<LegTransition> data = randomTransitions(600, 5, 2, rng);
  const std::string model_based = SacAgent(config).serialize();
  OfflineFineTuneOptions options;
  options.gradient_steps = 150;
  options.seed = 3;
  const auto a = fineTuneOffline(model_based, data, 5, 2, options).value();
  const auto b = fineTuneOffline(model_based, data, 5, 2, options).value();
  options.seed = 4;
  const auto c = fineTuneOffline(model_based, data, 5, 2, options).value();
  EXPECT_EQ(a.agent, b.agent);
  EXPECT_EQ(a.cql_agent, b.cql_agent);
  EXPECT_NE(a.agent, c.agent);
  EXPECT_NE(a.agent, model_based);
  ASSERT_EQ(a.stats.size(), b.stats.size());
  for (std::size_t k = 0; k < a.stats.size(); ++k) {
    EXPECT_EQ(a.stats[k].critic_loss, b.stats[k].critic_loss);
    EXPECT_EQ(a.stats[k].gap, b.stats[k].gap);
  }
}

// ---- the offline loop ----------------------------------------------------------------------

TEST(OfflineFineTune, ReportsBlocksProgressAndStopsOnCancel) {
  SacConfig config;
  config.batch_size = 64;
  std::mt19937_64 rng(7);
  const std::vector<LegTransition> data = randomTransitions(500, 5, 2, rng);
  const std::string model_based = SacAgent(config).serialize();
  OfflineFineTuneOptions options;
  options.gradient_steps = 250;
  std::vector<int> calls;
  options.progress = [&](int step, int steps, const OfflineStepStats& block) {
    EXPECT_EQ(steps, 250);
    EXPECT_EQ(block.step, step);
    calls.push_back(step);
  };
  const auto r = fineTuneOffline(model_based, data, 5, 2, options).value();
  EXPECT_EQ(r.steps, 250);
  EXPECT_FALSE(r.cancelled);
  EXPECT_EQ(calls, (std::vector<int>{100, 200, 250}));
  ASSERT_EQ(r.stats.size(), 3u);
  for (const OfflineStepStats& s : r.stats) {
    EXPECT_TRUE(std::isfinite(s.critic_loss) && std::isfinite(s.gap) && s.alpha > 0.0);
  }
  EXPECT_GT(r.wall_s, 0.0);
  EXPECT_EQ(SacAgent::deserialize(r.agent)->updates(), 250);
  EXPECT_EQ(CqlAgent::deserialize(r.cql_agent)->sacBlob(), r.agent);
  // cancelled from the first progress call: stops before step 101
  std::atomic<bool> cancel{false};
  options.cancel = &cancel;
  options.progress = [&](int, int, const OfflineStepStats&) { cancel = true; };
  const auto stopped = fineTuneOffline(model_based, data, 5, 2, options).value();
  EXPECT_TRUE(stopped.cancelled);
  EXPECT_EQ(stopped.steps, 100);
  EXPECT_EQ(SacAgent::deserialize(stopped.agent)->updates(), 100);
}

TEST(OfflineFineTune, RejectsBadInputWithAClearMessage) {
  SacConfig config;
  config.batch_size = 32;
  std::mt19937_64 rng(8);
  const std::vector<LegTransition> data = randomTransitions(50, 5, 2, rng);
  const std::string blob = SacAgent(config).serialize();
  auto message = [](const Result<OfflineFineTuneResult>& r) {
    return r ? std::string("(accepted)") : r.error();
  };
  auto contains = [&](const Result<OfflineFineTuneResult>& r, const std::string& what) {
    return message(r).find(what) != std::string::npos;
  };
  const auto empty = fineTuneOffline(blob, {}, 5, 2);
  EXPECT_TRUE(contains(empty, "no transitions")) << message(empty);
  const auto mismatch = fineTuneOffline(blob, data, 6, 3);
  EXPECT_TRUE(contains(mismatch, "state_dim 6")) << message(mismatch);
  const auto too_big = fineTuneOffline(blob, data, 9, 2);
  EXPECT_TRUE(contains(too_big, "outside")) << message(too_big);
  const auto damaged = fineTuneOffline(blob.substr(1), data, 5, 2);
  EXPECT_TRUE(contains(damaged, "model-based agent")) << message(damaged);
  OfflineFineTuneOptions options;
  options.gradient_steps = 0;
  EXPECT_TRUE(contains(fineTuneOffline(blob, data, 5, 2, options), "gradient_steps"));
  for (const int steps : {0, 201}) {
    options = {};
    options.return_steps = steps;
    EXPECT_TRUE(contains(fineTuneOffline(blob, data, 5, 2, options),
                         "return_steps = " + std::to_string(steps)));
  }
  options = {};
  options.cql.temperature = 0.0;
  EXPECT_TRUE(contains(fineTuneOffline(blob, data, 5, 2, options), "temperature"));
  std::vector<LegTransition> broken = data;
  broken[17].reward = NAN;
  const auto nan = fineTuneOffline(blob, broken, 5, 2);
  EXPECT_TRUE(contains(nan, "transition 17")) << message(nan);
}

TEST(OfflineFineTune, FineTunedPatternIsTheSameThresholdExtraction) {
  // the fine-tuned agent's pattern is extractPattern of its deterministic policy
  const CyclingModel model = CyclingModel::build(fes::Setup{}).value();
  SacConfig config;
  config.seed = 2;
  const SacAgent agent(config);
  CyclingEnvConfig env;
  env.muscles = 2;
  auto extracted = fineTunedPattern(agent.serialize(), model, env);
  ASSERT_TRUE(extracted) << extracted.error();
  std::mt19937_64 unused(0);
  const Policy policy = [&](const float* s, float* a) { agent.act(s, a, true, unused); };
  const ExtractedPattern direct = extractPattern(model, env, policy);
  EXPECT_EQ(extracted->pattern.name, "fine-tuned");
  EXPECT_EQ(extracted->pattern.muscles, direct.pattern.muscles);
  EXPECT_EQ(extracted->curve.intensity, direct.curve.intensity);
  env.muscles = 3;
  const auto wrong = fineTunedPattern(agent.serialize(), model, env);
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().find("muscles"), std::string::npos) << wrong.error();
}

TEST(OfflineFineTune, FineTunedPatternOnStatesIsTheSameExtractionOnTheRecordedStates) {
  SacConfig config;
  config.seed = 2;
  const SacAgent agent(config);
  std::mt19937_64 rng(4);
  const auto states = randomTransitions(400, 5, 2, rng);
  auto extracted = fineTunedPatternOnStates(agent.serialize(), 2, states);
  ASSERT_TRUE(extracted) << extracted.error();
  std::mt19937_64 unused(0);
  const Policy policy = [&](const float* s, float* a) { agent.act(s, a, true, unused); };
  const ExtractedPattern direct = extractPatternOnStates(policy, 2, states);
  EXPECT_EQ(extracted->pattern.name, "fine-tuned");
  EXPECT_EQ(extracted->pattern.muscles, direct.pattern.muscles);
  EXPECT_EQ(extracted->curve.intensity, direct.curve.intensity);
  const auto wrong = fineTunedPatternOnStates(agent.serialize(), 3, states);
  ASSERT_FALSE(wrong);
  EXPECT_NE(wrong.error().find("muscles"), std::string::npos) << wrong.error();
}

// ---- allocation-free updates ----------------------------------------------------------------

#if defined(FES_COUNT_ALLOCATIONS)
TEST(CqlAllocation, UpdatesDoNotAllocate) {
  for (const int n : {2, 3}) {
    SacConfig config;
    config.state_dim = 3 + n;
    config.action_dim = n;
    CqlAgent agent(config, CqlConfig{});
    std::mt19937_64 rng(3);
    ReplayBuffer buffer(1000, config.state_dim, n);
    fillBuffer(buffer, randomTransitions(1000, config.state_dim, n, rng));
    agent.update(buffer, rng);  // warm (first-call paths)
    Batch small(config.state_dim, n, config.batch_size);
    buffer.sample(100, rng, small);
    g_allocations = 0;
    g_counting = true;
    for (int k = 0; k < 3; ++k) agent.update(buffer, rng);
    agent.updateOnBatch(small);  // a smaller batch uses the same buffers
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << "n = " << n;
    EXPECT_TRUE(std::isfinite(agent.lastCqlStats().penalty));
  }
}
#endif

}  // namespace
}  // namespace fes::rl
