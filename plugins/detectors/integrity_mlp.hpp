// Claxton et al. 2024's integrity network, as the authors publish it
// (QVPR/aarapsiproject, Model_Structure.md; QVPR/pyaarapsi nn/modules.py,
// BasicMLPNN): four fully connected layers of `width` (128) with ReLU and
// dropout between them, one output neuron and a sigmoid. Trained with
// LibTorch (Adam, the published batch size 8 and learning rate 1e-5) on
// the weighted squared error
//     L = 1/N sum_k w_k (y_k - p_k)^2,   w_k = cautiousness when y_k = 1,
// where y = 1 marks a match outside the tolerance: the published weight
// alpha > 1 on out-of-tolerance examples makes a cautious monitor, one that
// seldom calls a wrong match good. (The paper's network outputs P(in
// tolerance) and weights its 0 labels; this one outputs 1 minus that, which
// leaves every squared error unchanged.)
//
// Deterministic for a seed: initial weights (PyTorch's default,
// U(-1/sqrt(fan_in), 1/sqrt(fan_in))), the shuffle of every epoch and every
// dropout mask come from advpr's Rng, never torch's global generator.
// Scoring is plain Eigen over the trained weights: no autograd per step,
// and safe to call from many clones at once.
#pragma once
#include <advpr/learned_detector.hpp>

namespace advpr {

struct IntegrityMlpSettings {
  int width = 128;
  int epochs = 50;  // the lab's setting for AP-GeM and NetVLAD features
  int batch_size = 8;
  double learning_rate = 1e-5;
  double dropout = 0.1;
  double cautiousness = 6.0;  // the lab's AP-GeM loss: 1 + weight_fp with weight_fp = 5
};

class IntegrityMlp : public OwnClassifier {
 public:
  explicit IntegrityMlp(const IntegrityMlpSettings& settings) : settings_(settings) {}
  void train(const FeatureMatrix& rows, const std::vector<int>& labels, std::uint64_t seed) override;
  double probability(const float* row, int features) const override;
  State state() const override;
  void setState(const State& state, int features) override;
  static constexpr int kLayers = 5;  // four hidden layers and the output layer

 private:
  IntegrityMlpSettings settings_;
  // Layer l maps weights_[l].cols() inputs to weights_[l].rows() outputs.
  std::vector<FeatureMatrix> weights_, biases_;
};

}  // namespace advpr
