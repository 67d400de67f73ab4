// Square Attack (Andriushchenko et al., ECCV 2020), the L-infinity version:
// a score-based black-box attack. It only *queries* the descriptor -- an
// image in, a descriptor out, as an adversary with the robot's VPR software
// (or a copy of its model behind an API) has -- never its gradients or
// weights. Random squares of +-epsilon per channel are tried within the
// attacked region; a try is kept when it improves the objective:
//   away:   push the descriptor away from the clean image's own descriptor
//           (untargeted; needs nothing but the camera image);
//   toward: pull it to the descriptor of a reference image drawn at random
//           (targeted: the robot should believe it is there).
// The region is the share `fraction` of the pixels (scattered or one patch,
// like the paper's attacks), the perturbation stays within +-epsilon of the
// clean image there, and the descriptor is called at most `queries` times.
// With `adaptive` the oracle is the robot's whole front end, its defence
// included, and each score averages `eot` calls (expectation over the
// transformations of a random defence); otherwise the bare descriptor (an
// adversary who does not know about the defence). With `constraint: flag`
// (issue 39) it also knows the detector: the robot's flag is a constraint
// on the search, checked by a probe before a square is kept.
#include <advpr/error.hpp>
#include <advpr/location_attack.hpp>

#include <algorithm>
#include <cmath>

namespace advpr {
namespace {
// The attacked pixels of one image: a mask, its bounding box (where squares
// are placed) and the perturbation delta in {-eps, 0, +eps} per value.
struct SquareRegion {
  cv::Mat clean, mask;
  int channels, top, bottom, left, right;

  SquareRegion(const cv::Mat& image, const std::vector<int>& region)
      : clean(image.clone()), mask(cv::Mat::zeros(image.size(), CV_8U)), channels(image.channels()),
        top(image.rows), bottom(0), left(image.cols), right(0) {
    for (int loc : region) {
      const int r = loc / image.cols, c = loc % image.cols;
      mask.at<uchar>(r, c) = 1;
      top = std::min(top, r), bottom = std::max(bottom, r + 1), left = std::min(left, c), right = std::max(right, c + 1);
    }
  }

  // The clean image with delta added where the mask is set.
  cv::Mat apply(const cv::Mat& delta) const {
    cv::Mat x = clean.clone();
    for (int r = top; r < bottom; ++r) {
      const float* dr = delta.ptr<float>(r);
      uchar* xr = x.ptr<uchar>(r);
      const uchar* m = mask.ptr<uchar>(r);
      for (int c = left; c < right; ++c)
        if (m[c])
          for (int ch = 0; ch < channels; ++ch)
            xr[c * channels + ch] = cv::saturate_cast<uchar>(xr[c * channels + ch] + dr[c * channels + ch]);
    }
    return x;
  }

  // The paper's initialisation: vertical stripes, one random sign per column and channel.
  cv::Mat stripes(float eps, Rng& rng) const {
    cv::Mat delta(clean.size(), CV_32FC(channels), cv::Scalar::all(0));
    for (int c = left; c < right; ++c)
      for (int ch = 0; ch < channels; ++ch) {
        const float sign = rng.bernoulli(0.5) ? 1.f : -1.f;
        for (int r = top; r < bottom; ++r) delta.ptr<float>(r)[c * channels + ch] = sign * eps;
      }
    return delta;
  }

  // A square covering the share p of the box at a random place, one random sign per channel.
  void paintSquare(cv::Mat& delta, double p, float eps, Rng& rng) const {
    const int box_h = bottom - top, box_w = right - left;
    const int side = std::clamp(static_cast<int>(std::lround(std::sqrt(p * box_h * box_w))), 1, std::min(box_h, box_w));
    const int r0 = top + static_cast<int>(rng.below(static_cast<std::uint64_t>(box_h - side + 1)));
    const int c0 = left + static_cast<int>(rng.below(static_cast<std::uint64_t>(box_w - side + 1)));
    for (int ch = 0; ch < channels; ++ch) {
      const float value = (rng.bernoulli(0.5) ? 1.f : -1.f) * eps;
      for (int r = r0; r < r0 + side; ++r)
        for (int c = c0; c < c0 + side; ++c) delta.ptr<float>(r)[c * channels + ch] = value;
    }
  }
};

class SquareAttack : public Attack {
 public:
  explicit SquareAttack(const Params& p)
      : epsilon_(p.getDouble("epsilon")), queries_(p.get<int>("queries")), toward_(p.getString("objective") == "toward"),
        adaptive_(p.getBool("adaptive")), eot_(p.get<int>("eot")), p_init_(p.getDouble("p_init")),
        placement_(parsePlacement(p.getString("placement"))), constrained_(p.getString("constraint") == "flag") {
    if (queries_ < 2 + (toward_ ? 1 : 0))
      fail("square: a budget of {} queries leaves none for the search (the clean image{} take{} {})", queries_,
           toward_ ? " and the target" : "", toward_ ? "" : "s", 1 + (toward_ ? 1 : 0));
  }
  AttackSpace space() const override { return AttackSpace::Image; }
  bool queriesDescriptor() const override { return true; }

  // With `constraint: flag` the attack knows the detector: a black box that
  // keeps a square only if the deployed robot, probed with the image, does
  // not flag it (one probe per improvement; none left, the search ends).
  bool detectorAware() const override { return constrained_; }

