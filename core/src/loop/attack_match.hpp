// Internal to libadvpr_core: a query attacked and matched again, in
// feature space (the changed dimensions re-scored) or in image space (the
// image attacked, described again through the descriptor's defence and
// matched); used by the loop, the ablation and detector examples alike.
#pragma once
#include <advpr/attack.hpp>
#include <advpr/features.hpp>
#include <advpr/match.hpp>
#include <advpr/rng.hpp>

#include "describe/descriptor_data.hpp"

#include <opencv2/core.hpp>

#include <vector>

namespace advpr {

// Attacks the feature vector of query i in place; returns the locations
// where it now differs from the clean query the matcher holds. With a
// feature defence the attack writes the undefended descriptor and the
// defence (drawing from `rng` after the attack) then acts on all of it. A
// detector-aware attack needs `adaptive` (the loop's step): elsewhere it fails by name.
std::vector<int> attackFeatureRow(const DescriptorData& desc, const AttackEntry& attack, int i, double fraction, Rng& rng,
                                  Eigen::Ref<FeatureRow> vector, const AdaptiveAttackContext* adaptive = nullptr);
// Attacks query i of `desc` with `attack` at `fraction` and matches the result.
// Feature space (images == nullptr): `vector` (pre-filled with the clean
// query) is attacked in place and only the changed dimensions are re-scored.
// Image space: a copy of the query image is attacked, described again by
// desc.image_descriptor into `vector`, and matched with one full pass.
// A defence of desc acts on the attacked image or vector, drawing from `rng`
// after the attack.
// With `distances` set, the distance to every reference is written there too.
Match attackAndMatch(const DescriptorData& desc, const ImageData* images, const AttackEntry& attack, int query_index,
                     double fraction, Rng& rng, Eigen::Ref<FeatureRow> vector, float* distances = nullptr);
// The two halves of the image-space path, for callers that attack an image
// once and describe it with several descriptors. An attack that queries the
// descriptor (Attack::queriesDescriptor()) needs `target`, the descriptor it
// attacks, and so one image per descriptor.
cv::Mat attackQueryImage(const ImageData& images, const AttackEntry& attack, int query_index, double fraction, Rng& rng,
                         const DescriptorData* target = nullptr);
// A detector-aware image attack on query i (the loop's attacked step, or a
// detector evaluation's example): a copy of its image attacked given
// `adaptive`, checked as attackQueryImage checks its result; an attack
// that queries the descriptor queries `target`'s, as attackQueryImage's.
cv::Mat attackQueryImageAdaptively(const ImageData& images, const AttackEntry& attack, int query_index, double fraction,
                                   Rng& rng, const AdaptiveAttackContext& adaptive, const DescriptorData& target);
// The same for several queries (fractions[j] and rngs[j] belong to
// queries[j]), handed to the attack up to Attack::imageBatchSize() at a time.
// The loop attacks ahead, in batches, with the attacks that take several
// images per call and do not query the descriptor (whose images are then
// the same for every descriptor).
bool attacksAhead(const Attack& attack);
std::vector<cv::Mat> attackQueryImages(const ImageData& images, const AttackEntry& attack,
                                       const std::vector<int>& queries, const std::vector<double>& fractions,
                                       std::vector<Rng>& rngs, const DescriptorData* target = nullptr);
// Describes `image` (through desc's defence, drawing from `rng`) into `vector` and matches it.
Match matchImage(const DescriptorData& desc, const cv::Mat& image, Eigen::Ref<FeatureRow> vector, Rng& rng,
                 float* distances = nullptr);
// The descriptor of `image` through desc's defence (image, then feature
// defence) when `through_defence`, else the bare descriptor's.
FeatureRow describeImage(const DescriptorData& desc, const cv::Mat& image, bool through_defence, Rng& rng);
// The same for several images, in describeImages calls of the descriptor's
// `batch` (image j's defence draws from rngs[j], as describeImage would):
// row j is describeImage of images[j] -- bit for bit for the weightless
// descriptors, up to the CNN engines' batch rounding (~1e-7; the conformance
// suite bounds it at 1e-5).
FeatureMatrix describeImages(const DescriptorData& desc, const std::vector<cv::Mat>& images, bool through_defence,
                             std::vector<Rng>& rngs);

}  // namespace advpr
