#include "rl/nn.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "rl/rng.h"

namespace fes::rl {

namespace {
constexpr std::string_view kMlpTag = "fescycle.rl.mlp";
constexpr std::uint32_t kMlpVersion = 1;
constexpr int kMaxLayerSize = 1 << 16;
constexpr int kMaxLayers = 64;
}  // namespace

template <class Scalar>
Mlp<Scalar>::Mlp(std::vector<int> sizes, std::vector<Activation> activations)
    : sizes_(std::move(sizes)), activations_(std::move(activations)) {
  if (sizes_.size() < 2 || activations_.size() != sizes_.size() - 1) {
    throw std::invalid_argument("Mlp: need {inputs, ..., outputs} and one activation per layer");
  }
  Eigen::Index total = 0;
  for (int l = 0; l < numLayers(); ++l) {
    if (sizes_[l] < 1 || sizes_[l + 1] < 1) throw std::invalid_argument("Mlp: empty layer");
    offsets_.push_back(total);
    total += Eigen::Index{sizes_[l + 1]} * (sizes_[l] + 1);
  }
  params_ = Vector::Zero(total);
}

template <class Scalar>
void Mlp<Scalar>::setInputScale(Vector scale) {
  if (scale.size() != 0 && scale.size() != inputSize()) {
    throw std::invalid_argument("Mlp: input scale needs one factor per input");
  }
  input_scale_ = std::move(scale);
}

template <class Scalar>
int Mlp<Scalar>::widestLayer() const {
  return *std::max_element(sizes_.begin(), sizes_.end());
}

template <class Scalar>
typename Mlp<Scalar>::WeightMap Mlp<Scalar>::weightIn(Vector& flat, int layer) const {
  return WeightMap(flat.data() + offsets_[layer], sizes_[layer + 1], sizes_[layer]);
}
template <class Scalar>
typename Mlp<Scalar>::ConstWeightMap Mlp<Scalar>::weightIn(const Vector& flat, int layer) const {
  return ConstWeightMap(flat.data() + offsets_[layer], sizes_[layer + 1], sizes_[layer]);
}
template <class Scalar>
typename Mlp<Scalar>::BiasMap Mlp<Scalar>::biasIn(Vector& flat, int layer) const {
  return BiasMap(flat.data() + offsets_[layer] + Eigen::Index{sizes_[layer + 1]} * sizes_[layer],
                 sizes_[layer + 1]);
}
template <class Scalar>
typename Mlp<Scalar>::ConstBiasMap Mlp<Scalar>::biasIn(const Vector& flat, int layer) const {
  return ConstBiasMap(
      flat.data() + offsets_[layer] + Eigen::Index{sizes_[layer + 1]} * sizes_[layer],
      sizes_[layer + 1]);
}

template <class Scalar>
void Mlp<Scalar>::initPyTorchDefault(std::mt19937_64& rng) {
  for (int l = 0; l < numLayers(); ++l) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(sizes_[l]));
    auto fill = [&](Scalar* data, Eigen::Index count) {
      for (Eigen::Index i = 0; i < count; ++i) {
        data[i] = static_cast<Scalar>(bound * (2.0 * uniform01(rng) - 1.0));
      }
    };
    WeightMap w = weight(l);
    BiasMap b = bias(l);
    fill(w.data(), w.size());
    fill(b.data(), b.size());
  }
}

// A workspace of another network or a batch beyond its size is a programming error;
// checking costs nothing next to the GEMMs.
template <class Scalar>
void checkWorkspace(const std::vector<int>& sizes, const MlpWorkspace<Scalar>& ws,
                    Eigen::Index batch) {
  if (batch < 1 || batch > ws.maxBatch() || ws.input().rows() != sizes.front() ||
      ws.layerOutput(static_cast<int>(sizes.size()) - 2).rows() != sizes.back()) {
    throw std::length_error("Mlp: workspace of another shape, or batch outside [1, max_batch]");
  }
}

template <class Scalar>
void Mlp<Scalar>::forward(MlpWorkspace<Scalar>& ws, Eigen::Index batch) const {
  checkWorkspace(sizes_, ws, batch);
  const bool scaled = input_scale_.size() != 0;
  if (scaled) {
    ws.scaled_input_.leftCols(batch).noalias() =
        input_scale_.asDiagonal() * ws.activations_[0].leftCols(batch);
  }
  for (int l = 0; l < numLayers(); ++l) {
    auto in = (l == 0 && scaled ? ws.scaled_input_ : ws.activations_[l]).leftCols(batch);
    auto out = ws.activations_[l + 1].leftCols(batch);
    const ConstBiasMap b = bias(l);
    // the bias first, then the GEMM over the batch adds to it (an `=` product would
    // clear the output first anyway)
    out.colwise() = b;
    out.noalias() += weight(l) * in;
    switch (activations_[l]) {
      case Activation::identity:
        break;
      case Activation::relu:
        out = out.cwiseMax(Scalar(0));
        break;
      case Activation::sigmoid:
        out.array() = Scalar(1) / (Scalar(1) + (-out.array()).exp());
        break;
    }
  }
}

