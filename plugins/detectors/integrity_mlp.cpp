#include "integrity_mlp.hpp"

#include <advpr/error.hpp>
#include <advpr/rng.hpp>

#include <torch/torch.h>

#include <cmath>
#include <numeric>

namespace advpr {
namespace {

// A matrix of `rows` x `cols` draws from U(-bound, bound), as PyTorch's nn.Linear starts.
torch::Tensor uniformTensor(Rng& rng, long rows, long cols, double bound) {
  torch::Tensor t = torch::empty({rows, cols}, torch::kFloat32);
  float* p = t.data_ptr<float>();
  for (long i = 0; i < rows * cols; ++i) p[i] = static_cast<float>(rng.uniform(-bound, bound));
  return t.requires_grad_(true);
}

// Inverted dropout's mask: 0 with probability p, else 1 / (1 - p).
torch::Tensor dropoutMask(Rng& rng, long rows, long cols, double p) {
  torch::Tensor t = torch::empty({rows, cols}, torch::kFloat32);
  float* m = t.data_ptr<float>();
  const auto keep = static_cast<float>(1.0 / (1.0 - p));
  for (long i = 0; i < rows * cols; ++i) m[i] = rng.uniform() < p ? 0.0f : keep;
  return t;
}

FeatureMatrix toMatrix(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().contiguous();
  FeatureMatrix m(c.size(0), c.size(1));
  std::copy(c.data_ptr<float>(), c.data_ptr<float>() + c.numel(), m.data());
  return m;
}

}  // namespace

void IntegrityMlp::train(const FeatureMatrix& rows, const std::vector<int>& labels, std::uint64_t seed) {
  const long n = rows.rows(), features = rows.cols(), width = settings_.width;
  Rng rng(seed);
  const std::vector<long> in{features, width, width, width, width}, out{width, width, width, width, 1};
  std::vector<torch::Tensor> w, b, params;
  for (int l = 0; l < kLayers; ++l) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(in[l]));
    w.push_back(uniformTensor(rng, out[l], in[l], bound));
    b.push_back(uniformTensor(rng, 1, out[l], bound));
    params.push_back(w.back());
    params.push_back(b.back());
  }
  torch::optim::Adam adam(params, torch::optim::AdamOptions(settings_.learning_rate));
  const torch::Tensor x = torch::from_blob(const_cast<float*>(rows.data()), {n, features}, torch::kFloat32).clone();
  torch::Tensor y = torch::empty({n, 1}, torch::kFloat32), weight = torch::empty({n, 1}, torch::kFloat32);
  for (long i = 0; i < n; ++i) {
    y[i][0] = static_cast<float>(labels[static_cast<std::size_t>(i)]);
    weight[i][0] = labels[static_cast<std::size_t>(i)] == 1 ? static_cast<float>(settings_.cautiousness) : 1.0f;
  }
  std::vector<long> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0L);
  for (int epoch = 0; epoch < settings_.epochs; ++epoch) {
    for (long i = n - 1; i > 0; --i) std::swap(order[i], order[rng.below(static_cast<std::uint64_t>(i + 1))]);
    for (long start = 0; start < n; start += settings_.batch_size) {
      const long count = std::min<long>(settings_.batch_size, n - start);
      const torch::Tensor pick = torch::from_blob(order.data() + start, {count}, torch::kInt64);
      torch::Tensor h = x.index_select(0, pick);
      for (int l = 0; l < kLayers; ++l) {
        if (l > 0) {
          h = torch::relu(h);
          if (settings_.dropout > 0) h = h * dropoutMask(rng, count, width, settings_.dropout);
        }
        h = torch::addmm(b[l], h, w[l].t());
      }
      const torch::Tensor error = y.index_select(0, pick) - torch::sigmoid(h);
      const torch::Tensor loss = (weight.index_select(0, pick) * error * error).mean();
      adam.zero_grad();
      loss.backward();
      adam.step();
    }
  }
  weights_.clear(), biases_.clear();
  for (int l = 0; l < kLayers; ++l) weights_.push_back(toMatrix(w[l])), biases_.push_back(toMatrix(b[l]));
  for (const auto& m : weights_)
    if (!m.allFinite()) fail("the integrity MLP's training diverged (non-finite weights); lower learning_rate");
}

double IntegrityMlp::probability(const float* row, int features) const {
  if (weights_.empty() || weights_[0].cols() != features)
    fail("the integrity MLP has no weights for {} inputs (train it first)", features);
  Eigen::VectorXf h = Eigen::Map<const Eigen::VectorXf>(row, features);
  for (int l = 0; l < kLayers; ++l) {
    if (l > 0) h = h.cwiseMax(0.0f);
    h = weights_[l] * h + biases_[l].transpose();
  }
  return 1.0 / (1.0 + std::exp(-static_cast<double>(h(0))));
}

OwnClassifier::State IntegrityMlp::state() const {
  State s;
  for (int l = 0; l < static_cast<int>(weights_.size()); ++l) {
    s.emplace_back("w" + std::to_string(l), weights_[l]);
    s.emplace_back("b" + std::to_string(l), biases_[l]);
  }
  return s;
}

void IntegrityMlp::setState(const State& state, int features) {
  if (state.size() != 2 * kLayers)
    fail("the integrity MLP's model holds {} matrices, not {} (w0, b0, ..., w4, b4)", state.size(), 2 * kLayers);
  std::vector<FeatureMatrix> w, b;
  long inputs = features;
  for (int l = 0; l < kLayers; ++l) {
    const auto& [wname, wm] = state[2 * l];
    const auto& [bname, bm] = state[2 * l + 1];
    if (wname != "w" + std::to_string(l) || bname != "b" + std::to_string(l))
      fail("the integrity MLP's matrices {} and {} should be w{} and b{}", wname, bname, l, l);
    const long outputs = l + 1 == kLayers ? 1 : state[0].second.rows();
    if (wm.rows() != outputs || wm.cols() != inputs || bm.rows() != 1 || bm.cols() != outputs)
      fail("the integrity MLP's layer {} is {}x{} with a {}x{} bias, not {}x{} with a 1x{} bias", l, wm.rows(),
           wm.cols(), bm.rows(), bm.cols(), outputs, inputs, outputs);
    w.push_back(wm), b.push_back(bm);
    inputs = outputs;
  }
  weights_ = std::move(w), biases_ = std::move(b);
}

}  // namespace advpr
