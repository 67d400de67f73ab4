// FGSM (and PGD) image attack on a TorchScript descriptor network (paper
// IV-G). Maximises a triplet loss: positive = the true match (mode
// ground_truth, the maximum effect) or the network's own clean estimate (mode
// estimate, no ground truth); negative = the closest reference, in the
// network's descriptor space, at least negative_gap frames from the positive.
// Images are attacked `batch` at a time (attackImages), the network frozen
// (no weight gradients) and laid out as the engine parameters say.
#include "attack_network.hpp"

#include <advpr/location_attack.hpp>
#include <advpr/error.hpp>

#include <torch/script.h>

#include <algorithm>
#include <mutex>

namespace advpr {
namespace {

class FgsmAttack : public Attack {
 public:
  explicit FgsmAttack(const Params& p)
      : uses_ground_truth_(p.getString("mode") == "ground_truth"),  // the choices are estimate | ground_truth
        random_negative_(p.getString("negative") == "random"),      // hard | random
        epsilon_(p.getDouble("epsilon")),
        alpha_(p.getDouble("alpha")),
        steps_(p.get<int>("steps")),
        batch_(p.get<int>("batch")),
        margin_(p.getDouble("margin")),
        gap_(p.get<int>("negative_gap")),
        placement_(parsePlacement(p.getString("placement"))),
        net_(p, "fgsm", batch_) {}

  AttackSpace space() const override { return AttackSpace::Image; }
  bool usesGroundTruth() const override { return uses_ground_truth_; }
  int imageBatchSize() const override { return batch_; }

  std::vector<int> attackImage(cv::Mat& image, const ImageAttackContext& ctx, Rng& rng) const override {
    std::vector<cv::Mat> images{image};
    std::vector<ImageAttackContext> contexts{ctx};
    std::vector<Rng> rngs{rng};
    auto locations = attackImages(images, contexts, rngs);
    image = images[0];
    rng = rngs[0];
    return std::move(locations[0]);
  }

  // One forward and backward pass per step for the whole batch; each image's
  // draws (negative, then locations) come from its own stream in the order
  // attackImage makes them, so a batch gives what one image at a time gives,
  // up to the rounding of batched convolutions (tests/fgsm_test.cpp).
  std::vector<std::vector<int>> attackImages(std::vector<cv::Mat>& images,
                                             const std::vector<ImageAttackContext>& contexts,
                                             std::vector<Rng>& rngs) const override {
    if (images.empty()) return {};
    if (contexts.size() != images.size() || rngs.size() != images.size())
      fail("internal: fgsm got {} images, {} contexts and {} random streams", images.size(), contexts.size(),
           rngs.size());
    for (const auto& image : images)
      if (image.size() != images[0].size() || image.type() != CV_8UC3)
        fail("fgsm: a batch needs 8-bit colour images of one size; got {}x{} type {} beside {}x{}", image.cols,
             image.rows, image.type(), images[0].cols, images[0].rows);
    const auto lock = net_.acquire();  // one autograd graph at a time through the module
    const torch::Tensor& refs = net_.referenceDescriptors(contexts[0].reference);
    std::vector<torch::Tensor> pixel_list;
    for (const auto& image : images) pixel_list.push_back(fgsm::toTensor(image));
    const torch::Tensor pixels = torch::stack(pixel_list);
    const auto positives = positivesOf(refs, pixels, contexts);
    const int rows = images[0].rows, cols = images[0].cols, n = static_cast<int>(images.size());
    std::vector<int64_t> negatives(n);
    std::vector<std::vector<int>> locations(n);
    for (int j = 0; j < n; ++j) {
      negatives[j] = pickNegative(refs, static_cast<int>(positives[j]), rngs[j]);
      locations[j] = selectPixelLocations(rows, cols, contexts[j].fraction, placement_, rngs[j]);
    }
    const auto rowsOf = [&](const std::vector<int64_t>& index) {
      return refs.index_select(0, torch::tensor(index, torch::kInt64));
    };
    const torch::Tensor attacked =
        fgsm::attack(net_.network(), net_.preprocessing(), pixels, rowsOf(positives), rowsOf(negatives), margin_,
                     epsilon_, steps_, alpha_, fgsm::pixelMask(rows, cols, locations), net_.engine());
    for (int j = 0; j < n; ++j) fgsm::toImage(attacked[j]).copyTo(images[j]);
    return locations;
  }

 private:
  // The positive of each image: its true match, or (mode estimate, or no
  // ground truth) the reference nearest to its clean descriptor.
  std::vector<int64_t> positivesOf(const torch::Tensor& refs, const torch::Tensor& pixels,
                                   const std::vector<ImageAttackContext>& contexts) const {
    std::vector<int64_t> positives(contexts.size(), -1);
    if (uses_ground_truth_)
      for (std::size_t j = 0; j < contexts.size(); ++j) positives[j] = contexts[j].true_reference;
    if (std::all_of(positives.begin(), positives.end(), [](int64_t p) { return p >= 0; })) return positives;
    const auto q = net_.describe(pixels);
    for (std::size_t j = 0; j < contexts.size(); ++j)
      if (positives[j] < 0) positives[j] = (refs - q[static_cast<int64_t>(j)]).norm(2, 1).argmin().item<int64_t>();
    return positives;
  }

  int pickNegative(const torch::Tensor& refs, int positive, Rng& rng) const {
    if (!random_negative_) return fgsm::closestFarReference(refs, positive, gap_, "fgsm");
    const auto far = fgsm::farReferences(static_cast<int>(refs.size(0)), positive, gap_, "fgsm");
    return far[rng.below(far.size())];
  }

  bool uses_ground_truth_, random_negative_;  // parsed once, not compared per image
  double epsilon_, alpha_;
  int steps_, batch_;
  double margin_;
  int gap_;
  Placement placement_;
  AttackNetwork net_;
};

}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  using namespace advpr;
  auto info = pluginInfo<FgsmAttack>("fgsm",
      "FGSM/PGD on a TorchScript descriptor: epsilon * sign(grad) of a triplet loss, in pixel units",
      AttackNetwork::pgdParams(4.0, 1, 1.0, "1 = FGSM (alpha unused); more = PGD iterations"));
  for (auto& spec : std::vector<ParamSpec>{
       stringParam("mode", "ground_truth", {"ground_truth", "estimate"},
                   "positive sample: the true match, or the network's own clean estimate"),
       stringParam("negative", "hard", {"hard", "random"}, "negative: the closest far reference, or a random far one"),
       intParam("negative_gap", 10, 0, 1000000, "a negative is more than this many frames from the positive"),
       doubleParam("margin", 2.0, 0.0, 10.0, "triplet margin (2 never clips L2-normalised descriptors)"),
       intParam("batch", 1, 1, 4096,
                "images attacked per forward/backward pass (faster over several cores: docs/performance.md)"),
       placementParam()})
    info.params.push_back(std::move(spec));
  AttackNetwork::addParams(info.params);
  info.example = AttackNetwork::exampleParams({{"negative_gap", std::int64_t{0}}});
  registrar.add(std::move(info));
}
