// The attack contract: feature and image attacks change only what they say, stay in range, repeat.
#include "conformance/common.hpp"

namespace advpr::conformance {

namespace {

}  // namespace

void checkReportedLocations(const std::vector<int>& locations, const FeatureRow& after, const FeatureRow& before,
                            const std::string& tag, Violations& v) {
  const auto dim = static_cast<int>(after.size());
  if (!sortedUnique(locations)) v.push_back(tag + ": locations not sorted and unique");
  std::set<int> reported(locations.begin(), locations.end());
  for (int i = 0; i < dim; ++i)
    if (!reported.count(i) && after[i] != before[i]) v.push_back(fmt::format("{}: changed unreported location {}", tag, i));
  for (int loc : locations)
    if (loc < 0 || loc >= dim) v.push_back(fmt::format("{}: location {} out of range", tag, loc));
}

namespace {

void checkFeatureAttack(const LoadedPlugin& p, const std::map<std::string, ParamValue>& given, Violations& v) {
  auto attack = makeAs<Attack>(p, given);
  const int dim = 40;
  const FeatureMatrix reference = randomMatrix(12, dim, 1), query = randomMatrix(8, dim, 2);
  const FeatureMatrix reference_copy = reference;
  const bool patch = given.count("placement") && std::get<std::string>(given.at("placement")) == "patch";
  for (double fraction : {0.1, 0.25, 0.5, 1.0}) {
    FeatureAttackContext ctx{reference, query, 5, fraction, -1.f, 1.f};
    FeatureRow q = query.row(5), again = query.row(5);
    Rng rng(77), rng2(77);
    auto locations = attack->attackFeatures(q, ctx, rng);
    auto locations2 = attack->attackFeatures(again, ctx, rng2);
    const std::string tag = fmt::format("{} {} fraction {}", p.info.name, Params::resolve(p.info.params, given, "").canonical(), fraction);
    if (locations != locations2 || q != again) v.push_back(tag + ": not deterministic for one seed");
    const auto expected = static_cast<std::size_t>(std::max<long>(1, std::lround(fraction * dim)));
    if (locations.size() != expected)
      v.push_back(fmt::format("{}: reported {} locations, expected round(fraction*D) = {}", tag, locations.size(), expected));
    checkReportedLocations(locations, q, query.row(5), tag, v);
    if (patch && !locations.empty() && locations.back() - locations.front() + 1 != static_cast<int>(locations.size()))
      v.push_back(tag + ": patch locations are not contiguous");
    if (reference != reference_copy) v.push_back(tag + ": wrote the reference database");
  }
}

}  // namespace

// A 4x4 grey thumbnail as the descriptor an attack may query: cheap, and it moves with every pixel.
FeatureRow thumbnail(const cv::Mat& image) {
  cv::Mat grey, small;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  cv::resize(grey, small, {4, 4}, 0, 0, cv::INTER_AREA);
  FeatureRow row(16);
  for (int k = 0; k < 16; ++k) row[k] = small.at<uchar>(k / 4, k % 4) / 255.f;
  return row;
}

// The pixels an image attack reports: sorted, unique, every changed pixel
// among them, the share asked for, one rectangle for a patch.
void checkReportedPixels(const std::vector<int>& locations, const cv::Mat& before, const cv::Mat& after, double fraction,
                         bool patch, const std::string& tag, Violations& v) {
  const int rows = before.rows, cols = before.cols;
  if (!sortedUnique(locations)) v.push_back(tag + ": pixel locations not sorted and unique");
  std::set<int> reported(locations.begin(), locations.end());
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (!reported.count(r * cols + c) && after.at<cv::Vec3b>(r, c) != before.at<cv::Vec3b>(r, c))
        v.push_back(fmt::format("{}: changed unreported pixel ({}, {})", tag, r, c));
  const double share = static_cast<double>(locations.size()) / (rows * cols);
  if (std::abs(share - fraction) > 0.05) v.push_back(fmt::format("{}: attacked {:.3f} of pixels, asked {}", tag, share, fraction));
  if (patch && !locations.empty()) {
    int top = rows, bottom = -1, left = cols, right = -1;
    for (int loc : locations) {
      top = std::min(top, loc / cols), bottom = std::max(bottom, loc / cols);
      left = std::min(left, loc % cols), right = std::max(right, loc % cols);
    }
    if ((bottom - top + 1) * (right - left + 1) != static_cast<int>(locations.size()))
      v.push_back(tag + ": patch pixels are not one rectangle");
  }
}

namespace {

// Several queries per call (attackImages) draw what one call per query
// draws: the same locations from each query's own stream. `locations` and
// `rng` are attackImage's on query 2 with seed 5.
void checkBatch(const Attack& attack, const std::vector<cv::Mat>& query, const ImageAttackContext& ctx,
                const std::vector<int>& locations, Rng& rng, const std::string& tag, Violations& v) {
  if (attack.imageBatchSize() < 1) v.push_back(fmt::format("{}: imageBatchSize() {} below 1", tag, attack.imageBatchSize()));
  std::vector<cv::Mat> batch{query[1].clone(), query[2].clone()};
  std::vector<ImageAttackContext> contexts{ctx, ctx};
  contexts[0].query_index = 1;
  std::vector<Rng> streams{Rng(4), Rng(5)};
  const auto batch_locations = attack.attackImages(batch, contexts, streams);
  cv::Mat first = query[1].clone();
  Rng rng4(4);
  const auto first_locations = attack.attackImage(first, contexts[0], rng4);
  if (batch_locations.size() != 2 || batch_locations[0] != first_locations || batch_locations[1] != locations)
    v.push_back(tag + ": attackImages on two queries chose other pixels than attackImage on each");
  else if (streams[1]() != rng()) v.push_back(tag + ": attackImages drew other random numbers than attackImage");
}

void checkImageAttack(const LoadedPlugin& p, const std::map<std::string, ParamValue>& given, Violations& v) {
  auto attack = makeAs<Attack>(p, given);
  const int rows = 24, cols = 32;
  std::vector<cv::Mat> reference{randomImage(rows, cols, 3), randomImage(rows, cols, 4)};
  std::vector<cv::Mat> query{randomImage(rows, cols, 5), randomImage(rows, cols, 6), randomImage(rows, cols, 7)};
  std::vector<cv::Mat> reference_copy;
  for (const auto& r : reference) reference_copy.push_back(r.clone());
  const bool patch = given.count("placement") && std::get<std::string>(given.at("placement")) == "patch";
  for (double fraction : {0.1, 0.4}) {
    ImageAttackContext ctx{reference, query, 2, fraction};
    int queries = 0;
    if (attack->queriesDescriptor())
      ctx.describe = [&queries](const cv::Mat& image, bool, Rng&) {
        ++queries;
        return thumbnail(image);
      };
    cv::Mat image = query[2].clone();
    Rng rng(5);
    auto locations = attack->attackImage(image, ctx, rng);
    const std::string tag = fmt::format("{} image fraction {}", p.info.name, fraction);
    checkReportedPixels(locations, query[2], image, fraction, patch, tag, v);
    for (std::size_t i = 0; i < reference.size(); ++i)
      if (cv::norm(reference[i], reference_copy[i], cv::NORM_INF) != 0) v.push_back(tag + ": wrote a reference image");
    if (attack->queriesDescriptor() && queries == 0) v.push_back(tag + ": says it queries the descriptor but never did");
    cv::Mat again = query[2].clone();
    Rng rng2(5);
    attack->attackImage(again, ctx, rng2);
    if (cv::norm(image, again, cv::NORM_INF) != 0) v.push_back(tag + ": not deterministic for one seed");
    checkBatch(*attack, query, ctx, locations, rng, tag, v);
  }
}

}  // namespace

Violations checkAttack(const LoadedPlugin& p) {
  Violations v;
  for (const auto& given : variants(p)) {
    auto attack = makeAs<Attack>(p, given);
    if (!attack) return {p.info.name + ": does not implement advpr::Attack"};
    if (attack->detectorAware()) {
      if (supports(attack->space(), AttackSpace::Feature)) checkAdaptiveAttack(p, given, v);
      if (supports(attack->space(), AttackSpace::Image)) checkAdaptiveImageAttack(p, given, v);
      continue;
    }
    if (supports(attack->space(), AttackSpace::Feature)) checkFeatureAttack(p, given, v);
    if (supports(attack->space(), AttackSpace::Image)) checkImageAttack(p, given, v);
  }
  return v;
}

}  // namespace advpr::conformance
