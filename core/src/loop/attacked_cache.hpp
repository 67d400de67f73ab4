// Internal to libadvpr_core: what one trial of the paradigm attacks, drawn
// and computed once and shared by every method (common random numbers): the
// attack draw of every query frame, the attacked images (image space) and
// the attacked vectors, matches and distance rows of one descriptor.
#pragma once
#include <advpr/error.hpp>

#include "loop/attack_match.hpp"
#include "loop/paradigm.hpp"
#include "loop/shared_images.hpp"

#include <algorithm>
#include <map>
#include <vector>

namespace advpr {


// Everything one trial needs about the attack at query i, drawn once and
// shared by all methods (common random numbers).
struct AttackDraw {
  double u;       // attacked if u < probability of the current state
  int attack;     // index into the attack list
  double fraction;
};

inline AttackDraw drawAttack(const ParadigmInputs& in, int trial, int query) {
  Rng rng = Rng::forEvent(in.truth_key, trial, kStreamAttackDraw, query);
  AttackDraw d;
  d.u = rng.uniform();
  d.attack = static_cast<int>(rng.below(in.attacks.size()));
  d.fraction = rng.uniform(in.fraction_min, in.fraction_max);
  return d;
}

// Image space: the attacked image of query i in a trial, computed on first
// use and shared by every descriptor (the draw does not depend on it) --
// except for attacks that query the descriptor, which make one per descriptor.
class AttackedImageCache {
 public:
  AttackedImageCache(const ParadigmInputs& in, int trial) : in_(in), trial_(trial) {}
  // The attacked image of query i against `target` (only attacks that query
  // the descriptor depend on it).
  const cv::Mat& image(int i, const AttackDraw& draw, const DescriptorData& target) {
    const AttackEntry& attack = in_.attacks[draw.attack];
    auto& images = images_[attack.attack->queriesDescriptor() ? &target : nullptr];
    if (images.empty()) images.resize(in_.query_position.size());  // nothing is allocated in feature space
    cv::Mat& image = images[i];
    if (!image.empty()) return image;
    SharedAttackedImages* shared = attack.attack->queriesDescriptor() ? nullptr : in_.shared_images;
    if (auto kept = shared ? shared->image(trial_, i) : std::nullopt) return image = *kept;
    Rng rng = Rng::forEvent(in_.truth_key, trial_, kStreamAttackContent, i);
    image = attackQueryImage(*in_.images, attack, i, draw.fraction, rng, &target);
    ++made_;
    if (shared) shared->keepImage(trial_, i, image);
    return image;
  }

  // Attacks that attack ahead (attacksAhead) get every one of `queries`
  // drawn for them at once, in batches, instead of one image on first use.
  void attackAhead(const std::vector<int>& queries, const std::vector<AttackDraw>& draws) {
    auto& images = images_[nullptr];
    if (images.empty()) images.resize(in_.query_position.size());
    for (std::size_t a = 0; a < in_.attacks.size(); ++a) {
      if (!attacksAhead(*in_.attacks[a].attack)) continue;
      std::vector<int> todo;
      std::vector<double> fractions;
      std::vector<Rng> rngs;
      for (const int i : queries)
        if (draws[i].attack == static_cast<int>(a) && images[i].empty()) {
          todo.push_back(i);
          fractions.push_back(draws[i].fraction);
          rngs.push_back(Rng::forEvent(in_.truth_key, trial_, kStreamAttackContent, i));
        }
      if (todo.empty()) continue;
      // Another descriptor's unit may have made this very batch (attacksAhead: the attack queries no descriptor).
      auto kept = in_.shared_images ? in_.shared_images->batch(trial_, static_cast<int>(a)) : std::nullopt;
      if (kept && kept->size() != todo.size()) fail("internal: a kept batch of {} images for {} queries", kept->size(), todo.size());
      if (!kept) {
        kept = attackQueryImages(*in_.images, in_.attacks[a], todo, fractions, rngs);
        made_ += static_cast<long long>(todo.size());
        if (in_.shared_images) in_.shared_images->keepBatch(trial_, static_cast<int>(a), *kept);
      }
      for (std::size_t j = 0; j < todo.size(); ++j) images[todo[j]] = (*kept)[j];
    }
  }
  // How many images the attacks made.
  long long madeImages() const { return made_; }
  bool batchesAttacks() const {
    return std::any_of(in_.attacks.begin(), in_.attacks.end(),
                       [](const AttackEntry& a) { return attacksAhead(*a.attack); });
  }

