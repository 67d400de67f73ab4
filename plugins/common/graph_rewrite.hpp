// Replacing nodes of a TorchScript graph: the engine's rewrites (ReLU6's
// clamp as hardtanh, 1x1 convolutions through oneDNN) find the nodes of one
// kind (torch::jit::findAllNodes, sub-blocks included, all collected before
// any is replaced) and put a node of another kind in each one's place.
#pragma once
#include <torch/csrc/jit/ir/ir.h>

namespace advpr::torch_network {

// `node` replaced by a node of `kind` on `inputs` whose one output has the
// type of the node's output and takes over its uses.
inline void replaceNode(torch::jit::Node* node, c10::Symbol kind, at::ArrayRef<torch::jit::Value*> inputs) {
  auto* replacement = node->owningGraph()->create(kind, inputs, 1);
  replacement->insertBefore(node);
  replacement->output()->setType(node->output()->type());
  node->output()->replaceAllUsesWith(replacement->output());
  node->destroy();
}

}  // namespace advpr::torch_network
