#include "rl/replay_buffer.h"

#include <stdexcept>

#include "rl/rng.h"

namespace fes::rl {

template <class Scalar>
BasicBatch<Scalar>::BasicBatch(int state_dim, int action_dim, Eigen::Index capacity)
    : states(MatrixX<Scalar>::Zero(state_dim, capacity)),
      actions(MatrixX<Scalar>::Zero(action_dim, capacity)),
      next_states(MatrixX<Scalar>::Zero(state_dim, capacity)),
      rewards(RowVectorX<Scalar>::Zero(capacity)),
      dones(RowVectorX<Scalar>::Zero(capacity)) {}

template <class Scalar>
void BasicBatch<Scalar>::set(Eigen::Index column, const float* state, const float* action,
                             double reward, const float* next_state, bool done) {
  const int sd = stateDim(), ad = actionDim();
  states.col(column) = Eigen::Map<const Eigen::VectorXf>(state, sd).cast<Scalar>();
  actions.col(column) = Eigen::Map<const Eigen::VectorXf>(action, ad).cast<Scalar>();
  next_states.col(column) = Eigen::Map<const Eigen::VectorXf>(next_state, sd).cast<Scalar>();
  rewards(column) = static_cast<Scalar>(reward);
  dones(column) = done ? Scalar(1) : Scalar(0);
}

ReplayBuffer::ReplayBuffer(Eigen::Index capacity, int state_dim, int action_dim) {
  if (capacity < 1 || state_dim < 1 || state_dim > kMaxReplayStateDim || action_dim < 1 ||
      action_dim > kMaxReplayActionDim) {
    throw std::invalid_argument("ReplayBuffer: capacity or dimensions out of range");
  }
  states_ = Eigen::MatrixXf::Zero(state_dim, capacity);
  actions_ = Eigen::MatrixXf::Zero(action_dim, capacity);
  next_states_ = Eigen::MatrixXf::Zero(state_dim, capacity);
  rewards_ = Eigen::RowVectorXf::Zero(capacity);
  dones_ = Eigen::RowVectorXf::Zero(capacity);
}

void ReplayBuffer::add(const float* state, const float* action, float reward,
                       const float* next_state, bool done) {
  states_.col(next_) = Eigen::Map<const Eigen::VectorXf>(state, stateDim());
  actions_.col(next_) = Eigen::Map<const Eigen::VectorXf>(action, actionDim());
  next_states_.col(next_) = Eigen::Map<const Eigen::VectorXf>(next_state, stateDim());
  rewards_(next_) = reward;
  dones_(next_) = done ? 1.0f : 0.0f;
  next_ = (next_ + 1) % capacity();
  if (size_ < capacity()) ++size_;
}

void ReplayBuffer::addMultiStep(const float* state, const float* action, float reward,
                                const float* next_state, double bootstrap_discount, double gamma) {
  const Eigen::Index slot = next_;
  add(state, action, reward, next_state, false);
  dones_(slot) = static_cast<float>(1.0 - bootstrap_discount / gamma);
}

void ReplayBuffer::clear() {
  next_ = 0;
  size_ = 0;
}

template <class Scalar>
void ReplayBuffer::copyTo(Eigen::Index index, Eigen::Index column, BasicBatch<Scalar>& out) const {
  // plain loops: a handful of floats per field, where Eigen's dynamic-size setup dominates
  const Eigen::Index sd = states_.rows(), ad = actions_.rows();
  const float* s = states_.data() + index * sd;
  const float* a = actions_.data() + index * ad;
  const float* s2 = next_states_.data() + index * sd;
  Scalar* os = out.states.data() + column * sd;
  Scalar* oa = out.actions.data() + column * ad;
  Scalar* os2 = out.next_states.data() + column * sd;
  for (Eigen::Index i = 0; i < sd; ++i) {
    os[i] = static_cast<Scalar>(s[i]);
    os2[i] = static_cast<Scalar>(s2[i]);
  }
  for (Eigen::Index i = 0; i < ad; ++i) oa[i] = static_cast<Scalar>(a[i]);
  out.rewards(column) = static_cast<Scalar>(rewards_(index));
  out.dones(column) = static_cast<Scalar>(dones_(index));
}

template <class Scalar>
void ReplayBuffer::sample(Eigen::Index count, std::mt19937_64& rng, BasicBatch<Scalar>& out) const {
  if (size_ == 0 || count > out.capacity() || out.stateDim() != stateDim() ||
      out.actionDim() != actionDim()) {
    throw std::invalid_argument("ReplayBuffer::sample: empty buffer or batch does not fit");
  }
  const auto n = static_cast<std::uint64_t>(size_);
  for (Eigen::Index k = 0; k < count; ++k) {
    copyTo(static_cast<Eigen::Index>(uniformIndex(rng, n)), k, out);
  }
  out.size = count;
}

template struct BasicBatch<float>;
template struct BasicBatch<double>;
template void ReplayBuffer::sample(Eigen::Index, std::mt19937_64&, BasicBatch<float>&) const;
template void ReplayBuffer::sample(Eigen::Index, std::mt19937_64&, BasicBatch<double>&) const;
template void ReplayBuffer::copyTo(Eigen::Index, Eigen::Index, BasicBatch<float>&) const;
template void ReplayBuffer::copyTo(Eigen::Index, Eigen::Index, BasicBatch<double>&) const;

}  // namespace fes::rl
