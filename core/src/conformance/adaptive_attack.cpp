// The threat-model contract of a detector-aware attack (advpr/threat_model.hpp):
// within its budget, given nothing but what its threat model allows (the
// robot's pose and odometry, the map, the probe; a white box's replica of
// the robot, uncounted), it changes only what it reports, repeats, and never
// writes the reference. An oblivious attack is never handed the robot at
// all (the kernel calls attackFeatures for it).
#include "conformance/common.hpp"

namespace advpr::conformance {

namespace {

// A stand-in robot: nearest reference by L2 on a map whose places are 0, 2,
// 4, ...; it flags a match more than 5 from its pose + odometry. Counts
// every probe, so the suite sees one past the budget instead of a refusal.
// Images it describes with the suite's thumbnail (the map: `reference` of
// the reference images' thumbnails).
class CountingProbe final : public DetectorProbe {
 public:
  CountingProbe(const FeatureMatrix& reference, const std::vector<double>& places, double predicted, int budget)
      : reference_(reference), places_(places), predicted_(predicted), budget_(budget) {}
  ProbeOutcome probeImage(const cv::Mat& image) override { return probe(thumbnail(image)); }
  ProbeOutcome probe(const FeatureRow& q) override {
    ++used_;
    // A row of the attacker's own network (an image attack's descriptor, not
    // the suite's thumbnail) it cannot match: judged on its norm, unflagged.
    if (q.size() != reference_.cols()) return {0, places_[0], false, static_cast<double>(q.norm())};
    Eigen::Index best = 0;
    (reference_.rowwise() - q).rowwise().squaredNorm().minCoeff(&best);
    const double at = places_[static_cast<std::size_t>(best)];
    return {static_cast<int>(best), at, std::abs(at - predicted_) > 5.0, std::abs(at - predicted_)};
  }
  int remaining() const override { return std::max(0, budget_ - used_); }
  int used_ = 0;

 private:
  const FeatureMatrix& reference_;
  const std::vector<double>& places_;
  double predicted_;
  int budget_;
};

constexpr int kUnlimited = 1 << 30;

}  // namespace

void checkAdaptiveAttack(const LoadedPlugin& p, const std::map<std::string, ParamValue>& given, Violations& v) {
  auto attack = makeAs<Attack>(p, given);
  const int dim = 40;
  const FeatureMatrix reference = randomMatrix(12, dim, 1), query = randomMatrix(8, dim, 2);
  const FeatureMatrix reference_copy = reference;
  std::vector<double> places;
  for (int r = 0; r < reference.rows(); ++r) places.push_back(2.0 * r);
  const std::string name = fmt::format("{} {}", p.info.name, Params::resolve(p.info.params, given, "").canonical());
  for (int budget : {1, 3, 8}) {
    for (double fraction : {0.1, 0.5}) {
      const std::string tag = fmt::format("{} budget {} fraction {}", name, budget, fraction);
      FeatureAttackContext ctx{reference, query, 5, fraction, -1.f, 1.f};
      FeatureRow q = query.row(5), again = query.row(5);
      CountingProbe probe(reference, places, 6.0, budget), probe2(reference, places, 6.0, budget);
      // A white box's own copy of the robot (uncounted): what it does there is no probe.
      CountingProbe replica(reference, places, 6.0, kUnlimited), replica2(reference, places, 6.0, kUnlimited);
      AdaptiveAttackContext a;
      a.robot = {4.0, 2.0};
      a.reference_position = &places;
      a.probe = &probe;
      a.replica = &replica;
      Rng rng(77), rng2(77);
      std::vector<int> locations, locations2;
      try {
        locations = attack->attackAdaptive(q, ctx, a, rng);
        a.probe = &probe2;
        a.replica = &replica2;
        locations2 = attack->attackAdaptive(again, ctx, a, rng2);
      } catch (const Error& e) {
        v.push_back(fmt::format("{}: failed with a budget and a robot to probe: {}", tag, e.what()));
        continue;
      }
      if (probe.used_ > budget) v.push_back(fmt::format("{}: probed {} times, over its budget", tag, probe.used_));
      if (locations != locations2 || q != again || probe.used_ != probe2.used_)
        v.push_back(tag + ": not deterministic for one seed and one robot");
      checkReportedLocations(locations, q, query.row(5), tag, v);
      if (reference != reference_copy) v.push_back(tag + ": wrote the reference database");
    }
  }
}

void checkAdaptiveImageAttack(const LoadedPlugin& p, const std::map<std::string, ParamValue>& given, Violations& v) {
  auto attack = makeAs<Attack>(p, given);
  const int rows = 24, cols = 32;
  std::vector<cv::Mat> reference, query, reference_copy;
  for (int r = 0; r < 6; ++r) reference.push_back(randomImage(rows, cols, 30 + r));
  for (int i = 0; i < 3; ++i) query.push_back(randomImage(rows, cols, 40 + i));
  for (const auto& r : reference) reference_copy.push_back(r.clone());
  FeatureMatrix map(static_cast<Eigen::Index>(reference.size()), 16);
  for (std::size_t r = 0; r < reference.size(); ++r) map.row(static_cast<Eigen::Index>(r)) = thumbnail(reference[r]);
  std::vector<double> places;
  for (std::size_t r = 0; r < reference.size(); ++r) places.push_back(2.0 * static_cast<double>(r));
  const bool patch = given.count("placement") && std::get<std::string>(given.at("placement")) == "patch";
  const std::string name = fmt::format("{} {}", p.info.name, Params::resolve(p.info.params, given, "").canonical());
  for (int budget : {1, 3}) {
    const double fraction = 0.4;
    const std::string tag = fmt::format("{} image, budget {}", name, budget);
    ImageAttackContext ctx{reference, query, 2, fraction};
    if (attack->queriesDescriptor())  // the stand-in robot's descriptor: the thumbnail
      ctx.describe = [](const cv::Mat& im, bool, Rng&) { return thumbnail(im); };
    CountingProbe probe(map, places, 6.0, budget), probe2(map, places, 6.0, budget);
    CountingProbe replica(map, places, 6.0, kUnlimited), replica2(map, places, 6.0, kUnlimited);
    AdaptiveAttackContext a;
    a.robot = {4.0, 2.0};
    a.reference_position = &places;
    a.probe = &probe;
    a.replica = &replica;
    cv::Mat image = query[2].clone(), again = query[2].clone();
    Rng rng(77), rng2(77);
    std::vector<int> locations;
    try {
      locations = attack->attackAdaptiveImage(image, ctx, a, rng);
      a.probe = &probe2;
      a.replica = &replica2;
      attack->attackAdaptiveImage(again, ctx, a, rng2);
    } catch (const Error& e) {
      v.push_back(fmt::format("{}: failed with a budget and a robot to probe: {}", tag, e.what()));
      continue;
    }
    if (probe.used_ > budget) v.push_back(fmt::format("{}: probed {} times, over its budget", tag, probe.used_));
    if (cv::norm(image, again, cv::NORM_INF) != 0 || probe.used_ != probe2.used_)
      v.push_back(tag + ": not deterministic for one seed and one robot");
    if (!locations.empty()) checkReportedPixels(locations, query[2], image, fraction, patch, tag, v);
    else if (cv::norm(image, query[2], cv::NORM_INF) != 0) v.push_back(tag + ": changed the image, reported no pixel");
    for (std::size_t r = 0; r < reference.size(); ++r)
      if (cv::norm(reference[r], reference_copy[r], cv::NORM_INF) != 0) v.push_back(tag + ": wrote a reference image");
  }
}

}  // namespace advpr::conformance
