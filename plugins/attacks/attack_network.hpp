// What the gradient attacks (fgsm, image_drift) share: the TorchScript
// descriptor network they differentiate, loaded once with its engine
// settings and preprocessing, used by one autograd graph at a time, and its
// descriptors of the reference images, computed once per reference set.
#pragma once
#include "fgsm_core.hpp"

#include <advpr/error.hpp>
#include <advpr/params.hpp>

#include <torch/script.h>

#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace advpr {

class AttackNetwork {
 public:
  AttackNetwork(const Params& p, const char* who, int batch)
      : who_(who), batch_(batch), pre_(fgsm::preprocessingFrom(p)), engine_(fgsm::Engine::fromParams(p)),
        module_(fgsm::loadEngine(p.getString("model"), who, engine_)) {}

  // Held while a graph runs through the module; sets the engine's threads.
  std::unique_lock<std::mutex> acquire() const {
    std::unique_lock<std::mutex> lock(mutex_);
    engine_.useThreads();
    return lock;
  }
  fgsm::Network network() const {
    return [this](const torch::Tensor& x) { return module_.forward({x}).toTensor(); };
  }
  const fgsm::Preprocessing& preprocessing() const { return pre_; }
  const fgsm::Engine& engine() const { return engine_; }
  // Descriptors of B x H x W x 3 pixels, without a graph.
  torch::Tensor describe(const torch::Tensor& pixels) const {
    torch::NoGradGuard no_grad;
    return fgsm::describe(network(), pre_, pixels, engine_);
  }
  // The network's descriptors of the reference images, `batch` per pass (call under acquire()).
  const torch::Tensor& referenceDescriptors(const std::vector<cv::Mat>& reference) const {
    if (reference.empty()) fail("{}: the reference traverse is empty", who_);
    if (cached_for_ != &reference || cached_.size(0) != static_cast<int64_t>(reference.size())) {
      std::vector<torch::Tensor> rows;
      for (std::size_t begin = 0; begin < reference.size(); begin += static_cast<std::size_t>(batch_)) {
        std::vector<torch::Tensor> pixels;
        for (std::size_t r = begin; r < std::min(reference.size(), begin + static_cast<std::size_t>(batch_)); ++r)
          pixels.push_back(fgsm::toTensor(reference[r]));
        rows.push_back(describe(torch::stack(pixels)));
      }
      cached_ = torch::cat(rows, 0).contiguous();
      cached_for_ = &reference;
    }
    return cached_;
  }

  // The network and PGD budget every network attack states first (defaults its own).
  static std::vector<ParamSpec> pgdParams(double epsilon, int steps, double alpha, const char* steps_help) {
    return {pathParam("model", "", "TorchScript network (.pt) of the robot's descriptor: 1x3xHxW -> 1xCxhxw, or 1xD "
                                   "with pooling: none"),
            doubleParam("epsilon", epsilon, 0.0, 255.0, "L-infinity budget in pixel units (0-255)"),
            intParam("steps", steps, 1, 1000, steps_help),
            doubleParam("alpha", alpha, 0.0, 255.0, "PGD step in pixel units")};
  }
  // A network attack's example parameters: the shared SqueezeNet features at 64x48, `extra` on top.
  static std::map<std::string, ParamValue> exampleParams(const std::map<std::string, ParamValue>& extra) {
    std::map<std::string, ParamValue> example{
        {"model", std::string("${ADVPR_MODELS:-../shared/models}/squeezenet1_0_features.ts.pt")},
        {"swap_rb", false}, {"scale", 1.0}, {"mean_0", 104.0}, {"mean_1", 117.0}, {"mean_2", 123.0},
        {"width", std::int64_t{64}}, {"height", std::int64_t{48}}};
    for (const auto& [key, value] : extra) example[key] = value;
    return example;
  }
  // The parameters every network attack takes beside its own: pooling, engine and preprocessing.
  static void addParams(std::vector<ParamSpec>& params) {
    for (auto& spec : torch_network::poolingParams()) params.push_back(std::move(spec));
    for (auto& spec : torch_network::engineParams()) params.push_back(std::move(spec));
    for (auto& spec : imagePreprocessingParams()) params.push_back(std::move(spec));
  }

 private:
  const char* who_;
  int batch_;
  fgsm::Preprocessing pre_;
  fgsm::Engine engine_;
  mutable torch::jit::script::Module module_;
  mutable std::mutex mutex_;
  mutable torch::Tensor cached_;
  mutable const std::vector<cv::Mat>* cached_for_ = nullptr;
};

}  // namespace advpr