template <class Scalar>
void Mlp<Scalar>::backward(MlpWorkspace<Scalar>& ws, Eigen::Index batch, Vector* param_grad,
                           bool accumulate, bool input_grad, int first_input) const {
  checkWorkspace(sizes_, ws, batch);
  if (first_input < 0 || first_input >= inputSize()) {
    throw std::out_of_range("Mlp::backward: first_input outside the input rows");
  }
  for (int l = numLayers() - 1; l >= 0; --l) {
    auto delta = ws.deltas_[l].leftCols(batch);  // dLoss/d(output of layer l)
    const auto out = ws.activations_[l + 1].leftCols(batch);
    // through the activation: dLoss/d(pre-activation), from the stored outputs
    switch (activations_[l]) {
      case Activation::identity:
        break;
      case Activation::relu:
        delta.array() = (out.array() > Scalar(0)).select(delta.array(), Scalar(0));
        break;
      case Activation::sigmoid:
        delta.array() *= out.array() * (Scalar(1) - out.array());
        break;
    }
    if (param_grad != nullptr) {
      WeightMap gw = weightIn(*param_grad, l);
      BiasMap gb = biasIn(*param_grad, l);
      const bool scaled = l == 0 && input_scale_.size() != 0;
      const auto in = (scaled ? ws.scaled_input_ : ws.activations_[l]).leftCols(batch);
      if (accumulate) {
        gw.noalias() += delta * in.transpose();
        gb.noalias() += delta.rowwise().sum();
      } else {
        gw.noalias() = delta * in.transpose();
        gb.noalias() = delta.rowwise().sum();
      }
    }
    if (l > 0) {
      ws.deltas_[l - 1].leftCols(batch).noalias() = weight(l).transpose() * delta;
    } else if (input_grad) {
      const int rows = inputSize() - first_input;
      auto grad = ws.input_grad_.middleRows(first_input, rows).leftCols(batch);
      grad.noalias() = weight(0).rightCols(rows).transpose() * delta;
      if (input_scale_.size() != 0) grad = input_scale_.tail(rows).asDiagonal() * grad;
    }
  }
}

template <class Scalar>
void Mlp<Scalar>::write(ByteWriter& out) const {
  out.u32(sizeof(Scalar));
  out.u32(static_cast<std::uint32_t>(numLayers()));
  for (const int size : sizes_) out.u32(static_cast<std::uint32_t>(size));
  for (const Activation a : activations_) out.u8(static_cast<std::uint8_t>(a));
  out.u64(static_cast<std::uint64_t>(params_.size()));
  out.scalars(params_.data(), params_.size());
}

template <class Scalar>
Result<Mlp<Scalar>> Mlp<Scalar>::read(ByteReader& in) {
  std::uint32_t scalar_bytes = 0, layers = 0;
  if (!in.u32(scalar_bytes) || !in.u32(layers)) return Error{"mlp: truncated header"};
  if (scalar_bytes != sizeof(Scalar)) {
    return Error{"mlp: stored with " + std::to_string(scalar_bytes) + "-byte scalars, expected " +
                 std::to_string(sizeof(Scalar))};
  }
  if (layers < 1 || layers > kMaxLayers) return Error{"mlp: implausible layer count"};
  std::vector<int> sizes(layers + 1);
  for (int& size : sizes) {
    std::uint32_t value = 0;
    if (!in.u32(value)) return Error{"mlp: truncated sizes"};
    if (value < 1 || value > kMaxLayerSize) return Error{"mlp: implausible layer size"};
    size = static_cast<int>(value);
  }
  std::vector<Activation> activations(layers);
  for (Activation& a : activations) {
    std::uint8_t value = 0;
    if (!in.u8(value)) return Error{"mlp: truncated activations"};
    if (value > static_cast<std::uint8_t>(Activation::sigmoid)) {
      return Error{"mlp: unknown activation " + std::to_string(value)};
    }
    a = static_cast<Activation>(value);
  }
  Mlp net(std::move(sizes), std::move(activations));
  std::uint64_t count = 0;
  if (!in.u64(count)) return Error{"mlp: truncated parameter count"};
  if (count != static_cast<std::uint64_t>(net.numParams())) {
    return Error{"mlp: parameter count does not match the layer sizes"};
  }
  if (!in.scalars(net.params_.data(), net.params_.size())) return Error{"mlp: truncated weights"};
  return net;
}

template <class Scalar>
std::string Mlp<Scalar>::serialize() const {
  ByteWriter out;
  write(out);
  return sealBlob(kMlpTag, kMlpVersion, out.bytes());
}

template <class Scalar>
Result<Mlp<Scalar>> Mlp<Scalar>::deserialize(std::string_view blob) {
  auto opened = openBlob(blob, kMlpTag, kMlpVersion);
  if (!opened) return Error{opened.error()};
  ByteReader in(opened->payload);
  auto net = read(in);
  if (net && !in.atEnd()) return Error{"mlp: trailing bytes after the weights"};
  return net;
}

template <class Scalar>
MlpWorkspace<Scalar>::MlpWorkspace(const Mlp<Scalar>& net, Eigen::Index max_batch)
    : max_batch_(max_batch) {
  if (max_batch < 1) throw std::invalid_argument("MlpWorkspace: max_batch < 1");
  for (const int size : net.sizes()) activations_.push_back(Matrix::Zero(size, max_batch));
  for (int l = 0; l < net.numLayers(); ++l) {
    deltas_.push_back(Matrix::Zero(net.sizes()[l + 1], max_batch));
  }
  input_grad_ = Matrix::Zero(net.inputSize(), max_batch);
  scaled_input_ = Matrix::Zero(net.inputSize(), max_batch);
}

template class Mlp<float>;
template class Mlp<double>;
template class MlpWorkspace<float>;
template class MlpWorkspace<double>;

}  // namespace fes::rl
