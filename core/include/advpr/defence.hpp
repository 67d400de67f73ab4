// Defence plugins transform every query before VPR uses it (paper II: the
// pre-processing defences it did not try). Image defences act on the camera
// image before the descriptor (JPEG, blur, median, bit depth, random
// resize-and-pad, noise); feature defences on the descriptor before matching
// (clipping to the reference's range, projection onto its PCA subspace).
//
// Where it sits: image -> [image attack] -> image defence -> descriptor ->
// [feature attack] -> feature defence -> matching. An image defence therefore
// cannot undo a feature-space attack (the adversary writes the descriptor it
// outputs); the kernel still runs it so the cost on clean recall is measured.
//
// May: learn from the clean reference descriptors in fit() (feature
// defences); draw from the rng it is handed (random defences get one keyed by
// seed, trial and frame, so runs are reproducible). May not: see the query
// traverse in fit(), ground truth or the attack; change the image's size or
// type, or the vector's length; keep state between calls (transforms are
// const and run in parallel).
#pragma once
#include <advpr/enum_names.hpp>
#include <advpr/features.hpp>
#include <advpr/plugin.hpp>
#include <advpr/rng.hpp>

#include <opencv2/core/mat.hpp>

#include <string>

namespace advpr {

enum class DefenceSpace { Image, Feature };
const char* toString(DefenceSpace space);  // "image", "feature"

class Defence : public PluginBase {
 public:
  static constexpr PluginKind kPluginKind = PluginKind::Defence;  // registrar.add<T>() reads it

 public:
  virtual DefenceSpace space() const = 0;
  // Is the reference traverse described through the same transformation?
  // (A blur of both keeps them comparable; a random resize-and-pad is a
  // test-time randomisation of the queries only.)
  virtual bool appliesToReference() const = 0;
  // Does the transformation draw from the rng? (Adaptive attacks then take an
  // expectation over transformations.)
  virtual bool isRandom() const { return false; }
  // Feature defences: learn from the clean reference descriptors.
  virtual void fit(const FeatureMatrix& reference) { (void)reference; }
  // Image defences: the transformed image (8-bit, same size and type).
  virtual cv::Mat transformImage(const cv::Mat& image, Rng& rng) const;
  // Feature defences: transforms `row` in place.
  virtual void transformFeatures(Eigen::Ref<FeatureRow> row, Rng& rng) const;
};

// defence.transformImage(image, rng), refused with an advpr::Error that
// names `what` (the image, or the descriptor it is for) when the defence
// changed the image's size or type. Every kernel path to an image defence
// goes through here.
cv::Mat defendImage(const Defence& defence, const cv::Mat& image, Rng& rng, const std::string& what);

}  // namespace advpr

ADVPR_ENUM_NAMES(DefenceSpace, {DefenceSpace::Image, "image"}, {DefenceSpace::Feature, "feature"});
