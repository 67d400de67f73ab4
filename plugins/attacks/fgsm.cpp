// FGSM (and PGD) image attack on a TorchScript descriptor network (paper
// IV-G). Maximises a triplet loss: positive = the true match (mode
// ground_truth, the maximum effect) or the network's own clean estimate (mode
// estimate, no ground truth); negative = the closest reference, in the
// network's descriptor space, at least negative_gap frames from the positive.
#include "fgsm_core.hpp"

#include <advpr/location_attack.hpp>
#include <advpr/error.hpp>

#include <torch/script.h>

#include <mutex>

namespace advpr {
namespace {

class FgsmAttack : public Attack {
 public:
  explicit FgsmAttack(const Params& p)
      : model_path_(p.getString("model")),
        uses_ground_truth_(p.getString("mode") == "ground_truth"),  // the choices are estimate | ground_truth
        random_negative_(p.getString("negative") == "random"),      // hard | random
        epsilon_(p.getDouble("epsilon")),
        alpha_(p.getDouble("alpha")),
        steps_(p.get<int>("steps")),
        margin_(p.getDouble("margin")),
        gap_(p.get<int>("negative_gap")),
        placement_(parsePlacement(p.getString("placement"))) {
    pre_ = fgsm::preprocessingFrom(p);
    module_ = fgsm::loadNetwork(model_path_, "fgsm");
  }

  AttackSpace space() const override { return AttackSpace::Image; }
  bool usesGroundTruth() const override { return uses_ground_truth_; }

  std::vector<int> attackImage(cv::Mat& image, const ImageAttackContext& ctx, Rng& rng) const override {
    std::lock_guard<std::mutex> lock(mutex_);  // one autograd graph at a time through the module
    const torch::Tensor& refs = referenceDescriptors(ctx.reference);
    const torch::Tensor pixels = fgsm::toTensor(image);
    int positive = ctx.true_reference;
    if (!uses_ground_truth_ || positive < 0) {
      torch::NoGradGuard no_grad;
      const auto q = fgsm::describe(network(), pre_, pixels);
      positive = static_cast<int>((refs - q).norm(2, 1).argmin().item<int64_t>());
    }
    const int negative = pickNegative(refs, positive, rng);
    // The perturbation is confined to the selected pixels (all of them at fraction 1).
    const auto locations = selectPixelLocations(image.rows, image.cols, ctx.fraction, placement_, rng);
    torch::Tensor mask = torch::zeros({image.rows * image.cols}, torch::kFloat32);
    for (int loc : locations) mask[loc] = 1.0f;
    mask = mask.view({image.rows, image.cols, 1});
    const torch::Tensor attacked = fgsm::attack(network(), pre_, pixels, refs[positive].unsqueeze(0),
                                                refs[negative].unsqueeze(0), margin_, epsilon_, steps_, alpha_, mask);
    fgsm::toImage(attacked).copyTo(image);
    return locations;
  }

 private:
  fgsm::Network network() const {
    return [this](const torch::Tensor& x) { return module_.forward({x}).toTensor(); };
  }

  // The network's descriptors of the reference images, computed once per reference set.
  const torch::Tensor& referenceDescriptors(const std::vector<cv::Mat>& reference) const {
    if (reference.empty()) fail("fgsm: the reference traverse is empty");
    if (cached_for_ != &reference || cached_.size(0) != static_cast<int64_t>(reference.size())) {
      torch::NoGradGuard no_grad;
      std::vector<torch::Tensor> rows;
      for (const auto& img : reference) rows.push_back(fgsm::describe(network(), pre_, fgsm::toTensor(img)));
      cached_ = torch::cat(rows, 0);
      cached_for_ = &reference;
    }
    return cached_;
  }

  int pickNegative(const torch::Tensor& refs, int positive, Rng& rng) const {
    const int n = static_cast<int>(refs.size(0));
    std::vector<int> far;
    for (int r = 0; r < n; ++r)
      if (std::abs(r - positive) > gap_) far.push_back(r);
    if (far.empty()) fail("fgsm: no reference lies more than negative_gap = {} frames from the positive", gap_);
    if (random_negative_) return far[rng.below(far.size())];
    const auto d = (refs - refs[positive].unsqueeze(0)).norm(2, 1);
    int best = far.front();
    for (int r : far)
      if (d[r].item<float>() < d[best].item<float>()) best = r;
    return best;
  }

  std::string model_path_;
  bool uses_ground_truth_, random_negative_;  // parsed once, not compared per image
  double epsilon_, alpha_;
  int steps_;
  double margin_;
  int gap_;
  Placement placement_;
  fgsm::Preprocessing pre_;
  mutable torch::jit::script::Module module_;
  mutable std::mutex mutex_;
  mutable torch::Tensor cached_;
  mutable const std::vector<cv::Mat>* cached_for_ = nullptr;
};

}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  using namespace advpr;
  auto info = pluginInfo<FgsmAttack>("fgsm",
      "FGSM/PGD on a TorchScript descriptor: epsilon * sign(grad) of a triplet loss, in pixel units",
      {pathParam("model", "", "TorchScript network (.pt): 1x3xHxW -> 1xCxhxw, or 1xD with pooling: none"),
       doubleParam("epsilon", 4.0, 0.0, 255.0, "L-infinity budget in pixel units (0-255)"),
       intParam("steps", 1, 1, 1000, "1 = FGSM; more = PGD iterations"),
       doubleParam("alpha", 1.0, 0.0, 255.0, "PGD step in pixel units (ignored by FGSM)"),
       stringParam("mode", "ground_truth", {"ground_truth", "estimate"},
                   "positive sample: the true match, or the network's own clean estimate"),
       stringParam("negative", "hard", {"hard", "random"}, "negative: the closest far reference, or a random far one"),
       intParam("negative_gap", 10, 0, 1000000, "a negative is more than this many frames from the positive"),
       doubleParam("margin", 2.0, 0.0, 10.0, "triplet margin (2 never clips L2-normalised descriptors)"),
       stringParam("pooling", "gem", {"gem", "mean", "none"},
                   "pooling of the feature map; none: the network outputs the descriptor"),
       doubleParam("gem_p", 3.0, 0.1, 100.0, "GeM exponent"),
       placementParam()});
  for (auto& spec : imagePreprocessingParams()) info.params.push_back(std::move(spec));
  info.example = {{"model", std::string("${ADVPR_MODELS:-../shared/models}/squeezenet1_0_features.ts.pt")},
                  {"swap_rb", false}, {"scale", 1.0}, {"mean_0", 104.0}, {"mean_1", 117.0}, {"mean_2", 123.0},
                  {"width", std::int64_t{64}}, {"height", std::int64_t{48}}, {"negative_gap", std::int64_t{0}}};
  registrar.add(std::move(info));
}
