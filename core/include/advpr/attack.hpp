// Attack plugins perturb the query's representation: its feature vector,
// its image, or both (space()).
//
// May: replace values at the locations it selects in the query copy it is
// handed; read (never write) the reference features/images and the previous
// queries. May not: write the reference database (it is handed const), touch
// any location it does not report, or look at ground truth unless it
// declares usesGroundTruth() (a white-box upper bound, as in the paper's FGSM study).
#pragma once
#include <advpr/attack_space.hpp>
#include <advpr/features.hpp>
#include <advpr/plugin.hpp>
#include <advpr/rng.hpp>
#include <advpr/threat_model.hpp>

#include <opencv2/core.hpp>
#include <functional>
#include <vector>

namespace advpr {


struct FeatureAttackContext {
  const FeatureMatrix& reference;  // read-only reference database (N x D)
  const FeatureMatrix& query;      // clean query traverse; rows < query_index are "previous"
  int query_index = 0;
  double fraction = 0.1;           // share of the D locations to attack, (0, 1]
  float value_min = 0.f;           // range of plausible feature values (from the reference)
  float value_max = 1.f;
};

struct ImageAttackContext {
  const std::vector<cv::Mat>& reference;  // read-only reference images
  const std::vector<cv::Mat>& query;      // clean query images; < query_index are "previous"
  int query_index = 0;
  double fraction = 0.1;                  // share of the pixels to attack
  int true_reference = -1;                // ground-truth match; set only for usesGroundTruth() attacks
  // Score-based black-box attacks (queriesDescriptor()): one query of the
  // descriptor under attack -- the robot's whole front end, its defence
  // included, when `through_defence` (an adaptive adversary), else the bare
  // descriptor. Returns the descriptor of `image`; `rng` drives random
  // defences (several calls with different rngs: expectation over
  // transformations). Empty for other attacks.
  std::function<FeatureRow(const cv::Mat& image, bool through_defence, Rng& rng)> describe;
};

class Attack : public PluginBase {
 public:
  static constexpr PluginKind kPluginKind = PluginKind::Attack;  // registrar.add<T>() reads it

 public:
  virtual AttackSpace space() const = 0;
  // An attack that needs the query's true reference (e.g. FGSM's maximum-
  // effect mode) says so; only then does the kernel fill true_reference.
  virtual bool usesGroundTruth() const { return false; }
  // A score-based black-box attack queries the descriptor (ImageAttackContext::
  // describe); the kernel then attacks each image once per descriptor.
  virtual bool queriesDescriptor() const { return false; }
  // A detector-aware attack (advpr/threat_model.hpp) attacks in the robot's
  // loop, one attacked step at a time, through attackAdaptive(); its
  // manifest entry must declare threat_model black_box or white_box. It
  // attacks nowhere else (no ablation, no offline evaluation, and learned
  // detectors never train on it: a defender does not know the attack that
  // adapts to it).
  virtual bool detectorAware() const { return false; }
  // Overwrites selected locations of `q` (a copy of the clean query) given
  // what its threat model lets it know; returns them, sorted and unique.
  virtual std::vector<int> attackAdaptive(Eigen::Ref<FeatureRow> q, const FeatureAttackContext& ctx,
                                          const AdaptiveAttackContext& adaptive, Rng& rng) const;
  // The same in image space (space() Image): overwrites selected pixels of
  // `image` (a copy of the clean query image) and returns them, sorted and
  // unique; the robot then describes the image through its own front end.
  // Its probes send images (DetectorProbe::probeImage).
  virtual std::vector<int> attackAdaptiveImage(cv::Mat& image, const ImageAttackContext& ctx,
                                               const AdaptiveAttackContext& adaptive, Rng& rng) const;
  // Overwrites selected locations of `q` (a copy of the clean query); returns
  // the selected locations, sorted and unique (the kernel re-scores only them).
  virtual std::vector<int> attackFeatures(Eigen::Ref<FeatureRow> q, const FeatureAttackContext& ctx,
                                          Rng& rng) const;
  // Overwrites selected pixels of `image` (8-bit, same size as the query's);
  // returns the selected pixel indices (row * cols + col), sorted and unique.
  virtual std::vector<int> attackImage(cv::Mat& image, const ImageAttackContext& ctx,
                                       Rng& rng) const;
  // An image attack that is faster on several images at once (a network's
  // batch) says how many it takes per call; the kernel then hands it up to
  // that many queries through attackImages(). 1: one image at a time.
  virtual int imageBatchSize() const { return 1; }
  // images[j] attacked as attackImage(images[j], contexts[j], rngs[j]) would
  // (each draws from its own stream), returning each one's locations. The
  // default calls attackImage on each in turn.
  virtual std::vector<std::vector<int>> attackImages(std::vector<cv::Mat>& images,
                                                     const std::vector<ImageAttackContext>& contexts,
                                                     std::vector<Rng>& rngs) const;
};

}  // namespace advpr