  std::vector<int> attackImage(cv::Mat& image, const ImageAttackContext& ctx, Rng& rng) const override {
    return search(image, ctx, rng, nullptr);
  }
  std::vector<int> attackAdaptiveImage(cv::Mat& image, const ImageAttackContext& ctx, const AdaptiveAttackContext& a,
                                       Rng& rng) const override {
    if (!a.probe) fail("square with constraint: flag keeps only what the robot does not flag: give its entry a query_budget");
    return search(image, ctx, rng, a.probe);
  }

 private:
  // The search; with `probe`, an improvement stands only if its image is not flagged.
  std::vector<int> search(cv::Mat& image, const ImageAttackContext& ctx, Rng& rng, DetectorProbe* probe) const {
    if (image.depth() != CV_8U) fail("square: image attacks need 8-bit images, got depth {}", image.depth());
    if (!ctx.describe) fail("square: queries the descriptor, but the kernel gave it none to query");
    auto region = selectPixelLocations(image.rows, image.cols, ctx.fraction, placement_, rng);
    if (region.empty()) return region;
    const SquareRegion area(image, region);
    int used = 0;
    auto describe = [&](const cv::Mat& x) {
      // One score = eot calls through a random defence (adaptive), else one.
      const int samples = adaptive_ ? eot_ : 1;
      FeatureRow mean;
      for (int s = 0; s < samples; ++s) {
        Rng draw(rng());  // a new transformation per call, from the attack's own stream
        ++used;
        const FeatureRow f = ctx.describe(x, adaptive_, draw);
        mean = s == 0 ? f : FeatureRow(mean + f);
      }
      return FeatureRow(mean / static_cast<float>(samples));
    };
    const FeatureRow anchor = toward_ ? describe(ctx.reference.at(rng.below(ctx.reference.size())).clone())
                                      : describe(area.clean);
    auto loss = [&](const cv::Mat& x) {
      const float distance = (describe(x) - anchor).squaredNorm();
      return toward_ ? distance : -distance;
    };
    auto unflagged = [&](const cv::Mat& x) { return !probe || (probe->remaining() > 0 && !probe->probeImage(x).flagged); };
    const int cost = adaptive_ ? eot_ : 1;
    const float eps = static_cast<float>(epsilon_);
    cv::Mat delta = area.stripes(eps, rng);
    cv::Mat best = area.apply(delta);
    if (!unflagged(best)) delta = cv::Mat::zeros(delta.size(), delta.type()), best = area.clean.clone();
    float best_loss = used + cost <= queries_ ? loss(best) : 0.f;
    for (int iteration = 0; used + cost <= queries_ && (!probe || probe->remaining() > 0); ++iteration) {
      // The paper's schedule: the square's share of the region halves as the search goes on.
      const double p = p_init_ / std::pow(2.0, scheduleStep(iteration));
      cv::Mat trial = delta.clone();
      area.paintSquare(trial, p, eps, rng);
      const cv::Mat candidate = area.apply(trial);
      const float candidate_loss = loss(candidate);
      if (candidate_loss < best_loss && unflagged(candidate)) {
        best_loss = candidate_loss;
        best = candidate;
        delta = trial;
      }
    }
    if (probe && cv::norm(best, area.clean, cv::NORM_INF) == 0) return {};  // nothing got past the detector
    best.copyTo(image);
    return region;
  }

  // Halvings of p after these many iterations: the paper's schedule, not
  // rescaled to the budget (its code rescales it to n_iters, which at the
  // budgets of a robot's attacker -- tens to hundreds of queries -- shrinks
  // the squares to a few pixels within the first iterations).
  static int scheduleStep(int iteration) {
    int halvings = 0;
    for (int at : {10, 50, 200, 500, 1000, 2000, 4000, 6000, 8000}) halvings += iteration > at;
    return halvings;
  }

  double epsilon_;
  int queries_;
  bool toward_, adaptive_;
  int eot_;
  double p_init_;
  Placement placement_;
  bool constrained_;
};
}  // namespace
}  // namespace advpr

ADVPR_EXPORT_PLUGINS(registrar) {
  registrar.add<advpr::SquareAttack>("square",
      "Square Attack (L-inf, score-based black box): queries the descriptor only, within a query budget",
      {advpr::doubleParam("epsilon", 16.0, 1.0, 255.0, "largest change of a pixel value (8-bit units)"),
       advpr::intParam("queries", 200, 1, 1000000, "descriptor calls allowed per image (the clean image's included)"),
       advpr::stringParam("objective", "away", {"away", "toward"},
                          "away from the clean image's descriptor, or toward a random reference image's"),
       advpr::boolParam("adaptive", false, "query through the robot's defence (an adversary who knows it)"),
       advpr::intParam("eot", 1, 1, 1000, "calls averaged per score when adaptive (expectation over transformations)"),
       advpr::doubleParam("p_init", 0.05, 0.001, 1.0, "first square's share of the attacked region"),
       advpr::stringParam("constraint", "none", {"none", "flag"},
                          "flag: detector-aware black box, a square kept only if the robot's detector lets it through "
                          "(one probe each; threat_model: black_box and a query_budget)"),
       advpr::placementParam()});
}
