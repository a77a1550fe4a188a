#pragma once
// Conservative Q-Learning (Kumar et al. 2020, CQL(H)) on top of the project's SAC: the
// paper's offline fine-tuning (Eq. 5). Each critic's loss gets, per state of the batch,
//   weight * ( T log sum_k exp((Q(s, a_k) - log q(a_k)) / T) - T log 3N  -  Q(s, a_data) )
// over 3N sampled actions a_k with their proposal densities q: N uniform on [0, 1]^n
// (q = 1), N from pi(.|s) and N from pi(.|s') (q = pi, the importance weights). Samples
// are constants: the term sends gradients into the critics only. Everything else is
// SacAgent's update (equations, defaults and the choice of weight and N: rl/CQL.md).
//
// Buffers exist from construction for batch_size states: updates never allocate. The
// samples come from the agent's own generator (CqlConfig::seed, kept in the blob), so
// the same blob + data + batch RNG give bit-identical agents, and weight 0 leaves every
// SAC random stream untouched: it is SAC to the bit.
#include <array>
#include <cstdint>
#include <random>
#include <string>
#include <string_view>

#include "core/result.h"
#include "rl/sac.h"

namespace fes::rl {

struct CqlConfig {
  // alpha_cql. 2 is the paper's "lse - Q_data + J_Q / 2" under Adam. With agents whose
  // networks see the cadence scaled (the kept learner of the default setup), 0.5 let a
  // fine-tuned pattern drift into a quadriceps / hamstrings overlap that no longer starts
  // one simulated rider; 2 keeps it near the data (CQL.md, "CQL weight").
  double weight = 2.0;
  // N per state from each of: uniform, pi(.|s), pi(.|s'). N = 1, 2, 4 and 10 gave the same
  // fine-tuned patterns (within ~1 deg) at 1.2 / 1.9 / 3.2 / 7.6 ms per update (CQL.md).
  int samples = 1;
  double temperature = 1.0;  // T of the log-sum-exp (1 = the paper's log sum exp Q)
  std::uint64_t seed = 1;    // the sample generator (uniform draws and policy noise)
};

// Empty when usable; otherwise what is wrong (field and allowed range).
std::string validateCqlConfig(const CqlConfig& config);

// The conservative term of the last update, per critic and averaged over the batch.
struct CqlStats {
  double penalty = 0.0;        // weight * (gap_1 + gap_2): what was added to the critic loss
  double gap[2] = {0.0, 0.0};  // T (lse - log 3N) - Q_i(s, a_data): soft-max over actions
                               // minus the data's value (> 0: data below the soft maximum)
  double q_data = 0.0;         // mean (Q1 + Q2) / 2 at the data actions
  double q_uniform = 0.0;      // ... at the uniform actions
  double q_policy = 0.0;       // ... at the actions of pi(.|s) and pi(.|s')
};

template <class Scalar>
class BasicCqlAgent : public BasicSacAgent<Scalar> {
  using Base = BasicSacAgent<Scalar>;

 public:
  using typename Base::BatchType;
  using typename Base::Matrix;
  using typename Base::RowVector;
  using typename Base::Workspace;

  // A fresh agent (weights from sac.seed) with the conservative term. Throws
  // std::invalid_argument on an invalid config (a programming error).
  BasicCqlAgent(const SacConfig& sac, const CqlConfig& cql);
  // The networks, optimisers, temperature and noise state of `sac`, with the term added.
  BasicCqlAgent(const Base& sac, const CqlConfig& cql);
  // From a model-based agent's blob ("fescycle.rl.sac-agent"): everything it holds is
  // kept exactly; errors name the blob problem or the config field.
  static Result<BasicCqlAgent> fromSac(std::string_view sac_blob, const CqlConfig& cql);

  const CqlConfig& cqlConfig() const { return cql_; }
  const CqlStats& lastCqlStats() const { return cql_stats_; }

  // For finite-difference checks: while frozen, the term reuses the samples of its last
  // draw (same batch size) instead of drawing new ones. Off by default.
  void freezeSamples(bool frozen) { frozen_ = frozen; }
  // The last draw, for tests: critic inputs [s; a_k] (state_dim + n rows; 3 N b columns
  // in blocks of b: N uniform, N from pi(.|s), N from pi(.|s')) and log q(a_k), for the
  // b = sampledStates() states of the last batch.
  const Matrix& sampleInputs() const { return ws_[0].input(); }
  const RowVector& sampleLogDensity() const { return log_density_; }
  Eigen::Index sampledStates() const { return drawn_size_; }

  // ---- serialisation ("fescycle.rl.cql-agent" blob) ---------------------------------
  // The SAC state plus the CQL config and sample generator. Hides Base::serialize();
  // sacBlob() is the same networks as a plain SAC agent (what the trainer saves, what
  // pattern extraction and SacAgent::deserialize take).
  std::string serialize() const;
  static Result<BasicCqlAgent> deserialize(std::string_view blob);
  std::string sacBlob() const { return Base::serialize(); }

 protected:
  double criticRegularizer(typename Base::CriticPass& pass) override;

 private:
  void drawSamples(const BatchType& batch, Eigen::Index size);

  CqlConfig cql_;
  std::mt19937_64 sample_rng_;
  CqlStats cql_stats_;
  bool frozen_ = false;
  Eigen::Index drawn_size_ = 0;  // batch size of the samples held (0: none yet)

  // for batch_size (B) states, N samples per source, K = 3N sampled actions per state;
  // sampled columns are laid out source by source, sample by sample: k * b + state
  Workspace actor_ws_;                                      // the actor on [s | s'], 2 B columns
  Matrix policy_out_;                                       // 2n x 2 N B: its output, tiled N times
  Matrix noise_, actions_, sigma_noise_, sampler_scratch_;  // n x 2 N B
  std::array<Workspace, 2> ws_;                             // the critics on [s; a_k], K B columns
  RowVector log_density_;                                   // 1 x K B: log q(a_k)
  RowVector weights_;          // 1 x K B: (Q - log q) / T, then the softmax
  VectorX<Scalar> max_, sum_;  // per state
};

using CqlAgent = BasicCqlAgent<float>;

extern template class BasicCqlAgent<float>;
extern template class BasicCqlAgent<double>;

}  // namespace fes::rl
