// Seconds per FGSM (and 10-step PGD) image through the SqueezeNet TorchScript
// network at 320x240 on a Corridor frame. Run: build/bin/advpr_bench_fgsm
// (from the repository root; needs ../shared).
#include "../plugins/attacks/fgsm_core.hpp"

#include <advpr/descriptor.hpp>

#include <torch/script.h>

#include <chrono>
#include <filesystem>
#include <iostream>

int main() {
  namespace fs = std::filesystem;
  const fs::path model = "../shared/models/squeezenet1_0_features.ts.pt";
  const fs::path image = "../shared/data/corridor/query/0000050.jpg";
  if (!fs::exists(model) || !fs::exists(image)) {
    std::cout << "skip: ../shared models or corridor data are absent\n";
    return 0;
  }
  auto module = torch::jit::load(model.string());
  module.eval();
  advpr::fgsm::Network net = [&](const torch::Tensor& x) { return module.forward({x}).toTensor(); };
  advpr::fgsm::Preprocessing pre;
  pre.width = 320;
  pre.height = 240;
  pre.swap_rb = false;
  pre.scale = 1.0;
  pre.mean[0] = 104, pre.mean[1] = 117, pre.mean[2] = 123;
  const auto pixels = advpr::fgsm::toTensor(advpr::readImage(image));
  torch::Tensor positive, negative;
  {
    torch::NoGradGuard no_grad;
    positive = advpr::fgsm::describe(net, pre, pixels);
    negative = advpr::fgsm::describe(net, pre, pixels.flip(1));
  }
  const auto mask = torch::ones({pixels.size(0), pixels.size(1), 1});
  for (int steps : {1, 10}) {
    advpr::fgsm::attack(net, pre, pixels, positive, negative, 2.0, 8.0, steps, 1.0, mask);  // warm up
    const int runs = steps == 1 ? 10 : 3;
    const auto start = std::chrono::steady_clock::now();
    for (int r = 0; r < runs; ++r) advpr::fgsm::attack(net, pre, pixels, positive, negative, 2.0, 8.0, steps, 1.0, mask);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / runs;
    std::cout << (steps == 1 ? "FGSM" : "PGD x10") << ": " << seconds << " s per 160x120 image (network input 320x240, "
              << torch::get_num_threads() << " threads)\n";
  }
  return 0;
}
