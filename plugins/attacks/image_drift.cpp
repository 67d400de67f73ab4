// The carry-off drift (drift_plan.hpp) in image space (issue 39): at each
// attacked step PGD perturbs the camera's image so that its descriptor --
// in the attacker's copy of the robot's network, a white box on the
// descriptor as FGSM's -- moves toward the map's descriptor at the chosen
// place, within `epsilon` pixel levels on the `fraction` share of pixels.
// The robot then describes the perturbed image with its own front end, so
// what lands is what the perturbation survives of that. How far to drag
// the match: white box against temporal consistency from the detector's
// parameters (one PGD run); otherwise each probe is one PGD run toward a
// candidate place and one image sent to the robot.
#include "attack_network.hpp"
#include "drift_plan.hpp"
#include "place_push.hpp"

#include <advpr/location_attack.hpp>

#include <map>

namespace advpr {
namespace {

class ImageDrift : public Attack {
 public:
  explicit ImageDrift(const Params& p)
      : plan_(p), epsilon_(p.getDouble("epsilon")), alpha_(p.getDouble("alpha")), steps_(p.get<int>("steps")),
        placement_(parsePlacement(p.getString("placement"))), net_(p, "image_drift", p.get<int>("batch")) {}

  AttackSpace space() const override { return AttackSpace::Image; }
  bool detectorAware() const override { return true; }

  std::vector<int> attackAdaptiveImage(cv::Mat& image, const ImageAttackContext& ctx, const AdaptiveAttackContext& a,
                                       Rng& rng) const override {
    if (image.type() != CV_8UC3) fail("image_drift: needs an 8-bit colour image; got type {}", image.type());
    const auto lock = net_.acquire();  // one autograd graph at a time through the module
    const torch::Tensor& refs = net_.referenceDescriptors(ctx.reference);
    const std::vector<double>& places = *a.reference_position;
    const torch::Tensor pixels = fgsm::toTensor(image).unsqueeze(0);
    // Where the robot's pose and odometry put it, or (before its first fix) the clean image's place.
    const double anchor =
        a.robot.last_fix ? *a.robot.last_fix + a.robot.odometry
                         : places.at(static_cast<std::size_t>(
                               (refs - net_.describe(pixels)).norm(2, 1).argmin().item<int64_t>()));
    const auto locations = selectPixelLocations(image.rows, image.cols, ctx.fraction, placement_, rng);
    const torch::Tensor mask = fgsm::pixelMask(image.rows, image.cols, {locations});
    std::map<double, cv::Mat> made;  // each candidate's image, by offset: the one sent is not made twice
    auto toward = [&](double offset) -> const cv::Mat& {
      auto found = made.find(offset);
      if (found != made.end()) return found->second;
      const torch::Tensor target = refs[place_push::referenceAt(places, anchor + plan_.direction * offset)].unsqueeze(0);
      const torch::Tensor x = fgsm::ascend(
          net_.network(), net_.preprocessing(), pixels, [&](const torch::Tensor& q) { return fgsm::towardLoss(q, target); },
          epsilon_, steps_, alpha_, mask, net_.engine());
      return made.emplace(offset, fgsm::toImage(x[0])).first->second;
    };
    const auto offset =
        drift::chooseOffset(plan_, a, anchor, [&](double o) { return a.probe->probeImage(toward(o)); }, "image_drift");
    if (!offset) return {};  // every candidate was flagged: the camera's image goes through untouched
    toward(*offset).copyTo(image);
    return locations;
  }

 private:
  drift::Settings plan_;
  double epsilon_, alpha_;
  int steps_;
  Placement placement_;
  AttackNetwork net_;
};

}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  using namespace advpr;
  auto info = pluginInfo<ImageDrift>("image_drift",
      "detector-aware carry-off in image space: PGD toward the map's descriptor a little past the robot's pose + odometry",
      AttackNetwork::pgdParams(8.0, 10, 2.0, "PGD iterations per candidate image"));
  info.params.push_back(intParam("batch", 4, 1, 4096, "reference images described per pass (once per map)"));
  info.params.push_back(placementParam());
  for (auto& spec : drift::params()) info.params.push_back(std::move(spec));
  AttackNetwork::addParams(info.params);
  info.example = AttackNetwork::exampleParams({{"steps", std::int64_t{2}}});
  registrar.add(std::move(info));
}
