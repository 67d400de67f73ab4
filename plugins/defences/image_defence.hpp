// Shared by the image defences: the space, and whether the reference
// traverse goes through the same transformation (the `on_reference`
// parameter, with a default per defence).
#pragma once
#include <advpr/defence.hpp>
#include <advpr/error.hpp>

#include <opencv2/core.hpp>

namespace advpr {

class ImageDefence : public Defence {
 public:
  explicit ImageDefence(const Params& p) : on_reference_(p.getBool("on_reference")) {}
  DefenceSpace space() const override { return DefenceSpace::Image; }
  bool appliesToReference() const override { return on_reference_; }

 private:
  bool on_reference_;
};

inline ParamSpec onReferenceParam(bool default_value) {
  return boolParam("on_reference", default_value,
                   "also describe the reference traverse through this defence (keeps both in one domain)");
}

// Images a defence may transform: 8-bit, grey or BGR.
inline void checkDefendable(const cv::Mat& image, const char* defence) {
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    fail("defence '{}' needs 8-bit grey or BGR images, got {} channels of depth {}", defence, image.channels(),
         image.depth());
}

}  // namespace advpr