 private:
  const ParadigmInputs& in_;
  int trial_;
  std::map<const DescriptorData*, std::vector<cv::Mat>> images_;  // [null]: shared by every descriptor
  long long made_ = 0;
};

// Attacked vectors, matches and (when a detector reads them) distance rows,
// shared by every method of a trial (common random numbers make them
// identical). Every query a method could see attacked (its draw below the
// larger attack probability) is attacked and matched up front: in feature
// space in one batch (ReferenceIndex::perturbedBatch: the trial's queries per block
// of references), in image space described in batches of the descriptor's
// `batch` when it is above 1 (one network call each). Otherwise, and with
// ADVPR_PER_QUERY_MATCHING=1 (the reference path the tests and benchmark
// compare against), each on first use.
class AttackedMatchCache {
 public:
  AttackedMatchCache(const ParadigmInputs& in, const DescriptorData& desc, int trial, AttackedImageCache* images,
                     bool keep_distances, const std::vector<AttackDraw>& draws, bool batched)
      : in_(in), desc_(desc), trial_(trial), images_(images), keep_distances_(keep_distances),
        slot_(desc_.query.rows(), -1) {
    // Image space with a descriptor that describes one image per call and
    // attacks that attack one: on first use, so only the images some method
    // sees attacked are made and the network runs while the other trial
    // thread attacks (up front, 18% more images and 28% fewer per second:
    // docs/performance.md). Attacks that take batches attack up front.
    if (!batched || (images_ && imagesPerCall() <= 1 && !images_->batchesAttacks())) return;
    const double p = std::max(in.scenario.attack_probability_safe, in.scenario.attack_probability_unsafe);
    std::vector<int> queries;
    for (int i = 0; i < static_cast<int>(draws.size()); ++i)  // a detector-aware attack attacks in the loop (trial.cpp)
      if (draws[i].u < p && !in.attacks[draws[i].attack].attack->detectorAware()) queries.push_back(i);
    if (images_) {
      images_->attackAhead(queries, draws);
      if (imagesPerCall() <= 1) return;
      reserve(static_cast<int>(queries.size()));
      matchImagesInBatches(queries, draws);
      return;
    }
    reserve(static_cast<int>(queries.size()));
    std::vector<std::vector<int>> locations(queries.size());
    std::vector<ReferenceIndex::PerturbedQuery> batch(queries.size());
    for (std::size_t j = 0; j < queries.size(); ++j) {
      const int i = queries[j];
      const int s = take(i);
      auto row = vectors_.row(s);
      Rng rng = Rng::forEvent(in.truth_key, trial, kStreamAttackContent, i);
      locations[j] = attackFeatureRow(desc_, in.attacks[draws[i].attack], i, draws[i].fraction, rng, row);
      batch[j] = {i, row.data(), &locations[j], distanceRow(s)};
    }
    const auto matches = desc_.index->perturbedBatch(batch);
    for (std::size_t j = 0; j < queries.size(); ++j) matches_[slot_[queries[j]]] = matches[j];
  }

  const Match& match(int i, const AttackDraw& draw) {
    if (slot_[i] < 0) {
      if (vectors_.rows() == 0) reserve(static_cast<int>(desc_.query.rows()));
      const int s = take(i);
      auto row = vectors_.row(s);
      float* distances = distanceRow(s);
      if (images_) {
        Rng rng = Rng::forEvent(in_.truth_key, trial_, kStreamDefence, i);
        matches_[s] = matchImage(desc_, images_->image(i, draw, desc_), row, rng, distances);
        ++described_;
      } else {
        Rng rng = Rng::forEvent(in_.truth_key, trial_, kStreamAttackContent, i);
        matches_[s] = attackAndMatch(desc_, nullptr, in_.attacks[draw.attack], i, draw.fraction, rng, row,
                                     distances);
      }
    }
    return matches_[slot_[i]];
  }
  // Image space: how many attacked images this cache described.
  long long describedImages() const { return described_; }
  // The attacked vector and distance row of query i (valid after match(i, ...)).
  const float* vector(int i) const { return vectors_.row(slot_[i]).data(); }
  const float* distances(int i) { return distanceRow(slot_[i]); }

 private:
  int imagesPerCall() const { return desc_.image_descriptor ? desc_.image_descriptor->batchSize() : 1; }

  void matchImagesInBatches(const std::vector<int>& queries, const std::vector<AttackDraw>& draws) {
    std::vector<cv::Mat> attacked;
    std::vector<Rng> rngs;
    rngs.reserve(queries.size());
    for (const int i : queries) {
      attacked.push_back(images_->image(i, draws[i], desc_));
      rngs.push_back(Rng::forEvent(in_.truth_key, trial_, kStreamDefence, i));
    }
    const FeatureMatrix described = describeImages(desc_, attacked, true, rngs);
    described_ += static_cast<long long>(queries.size());
    for (std::size_t j = 0; j < queries.size(); ++j) {
      const int s = take(queries[j]);
      vectors_.row(s) = described.row(static_cast<Eigen::Index>(j));
      matches_[s] = desc_.index->match(vectors_.row(s).data(), distanceRow(s));
    }
  }

  // Room for `count` attacked queries (the batch; or every query, on first use).
  void reserve(int count) {
    vectors_.resize(count, desc_.query.cols());
    matches_.resize(count);
    if (keep_distances_) distances_.resize(count, desc_.reference.rows());
  }
  // The next free slot for query i, its vector set to the clean one (the attack changes it in place).
  int take(int i) {
    if (used_ >= vectors_.rows()) fail("internal: attacked query {} outside the {} planned", i, vectors_.rows());
    vectors_.row(used_) = desc_.query.row(i);
    return slot_[i] = used_++;
  }
  float* distanceRow(int s) { return distances_.size() ? distances_.row(s).data() : nullptr; }

  const ParadigmInputs& in_;
  const DescriptorData& desc_;
  int trial_;
  AttackedImageCache* images_;  // null in feature space
  bool keep_distances_;
  std::vector<int> slot_;       // query -> row of vectors_/matches_/distances_, -1 before
  int used_ = 0;
  std::vector<Match> matches_;
  FeatureMatrix vectors_;
  FeatureMatrix distances_;  // empty unless a detector reads distance rows
  long long described_ = 0;
};

// What is shared by every descriptor and method of one trial.

}  // namespace advpr
