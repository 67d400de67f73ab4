// A small TorchScript descriptor network the gradient-attack tests save and
// load as a model file (3 -> 8 -> 6 channels, sigmoid output: GeM-poolable).
#pragma once
#include <torch/script.h>

#include <filesystem>

namespace {

void saveSmallNetwork(const std::filesystem::path& path) {
  torch::manual_seed(5);
  torch::jit::Module m("SmallNet");
  m.register_parameter("w1", torch::randn({8, 3, 3, 3}) * 0.3, false);
  m.register_parameter("w2", torch::randn({6, 8, 3, 3}) * 0.3, false);
  m.define(R"(
def forward(self, x):
    y = torch.relu(torch.conv2d(x, self.w1, None, [1, 1], [1, 1]))
    return torch.sigmoid(torch.conv2d(y, self.w2, None, [2, 2], [1, 1]))
)");
  m.save(path.string());
}

}  // namespace
