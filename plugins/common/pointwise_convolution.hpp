// 1x1 convolutions through oneDNN in both directions. At one intra-op
// thread and batches under 16, LibTorch 1.13 runs a 1x1, stride-1
// convolution through its THNN fallback (`_slow_conv2d_forward` and
// `_slow_conv2d_backward`: a BLAS product plus a copy of a channels_last
// input) -- a heuristic from machines without oneDNN's AVX-512 kernels. On
// this CPU oneDNN is faster both ways (MobileNetV2's FGSM step 14% shorter at
// one thread, docs/performance.md). A 1x1 convolution's input gradient is the
// 1x1 convolution of the output gradient with the transposed weights, so the
// backward pass is oneDNN's forward kernel again.
//
// The operator is registered with LibTorch's dispatcher once per process
// (whichever plugin loads first; both compile this header) under
// advpr::pointwise_convolution, and the library that registered it stays
// loaded, so its kernel outlives a registry that unloads plugins.
#pragma once
#include "common/graph_rewrite.hpp"

#include <dlfcn.h>
#include <torch/csrc/jit/ir/constants.h>
#include <torch/library.h>
#include <torch/script.h>
#include <torch/torch.h>

#include <mutex>
#include <optional>
#include <utility>

namespace advpr::torch_network {

class PointwiseConvolution : public torch::autograd::Function<PointwiseConvolution> {
 public:
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& input,
                               const torch::Tensor& weight, const torch::Tensor& weight_t, const torch::Tensor& bias) {
    ctx->saved_data["weight_t"] = weight_t;
    return at::mkldnn_convolution(input, weight, bias, {0, 0}, {1, 1}, {1, 1}, 1);
  }
  // Constant weights (a frozen graph's) need no gradient: only the input's.
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad) {
    const torch::Tensor weight_t = ctx->saved_data["weight_t"].toTensor();
    const torch::Tensor grad_input =
        at::mkldnn_convolution(grad[0], weight_t, c10::nullopt, {0, 0}, {1, 1}, {1, 1}, 1);
    return {grad_input, torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

inline torch::Tensor pointwiseConvolution(const torch::Tensor& input, const torch::Tensor& weight,
                                          const torch::Tensor& weight_t, const torch::Tensor& bias) {
  return PointwiseConvolution::apply(input, weight, weight_t, bias);
}

inline const char* pointwiseConvolutionName() { return "advpr::pointwise_convolution"; }

// Registers the operator unless another library already has. The Library is
// never freed, and the shared object holding the kernel is pinned
// (RTLD_NODELETE): a dispatcher entry must not point into unmapped code.
inline void registerPointwiseConvolution() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (c10::Dispatcher::singleton().findSchema({pointwiseConvolutionName(), ""})) return;
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(&pointwiseConvolution), &info) != 0 && info.dli_fname != nullptr)
      dlopen(info.dli_fname, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
    static auto* library = new torch::Library(torch::Library::FRAGMENT, "advpr", c10::nullopt, __FILE__, __LINE__);
    try {
      library->def("pointwise_convolution(Tensor input, Tensor weight, Tensor weight_t, Tensor bias) -> Tensor",
                   &pointwiseConvolution);
    } catch (const c10::Error&) {
      // Another plugin, loading on another thread, registered it first.
      if (!c10::Dispatcher::singleton().findSchema({pointwiseConvolutionName(), ""})) throw;
    }
  });
}

namespace detail {

inline bool isIntList(const torch::jit::Value* v, int64_t each) {
  const auto value = torch::jit::toIValue(v);
  if (!value || !value->isIntList()) return false;
  for (const int64_t x : value->toIntVector())
    if (x != each) return false;
  return true;
}

// The weight and bias of a 1x1, stride-1, unpadded, undilated, ungrouped
// convolution with constant parameters (aten::_convolution as traced graphs
// write it, or aten::conv2d); nullopt for any other node.
inline std::optional<std::pair<torch::Tensor, torch::Tensor>> pointwiseParameters(const torch::jit::Node* node) {
  static const auto convolution = c10::Symbol::fromQualString("aten::_convolution");
  static const auto conv2d = c10::Symbol::fromQualString("aten::conv2d");
  size_t groups_at = 0;
  if (node->kind() == convolution && node->inputs().size() == 13) {
    const auto transposed = torch::jit::toIValue(node->input(6));
    if (!transposed || !transposed->isBool() || transposed->toBool()) return std::nullopt;
    groups_at = 8;
  } else if (node->kind() == conv2d && node->inputs().size() == 7) {
    groups_at = 6;
  } else {
    return std::nullopt;
  }
  const auto weight = torch::jit::toIValue(node->input(1));
  const auto bias = torch::jit::toIValue(node->input(2));
  const auto groups = torch::jit::toIValue(node->input(groups_at));
  if (!weight || !weight->isTensor() || !bias || !(bias->isTensor() || bias->isNone())) return std::nullopt;
  const torch::Tensor w = weight->toTensor();
  if (w.dim() != 4 || w.size(2) != 1 || w.size(3) != 1 || w.scalar_type() != torch::kFloat32) return std::nullopt;
  if (!groups || !groups->isInt() || groups->toInt() != 1) return std::nullopt;
  if (!isIntList(node->input(3), 1) || !isIntList(node->input(4), 0) || !isIntList(node->input(5), 1))
    return std::nullopt;
  return std::make_pair(w, bias->isTensor() ? bias->toTensor() : torch::zeros({w.size(0)}));
}

}  // namespace detail

// Every 1x1 convolution with constant weights in the graph becomes
// advpr::pointwise_convolution; returns how many did.
inline int pointwiseConvolutionThroughOneDnn(torch::jit::Graph& graph) {
  registerPointwiseConvolution();
  const auto op = c10::Symbol::fromQualString(pointwiseConvolutionName());
  int rewritten = 0;
  for (const char* kind : {"aten::_convolution", "aten::conv2d"})
    for (auto* node : torch::jit::findAllNodes(graph, c10::Symbol::fromQualString(kind), /*recurse=*/true)) {
      const auto parameters = detail::pointwiseParameters(node);
      if (!parameters) continue;
      const auto& [weight, bias] = *parameters;
      torch::jit::WithInsertPoint here(node);
      replaceNode(node, op,
                  {node->input(0), graph.insertConstant(weight.contiguous()),
                   graph.insertConstant(weight.transpose(0, 1).contiguous()), graph.insertConstant(bias.contiguous())});
      ++rewritten;
    }
  return rewritten;
}

}  // namespace advpr::torch_network
