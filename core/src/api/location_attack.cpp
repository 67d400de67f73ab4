#include <advpr/error.hpp>
#include <advpr/location_attack.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace advpr {

bool supports(AttackSpace declared, AttackSpace wanted) {
  return (static_cast<int>(declared) & static_cast<int>(wanted)) != 0;
}

const char* toString(AttackSpace space) { return enumName(space); }

std::vector<int> Attack::attackFeatures(Eigen::Ref<FeatureRow>, const FeatureAttackContext&,
                                        Rng&) const {
  fail("this attack does not work in feature space; set attacks.space: image, or pick another attack");
}

std::vector<int> Attack::attackAdaptive(Eigen::Ref<FeatureRow>, const FeatureAttackContext&,
                                        const AdaptiveAttackContext&, Rng&) const {
  fail("this attack is oblivious (it does not adapt to a detector); declare threat_model: oblivious");
}

std::vector<int> Attack::attackAdaptiveImage(cv::Mat&, const ImageAttackContext&, const AdaptiveAttackContext&,
                                             Rng&) const {
  fail("this attack does not adapt to a detector in image space; set attacks.space: feature, or declare threat_model: "
       "oblivious");
}

const char* toString(ThreatModel model) { return enumName(model); }

std::vector<int> Attack::attackImage(cv::Mat&, const ImageAttackContext&, Rng&) const {
  fail("this attack does not work in image space; set attacks.space: feature, or pick another attack");
}

std::vector<std::vector<int>> Attack::attackImages(std::vector<cv::Mat>& images,
                                                   const std::vector<ImageAttackContext>& contexts,
                                                   std::vector<Rng>& rngs) const {
  if (contexts.size() != images.size() || rngs.size() != images.size())
    fail("internal: attackImages got {} images, {} contexts and {} random streams", images.size(), contexts.size(),
         rngs.size());
  std::vector<std::vector<int>> locations;
  locations.reserve(images.size());
  for (std::size_t j = 0; j < images.size(); ++j) locations.push_back(attackImage(images[j], contexts[j], rngs[j]));
  return locations;
}

bool LocationAttack::fillPixels(cv::Mat&, const std::vector<int>&, const ImageAttackContext&, Rng&) const {
  fail("this attack fills descriptor values only; set attacks.space: feature, or pick an image attack");
}

Placement parsePlacement(const std::string& text) {
  if (const auto p = enumFromName<Placement>(text)) return *p;
  fail("placement '{}' is not one of: {}", text, fmt::join(enumNames<Placement>(), ", "));
}

ParamSpec placementParam() {
  return stringParam("placement", "noise", enumNames<Placement>(),
                     "noise: scattered locations; patch: one contiguous block/rectangle");
}

namespace {
int countFor(std::int64_t total, double fraction) {
  if (!(fraction > 0.0 && fraction <= 1.0))
    fail("attack fraction {} is outside (0, 1]; use a share such as 0.4 for 40%", fraction);
  return static_cast<int>(std::clamp<std::int64_t>(std::llround(fraction * total), 1, total));
}

// k distinct indices of [0, n), sorted (partial Fisher-Yates).
std::vector<int> sampleDistinct(int n, int k, Rng& rng) {
  std::vector<int> pool(n);
  std::iota(pool.begin(), pool.end(), 0);
  rng.partialShuffle(pool, static_cast<std::size_t>(k));
  // Increasing order by marking the drawn and reading the marks back: O(n);
  // sorting them was 3% of the feature-space paradigm's profile.
  std::vector<unsigned char> drawn(n, 0);
  for (int i = 0; i < k; ++i) drawn[pool[i]] = 1;
  int kept = 0;
  for (int v = 0; v < n; ++v)
    if (drawn[v]) pool[kept++] = v;
  pool.resize(k);
  return pool;
}
}  // namespace

std::vector<int> selectFeatureLocations(int dim, double fraction, Placement placement, Rng& rng) {
  if (dim <= 0) fail("cannot attack an empty feature vector (dimension {})", dim);
  const int k = countFor(dim, fraction);
  if (placement == Placement::Noise) return sampleDistinct(dim, k, rng);
  std::vector<int> block(k);
  std::iota(block.begin(), block.end(), static_cast<int>(rng.below(dim - k + 1)));
  return block;
}

std::vector<int> selectPixelLocations(int rows, int cols, double fraction, Placement placement,
                                      Rng& rng) {
  if (rows <= 0 || cols <= 0) fail("cannot attack an empty image ({}x{})", cols, rows);
  if (placement == Placement::Noise) return sampleDistinct(rows * cols, countFor(rows * cols, fraction), rng);
  countFor(rows * cols, fraction);  // validates fraction
  const int h = std::clamp(static_cast<int>(std::lround(std::sqrt(fraction) * rows)), 1, rows);
  const int w = std::clamp(static_cast<int>(std::lround(fraction * rows * cols / h)), 1, cols);
  const int top = static_cast<int>(rng.below(rows - h + 1));
  const int left = static_cast<int>(rng.below(cols - w + 1));
  std::vector<int> out;
  out.reserve(static_cast<std::size_t>(h) * w);
  for (int r = top; r < top + h; ++r)
    for (int c = left; c < left + w; ++c) out.push_back(r * cols + c);
  return out;
}

LocationAttack::LocationAttack(const Params& params)
    : placement_(parsePlacement(params.getString("placement"))) {}

std::vector<int> LocationAttack::attackFeatures(Eigen::Ref<FeatureRow> q,
                                                const FeatureAttackContext& ctx, Rng& rng) const {
  auto locations = selectFeatureLocations(static_cast<int>(q.size()), ctx.fraction, placement_, rng);
  if (!fillFeatures(q, locations, ctx, rng)) locations.clear();
  return locations;
}

std::vector<int> LocationAttack::attackImage(cv::Mat& image, const ImageAttackContext& ctx,
                                             Rng& rng) const {
  if (image.depth() != CV_8U) fail("image attacks need 8-bit images, got depth {}", image.depth());
  auto locations = selectPixelLocations(image.rows, image.cols, ctx.fraction, placement_, rng);
  if (!fillPixels(image, locations, ctx, rng)) locations.clear();
  return locations;
}

}  // namespace advpr
