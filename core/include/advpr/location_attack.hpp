// Kernel building block for attacks that pick locations (scattered "noise" or
// one contiguous "patch") and then fill them from some source. The four
// attacks of the paper (flat, random, query, reference) differ only in the
// source, so each plugin implements fillFeatures()/fillPixels() alone.
#pragma once
#include <advpr/enum_names.hpp>
#include <advpr/attack.hpp>

#include <string>
#include <vector>

namespace advpr {

enum class Placement { Noise, Patch };
Placement parsePlacement(const std::string& text);  // "noise" | "patch"
ParamSpec placementParam();

// round(fraction * dim) distinct locations (at least one), sorted. Noise:
// uniformly scattered. Patch: one contiguous block [start, start + k).
std::vector<int> selectFeatureLocations(int dim, double fraction, Placement placement, Rng& rng);
// Pixel indices (row * cols + col), sorted. Noise: round(fraction * rows *
// cols) scattered pixels. Patch: one axis-aligned rectangle with the image's
// aspect ratio and area as close to fraction * rows * cols as whole pixels allow.
std::vector<int> selectPixelLocations(int rows, int cols, double fraction, Placement placement,
                                      Rng& rng);

class LocationAttack : public Attack {
 public:
  explicit LocationAttack(const Params& params);
  AttackSpace space() const override { return AttackSpace::Both; }
  std::vector<int> attackFeatures(Eigen::Ref<FeatureRow> q, const FeatureAttackContext& ctx,
                                  Rng& rng) const final;
  std::vector<int> attackImage(cv::Mat& image, const ImageAttackContext& ctx,
                               Rng& rng) const final;

 protected:
  // Writes q[loc] for every loc in `locations`. Returns false when the source
  // has nothing to copy (e.g. no previous query yet); the attack then changes nothing.
  virtual bool fillFeatures(Eigen::Ref<FeatureRow> q, const std::vector<int>& locations,
                            const FeatureAttackContext& ctx, Rng& rng) const = 0;
  // Default: the attack works in feature space only (declare space() so) and
  // says so if image space reaches it anyway.
  virtual bool fillPixels(cv::Mat& image, const std::vector<int>& locations,
                          const ImageAttackContext& ctx, Rng& rng) const;

 private:
  Placement placement_;
};

}  // namespace advpr

ADVPR_ENUM_NAMES(Placement, {Placement::Noise, "noise"}, {Placement::Patch, "patch"});
