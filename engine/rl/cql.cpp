#include "rl/cql.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "rl/nn_squashed_gaussian.h"
#include "rl/rng.h"

namespace fes::rl {

namespace {

constexpr std::string_view kCqlTag = "fescycle.rl.cql-agent";
constexpr std::uint32_t kCqlVersion = 2;  // 2: the SAC part has state_scale
// the sample stream differs from the SAC noise stream even when both seeds are equal
constexpr std::uint64_t kSampleSeedSalt = 0xc2b2ae3d27d4eb4full;

const CqlConfig& validated(const CqlConfig& config) {
  const std::string problem = validateCqlConfig(config);
  if (!problem.empty()) throw std::invalid_argument("CqlConfig: " + problem);
  return config;
}

}  // namespace

std::string validateCqlConfig(const CqlConfig& c) {
  if (!(c.weight >= 0.0 && c.weight <= 1e6)) return "weight outside [0, 1e6]";
  if (c.samples < 1 || c.samples > 64) return "samples outside [1, 64]";
  if (!(c.temperature > 0.0 && c.temperature <= 1e6)) return "temperature outside (0, 1e6]";
  return {};
}

template <class Scalar>
BasicCqlAgent<Scalar>::BasicCqlAgent(const SacConfig& sac, const CqlConfig& cql)
    : BasicCqlAgent(Base(sac), cql) {}

template <class Scalar>
BasicCqlAgent<Scalar>::BasicCqlAgent(const Base& sac, const CqlConfig& cql)
    : Base(sac),
      cql_(validated(cql)),
      sample_rng_(cql.seed ^ kSampleSeedSalt),
      actor_ws_(this->actor(), 2 * Eigen::Index{sac.config().batch_size}),
      ws_{{this->makeCriticWorkspace(3 * cql.samples * Eigen::Index{sac.config().batch_size}),
           this->makeCriticWorkspace(3 * cql.samples * Eigen::Index{sac.config().batch_size})}} {
  const Eigen::Index b = this->config().batch_size, n = this->config().action_dim;
  const Eigen::Index policy_columns = 2 * cql.samples * b, sampled = 3 * cql.samples * b;
  policy_out_ = Matrix::Zero(2 * n, policy_columns);
  noise_ = Matrix::Zero(n, policy_columns);
  actions_ = Matrix::Zero(n, policy_columns);
  sigma_noise_ = Matrix::Zero(n, policy_columns);
  sampler_scratch_ = Matrix::Zero(n, policy_columns);
  log_density_ = RowVector::Zero(sampled);
  weights_ = RowVector::Zero(sampled);
  max_ = VectorX<Scalar>::Zero(b);
  sum_ = VectorX<Scalar>::Zero(b);
}

template <class Scalar>
Result<BasicCqlAgent<Scalar>> BasicCqlAgent<Scalar>::fromSac(std::string_view sac_blob,
                                                             const CqlConfig& cql) {
  if (const std::string problem = validateCqlConfig(cql); !problem.empty()) {
    return Error{"CqlConfig: " + problem};
  }
  auto sac = Base::deserialize(sac_blob);
  if (!sac) return Error{"model-based agent: " + sac.error()};
  return BasicCqlAgent(sac.value(), cql);
}

// ---- the conservative term ------------------------------------------------------------

template <class Scalar>
void BasicCqlAgent<Scalar>::drawSamples(const BatchType& batch, Eigen::Index b) {
  const SacConfig& c = this->config();
  const Eigen::Index sd = c.state_dim, n = c.action_dim, samples = cql_.samples;
  const Eigen::Index sampled = 3 * samples * b, policy_columns = 2 * samples * b;
  Matrix& input = ws_[0].input();
  // states: every sampled action is valued at the batch's own s (also those from pi(.|s'))
  for (Eigen::Index k = 0; k < 3 * samples; ++k) {
    input.block(0, k * b, sd, b) = batch.states.leftCols(b);
  }
  // N uniform actions per state on [0, 1]^n: density 1, log density 0
  for (Eigen::Index col = 0; col < samples * b; ++col) {
    for (Eigen::Index i = 0; i < n; ++i) {
      input(sd + i, col) = static_cast<Scalar>(uniform01(sample_rng_));
    }
  }
  log_density_.head(samples * b).setZero();
  // pi(.|s) and pi(.|s'): the actor once on the 2 B states, its output tiled N times,
  // then one squashed-Gaussian draw over all 2 N B columns
  actor_ws_.input().leftCols(b) = batch.states.leftCols(b);
  actor_ws_.input().middleCols(b, b) = batch.next_states.leftCols(b);
  this->actor().forward(actor_ws_, 2 * b);
  const auto out = actor_ws_.output(2 * b);
  for (Eigen::Index k = 0; k < samples; ++k) {
    policy_out_.middleCols(k * b, b) = out.leftCols(b);
    policy_out_.middleCols((samples + k) * b, b) = out.rightCols(b);
  }
  // sampler_scratch_ holds the Box-Muller angles first (n N B values, half of it)
  fillStandardNormalVectorised(noise_.data(), static_cast<long>(n * policy_columns),
                               sampler_scratch_.data(), sample_rng_);
  squashedGaussianSample<Scalar>(
      policy_out_.leftCols(policy_columns), noise_.leftCols(policy_columns),
      LogStdRange{c.log_std_min, c.log_std_max}, actions_.leftCols(policy_columns),
      sigma_noise_.leftCols(policy_columns), log_density_.data() + samples * b,
      sampler_scratch_.leftCols(policy_columns));
  input.block(sd, samples * b, n, policy_columns) = actions_.leftCols(policy_columns);
  ws_[1].input().leftCols(sampled) = input.leftCols(sampled);
  drawn_size_ = b;
}

template <class Scalar>
double BasicCqlAgent<Scalar>::criticRegularizer(typename Base::CriticPass& pass) {
  const Eigen::Index b = pass.size, samples = cql_.samples, k_count = 3 * samples;
  const Eigen::Index sampled = k_count * b;
  if (!frozen_ || drawn_size_ != b) drawSamples(pass.batch, b);
  const auto weight = static_cast<Scalar>(cql_.weight);
  const auto temperature = static_cast<Scalar>(cql_.temperature);
  const Scalar inv_b = Scalar(1) / static_cast<Scalar>(b);
  const double log_count = std::log(static_cast<double>(k_count));
  double penalty = 0.0, q_uniform = 0.0, q_policy = 0.0;
  for (int i = 0; i < 2; ++i) {
    this->critic(i).forward(ws_[i], sampled);
    const auto q = ws_[i].output(sampled);
    q_uniform += static_cast<double>(q.leftCols(samples * b).sum());
    q_policy += static_cast<double>(q.rightCols(2 * samples * b).sum());
    // per state b the K values x_k = (Q(s, a_k) - log q(a_k)) / T sit in row b of a
    // B x K view; log-sum-exp with the row maximum taken out
    weights_.head(sampled) = (q - log_density_.head(sampled)) / temperature;
    Eigen::Map<MatrixX<Scalar>> x(weights_.data(), b, k_count);
    max_.head(b) = x.rowwise().maxCoeff();
    x.colwise() -= max_.head(b);
    x.array() = x.array().exp();
    sum_.head(b) = x.rowwise().sum();
    // T lse = T (max + log sum); its derivative in Q(s, a_k) is the softmax weight
    const double mean_lse = static_cast<double>(temperature) *
                            (static_cast<double>(max_.head(b).sum()) +
                             static_cast<double>(sum_.head(b).array().log().sum())) /
                            static_cast<double>(b);
    const Eigen::Map<const RowVector> q_data(i == 0 ? pass.q1.data() : pass.q2.data(), b);
    const double gap = mean_lse - static_cast<double>(temperature) * log_count -
                       static_cast<double>(q_data.mean());
    cql_stats_.gap[i] = gap;
    penalty += static_cast<double>(weight) * gap;
    // d(weight mean_b T lse_b)/dQ(s_b, a_k) = weight / B softmax_k; the data term
    // -weight mean_b Q(s_b, a_b) edits the Bellman pass's dLoss/dQ
    sum_.head(b) = (weight * inv_b) / sum_.head(b).array();
    x.array().colwise() *= sum_.head(b).array();
    ws_[i].outputGrad().leftCols(sampled) = weights_.head(sampled);
    this->critic(i).backward(ws_[i], sampled, &this->criticGradientMutable(i), true, false);
    (i == 0 ? pass.dq1 : pass.dq2).array() -= weight * inv_b;
  }
  cql_stats_.penalty = penalty;
  cql_stats_.q_data =
      static_cast<double>(pass.q1.sum() + pass.q2.sum()) / (2.0 * static_cast<double>(b));
  cql_stats_.q_uniform = q_uniform / (2.0 * static_cast<double>(samples * b));
  cql_stats_.q_policy = q_policy / (4.0 * static_cast<double>(samples * b));
  return penalty;
}

// ---- serialisation --------------------------------------------------------------------

template <class Scalar>
std::string BasicCqlAgent<Scalar>::serialize() const {
  ByteWriter out;
  out.f64(cql_.weight);
  out.u32(static_cast<std::uint32_t>(cql_.samples));
  out.f64(cql_.temperature);
  out.u64(cql_.seed);
  std::ostringstream rng_text;
  rng_text << sample_rng_;
  out.str(rng_text.str());
  this->writeState(out);
  return sealBlob(kCqlTag, kCqlVersion, out.bytes());
}

template <class Scalar>
Result<BasicCqlAgent<Scalar>> BasicCqlAgent<Scalar>::deserialize(std::string_view blob) {
  auto opened = openBlob(blob, kCqlTag, kCqlVersion);
  if (!opened) return Error{opened.error()};
  ByteReader in(opened->payload);
  CqlConfig cql;
  std::uint32_t samples = 0;
  in.f64(cql.weight);
  in.u32(samples);
  in.f64(cql.temperature);
  in.u64(cql.seed);
  std::string rng_text;
  if (!in.str(rng_text, 1 << 16)) return Error{"cql agent: truncated"};
  if (samples > 64) return Error{"cql agent: samples outside [1, 64]"};
  cql.samples = static_cast<int>(samples);
  if (const std::string problem = validateCqlConfig(cql); !problem.empty()) {
    return Error{"cql agent: stored config invalid: " + problem};
  }
  std::istringstream rng_in(rng_text);
  std::mt19937_64 sample_rng;
  rng_in >> sample_rng;
  if (!rng_in) return Error{"cql agent: bad sample generator state"};
  // the SAC part may have any shapes: read it into a default agent, then build the CQL
  // buffers around it
  BasicCqlAgent reader(SacConfig{}, CqlConfig{});
  // the SAC part is in the format of the same version (2 added its state_scale)
  if (std::string problem = reader.readState(in, opened->version); !problem.empty()) {
    return Error{problem};
  }
  if (!in.atEnd()) return Error{"cql agent: trailing bytes"};
  BasicCqlAgent agent(static_cast<const Base&>(reader), cql);
  agent.sample_rng_ = sample_rng;
  return agent;
}

template class BasicCqlAgent<float>;
template class BasicCqlAgent<double>;

}  // namespace fes::rl
