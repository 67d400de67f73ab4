// A TorchScript descriptor network run by LibTorch (its CPU convolutions use
// oneDNN), pooled and L2-normalised exactly as the fgsm attack describes
// images (common/torch_network.hpp): the same .pt files, so a model can be described on
// whichever engine is faster for it (docs/performance.md), and the attack and
// the descriptor agree on what the network sees.
#include "common/torch_network.hpp"

#include <advpr/descriptor.hpp>
#include <advpr/error.hpp>
#include <advpr/large_buffers.hpp>
#include <advpr/parallel.hpp>
#include <advpr/plugin.hpp>

#include <torch/script.h>

#include <mutex>

namespace advpr {
namespace {

class TorchScriptDescriptor : public NetworkDescriptor {
 public:
  explicit TorchScriptDescriptor(const Params& p)
      : NetworkDescriptor(p),
        model_(p.getString("model")),
        pre_(torch_network::preprocessingFrom(p)),
        engine_(torch_network::Engine::fromParams(p)),
        module_(torch_network::loadEngine(model_, "torchscript", engine_)) {
    batch_size_ = p.get<int>("batch");
  }

  FeatureMatrix describeImages(const std::vector<cv::Mat>& images) const override {
    if (images.empty()) return FeatureMatrix(0, std::max(0, knownDim()));
    std::lock_guard<std::mutex> lock(networkMutex());
    torch::NoGradGuard no_grad;
    engine_.useThreads();
    std::vector<torch::Tensor> inputs;
    for (const auto& image : images) inputs.push_back(torch_network::networkInput(pre_, torch_network::toTensor(image)));
    const torch::Tensor batch = engine_.layout(torch::cat(inputs, 0));
    torch::Tensor map;
    try {
      map = module_.forward({batch}).toTensor();
    } catch (const std::exception& e) {
      fail("torchscript: '{}' failed on a batch of {} images of {}x{}: {} -- a traced graph may have a fixed batch "
           "(set batch: 1) or input size (set width/height to the traced size); a linear layer on a 1-d input "
           "needs linear: aten",
           model_, images.size(), pre_.width, pre_.height, e.what());
    }
    const torch::Tensor pooled = torch_network::pool(pre_, map).contiguous();
    if (pooled.size(0) != static_cast<int64_t>(images.size()))
      fail("torchscript: '{}' returned {} descriptors for a batch of {} images; set batch: 1", model_, pooled.size(0),
           images.size());
    FeatureMatrix out(pooled.size(0), pooled.size(1));
    std::memcpy(out.data(), pooled.data_ptr<float>(), sizeof(float) * static_cast<std::size_t>(out.size()));
    return remember(std::move(out));
  }

 private:
  std::string model_;
  torch_network::Preprocessing pre_;
  torch_network::Engine engine_;
  mutable torch::jit::script::Module module_;
};

}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  using namespace advpr;
  auto info = pluginInfo<TorchScriptDescriptor>("torchscript",
      "a TorchScript network run by LibTorch, its feature map pooled (GeM, mean, none) and L2-normalised",
      {pathParam("model", "", "TorchScript network (.pt): Bx3xHxW -> BxCxhxw, or BxD with pooling: none"),
       intParam("batch", 1, 1, 4096, "images per forward pass; above 1 the loop describes a trial's attacked images up front "
                "in batches (SqueezeNet at 320x240: 55 img/s one per call, 80 four per call, docs/performance.md)")});
  for (auto& spec : torch_network::poolingParams()) info.params.push_back(std::move(spec));
  for (auto& spec : torch_network::engineParams()) info.params.push_back(std::move(spec));
  for (auto& spec : imagePreprocessingParams()) info.params.push_back(std::move(spec));
  info.example = {{"model", std::string("${ADVPR_MODELS:-../shared/models}/squeezenet1_0_features.ts.pt")},
                  {"swap_rb", false}, {"scale", 1.0}, {"mean_0", 104.0}, {"mean_1", 117.0}, {"mean_2", 123.0},
                  {"width", std::int64_t{64}}, {"height", std::int64_t{48}}};
  registrar.add(std::move(info));
}
