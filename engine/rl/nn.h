#pragma once
// Dense networks for the RL core.
//
// An Mlp holds the parameters only, all of them in one flat vector (layer by layer: W_l
// column-major, then b_l), so Adam, Polyak averaging, serialisation and bit-exactness
// checks are single loops over one array. An MlpWorkspace holds the activations of one
// forward pass (and the backward buffers), preallocated for a maximum batch size: the
// network stays const while it runs, and forward/backward never allocate.
//
// Layout: one sample per COLUMN (features x batch, Eigen's column-major default), so each
// layer is one GEMM over the whole batch, A_{l+1} = act(W_l A_l + b_l).
//
// The math is templated on the scalar: the agent trains in float, the gradient tests run
// in double. Both are instantiated in nn.cpp.
#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"
#include "rl/nn_serialize.h"

namespace fes::rl {

enum class Activation : std::uint8_t { identity = 0, relu = 1, sigmoid = 2 };

template <class Scalar>
using MatrixX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
template <class Scalar>
using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
template <class Scalar>
using RowVectorX = Eigen::Matrix<Scalar, 1, Eigen::Dynamic>;

template <class Scalar>
class MlpWorkspace;

template <class Scalar>
class Mlp {
 public:
  using Matrix = MatrixX<Scalar>;
  using Vector = VectorX<Scalar>;
  using WeightMap = Eigen::Map<Matrix>;
  using ConstWeightMap = Eigen::Map<const Matrix>;
  using BiasMap = Eigen::Map<Vector>;
  using ConstBiasMap = Eigen::Map<const Vector>;

  // sizes = {inputs, hidden..., outputs}; one activation per layer (sizes.size() - 1).
  // Parameters start at zero; call initPyTorchDefault.
  Mlp(std::vector<int> sizes, std::vector<Activation> activations);

  int numLayers() const { return static_cast<int>(activations_.size()); }
  int inputSize() const { return sizes_.front(); }
  int outputSize() const { return sizes_.back(); }
  const std::vector<int>& sizes() const { return sizes_; }
  const std::vector<Activation>& activations() const { return activations_; }
  Eigen::Index numParams() const { return params_.size(); }
  int widestLayer() const;

  Vector& params() { return params_; }
  const Vector& params() const { return params_; }
  WeightMap weight(int layer) { return weightIn(params_, layer); }
  ConstWeightMap weight(int layer) const { return weightIn(params_, layer); }
  BiasMap bias(int layer) { return biasIn(params_, layer); }
  ConstBiasMap bias(int layer) const { return biasIn(params_, layer); }
  // Views of one layer inside any vector laid out like params() (e.g. a gradient).
  WeightMap weightIn(Vector& flat, int layer) const;
  ConstWeightMap weightIn(const Vector& flat, int layer) const;
  BiasMap biasIn(Vector& flat, int layer) const;
  ConstBiasMap biasIn(const Vector& flat, int layer) const;

  // A fixed factor per input row, applied before the first layer (input normalisation,
  // e.g. a cadence of ~10 rad/s beside sines of ~1); empty = inputs as given. Not a
  // parameter and not part of write()/serialize(): the network's owner sets it.
  void setInputScale(Vector scale);
  const Vector& inputScale() const { return input_scale_; }

  // PyTorch's nn.Linear default: W and b uniform in +-1/sqrt(fan_in), layer by layer,
  // weights (column-major) before biases.
  void initPyTorchDefault(std::mt19937_64& rng);

  // Runs the first `batch` columns of ws.input() through the network; the result is
  // ws.output(batch). Keeps the activations in `ws` for backward().
  void forward(MlpWorkspace<Scalar>& ws, Eigen::Index batch) const;

  // Back-propagates ws.outputGrad() (dLoss/dOutput, first `batch` columns, filled by the
  // caller) through the activations of the last forward() on `ws`. Overwrites the
  // outputGrad and internal buffers of `ws`.
  //   param_grad: nullptr = skip the parameter gradients (e.g. when only dLoss/dInput is
  //               wanted); otherwise a vector laid out like params(), set or, with
  //               `accumulate`, added to.
  //   input_grad: also compute dLoss/dInput into ws.inputGrad(), for input rows
  //               first_input .. inputSize()-1 only (e.g. the action rows of a critic).
  void backward(MlpWorkspace<Scalar>& ws, Eigen::Index batch, Vector* param_grad, bool accumulate,
                bool input_grad, int first_input = 0) const;

  // Serialisation: write/read inside a caller's payload, or a sealed blob of its own.
  void write(ByteWriter& out) const;
  static Result<Mlp> read(ByteReader& in);
  std::string serialize() const;
  static Result<Mlp> deserialize(std::string_view blob);

  bool sameShape(const Mlp& other) const {
    return sizes_ == other.sizes_ && activations_ == other.activations_;
  }

 private:
  std::vector<int> sizes_;
  std::vector<Activation> activations_;
  std::vector<Eigen::Index> offsets_;  // start of W_l in params_; b_l follows W_l
  Vector params_;
  Vector input_scale_;
};

template <class Scalar>
class MlpWorkspace {
 public:
  using Matrix = MatrixX<Scalar>;
  using ConstBlock = Eigen::Block<const Matrix, Eigen::Dynamic, Eigen::Dynamic, true>;  // leftCols

  MlpWorkspace(const Mlp<Scalar>& net, Eigen::Index max_batch);

  Eigen::Index maxBatch() const { return max_batch_; }
  // inputs x max_batch: the caller writes the first `batch` columns before forward().
  Matrix& input() { return activations_.front(); }
  const Matrix& input() const { return activations_.front(); }
  ConstBlock output(Eigen::Index batch) const { return activations_.back().leftCols(batch); }
  // outputs x max_batch: dLoss/dOutput, written by the caller before backward().
  Matrix& outputGrad() { return deltas_.back(); }
  // inputs x max_batch: dLoss/dInput after backward(..., input_grad = true).
  const Matrix& inputGrad() const { return input_grad_; }

  // Activations after layer l (l = -1: the input), for tests and diagnostics.
  const Matrix& layerOutput(int layer) const { return activations_[layer + 1]; }

 private:
  friend class Mlp<Scalar>;
  Eigen::Index max_batch_;
  std::vector<Matrix> activations_;  // [0] input, [l+1] output of layer l
  std::vector<Matrix> deltas_;       // [l] dLoss/d(output of layer l), then d(pre-activation)
  Matrix input_grad_;
  Matrix scaled_input_;  // the first layer's input when the network scales its inputs
};

extern template class Mlp<float>;
extern template class Mlp<double>;
extern template class MlpWorkspace<float>;
extern template class MlpWorkspace<double>;

}  // namespace fes::rl
