#include "rl/sac.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "rl/rng.h"

namespace fes::rl {

namespace {

constexpr std::string_view kAgentTag = "fescycle.rl.sac-agent";
constexpr std::uint32_t kAgentVersion = 2;  // 2: state_scale
// a different stream than the weight initialisation, from the same seed
constexpr std::uint64_t kNoiseSeedSalt = 0x9e3779b97f4a7c15ull;

const SacConfig& validated(const SacConfig& config) {
  const std::string problem = validateSacConfig(config);
  if (!problem.empty()) throw std::invalid_argument("SacConfig: " + problem);
  return config;
}

// The input scale of a network whose input is the state followed by `extra` rows
// (a critic's actions) left as they are; empty when the config has none.
template <class Scalar>
VectorX<Scalar> inputScale(const SacConfig& c, int extra) {
  if (c.state_scale.empty()) return {};
  VectorX<Scalar> scale = VectorX<Scalar>::Ones(c.state_dim + extra);
  for (int i = 0; i < c.state_dim; ++i) scale[i] = static_cast<Scalar>(c.state_scale[i]);
  return scale;
}

template <class Scalar>
Mlp<Scalar> makeActor(const SacConfig& c) {
  Mlp<Scalar> net({c.state_dim, c.hidden, c.hidden, 2 * c.action_dim},
                  {Activation::relu, Activation::relu, Activation::identity});
  net.setInputScale(inputScale<Scalar>(c, 0));
  return net;
}

template <class Scalar>
Mlp<Scalar> makeCritic(const SacConfig& c) {
  Mlp<Scalar> net({c.state_dim + c.action_dim, c.hidden, c.hidden, 1},
                  {Activation::relu, Activation::relu, Activation::identity});
  net.setInputScale(inputScale<Scalar>(c, c.action_dim));
  return net;
}

template <class Scalar>
Scalar mean(const Scalar* values, Eigen::Index count) {
  return Eigen::Map<const RowVectorX<Scalar>>(values, count).mean();
}

}  // namespace

std::string validateSacConfig(const SacConfig& c) {
  if (c.state_dim < 1 || c.state_dim > kMaxReplayStateDim) return "state_dim outside [1, 8]";
  if (c.action_dim < 1 || c.action_dim > kMaxReplayActionDim) return "action_dim outside [1, 4]";
  if (c.actor_interval < 1 || c.actor_interval > 100) return "actor_interval outside [1, 100]";
  if (c.hidden < 1 || c.hidden > 4096) return "hidden outside [1, 4096]";
  if (c.batch_size < 1 || c.batch_size > 65536) return "batch_size outside [1, 65536]";
  if (!(c.gamma >= 0.0 && c.gamma <= 1.0)) return "gamma outside [0, 1]";
  if (!(c.tau >= 0.0 && c.tau <= 1.0)) return "tau outside [0, 1]";
  if (!(c.actor_lr >= 0.0 && c.critic_lr >= 0.0 && c.alpha_lr >= 0.0)) {
    return "a learning rate is negative or NaN";
  }
  if (!(c.initial_alpha > 0.0) || !std::isfinite(c.initial_alpha)) {
    return "initial_alpha must be positive";
  }
  if (std::isinf(c.target_entropy)) return "target_entropy is infinite";
  if (!(c.log_std_min < c.log_std_max)) return "log_std_min must be below log_std_max";
  if (!c.state_scale.empty()) {
    if (static_cast<int>(c.state_scale.size()) != c.state_dim) {
      return "state_scale needs one factor per state dimension";
    }
    for (const double v : c.state_scale) {
      if (!(v > 0.0) || !std::isfinite(v)) return "a state_scale factor is not positive and finite";
    }
  }
  return {};
}

template <class Scalar>
BasicSacAgent<Scalar>::BasicSacAgent(const SacConfig& config)
    : config_(validated(config)),
      range_{config.log_std_min, config.log_std_max},
      actor_(makeActor<Scalar>(config)),
      critics_{{makeCritic<Scalar>(config), makeCritic<Scalar>(config)}},
      target_critics_(critics_),
      actor_grad_(Vector::Zero(actor_.numParams())),
      critic_grads_{{Vector::Zero(critics_[0].numParams()), Vector::Zero(critics_[1].numParams())}},
      actor_opt_(actor_.numParams(), AdamOptions{config.actor_lr}),
      critic_opts_{{Adam<Scalar>(critics_[0].numParams(), AdamOptions{config.critic_lr}),
                    Adam<Scalar>(critics_[1].numParams(), AdamOptions{config.critic_lr})}},
      alpha_opt_(1, AdamOptions{config.alpha_lr}),
      log_alpha_(Vector::Constant(1, static_cast<Scalar>(std::log(config.initial_alpha)))),
      log_alpha_grad_(Vector::Zero(1)),
      noise_rng_(config.seed ^ kNoiseSeedSalt),
      actor_ws_(actor_, config.batch_size),
      critic_ws_{
          {Workspace(critics_[0], config.batch_size), Workspace(critics_[1], config.batch_size)}},
      target_noise_(Matrix::Zero(config.action_dim, config.batch_size)),
      actor_noise_(Matrix::Zero(config.action_dim, config.batch_size)),
      sigma_noise_(Matrix::Zero(config.action_dim, config.batch_size)),
      actions_(Matrix::Zero(config.action_dim, config.batch_size)),
      d_actions_(Matrix::Zero(config.action_dim, config.batch_size)),
      targets_y_(RowVector::Zero(config.batch_size)),
      log_pi_(RowVector::Zero(config.batch_size)),
      next_log_pi_(RowVector::Zero(config.batch_size)),
      d_log_pi_(RowVector::Zero(config.batch_size)),
      batch_(config.state_dim, config.action_dim, config.batch_size),
      act_ws_(actor_, 1),
      q_ws_{{Workspace(critics_[0], 1), Workspace(critics_[1], 1)}} {
  // initial weights: actor, then critic 1, then critic 2, from one seeded stream; the
  // targets start as copies of the critics
  std::mt19937_64 init_rng(config.seed);
  actor_.initPyTorchDefault(init_rng);
  for (int i = 0; i < 2; ++i) {
    critics_[i].initPyTorchDefault(init_rng);
    target_critics_[i] = critics_[i];
  }
}

// ---- acting ---------------------------------------------------------------------------

template <class Scalar>
void BasicSacAgent<Scalar>::act(const Scalar* state, Scalar* action_out, bool deterministic,
                                std::mt19937_64& rng) const {
  const int n = config_.action_dim;
  if (!deterministic) {
    // one standard normal per muscle, in order: the stream act() has always drawn
    Scalar eps[kMaxReplayActionDim];
    for (int i = 0; i < n; ++i) eps[i] = static_cast<Scalar>(standardNormal(rng));
    actWithNoise(state, eps, action_out);
    return;
  }
  act_ws_.input().col(0) = Eigen::Map<const Vector>(state, config_.state_dim);
  actor_.forward(act_ws_, 1);
  const auto out = act_ws_.output(1);
  for (int i = 0; i < n; ++i) action_out[i] = stableSigmoid(out(i, 0));
}

template <class Scalar>
void BasicSacAgent<Scalar>::actWithNoise(const Scalar* state, const Scalar* eps,
                                         Scalar* action_out) const {
  const int n = config_.action_dim;
  act_ws_.input().col(0) = Eigen::Map<const Vector>(state, config_.state_dim);
  actor_.forward(act_ws_, 1);
  const auto out = act_ws_.output(1);
  for (int i = 0; i < n; ++i) {
    const Scalar log_std =
        std::clamp(out(n + i, 0), static_cast<Scalar>(range_.min), static_cast<Scalar>(range_.max));
    action_out[i] = stableSigmoid(out(i, 0) + std::exp(log_std) * eps[i]);
  }
}

template <class Scalar>
void BasicSacAgent<Scalar>::actBatch(const Eigen::Ref<const Matrix>& states,
                                     Eigen::Ref<Matrix> actions, bool deterministic,
                                     std::mt19937_64& rng) const {
  if (states.rows() != config_.state_dim || actions.rows() != config_.action_dim ||
      actions.cols() != states.cols()) {
    throw std::invalid_argument("actBatch: shapes do not match the agent");
  }
  // the training workspace is not touched (const); act_ws_ has one column, so run
  // column by column through it: the same arithmetic as act()
  for (Eigen::Index b = 0; b < states.cols(); ++b) {
    act(states.col(b).data(), actions.col(b).data(), deterministic, rng);
  }
}

template <class Scalar>
typename BasicSacAgent<Scalar>::PolicyScratch BasicSacAgent<Scalar>::makePolicyScratch(
    Eigen::Index max_batch) const {
  const Matrix zero = Matrix::Zero(config_.action_dim, max_batch);
  return PolicyScratch{Workspace(actor_, max_batch), zero, zero, zero, zero};
}

template <class Scalar>
void BasicSacAgent<Scalar>::samplePolicy(const Eigen::Ref<const Matrix>& states,
                                         const Eigen::Ref<const Matrix>& noise,
                                         Eigen::Ref<Matrix> actions, Scalar* log_pi,
                                         PolicyScratch& scratch) const {
  const Eigen::Index b = states.cols();
  scratch.net.input().leftCols(b) = states;
  actor_.forward(scratch.net, b);
  scratch.noise.leftCols(b) = noise.leftCols(b);  // the sampler wants contiguous buffers
  squashedGaussianSample<Scalar>(scratch.net.output(b), scratch.noise.leftCols(b), range_,
                                 scratch.actions.leftCols(b), scratch.sigma_noise.leftCols(b),
                                 log_pi, scratch.work.leftCols(b));
  actions.leftCols(b) = scratch.actions.leftCols(b);
}

// ---- critics --------------------------------------------------------------------------

template <class Scalar>
double BasicSacAgent<Scalar>::q(const Scalar* state, const Scalar* action) const {
  const int sd = config_.state_dim, n = config_.action_dim;
  Scalar value[2];
  for (int i = 0; i < 2; ++i) {
    q_ws_[i].input().col(0).head(sd) = Eigen::Map<const Vector>(state, sd);
    q_ws_[i].input().col(0).tail(n) = Eigen::Map<const Vector>(action, n);
    critics_[i].forward(q_ws_[i], 1);
    value[i] = q_ws_[i].output(1)(0, 0);
  }
  return static_cast<double>(std::min(value[0], value[1]));
}

template <class Scalar>
void BasicSacAgent<Scalar>::evaluateCritics(const Eigen::Ref<const Matrix>& states,
                                            const Eigen::Ref<const Matrix>& actions, Scalar* q1,
                                            Scalar* q2, Workspace& ws1, Workspace& ws2) const {
  const Eigen::Index b = states.cols();
  Workspace* ws[2] = {&ws1, &ws2};
  Scalar* out[2] = {q1, q2};
  for (int i = 0; i < 2; ++i) {
    if (out[i] == nullptr) continue;
    ws[i]->input().topLeftCorner(config_.state_dim, b) = states;
    ws[i]->input().bottomLeftCorner(config_.action_dim, b) = actions;
    critics_[i].forward(*ws[i], b);
    Eigen::Map<RowVector>(out[i], b) = ws[i]->output(b);
  }
}

// ---- learning -------------------------------------------------------------------------

template <class Scalar>
UpdateStats BasicSacAgent<Scalar>::update(const ReplayBuffer& buffer, std::mt19937_64& rng) {
  if (buffer.size() == 0) return {};
  buffer.sample(config_.batch_size, rng, batch_);
  return updateOnBatch(batch_);
}

template <class Scalar>
UpdateStats BasicSacAgent<Scalar>::updateOnBatch(const BatchType& batch) {
  // the order of sac_update_torch.py: critics, actor (with the new critics), temperature,
  // targets
  const Eigen::Index b = checkedBatch(batch);
  drawNoise(b);
  computeTargets(batch);
  criticGradients(batch);
  applyCriticStep();
  if (updates_ % config_.actor_interval == 0) {
    actorGradients(batch);
    applyActorStep();
    updateTemperature();
  }
  updateTargets();
  ++updates_;
  return stats_;
}

template <class Scalar>
Eigen::Index BasicSacAgent<Scalar>::checkedBatch(const BatchType& batch) const {
  if (batch.size < 1 || batch.size > config_.batch_size || batch.stateDim() != config_.state_dim ||
      batch.actionDim() != config_.action_dim) {
    throw std::length_error("SacAgent: batch is empty, larger than batch_size or mis-shaped");
  }
  return batch.size;
}

template <class Scalar>
void BasicSacAgent<Scalar>::fillCriticInputs(const Matrix& states, const Matrix& actions,
                                             Eigen::Index batch) {
  for (Workspace& ws : critic_ws_) {
    ws.input().topLeftCorner(config_.state_dim, batch) = states.leftCols(batch);
    ws.input().bottomLeftCorner(config_.action_dim, batch) = actions.leftCols(batch);
  }
}

template <class Scalar>
void BasicSacAgent<Scalar>::drawNoise(Eigen::Index batch) {
  const Eigen::Index count = config_.action_dim * batch;
  // d_actions_ is free here and holds the count / 2 angles
  fillStandardNormalVectorised(target_noise_.data(), count, d_actions_.data(), noise_rng_);
  fillStandardNormalVectorised(actor_noise_.data(), count, d_actions_.data(), noise_rng_);
}

template <class Scalar>
void BasicSacAgent<Scalar>::computeTargets(const BatchType& batch) {
  const Eigen::Index b = checkedBatch(batch);
  // a' ~ pi(.|s') and its log-probability
  actor_ws_.input().leftCols(b) = batch.next_states.leftCols(b);
  actor_.forward(actor_ws_, b);
  squashedGaussianSample<Scalar>(actor_ws_.output(b), target_noise_.leftCols(b), range_,
                                 actions_.leftCols(b), sigma_noise_.leftCols(b),
                                 next_log_pi_.data(), d_actions_.leftCols(b));
  // min of the target critics at (s', a')
  fillCriticInputs(batch.next_states, actions_, b);
  for (int i = 0; i < 2; ++i) target_critics_[i].forward(critic_ws_[i], b);
  const auto alpha = static_cast<Scalar>(std::exp(log_alpha_(0)));
  const auto gamma = static_cast<Scalar>(config_.gamma);
  const auto q1 = critic_ws_[0].output(b);
  const auto q2 = critic_ws_[1].output(b);
  targets_y_.head(b).array() =
      batch.rewards.head(b).array() +
      gamma * (Scalar(1) - batch.dones.head(b).array()) *
          (q1.array().min(q2.array()) - alpha * next_log_pi_.head(b).array());
}

template <class Scalar>
double BasicSacAgent<Scalar>::criticGradients(const BatchType& batch) {
  const Eigen::Index b = checkedBatch(batch);
  fillCriticInputs(batch.states, batch.actions, b);
  for (int i = 0; i < 2; ++i) critics_[i].forward(critic_ws_[i], b);
  const auto q1 = critic_ws_[0].output(b);
  const auto q2 = critic_ws_[1].output(b);
  const auto y = targets_y_.head(b);
  const Scalar bellman = (q1 - y).squaredNorm() / static_cast<Scalar>(b) +
                         (q2 - y).squaredNorm() / static_cast<Scalar>(b);
  stats_.mean_q = static_cast<double>((q1 + q2).sum()) / (2.0 * static_cast<double>(b));
  // dLoss/dQ_i = 2 (Q_i - y) / B, straight into the critics' output gradients
  const Scalar scale = Scalar(2) / static_cast<Scalar>(b);
  critic_ws_[0].outputGrad().leftCols(b) = scale * (q1 - y);
  critic_ws_[1].outputGrad().leftCols(b) = scale * (q2 - y);
  for (Vector& g : critic_grads_) g.setZero();
  CriticPass pass{batch,
                  b,
                  Eigen::Map<const RowVector>(q1.data(), b),
                  Eigen::Map<const RowVector>(q2.data(), b),
                  Eigen::Map<RowVector>(critic_ws_[0].outputGrad().data(), b),
                  Eigen::Map<RowVector>(critic_ws_[1].outputGrad().data(), b)};
  const double extra = criticRegularizer(pass);
  for (int i = 0; i < 2; ++i) {
    critics_[i].backward(critic_ws_[i], b, &critic_grads_[i], true, false);
  }
  stats_.critic_loss = static_cast<double>(bellman) + extra;
  return stats_.critic_loss;
}

template <class Scalar>
void BasicSacAgent<Scalar>::applyCriticStep() {
  for (int i = 0; i < 2; ++i) critic_opts_[i].step(critics_[i].params(), critic_grads_[i]);
}

template <class Scalar>
double BasicSacAgent<Scalar>::actorGradients(const BatchType& batch) {
  const Eigen::Index b = checkedBatch(batch);
  const int sd = config_.state_dim, n = config_.action_dim;
  // a~ = sigmoid(mu + sigma eps) on the batch's states (reparameterised)
  actor_ws_.input().leftCols(b) = batch.states.leftCols(b);
  actor_.forward(actor_ws_, b);
  squashedGaussianSample<Scalar>(actor_ws_.output(b), actor_noise_.leftCols(b), range_,
                                 actions_.leftCols(b), sigma_noise_.leftCols(b), log_pi_.data(),
                                 d_actions_.leftCols(b));
  fillCriticInputs(batch.states, actions_, b);
  for (int i = 0; i < 2; ++i) critics_[i].forward(critic_ws_[i], b);
  const auto alpha = static_cast<Scalar>(std::exp(log_alpha_(0)));
  const Scalar inv_b = Scalar(1) / static_cast<Scalar>(b);
  // loss = mean(alpha log pi - min(Q1, Q2)); the min routes the gradient to the smaller
  // critic (half to each on a tie, as torch.min)
  Scalar loss = 0;
  auto g1 = critic_ws_[0].outputGrad().leftCols(b);
  auto g2 = critic_ws_[1].outputGrad().leftCols(b);
  const auto q1 = critic_ws_[0].output(b);
  const auto q2 = critic_ws_[1].output(b);
  for (Eigen::Index k = 0; k < b; ++k) {
    const Scalar v1 = q1(0, k), v2 = q2(0, k);
    loss += alpha * log_pi_(k) - std::min(v1, v2);
    const Scalar w1 = v1 < v2 ? Scalar(1) : (v1 > v2 ? Scalar(0) : Scalar(0.5));
    g1(0, k) = -w1 * inv_b;
    g2(0, k) = -(Scalar(1) - w1) * inv_b;
  }
  // dLoss/da~ through both critics (no critic parameter gradients needed)
  for (int i = 0; i < 2; ++i) critics_[i].backward(critic_ws_[i], b, nullptr, false, true, sd);
  d_actions_.leftCols(b) =
      critic_ws_[0].inputGrad().block(sd, 0, n, b) + critic_ws_[1].inputGrad().block(sd, 0, n, b);
  d_log_pi_.head(b).setConstant(alpha * inv_b);
  squashedGaussianBackward<Scalar>(
      actor_ws_.output(b), actions_.leftCols(b), sigma_noise_.leftCols(b), d_log_pi_.data(),
      d_actions_.leftCols(b), range_, actor_ws_.outputGrad().leftCols(b));
  actor_.backward(actor_ws_, b, &actor_grad_, false, false);
  stats_.alpha = static_cast<double>(alpha);
  stats_.actor_loss = static_cast<double>(loss * inv_b);
  stats_.mean_log_pi = static_cast<double>(mean(log_pi_.data(), b));
  return stats_.actor_loss;
}

template <class Scalar>
void BasicSacAgent<Scalar>::applyActorStep() {
  actor_opt_.step(actor_.params(), actor_grad_);
}

template <class Scalar>
void BasicSacAgent<Scalar>::updateTemperature() {
  // d/dlog(alpha) of -mean(log alpha (log pi + H)) = -(mean log pi + H)
  log_alpha_grad_(0) =
      -(static_cast<Scalar>(stats_.mean_log_pi) + static_cast<Scalar>(config_.targetEntropy()));
  alpha_opt_.step(log_alpha_, log_alpha_grad_);
}

template <class Scalar>
void BasicSacAgent<Scalar>::updateTargets() {
  const auto tau = static_cast<Scalar>(config_.tau);
  const Scalar keep = Scalar(1) - tau;
  for (int i = 0; i < 2; ++i) {
    target_critics_[i].params() = keep * target_critics_[i].params() + tau * critics_[i].params();
  }
}

// ---- serialisation --------------------------------------------------------------------

template <class Scalar>
void BasicSacAgent<Scalar>::writeState(ByteWriter& out) const {
  const SacConfig& c = config_;
  out.u32(sizeof(Scalar));
  for (const int v : {c.state_dim, c.action_dim, c.hidden, c.batch_size}) {
    out.u32(static_cast<std::uint32_t>(v));
  }
  for (const double v : {c.gamma, c.tau, c.actor_lr, c.critic_lr, c.alpha_lr, c.initial_alpha,
                         c.target_entropy, c.log_std_min, c.log_std_max}) {
    out.f64(v);
  }
  out.u64(c.seed);
  out.u32(static_cast<std::uint32_t>(c.state_scale.size()));
  for (const double v : c.state_scale) out.f64(v);
  out.i64(updates_);
  out.scalars(log_alpha_.data(), 1);
  std::ostringstream rng_text;
  rng_text << noise_rng_;
  out.str(rng_text.str());
  actor_.write(out);
  for (const Network& net : critics_) net.write(out);
  for (const Network& net : target_critics_) net.write(out);
  actor_opt_.write(out);
  for (const Adam<Scalar>& opt : critic_opts_) opt.write(out);
  alpha_opt_.write(out);
}

template <class Scalar>
std::string BasicSacAgent<Scalar>::readState(ByteReader& in, std::uint32_t version) {
  std::uint32_t scalar_bytes = 0;
  if (!in.u32(scalar_bytes)) return "sac agent: truncated";
  if (scalar_bytes != sizeof(Scalar)) return "sac agent: stored with another scalar type";
  SacConfig c;
  std::uint32_t ints[4] = {};
  for (std::uint32_t& v : ints) in.u32(v);
  for (double* v : {&c.gamma, &c.tau, &c.actor_lr, &c.critic_lr, &c.alpha_lr, &c.initial_alpha,
                    &c.target_entropy, &c.log_std_min, &c.log_std_max}) {
    in.f64(*v);
  }
  in.u64(c.seed);
  if (version >= 2) {
    std::uint32_t scales = 0;
    if (!in.u32(scales) || scales > kMaxReplayStateDim) return "sac agent: bad state_scale";
    c.state_scale.resize(scales);
    for (double& v : c.state_scale) in.f64(v);
  }
  if (!in.ok()) return "sac agent: truncated config";
  for (const std::uint32_t v : ints) {
    if (v > (1u << 20)) return "sac agent: implausible config";
  }
  c.state_dim = static_cast<int>(ints[0]);
  c.action_dim = static_cast<int>(ints[1]);
  c.hidden = static_cast<int>(ints[2]);
  c.batch_size = static_cast<int>(ints[3]);
  if (const std::string problem = validateSacConfig(c); !problem.empty()) {
    return "sac agent: stored config invalid: " + problem;
  }
  BasicSacAgent loaded(c);
  in.i64(loaded.updates_);
  in.scalars(loaded.log_alpha_.data(), 1);
  std::string rng_text;
  if (!in.str(rng_text, 1 << 16)) return "sac agent: truncated";
  std::istringstream rng_in(rng_text);
  rng_in >> loaded.noise_rng_;
  if (!rng_in) return "sac agent: bad noise generator state";
  auto read_net = [&in](Network& net) -> std::string {
    auto read = Network::read(in);
    if (!read) return read.error();
    if (!read->sameShape(net)) return "sac agent: a network has the wrong shape";
    auto scale = net.inputScale();  // from the config; not part of a network's bytes
    net = std::move(read).value();
    net.setInputScale(std::move(scale));
    return {};
  };
  std::string problem = read_net(loaded.actor_);
  for (Network& net : loaded.critics_) {
    if (problem.empty()) problem = read_net(net);
  }
  for (Network& net : loaded.target_critics_) {
    if (problem.empty()) problem = read_net(net);
  }
  if (problem.empty()) problem = loaded.actor_opt_.read(in);
  for (Adam<Scalar>& opt : loaded.critic_opts_) {
    if (problem.empty()) problem = opt.read(in);
  }
  if (problem.empty()) problem = loaded.alpha_opt_.read(in);
  if (!problem.empty()) return problem;
  if (!in.ok()) return "sac agent: truncated";
  *this = std::move(loaded);
  return {};
}

template <class Scalar>
std::string BasicSacAgent<Scalar>::serialize() const {
  ByteWriter out;
  writeState(out);
  return sealBlob(kAgentTag, kAgentVersion, out.bytes());
}

template <class Scalar>
Result<BasicSacAgent<Scalar>> BasicSacAgent<Scalar>::deserialize(std::string_view blob) {
  BasicSacAgent agent{SacConfig{}};
  // load() keeps the architecture; deserialize takes whatever the blob holds
  auto opened = openBlob(blob, kAgentTag, kAgentVersion);
  if (!opened) return Error{opened.error()};
  ByteReader in(opened->payload);
  if (std::string problem = agent.readState(in, opened->version); !problem.empty()) {
    return Error{problem};
  }
  if (!in.atEnd()) return Error{"sac agent: trailing bytes"};
  return agent;
}

template <class Scalar>
std::string BasicSacAgent<Scalar>::load(std::string_view blob) {
  auto loaded = deserialize(blob);
  if (!loaded) return loaded.error();
  const SacConfig& c = loaded->config();
  if (c.state_dim != config_.state_dim || c.action_dim != config_.action_dim ||
      c.hidden != config_.hidden || c.batch_size != config_.batch_size) {
    return "sac agent: the blob's shapes (dimensions, hidden, batch) differ from this agent's";
  }
  *this = std::move(loaded).value();
  return {};
}

template <class Scalar>
bool BasicSacAgent<Scalar>::save(std::ostream& out) const {
  return writeBlob(out, serialize());
}

template <class Scalar>
std::string BasicSacAgent<Scalar>::load(std::istream& in) {
  auto blob = readBlob(in);
  if (!blob) return blob.error();
  return load(blob.value());
}

template class BasicSacAgent<float>;
template class BasicSacAgent<double>;

}  // namespace fes::rl
