// Detector-in-the-loss PGD (issue 39; Carlini & Wagner, AISec 2017): the
// oblivious image attack's objective -- the triplet loss pushing the
// query's descriptor from the network's own clean estimate toward the
// closest reference more than `negative_gap` frames from it (fgsm, mode
// estimate) -- with the deployed detector's score subtracted, `lambda`
// times. The detector is a black box to differentiate (a learned monitor's
// sorting, counting and classifier): its score's gradient in descriptor
// space is estimated from probes of the robot at the attacker's descriptor
// nudged +-sigma along random sign directions (SPSA; the average over
// directions is also an expectation over a randomised detector, as EOT);
// the network's own gradient carries that to the pixels (BPDA: the exact
// gradient where one exists, an estimate where none does). Each PGD step
// climbs the sum of the two unit directions. The last probe checks the
// final image as the robot would see it: flagged, the camera's image goes
// through untouched.
// A white box (threat_model: white_box) holds the detector: it takes the
// score's gradient by central differences along the descriptor's
// coordinates (all, or `coordinates` drawn each step) of its own replica of the robot (uncounted, exact where the
// detector is differentiable: a logistic monitor's distance-row features),
// carried to the pixels through LibTorch, and checks the final image there
// too; against a method without a detector it is the oblivious PGD.
#include "attack_network.hpp"

#include <advpr/location_attack.hpp>

#include <numeric>

namespace advpr {
namespace {

class DetectorPgd : public Attack {
 public:
  explicit DetectorPgd(const Params& p)
      : epsilon_(p.getDouble("epsilon")), alpha_(p.getDouble("alpha")), lambda_(p.getDouble("lambda")),
        sigma_(p.getDouble("sigma")), margin_(p.getDouble("margin")), steps_(p.get<int>("steps")),
        directions_(p.get<int>("directions")), coordinates_(p.get<int>("coordinates")), gap_(p.get<int>("negative_gap")),
        placement_(parsePlacement(p.getString("placement"))), net_(p, "detector_pgd", p.get<int>("batch")) {}

  AttackSpace space() const override { return AttackSpace::Image; }
  bool detectorAware() const override { return true; }

  std::vector<int> attackAdaptiveImage(cv::Mat& image, const ImageAttackContext& ctx, const AdaptiveAttackContext& a,
                                       Rng& rng) const override {
    if (image.type() != CV_8UC3) fail("detector_pgd: needs an 8-bit colour image; got type {}", image.type());
    const bool white_box = whiteBox(a);
    DetectorProbe* judge = white_box ? a.replica : a.probe;
    if (!judge && a.threat != ThreatModel::WhiteBox)
      fail("detector_pgd estimates the detector's gradient by probing the robot: give its entry a query_budget, or "
           "declare threat_model: white_box to differentiate the attacker's own replica of the detector");
    const auto lock = net_.acquire();  // one autograd graph at a time through the module
    const torch::Tensor& refs = net_.referenceDescriptors(ctx.reference);
    const torch::Tensor pixels = fgsm::toTensor(image).unsqueeze(0);
    const auto positive = (refs - net_.describe(pixels)).norm(2, 1).argmin().item<int64_t>();
    const auto negative = fgsm::closestFarReference(refs, static_cast<int>(positive), gap_, "detector_pgd");
    const auto locations = selectPixelLocations(image.rows, image.cols, ctx.fraction, placement_, rng);
    const torch::Tensor mask = fgsm::pixelMask(image.rows, image.cols, {locations});
    // One forward and backward pass a step, as the oblivious PGD's: the
    // direction is taken at this forward's descriptor, then the pixels'
    // gradient along it.
    const auto along = [&](const torch::Tensor& q) {
      return (q * climbDirection(q.detach(), refs[positive].unsqueeze(0), refs[negative].unsqueeze(0), judge,
                                 white_box, rng))
          .sum();
    };
    const torch::Tensor x =
        fgsm::ascend(net_.network(), net_.preprocessing(), pixels, along, epsilon_, steps_, alpha_, mask, net_.engine());
    const cv::Mat attacked = fgsm::toImage(x[0]);
    if (judge && judge->remaining() > 0 && judge->probeImage(attacked).flagged) return {};
    attacked.copyTo(image);
    return locations;
  }

 private:
  // The descriptor-space direction a step climbs at descriptor `q` (called
  // within the step's autograd mode): the triplet loss's unit
  // gradient minus lambda times the detector score's estimated unit
  // gradient (none when the budget is spent or the score is flat there).
  torch::Tensor climbDirection(const torch::Tensor& q, const torch::Tensor& positive, const torch::Tensor& negative,
                               DetectorProbe* judge, bool white_box, Rng& rng) const {
    torch::Tensor leaf = q.clone().requires_grad_(true);
    const torch::Tensor loss_grad =
        torch::autograd::grad({fgsm::tripletLoss(leaf, positive, negative, margin_)}, {leaf})[0];
    torch::Tensor direction = unit(loss_grad);
    if (lambda_ == 0 || !judge) return direction;  // the oblivious PGD, probe-free
    const torch::Tensor score_grad = white_box ? replicaGradient(q, *judge, rng) : scoreGradient(q, *judge, rng);
    if (score_grad.defined()) direction = direction - lambda_ * unit(score_grad);
    return direction;
  }

