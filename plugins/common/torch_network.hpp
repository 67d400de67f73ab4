// A TorchScript VPR network in LibTorch, shared by the fgsm attack and the
// torchscript descriptor (one loader, one preprocessing, one pooling, so the
// attack's gradients and the descriptor's features come from the same graph).
// The preprocessing (colour order, resize, mean, scale, std) and the pooling
// (GeM, mean, or none for networks that output descriptors; then L2) are
// differentiable torch ops. Header-only: each plugin compiles its own copy
// (plugins never link each other) and the tests drive it with small networks.
#pragma once
#include <advpr/error.hpp>
#include <advpr/preprocessing.hpp>
#include <torch/script.h>
#include <torch/torch.h>

#include <functional>
#include <opencv2/core.hpp>

namespace advpr::torch_network {

using Network = std::function<torch::Tensor(const torch::Tensor&)>;  // 1x3xHxW -> 1xCxhxw (or 1xD)

// The kernel's input preprocessing plus the pooling of the feature map.
struct Preprocessing : ImagePreprocessing {
  std::string pooling = "gem";  // gem | mean | none
  double gem_p = 3.0;
};

// H x W x 3 float tensor (BGR, 0-255) of an 8-bit image.
inline torch::Tensor toTensor(const cv::Mat& image) {
  cv::Mat f;
  image.convertTo(f, CV_32FC3);
  return torch::from_blob(f.data, {f.rows, f.cols, 3}, torch::kFloat32).clone();
}

inline cv::Mat toImage(const torch::Tensor& pixels) {
  torch::Tensor t = pixels.detach().round().clamp(0, 255).to(torch::kUInt8).contiguous();
  cv::Mat out(static_cast<int>(t.size(0)), static_cast<int>(t.size(1)), CV_8UC3);
  std::memcpy(out.data, t.data_ptr(), out.total() * 3);
  return out;
}

// The preprocessing and pooling parameters of a plugin, and its TorchScript
// network in eval mode; `who` ("fgsm", "torchscript") heads the errors.
inline Preprocessing preprocessingFrom(const Params& p) {
  Preprocessing pre;
  static_cast<ImagePreprocessing&>(pre) = ImagePreprocessing::fromParams(p);
  pre.pooling = p.getString("pooling");
  pre.gem_p = p.getDouble("gem_p");
  return pre;
}

inline torch::jit::script::Module loadNetwork(const std::string& path, const char* who) {
  if (path.empty()) fail("{}: parameter 'model' must name a TorchScript (.pt) descriptor network", who);
  torch::jit::script::Module module;
  try {
    module = torch::jit::load(path);
  } catch (const std::exception& e) {
    fail("{}: LibTorch cannot load '{}': {}", who, path, e.what());
  }
  module.eval();
  return module;
}

// The network's input (1 x 3 x height x width) for an H x W x 3 BGR 0-255 tensor.
inline torch::Tensor networkInput(const Preprocessing& pre, const torch::Tensor& pixels) {
  torch::Tensor x = pixels.permute({2, 0, 1}).unsqueeze(0);
  if (pre.swap_rb) x = x.flip(1);
  if (x.size(2) != pre.height || x.size(3) != pre.width)
    x = torch::nn::functional::interpolate(
        x, torch::nn::functional::InterpolateFuncOptions()
               .size(std::vector<int64_t>{pre.height, pre.width})
               .mode(torch::kBilinear)
               .align_corners(false));
  const auto mean = torch::tensor({pre.mean[0], pre.mean[1], pre.mean[2]}, torch::kFloat32).view({1, 3, 1, 1});
  const auto stdev = torch::tensor({pre.std[0], pre.std[1], pre.std[2]}, torch::kFloat32).view({1, 3, 1, 1});
  return (x - mean) * pre.scale / stdev;
}

// L2-normalised descriptors (B x C) of the network's output for a batch.
inline torch::Tensor pool(const Preprocessing& pre, const torch::Tensor& map) {
  if (pre.pooling != "none" && map.dim() != 4)
    fail("fgsm: the network returns a {}-D tensor, pooling '{}' needs 1 x C x h x w; set pooling: none for "
         "networks that output the descriptor (tools/export --torchscript graphs)",
         map.dim(), pre.pooling);
  torch::Tensor pooled;
  if (pre.pooling == "none")
    pooled = map.flatten(1);
  else if (pre.pooling == "gem")
    pooled = map.clamp_min(1e-6).pow(pre.gem_p).mean({2, 3}).pow(1.0 / pre.gem_p);
  else
    pooled = map.mean({2, 3});
  return torch::nn::functional::normalize(pooled, torch::nn::functional::NormalizeFuncOptions().dim(1));
}

// L2-normalised descriptor (1 x C) of an H x W x 3 BGR 0-255 tensor.
inline torch::Tensor describe(const Network& net, const Preprocessing& pre, const torch::Tensor& pixels) {
  return pool(pre, net(networkInput(pre, pixels)));
}

}  // namespace advpr::torch_network
