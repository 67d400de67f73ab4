// A TorchScript VPR network in LibTorch, shared by the fgsm attack and the
// torchscript descriptor (one loader, one preprocessing, one pooling, so the
// attack's gradients and the descriptor's features come from the same graph).
// The preprocessing (colour order, resize, mean, scale, std) and the pooling
// (GeM, mean, or none for networks that output descriptors; then L2) are
// differentiable torch ops. Header-only: each plugin compiles its own copy
// (plugins never link each other) and the tests drive it with small networks.
#pragma once
#include <advpr/error.hpp>
#include <advpr/large_buffers.hpp>
#include <advpr/parallel.hpp>
#include <advpr/plugin.hpp>
#include <advpr/preprocessing.hpp>
#include "common/pointwise_convolution.hpp"
#include <torch/csrc/jit/ir/constants.h>
#include <torch/csrc/jit/passes/subgraph_rewrite.h>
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

// Every graph of the module's methods, submodules' included: runOnModule()
// reaches only the top module's methods, and an unfrozen module calls its
// submodules' own graphs.
inline void forEachGraph(torch::jit::script::Module& module,
                         const std::function<void(std::shared_ptr<torch::jit::Graph>&)>& fn) {
  for (const auto& part : module.modules())
    for (const auto& method : part.get_methods()) {
      auto graph = torch::jit::toGraphFunction(method.function()).graph();
      fn(graph);
    }
}

// Every aten::linear of the network becomes oneDNN's inner product on a
// copy of its input: LibTorch runs linear layers through the system BLAS
// (Debian's: OpenBLAS), which reaches ~55% of oneDNN's speed on a ViT's
// 530 x 768 x 3072 products here (SALAD 1.2x, docs/performance.md). The
// inputs and outputs stay dense tensors, so the other operations and the
// pooling see what they saw; only the rounding of the products differs.
// oneDNN's inner product has a backward pass, so gradients flow through it.
inline void linearThroughOneDnn(torch::jit::script::Module& module) {
  torch::jit::SubgraphRewriter rewriter;
  rewriter.RegisterRewritePattern(R"IR(
graph(%input, %weight, %bias):
  %out = aten::linear(%input, %weight, %bias)
  return (%out))IR",
                                  R"IR(
graph(%input, %weight, %bias):
  %none : NoneType = prim::Constant()
  %format : int = prim::Constant[value=0]()
  %dense = aten::contiguous(%input, %format)
  %onednn = aten::to_mkldnn(%dense, %none)
  %product = aten::mkldnn_linear(%onednn, %weight, %bias)
  %out = aten::to_dense(%product, %none)
  return (%out))IR");
  forEachGraph(module, [&](std::shared_ptr<torch::jit::Graph>& graph) { rewriter.runOnGraph(graph); });
}

// Every aten::clamp with constant numeric bounds (ReLU6 as a traced graph
// writes it) becomes aten::hardtanh, as torchvision's ReLU6 is: the same
// values forward, and a gradient of one kernel where clamp's is built from
// two comparisons, a logical and and a where, each a full-size tensor
// (MobileNetV2's 35 ReLU6 made its FGSM 1.4x slower than torchvision's,
// docs/performance.md). Only at an input exactly on a bound do the
// gradients differ (hardtanh's 0, clamp's 1).
inline void clampAsHardtanh(torch::jit::script::Module& module) {
  const auto clamp = c10::Symbol::fromQualString("aten::clamp");
  const auto hardtanh = c10::Symbol::fromQualString("aten::hardtanh");
  const auto numeric = [](const torch::jit::Value* v) {
    const auto value = torch::jit::toIValue(v);
    return value && (value->isDouble() || value->isInt());
  };
  forEachGraph(module, [&](std::shared_ptr<torch::jit::Graph>& graph) {
    for (auto* node : torch::jit::findAllNodes(*graph, clamp, /*recurse=*/true))
      if (node->inputs().size() == 3 && numeric(node->input(1)) && numeric(node->input(2)))
        replaceNode(node, hardtanh, {node->input(0), node->input(1), node->input(2)});
  });
}

// How a plugin runs its network; the descriptor and the attack read the same
// parameters (engineParams()), so a model runs the same way in both.
struct Engine {
  bool freeze = true;          // weights as constants, batch norms folded (torch.jit.freeze)
  bool channels_last = false;  // the input batch NHWC: oneDNN keeps it through the convolutions
  bool onednn_linear = true;   // linearThroughOneDnn
  bool onednn_pointwise = true;  // pointwiseConvolutionThroughOneDnn (frozen weights only)
  int threads = 0;             // LibTorch intra-op threads, 0 = every core
  // LibTorch allocates every intermediate tensor anew; without this each
  // pass page-faults its working set again (a 4 KiB fault costs ~15 us on
  // this VM: SALAD's forward 0.47 -> 0.80 img/s, SqueezeNet's FGSM 1.9x,
  // docs/performance.md).
  bool keep_freed_memory = true;

