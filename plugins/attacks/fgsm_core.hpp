// FGSM / PGD on a batch of images for a VPR descriptor network, in LibTorch:
// the network, its preprocessing and pooling come from
// common/torch_network.hpp, so the gradient reaches the original 0-255
// pixels and epsilon means the same for every model. Header-only so the
// tests can drive it with small networks of their own.
#pragma once
#include "common/torch_network.hpp"

#include <advpr/error.hpp>

#include <cstdlib>
#include <functional>
#include <vector>

namespace advpr::fgsm {

using torch_network::describe;
using torch_network::Engine;
using torch_network::loadEngine;
using torch_network::loadNetwork;
using torch_network::Network;
using torch_network::networkInput;
using torch_network::pool;
using torch_network::Preprocessing;
using torch_network::preprocessingFrom;
using torch_network::toImage;
using torch_network::toTensor;

// Triplet loss the attack maximises, summed over the batch (B x D rows):
// relu(d(q, positive) - d(q, negative) + margin). Each image's loss depends
// on its own pixels only, so the sum's gradient is every image's own.
inline torch::Tensor tripletLoss(const torch::Tensor& q, const torch::Tensor& positive, const torch::Tensor& negative,
                                 double margin) {
  return torch::relu((q - positive).norm(2, 1) - (q - negative).norm(2, 1) + margin).sum();
}

inline torch::Tensor lossOf(const Network& net, const Preprocessing& pre, const torch::Tensor& pixels,
                            const torch::Tensor& positive, const torch::Tensor& negative, double margin,
                            const Engine& engine = {}) {
  return tripletLoss(describe(net, pre, pixels, engine), positive, negative, margin);
}

// The pixels each image's perturbation is confined to (all of them at
// fraction 1): B x H x W x 1, 1 at image j's locations[j] (row * cols + col).
inline torch::Tensor pixelMask(int rows, int cols, const std::vector<std::vector<int>>& locations) {
  const auto n = static_cast<int64_t>(locations.size());
  torch::Tensor mask = torch::zeros({n, static_cast<int64_t>(rows) * cols}, torch::kFloat32);
  float* m = mask.data_ptr<float>();
  for (std::size_t j = 0; j < locations.size(); ++j)
    for (int loc : locations[j]) m[j * static_cast<std::size_t>(rows) * cols + static_cast<std::size_t>(loc)] = 1.0f;
  return mask.view({n, rows, cols, 1});
}

// The references more than `gap` indices from `positive` (an attack's
// negatives: far enough along the route to be a wrong place); none: an error.
inline std::vector<int> farReferences(int count, int positive, int gap, const char* who) {
  std::vector<int> far;
  for (int r = 0; r < count; ++r)
    if (std::abs(r - positive) > gap) far.push_back(r);
  if (far.empty()) fail("{}: no reference lies more than negative_gap = {} frames from the positive", who, gap);
  return far;
}

// The hard negative: of the far references, the one closest to the
// positive's descriptor (rows of `refs`).
inline int closestFarReference(const torch::Tensor& refs, int positive, int gap, const char* who) {
  const auto far = farReferences(static_cast<int>(refs.size(0)), positive, gap, who);
  const torch::Tensor d = (refs - refs[positive].unsqueeze(0)).norm(2, 1).contiguous();
  const float* distance = d.data_ptr<float>();
  int best = far.front();
  for (int r : far)
    if (distance[r] < distance[best]) best = r;
  return best;
}

// A loss of the batch's descriptors (B x D) that an attack maximises.
using Loss = std::function<torch::Tensor(const torch::Tensor& descriptors)>;

// The targeted loss: minus each image's L2 distance to its own row of
// `target`, summed -- maximising it pulls each descriptor toward its target
// (an attack that wants the query matched to a chosen place).
inline torch::Tensor towardLoss(const torch::Tensor& q, const torch::Tensor& target) {
  return -(q - target).norm(2, 1).sum();
}

// d loss / d pixels, of the pixels alone: autograd::grad, not backward(),
// which would also compute (and accumulate) the gradient of every weight
// that requires one.
inline torch::Tensor gradientOf(const Network& net, const Preprocessing& pre, const torch::Tensor& pixels,
                                const Loss& loss, const Engine& engine = {}) {
  torch::AutoGradMode with_gradients(true);  // whatever guard the caller holds
  torch::Tensor x = pixels.detach().clone().requires_grad_(true);
  const torch::Tensor value = loss(describe(net, pre, x, engine));
  return torch::autograd::grad({value}, {x})[0].detach();
}

inline torch::Tensor gradient(const Network& net, const Preprocessing& pre, const torch::Tensor& pixels,
                              const torch::Tensor& positive, const torch::Tensor& negative, double margin,
                              const Engine& engine = {}) {
  return gradientOf(net, pre, pixels, [&](const torch::Tensor& q) { return tripletLoss(q, positive, negative, margin); },
                    engine);
}

// steps == 1: FGSM, x + epsilon * sign(grad). steps > 1: PGD with step alpha,
// projected back into the L-infinity ball of radius epsilon. Always clipped to
// [0, 255]. `pixels` H x W x 3 or B x H x W x 3; `mask` (H x W x 1 or
// B x H x W x 1, 0/1) limits the pixels that may change.
inline torch::Tensor ascend(const Network& net, const Preprocessing& pre, const torch::Tensor& pixels, const Loss& loss,
                            double epsilon, int steps, double alpha, const torch::Tensor& mask,
                            const Engine& engine = {}) {
  torch::Tensor x = pixels.detach().clone();
  if (epsilon <= 0) return x;
  const double step = steps == 1 ? epsilon : alpha;
  for (int s = 0; s < steps; ++s) {
    x = x + step * gradientOf(net, pre, x, loss, engine).sign() * mask;
    x = torch::min(torch::max(x, pixels - epsilon), pixels + epsilon).clamp(0, 255);
  }
  return x;
}

// The triplet attack: `positive`/`negative` one row per image.
inline torch::Tensor attack(const Network& net, const Preprocessing& pre, const torch::Tensor& pixels,
                            const torch::Tensor& positive, const torch::Tensor& negative, double margin,
                            double epsilon, int steps, double alpha, const torch::Tensor& mask,
                            const Engine& engine = {}) {
  return ascend(net, pre, pixels,
                [&](const torch::Tensor& q) { return tripletLoss(q, positive, negative, margin); }, epsilon, steps,
                alpha, mask, engine);
}

}  // namespace advpr::fgsm
