// FGSM / PGD on an image for a VPR descriptor network, in LibTorch: the
// network, its preprocessing and pooling come from common/torch_network.hpp,
// so the gradient reaches the original 0-255 pixels and epsilon means the
// same for every model. Header-only so the tests can drive it with small
// networks of their own.
#pragma once
#include "common/torch_network.hpp"

namespace advpr::fgsm {

using torch_network::describe;
using torch_network::loadNetwork;
using torch_network::Network;
using torch_network::networkInput;
using torch_network::pool;
using torch_network::Preprocessing;
using torch_network::preprocessingFrom;
using torch_network::toImage;
using torch_network::toTensor;

// Triplet loss the attack maximises: relu(d(q, positive) - d(q, negative) + margin).
inline torch::Tensor tripletLoss(const torch::Tensor& q, const torch::Tensor& positive, const torch::Tensor& negative,
                                 double margin) {
  return torch::relu((q - positive).norm() - (q - negative).norm() + margin);
}

inline torch::Tensor lossOf(const Network& net, const Preprocessing& pre, const torch::Tensor& pixels,
                            const torch::Tensor& positive, const torch::Tensor& negative, double margin) {
  return tripletLoss(describe(net, pre, pixels), positive, negative, margin);
}

// d loss / d pixels.
inline torch::Tensor gradient(const Network& net, const Preprocessing& pre, const torch::Tensor& pixels,
                              const torch::Tensor& positive, const torch::Tensor& negative, double margin) {
  torch::Tensor x = pixels.detach().clone().requires_grad_(true);
  lossOf(net, pre, x, positive, negative, margin).backward();
  return x.grad().detach();
}

// steps == 1: FGSM, x + epsilon * sign(grad). steps > 1: PGD with step alpha,
// projected back into the L-infinity ball of radius epsilon. Always clipped to
// [0, 255]. `mask` (H x W x 1, 0/1) limits the pixels that may change.
inline torch::Tensor attack(const Network& net, const Preprocessing& pre, const torch::Tensor& pixels,
                            const torch::Tensor& positive, const torch::Tensor& negative, double margin,
                            double epsilon, int steps, double alpha, const torch::Tensor& mask) {
  torch::Tensor x = pixels.detach().clone();
  if (epsilon <= 0) return x;
  const double step = steps == 1 ? epsilon : alpha;
  for (int s = 0; s < steps; ++s) {
    x = x + step * gradient(net, pre, x, positive, negative, margin).sign() * mask;
    x = torch::min(torch::max(x, pixels - epsilon), pixels + epsilon).clamp(0, 255);
  }
  return x;
}

}  // namespace advpr::fgsm