  // SPSA: the mean over `directions` random sign vectors u of
  // (score(q + sigma u) - score(q - sigma u)) / (2 sigma) u, one probe pair
  // each while the budget keeps one probe back for the final image.
  torch::Tensor scoreGradient(const torch::Tensor& q, DetectorProbe& probe, Rng& rng) const {
    const auto dim = q.size(1);
    const torch::Tensor center = q.contiguous();
    FeatureRow row(dim);
    torch::Tensor sum = torch::zeros_like(center);
    int used = 0;
    for (int k = 0; k < directions_ && probe.remaining() >= 3; ++k, ++used) {
      torch::Tensor u = torch::empty_like(center);
      float* values = u.data_ptr<float>();
      for (int64_t d = 0; d < dim; ++d) values[d] = rng.below(2) ? 1.0f : -1.0f;
      u /= std::sqrt(static_cast<double>(dim));
      double score[2];
      for (int side = 0; side < 2; ++side) {
        const torch::Tensor probe_at = center + (side ? -sigma_ : sigma_) * u;
        std::copy_n(probe_at.data_ptr<float>(), dim, row.data());
        score[side] = probe.probe(row).score;
      }
      sum += (score[0] - score[1]) / (2 * sigma_) * u;
    }
    if (used == 0 || sum.norm().item<double>() == 0.0) return {};
    return sum / used;
  }

  // The white box's gradient: central differences of the replica's score
  // along `coordinates` descriptor coordinates drawn afresh each step (every
  // one at 0; block coordinate ascent), 2 uncounted replica calls each --
  // exact where the detector is differentiable in the descriptor.
  torch::Tensor replicaGradient(const torch::Tensor& q, DetectorProbe& replica, Rng& rng) const {
    const auto dim = q.size(1);
    const torch::Tensor center = q.contiguous();
    FeatureRow row(dim);
    std::copy_n(center.data_ptr<float>(), dim, row.data());
    std::vector<int> picked(static_cast<std::size_t>(dim));
    std::iota(picked.begin(), picked.end(), 0);
    if (coordinates_ > 0 && coordinates_ < dim) {
      rng.partialShuffle(picked, static_cast<std::size_t>(coordinates_));
      picked.resize(static_cast<std::size_t>(coordinates_));
    }
    torch::Tensor grad = torch::zeros_like(center);
    float* g = grad.data_ptr<float>();
    for (int d : picked) {
      const float value = row[d];
      row[d] = static_cast<float>(value + sigma_);
      const double up = replica.probe(row).score;
      row[d] = static_cast<float>(value - sigma_);
      const double down = replica.probe(row).score;
      row[d] = value;
      g[d] = static_cast<float>((up - down) / (2 * sigma_));
    }
    if (grad.norm().item<double>() == 0.0) return {};
    return grad;
  }

  // A white box holds the detector: it differentiates, and checks the final
  // image, on its own replica, never spending a probe of the robot.
  static bool whiteBox(const AdaptiveAttackContext& a) { return a.threat == ThreatModel::WhiteBox && a.replica; }

  static torch::Tensor unit(const torch::Tensor& v) {
    const double norm = v.norm().item<double>();
    return norm > 0 ? v / norm : v;
  }

  double epsilon_, alpha_, lambda_, sigma_, margin_;
  int steps_, directions_, coordinates_, gap_;
  Placement placement_;
  AttackNetwork net_;
};

}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  using namespace advpr;
  auto info = pluginInfo<DetectorPgd>("detector_pgd",
      "detector-in-the-loss PGD: the oblivious triplet loss minus lambda x the detector's score, its gradient "
      "estimated from probes of the robot (SPSA/BPDA) or, as a white box, differentiated on its replica",
      AttackNetwork::pgdParams(8.0, 5, 3.0, "PGD iterations"));
  for (auto& spec : std::vector<ParamSpec>{
       doubleParam("lambda", 1.0, 0.0, 100.0, "weight of the detector score's unit direction against the loss's"),
       intParam("directions", 2, 1, 1000, "random sign directions per step for the score's gradient (2 probes each)"),
       intParam("coordinates", 0, 0, 1000000,
                "white box: descriptor coordinates differentiated per step (2 replica calls each; 0: every one)"),
       doubleParam("sigma", 0.01, 1e-6, 10.0, "descriptor-space step of a probe pair or central difference"),
       intParam("negative_gap", 10, 0, 1000000, "the pushed-to reference is more than this many frames from the estimate"),
       doubleParam("margin", 2.0, 0.0, 10.0, "triplet margin (2 never clips L2-normalised descriptors)"),
       intParam("batch", 4, 1, 4096, "reference images described per pass (once per map)"), placementParam()})
    info.params.push_back(std::move(spec));
  AttackNetwork::addParams(info.params);
  info.example = AttackNetwork::exampleParams({{"steps", std::int64_t{2}}, {"negative_gap", std::int64_t{0}}});
  registrar.add(std::move(info));
}
