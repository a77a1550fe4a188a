#pragma once
// Experience replay: a fixed-capacity ring buffer of transitions (s, a, r, s', done) in
// float, and the Batch the agent trains on. One transition per column (as in nn.h).
// `done` = 1 marks a terminal state (no bootstrap from s'); a time-limit truncation is
// stored as done = 0. Targets bootstrap with gamma (1 - done), so a multi-step return
// (rl/multi_step_returns.h) stores the fractional done = 1 - discount / gamma.
#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "rl/nn.h"

namespace fes::rl {

inline constexpr int kMaxReplayStateDim = 8;
inline constexpr int kMaxReplayActionDim = 4;

template <class Scalar>
struct BasicBatch {
  BasicBatch(int state_dim, int action_dim, Eigen::Index capacity);

  Eigen::Index capacity() const { return states.cols(); }
  int stateDim() const { return static_cast<int>(states.rows()); }
  int actionDim() const { return static_cast<int>(actions.rows()); }
  // Writes column `column` (< capacity); does not change `size`.
  void set(Eigen::Index column, const float* state, const float* action, double reward,
           const float* next_state, bool done);

  MatrixX<Scalar> states, actions, next_states;  // dim x capacity; the first `size` are used
  RowVectorX<Scalar> rewards, dones;             // 1 x capacity; done in [0, 1]
  Eigen::Index size = 0;
};
using Batch = BasicBatch<float>;

class ReplayBuffer {
 public:
  // Dimensions up to kMaxReplayStateDim / kMaxReplayActionDim (throws otherwise).
  ReplayBuffer(Eigen::Index capacity, int state_dim, int action_dim);

  // Stores one transition, overwriting the oldest once full. Allocation-free.
  void add(const float* state, const float* action, float reward, const float* next_state,
           bool done);
  // An m-step transition: reward = the m-step return, next_state = s(t+m), and the
  // target's bootstrap multiplied by `bootstrap_discount` (gamma^m) instead of gamma.
  void addMultiStep(const float* state, const float* action, float reward, const float* next_state,
                    double bootstrap_discount, double gamma);
  void clear();

  Eigen::Index size() const { return size_; }
  Eigen::Index capacity() const { return states_.cols(); }
  int stateDim() const { return static_cast<int>(states_.rows()); }
  int actionDim() const { return static_cast<int>(actions_.rows()); }

  // `count` (<= out.capacity()) transitions drawn uniformly with replacement, using `rng`
  // only; sets out.size = count. Allocation-free. Requires size() > 0.
  template <class Scalar>
  void sample(Eigen::Index count, std::mt19937_64& rng, BasicBatch<Scalar>& out) const;
  // Copies stored transition `index` (storage order, < size()) into column `column`.
  template <class Scalar>
  void copyTo(Eigen::Index index, Eigen::Index column, BasicBatch<Scalar>& out) const;

  // Stored transition `index` (storage order), for inspection and offline tools.
  const float* state(Eigen::Index index) const { return states_.col(index).data(); }
  const float* action(Eigen::Index index) const { return actions_.col(index).data(); }
  const float* nextState(Eigen::Index index) const { return next_states_.col(index).data(); }
  float reward(Eigen::Index index) const { return rewards_(index); }
  float done(Eigen::Index index) const { return dones_(index); }  // 0, 1 or fractional

 private:
  Eigen::MatrixXf states_, actions_, next_states_;
  Eigen::RowVectorXf rewards_, dones_;
  Eigen::Index next_ = 0;  // where the next add() writes
  Eigen::Index size_ = 0;
};

extern template struct BasicBatch<float>;
extern template struct BasicBatch<double>;

}  // namespace fes::rl
