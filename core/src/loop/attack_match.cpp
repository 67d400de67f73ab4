#include "loop/attack_match.hpp"

#include <advpr/error.hpp>

#include <cmath>
#include <cstring>

namespace advpr {

namespace {

// "attack 'flat-noise' (plugin flat, libadvpr_attack_flat.so)"
std::string attackOrigin(const AttackEntry& entry) {
  return fmt::format("attack '{}' (plugin {}{})", entry.label, entry.plugin,
                     entry.library.empty() ? "" : ", " + entry.library);
}

// The locations an attack reports, as the Attack contract promises them:
// inside 0..count-1, strictly ascending (sorted, each once). Duplicates or
// a descending list changed the re-scored distances (issue 41, finding 5).
void checkLocations(const AttackEntry& entry, const std::string& where, const std::vector<int>& locations, int count,
                    const char* unit) {
  for (std::size_t k = 0; k < locations.size(); ++k) {
    if (locations[k] < 0 || locations[k] >= count)
      fail("{} on {}: returned location {}, outside the {}'s 0..{}", attackOrigin(entry), where, locations[k], unit,
           count - 1);
    if (k > 0 && locations[k] <= locations[k - 1])
      fail("{} on {}: returned locations {} then {}; it returns each location it changed once, in ascending order",
           attackOrigin(entry), where, locations[k - 1], locations[k]);
  }
}

// What an attack returned where it enters the loop: every value finite (a
// NaN would match no reference at all and index the positions with -1) and,
// against the `clean` row it was handed, every changed value at a location
// it reports (the re-scoring reads only those). `locations` null: checked
// after the defence, the defence's doing.
void checkAttackedRow(const AttackEntry& entry, const DescriptorData& desc, int i, const Eigen::Ref<FeatureRow>& vector,
                      const std::vector<int>* locations, const FeatureRow& clean) {
  const int dim = static_cast<int>(vector.size());
  const std::string where = fmt::format("query {} of descriptor '{}'", i, desc.label);
  if (locations) checkLocations(entry, where, *locations, dim, "vector");
  for (int k = 0; k < dim; ++k)
    if (!std::isfinite(vector[k]))
      fail("{} on {}: {} {} at dimension {}; every value must stay finite", attackOrigin(entry), where,
           locations ? "wrote" : "then the descriptor's defence gave", vector[k], k);
  if (!locations) return;
  auto reported = locations->begin();
  for (int k = 0; k < dim; ++k) {
    while (reported != locations->end() && *reported < k) ++reported;
    if (vector[k] != clean[k] && (reported == locations->end() || *reported != k))
      fail("{} on {}: changed dimension {} ({} -> {}) without reporting it; an attack returns every location it "
           "writes (the kernel re-scores only those)", attackOrigin(entry), where, k, clean[k], vector[k]);
  }
}

// The same for an attacked image: reported pixels in range and ascending, every changed pixel among them.
void checkAttackedImage(const AttackEntry& entry, const std::string& where, const cv::Mat& clean, const cv::Mat& image,
                        const std::vector<int>& locations) {
  if (image.size() != clean.size() || image.type() != clean.type())
    fail("{} on {}: returned a {}x{} image of type {} for its {}x{} image of type {}; an image attack must keep the "
         "image's size and type", attackOrigin(entry), where, image.cols, image.rows, image.type(), clean.cols,
         clean.rows, clean.type());
  checkLocations(entry, where, locations, clean.rows * clean.cols, "image's pixels");
  const std::size_t pixel = clean.elemSize();
  auto reported = locations.begin();
  for (int r = 0; r < clean.rows; ++r)
    for (int c = 0; c < clean.cols; ++c) {
      const int k = r * clean.cols + c;
      if (std::memcmp(clean.ptr(r) + c * pixel, image.ptr(r) + c * pixel, pixel) == 0) continue;
      while (reported != locations.end() && *reported < k) ++reported;
      if (reported == locations.end() || *reported != k)
        fail("{} on {}: changed pixel {} (row {}, column {}) without reporting it; an attack returns every pixel it "
             "writes", attackOrigin(entry), where, k, r, c);
    }
}

// The descriptor oracle of an attack that queries it: `target`'s front end
// (its defences when the attack asks to go through them).
std::function<FeatureRow(const cv::Mat&, bool, Rng&)> describeThrough(const DescriptorData& target) {
  return [&target](const cv::Mat& im, bool through_defence, Rng& r) { return describeImage(target, im, through_defence, r); };
}

}  // namespace

std::vector<cv::Mat> attackQueryImages(const ImageData& images, const AttackEntry& entry,
                                       const std::vector<int>& queries, const std::vector<double>& fractions,
                                       std::vector<Rng>& rngs, const DescriptorData* target) {
  const Attack& attack = *entry.attack;
  if (fractions.size() != queries.size() || rngs.size() != queries.size())
    fail("internal: {} queries to attack with {} fractions and {} random streams", queries.size(), fractions.size(),
         rngs.size());
  if (attack.queriesDescriptor() && !target) fail("internal: an attack that queries the descriptor was run without one");
  const std::size_t batch = static_cast<std::size_t>(std::max(1, attack.imageBatchSize()));
  std::vector<cv::Mat> attacked;
  attacked.reserve(queries.size());
  for (std::size_t begin = 0; begin < queries.size(); begin += batch) {
    const std::size_t end = std::min(queries.size(), begin + batch);
    std::vector<cv::Mat> part;
    std::vector<ImageAttackContext> contexts;
    for (std::size_t j = begin; j < end; ++j) {
      const int i = queries[j];
      part.push_back(images.query.at(i).clone());
      contexts.push_back({images.reference, images.query, i, fractions[j]});
      if (attack.usesGroundTruth()) contexts.back().true_reference = images.true_match.at(i);
      if (attack.queriesDescriptor()) contexts.back().describe = describeThrough(*target);
    }
    std::vector<Rng> streams(rngs.begin() + begin, rngs.begin() + end);
    std::vector<std::vector<int>> written;
    if (part.size() == 1) written.push_back(attack.attackImage(part[0], contexts[0], streams[0]));
    else written = attack.attackImages(part, contexts, streams);
    if (part.size() != end - begin || written.size() != end - begin)
      fail("{}: returned {} images and {} location lists for a batch of {}", attackOrigin(entry), part.size(),
           written.size(), end - begin);
    for (std::size_t j = begin; j < end; ++j) {
      const cv::Mat& clean = images.query.at(queries[j]);
      const cv::Mat& image = part[j - begin];
      checkAttackedImage(entry,
                         fmt::format("query image {}{}", queries[j],
                                     target ? fmt::format(" of descriptor '{}'", target->label) : std::string()),
                         clean, image, written[j - begin]);
      attacked.push_back(image);
      rngs[j] = streams[j - begin];  // each caller's stream goes on after the attack's draws
    }
  }
  return attacked;
}

cv::Mat attackQueryImageAdaptively(const ImageData& images, const AttackEntry& entry, int i, double fraction, Rng& rng,
                                   const AdaptiveAttackContext& adaptive, const DescriptorData& target) {
  cv::Mat image = images.query.at(i).clone();
  ImageAttackContext ctx{images.reference, images.query, i, fraction};
  if (entry.attack->queriesDescriptor()) ctx.describe = describeThrough(target);
  const auto locations = entry.attack->attackAdaptiveImage(image, ctx, adaptive, rng);
  checkAttackedImage(entry, fmt::format("query image {}", i), images.query.at(i), image, locations);
  return image;
}

bool attacksAhead(const Attack& attack) { return attack.imageBatchSize() > 1 && !attack.queriesDescriptor(); }

cv::Mat attackQueryImage(const ImageData& images, const AttackEntry& entry, int i, double fraction, Rng& rng,
                         const DescriptorData* target) {
  std::vector<Rng> rngs{rng};
  cv::Mat attacked = attackQueryImages(images, entry, {i}, {fraction}, rngs, target).front();
  rng = rngs[0];
  return attacked;
}

FeatureMatrix describeImages(const DescriptorData& desc, const std::vector<cv::Mat>& images, bool through_defence,
                             std::vector<Rng>& rngs) {
  if (!desc.image_descriptor)
    fail("descriptor '{}' does not work on images, so it cannot be used with attacks.space: image", desc.label);
  if (rngs.size() != images.size()) fail("internal: {} random streams for {} images", rngs.size(), images.size());
  const bool defended = through_defence && desc.defence;
  const Eigen::Index dim = desc.attackableQuery().cols();
  const std::size_t batch = std::max(1, desc.image_descriptor->batchSize());
  FeatureMatrix described(static_cast<Eigen::Index>(images.size()), dim);
  for (std::size_t begin = 0; begin < images.size(); begin += batch) {
    const std::size_t end = std::min(images.size(), begin + batch);
    std::vector<cv::Mat> seen(images.begin() + begin, images.begin() + end);
    if (defended && desc.defence->space() == DefenceSpace::Image)
      for (std::size_t j = begin; j < end; ++j)
        seen[j - begin] = defendImage(*desc.defence, images[j], rngs[j], desc.label);
    const FeatureMatrix part = desc.image_descriptor->describeImages(seen);
    if (part.rows() != static_cast<Eigen::Index>(seen.size()) || part.cols() != dim)
      fail("descriptor '{}' gave {} x {} features for {} attacked images, {} dimensions for the traverse", desc.label,
           part.rows(), part.cols(), seen.size(), dim);
    if (!part.allFinite())
      checkFinite(part, fmt::format("descriptor '{}' on attacked images {}..{} (rows of this batch)", desc.label, begin,
                                    end - 1));
    described.middleRows(static_cast<Eigen::Index>(begin), part.rows()) = part;
  }
  if (defended && desc.hasFeatureDefence())
    for (Eigen::Index j = 0; j < described.rows(); ++j) {
      FeatureRow vector = described.row(j);
      desc.defence->transformFeatures(vector, rngs[j]);
      described.row(j) = vector;
    }
  return described;
}

FeatureRow describeImage(const DescriptorData& desc, const cv::Mat& image, bool through_defence, Rng& rng) {
  std::vector<Rng> streams{rng};
  FeatureRow vector = describeImages(desc, {image}, through_defence, streams).row(0);
  rng = streams[0];  // the caller's stream goes on after the defence's draws
  return vector;
}

Match matchImage(const DescriptorData& desc, const cv::Mat& image, Eigen::Ref<FeatureRow> vector, Rng& rng,
                 float* distances) {
  vector = describeImage(desc, image, true, rng);
  return desc.index->match(vector.data(), distances);
}

std::vector<int> attackFeatureRow(const DescriptorData& desc, const AttackEntry& entry, int i, double fraction, Rng& rng,
                                  Eigen::Ref<FeatureRow> vector, const AdaptiveAttackContext* adaptive) {
  const Attack& attack = *entry.attack;
  if (attack.detectorAware() && !adaptive)
    fail("{} adapts to the robot's detector, so it attacks where a detector runs: the paradigm's loop and the "
         "detector evaluation; the attack ablation and a detector's training examples take oblivious attacks -- "
         "turn the ablation off (ablation: {{enabled: false}}) or list the attack in a manifest without one",
         attackOrigin(entry));
  FeatureAttackContext ctx{desc.attackableReference(), desc.attackableQuery(), i, fraction, desc.value_min,
                           desc.value_max};
  auto attackRow = [&](Eigen::Ref<FeatureRow> row) {
    return adaptive ? attack.attackAdaptive(row, ctx, *adaptive, rng) : attack.attackFeatures(row, ctx, rng);
  };
  if (!desc.hasFeatureDefence()) {
    const FeatureRow clean = vector;
    auto locations = attackRow(vector);
    checkAttackedRow(entry, desc, i, vector, &locations, clean);
    return locations;
  }
  vector = desc.undefended_query.row(i);
  const FeatureRow clean = vector;
  auto written = attackRow(vector);
  checkAttackedRow(entry, desc, i, vector, &written, clean);
  desc.defence->transformFeatures(vector, rng);
  checkAttackedRow(entry, desc, i, vector, nullptr, clean);  // after the defence: the defence's doing
  std::vector<int> changed;
  for (int k = 0; k < vector.size(); ++k)
    if (vector[k] != desc.query(i, k)) changed.push_back(k);
  return changed;
}

Match attackAndMatch(const DescriptorData& desc, const ImageData* images, const AttackEntry& attack, int i,
                     double fraction, Rng& rng, Eigen::Ref<FeatureRow> vector, float* distances) {
  if (!images) {
    const auto locations = attackFeatureRow(desc, attack, i, fraction, rng, vector);
    return desc.index->perturbed(i, vector.data(), locations, distances);
  }
  const cv::Mat attacked = attackQueryImage(*images, attack, i, fraction, rng, &desc);
  return matchImage(desc, attacked, vector, rng, distances);
}

}  // namespace advpr
