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

#include <torch/csrc/jit/passes/subgraph_rewrite.h>
#include <torch/script.h>

#include <mutex>

namespace advpr {
namespace {

class TorchScriptDescriptor : public ImageDescriptor {
 public:
  explicit TorchScriptDescriptor(const Params& p)
      : model_(p.getString("model")),
        threads_(p.get<int>("threads")),
        pre_(torch_network::preprocessingFrom(p)),
        channels_last_(p.getString("memory_format") == "channels_last"),
        module_(loadForInference(model_, p.getBool("freeze"))) {
    batch_size_ = p.get<int>("batch");
    if (p.getString("linear") == "onednn") linearThroughOneDnn(module_);
    // LibTorch allocates every intermediate tensor anew; without this each
    // forward pass page-faults its working set again (SALAD 0.47 -> 0.80 img/s
    // here, docs/performance.md).
    if (p.getBool("keep_freed_memory")) keepFreedMemory();
  }

  int dim() const override {
    if (dim_ < 0) describeImages({cv::Mat(pre_.height, pre_.width, CV_8UC3, cv::Scalar::all(0))});
    return dim_;
  }

  FeatureMatrix describeImages(const std::vector<cv::Mat>& images) const override {
    if (images.empty()) return FeatureMatrix(0, dim_ < 0 ? 0 : dim_);
    std::lock_guard<std::mutex> lock(mutex_);  // one forward pass at a time through the module
    torch::NoGradGuard no_grad;
    // Only when it changes: set_num_threads on every call halved SqueezeNet's
    // throughput (each call rebuilds LibTorch's thread state).
    const int threads = threadCount(threads_);
    if (torch::get_num_threads() != threads) torch::set_num_threads(threads);
    std::vector<torch::Tensor> inputs;
    for (const auto& image : images) inputs.push_back(torch_network::networkInput(pre_, torch_network::toTensor(image)));
    // The pixels arrive as permuted H x W x 3 images, neither layout: make
    // the batch one of the two (a ViT ran at 60% of its speed on the mixed one).
    const torch::Tensor batch = torch::cat(inputs, 0).contiguous(
        channels_last_ ? at::MemoryFormat::ChannelsLast : at::MemoryFormat::Contiguous);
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
    dim_ = static_cast<int>(out.cols());
    return out;
  }

 private:
  // Frozen, the weights become constants and batch norms fold into the
  // convolutions (torch.jit.freeze); the describer needs no gradient, unlike
  // the fgsm attack that loads the same file.
  static torch::jit::script::Module loadForInference(const std::string& path, bool freeze) {
    auto module = torch_network::loadNetwork(path, "torchscript");
    if (!freeze) return module;
    try {
      return torch::jit::freeze(module);
    } catch (const std::exception& e) {
      fail("torchscript: LibTorch cannot freeze '{}' ({}); set freeze: false", path, e.what());
    }
  }

  // Every aten::linear of the network becomes oneDNN's inner product on a
  // copy of its input: LibTorch runs linear layers through the system BLAS
  // (Debian's: OpenBLAS), which reaches ~55% of oneDNN's speed on a ViT's
  // 530 x 768 x 3072 products here (SALAD 1.2x, docs/performance.md). The
  // inputs and outputs stay dense tensors, so the other operations and the
  // pooling see what they saw; only the rounding of the products differs.
  static void linearThroughOneDnn(torch::jit::script::Module& module) {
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
    // runOnModule() reaches only the top module's methods: an unfrozen
    // module calls its submodules' own graphs.
    for (const auto& part : module.modules())
      for (const auto& method : part.get_methods()) {
        auto graph = torch::jit::toGraphFunction(method.function()).graph();
        rewriter.runOnGraph(graph);
      }
  }

  std::string model_;
  int threads_;
  torch_network::Preprocessing pre_;
  bool channels_last_;
  mutable torch::jit::script::Module module_;
  mutable std::mutex mutex_;
  mutable int dim_ = -1;
};

}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  using namespace advpr;
  auto info = pluginInfo<TorchScriptDescriptor>("torchscript",
      "a TorchScript network run by LibTorch, its feature map pooled (GeM, mean, none) and L2-normalised",
      {pathParam("model", "", "TorchScript network (.pt): Bx3xHxW -> BxCxhxw, or BxD with pooling: none"),
       stringParam("pooling", "gem", {"gem", "mean", "none"},
                   "pooling of the feature map; none: the network outputs the descriptor"),
       doubleParam("gem_p", 3.0, 0.1, 100.0, "GeM exponent"),
       intParam("batch", 1, 1, 4096, "images per forward pass (1: fastest for every model measured on CPU, docs/performance.md)"),
       intParam("threads", 0, 0, 1024, "LibTorch intra-op threads; 0 = every core"),
       boolParam("keep_freed_memory", true,
                 "keep freed memory for reuse instead of returning it to the OS (process-wide glibc setting: "
                 "blocks < 32 MB on the heap, up to 1 GB untrimmed); saves re-faulting every tensor's pages"),
       stringParam("linear", "onednn", {"onednn", "aten"},
                   "engine of the network's linear layers: onednn (oneDNN's inner product, 1.2x on SALAD) or aten "
                   "(LibTorch's BLAS, as PyTorch runs them)"),
       boolParam("freeze", true, "freeze the module (weights as constants, batch norms folded) before inference"),
       stringParam("memory_format", "contiguous", {"contiguous", "channels_last"},
                   "layout of the input batch: channels_last lets oneDNN keep NHWC through the convolutions "
                   "(2-5x on SqueezeNet, slower on ResNets: bench/descriptor_throughput.py measures each)")});
  for (auto& spec : imagePreprocessingParams()) info.params.push_back(std::move(spec));
  info.example = {{"model", std::string("${ADVPR_MODELS:-../shared/models}/squeezenet1_0_features.ts.pt")},
                  {"swap_rb", false}, {"scale", 1.0}, {"mean_0", 104.0}, {"mean_1", 117.0}, {"mean_2", 123.0},
                  {"width", std::int64_t{64}}, {"height", std::int64_t{48}}};
  registrar.add(std::move(info));
}