  static Engine fromParams(const Params& p) {
    Engine e;
    e.freeze = p.getBool("freeze");
    e.channels_last = p.getString("memory_format") == "channels_last";
    e.onednn_linear = p.getString("linear") == "onednn";
    e.onednn_pointwise = p.getString("pointwise") == "onednn";
    e.threads = p.get<int>("threads");
    e.keep_freed_memory = p.getBool("keep_freed_memory");
    return e;
  }
  // The batch in the layout the network is run in: the pixels arrive as
  // permuted H x W x 3 images, neither layout (a ViT ran at 60% of its speed
  // on the mixed one).
  torch::Tensor layout(const torch::Tensor& batch) const {
    return batch.contiguous(channels_last ? at::MemoryFormat::ChannelsLast : at::MemoryFormat::Contiguous);
  }
  // Only when it changes: set_num_threads on every call halved SqueezeNet's
  // throughput (each call rebuilds LibTorch's thread state).
  void useThreads() const {
    const int wanted = threadCount(threads);
    if (torch::get_num_threads() != wanted) torch::set_num_threads(wanted);
  }
};

// The network of `path` made ready to run as `engine` says. Frozen, its
// weights are constants: a gradient attack then computes the gradient of
// the input only (no weight gradients) through folded batch norms.
inline torch::jit::script::Module loadEngine(const std::string& path, const char* who, const Engine& engine) {
  auto module = loadNetwork(path, who);
  if (engine.keep_freed_memory) keepFreedMemory();
  if (engine.freeze) {
    try {
      module = torch::jit::freeze(module);
    } catch (const std::exception& e) {
      fail("{}: LibTorch cannot freeze '{}' ({}); set freeze: false", who, path, e.what());
    }
  }
  if (engine.onednn_linear) linearThroughOneDnn(module);
  if (engine.onednn_pointwise)
    forEachGraph(module, [](std::shared_ptr<torch::jit::Graph>& graph) { pointwiseConvolutionThroughOneDnn(*graph); });
  clampAsHardtanh(module);
  return module;
}

// The network's input (B x 3 x height x width) for H x W x 3 (B = 1) or
// B x H x W x 3 BGR 0-255 pixels.
inline torch::Tensor networkInput(const Preprocessing& pre, const torch::Tensor& pixels) {
  const torch::Tensor batch = pixels.dim() == 3 ? pixels.unsqueeze(0) : pixels;
  torch::Tensor x = batch.permute({0, 3, 1, 2});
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

// L2-normalised descriptors (B x C) of H x W x 3 (B = 1) or B x H x W x 3 BGR 0-255 pixels.
inline torch::Tensor describe(const Network& net, const Preprocessing& pre, const torch::Tensor& pixels,
                              const Engine& engine = {}) {
  return pool(pre, net(engine.layout(networkInput(pre, pixels))));
}

// The pooling parameters (Preprocessing::pooling, gem_p).
inline std::vector<ParamSpec> poolingParams() {
  return {stringParam("pooling", "gem", {"gem", "mean", "none"},
                      "pooling of the feature map; none: the network outputs the descriptor"),
          doubleParam("gem_p", 3.0, 0.1, 100.0, "GeM exponent")};
}

// The engine's parameters, shared by every plugin that runs a TorchScript network.
inline std::vector<ParamSpec> engineParams() {
  return {intParam("threads", 0, 0, 1024, "LibTorch intra-op threads; 0 = every core"),
          boolParam("keep_freed_memory", true,
                    "keep freed memory for reuse instead of returning it to the OS (process-wide glibc setting: "
                    "blocks < 32 MB on the heap, up to 1 GB untrimmed); saves re-faulting every tensor's pages"),
          stringParam("linear", "onednn", {"onednn", "aten"},
                      "engine of the network's linear layers: onednn (oneDNN's inner product, 1.2x on SALAD) or aten "
                      "(LibTorch's BLAS, as PyTorch runs them)"),
          stringParam("pointwise", "onednn", {"onednn", "aten"},
                      "engine of the network's 1x1 convolutions (constant weights: frozen): onednn both ways, or aten "
                      "(LibTorch's choice: its THNN fallback at one thread, as PyTorch runs them)"),
          boolParam("freeze", true, "freeze the module (weights as constants, batch norms folded) before running it"),
          stringParam("memory_format", "contiguous", {"contiguous", "channels_last"},
                      "layout of the input batch: channels_last lets oneDNN keep NHWC through the convolutions "
                      "(2-5x on SqueezeNet, slower on some ResNets: bench/ measures each)")};
}

}  // namespace advpr::torch_network
