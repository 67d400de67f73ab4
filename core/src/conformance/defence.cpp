// The defence contract.
#include "conformance/common.hpp"

namespace advpr::conformance {

Violations checkDefence(const LoadedPlugin& p) {
  Violations v;
  for (const auto& given : variants(p)) {
    auto defence = makeAs<Defence>(p, given);
    if (!defence) return {p.info.name + ": does not implement advpr::Defence"};
    const std::string tag = fmt::format("{} {}", p.info.name, Params::resolve(p.info.params, given, "").canonical());
    if (defence->space() == DefenceSpace::Feature) {
      const FeatureMatrix reference = randomMatrix(30, 12, 3);
      const FeatureMatrix reference_copy = reference;
      defence->fit(reference);
      if (reference != reference_copy) v.push_back(tag + ": fit() wrote the reference");
      for (int k = 0; k < 5; ++k) {
        // Queries partly outside the reference's range, so clipping has work to do.
        FeatureRow a = 2.f * randomMatrix(1, 12, 40 + k), b = a;
        Rng r1(k), r2(k), r3(k + 100);
        defence->transformFeatures(a, r1);
        defence->transformFeatures(b, r2);
        if (a.size() != 12) v.push_back(tag + ": changed the descriptor's length");
        else if (a != b) v.push_back(tag + ": not deterministic for one seed");
        if (!a.allFinite()) v.push_back(tag + ": non-finite output");
        FeatureRow c = 2.f * randomMatrix(1, 12, 40 + k);
        defence->transformFeatures(c, r3);
        if (!defence->isRandom() && c != a) v.push_back(tag + ": says it is not random but depends on the rng");
      }
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const cv::Mat image = randomImage(27, 48, 60 + k), copy = image.clone();
      Rng r1(k), r2(k), r3(k + 100);
      const cv::Mat a = defence->transformImage(image, r1), b = defence->transformImage(image, r2);
      if (cv::norm(image, copy, cv::NORM_INF) != 0) v.push_back(tag + ": wrote the image it was given");
      if (a.size() != image.size() || a.type() != image.type()) {
        v.push_back(fmt::format("{}: turned a 48x27 8UC3 image into {}x{} of type {}", tag, a.cols, a.rows, a.type()));
        continue;
      }
      if (cv::norm(a, b, cv::NORM_INF) != 0) v.push_back(tag + ": not deterministic for one seed");
      const cv::Mat c = defence->transformImage(image, r3);
      if (!defence->isRandom() && cv::norm(a, c, cv::NORM_INF) != 0)
        v.push_back(tag + ": says it is not random but depends on the rng");
      const cv::Mat grey = randomImage(27, 48, 70 + k);
      cv::Mat single;
      cv::cvtColor(grey, single, cv::COLOR_BGR2GRAY);
      const cv::Mat g = defence->transformImage(single, r1);
      if (g.size() != single.size() || g.type() != single.type()) v.push_back(tag + ": does not keep a grey image grey");
    }
  }
  return v;
}

}  // namespace advpr::conformance
