// Descriptor plugins turn a traverse (images or stored features) into one
// feature vector per frame.
//
// May: read the traverse's files, learn from the reference traverse in fit()
// (e.g. a vocabulary). May not: see the query traverse in fit(), keep state
// that makes describe() depend on call order, or see attacks or ground truth.
#pragma once
#include <advpr/features.hpp>
#include <advpr/image_io.hpp>
#include <advpr/plugin.hpp>

#include <atomic>
#include <filesystem>
#include <functional>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace advpr {

struct Traverse {
  std::string role;                          // "reference" or "query"
  std::vector<std::string> names;            // frame names, in traverse order
  std::vector<std::filesystem::path> images;  // one per frame, empty for feature files
  std::filesystem::path features;            // .npy/.csv with one row per frame, or empty
  std::size_t size() const { return names.size(); }
};

using ProgressFn = std::function<void(std::size_t done, std::size_t total)>;

class Descriptor : public PluginBase {
 public:
  static constexpr PluginKind kPluginKind = PluginKind::Descriptor;  // registrar.add<T>() reads it

 public:
  // Length of the vectors describe() returns (valid after fit()).
  virtual int dim() const = 0;
  // Learns from the reference traverse; default: nothing to learn.
  virtual void fit(const Traverse& reference) { (void)reference; }
  // True when fit() learns something, so cached query features also depend on
  // the reference traverse.
  virtual bool fitsOnReference() const { return false; }
  // One row per frame of `traverse`.
  virtual FeatureMatrix describe(const Traverse& traverse, const ProgressFn& progress) const = 0;
};

// Base for descriptors computed image by image (everything but stored
// features): loads images with clear errors and batches them.
class ImageDescriptor : public Descriptor {
 public:
  FeatureMatrix describe(const Traverse& traverse, const ProgressFn& progress) const override;
  // Features of decoded images (BGR, 8-bit). Also used for image-space attacks.
  virtual FeatureMatrix describeImages(const std::vector<cv::Mat>& images) const = 0;
  // Images per describeImages call when a caller has many (the plugin's `batch`).
  int batchSize() const { return batch_size_; }

 protected:
  int batch_size_ = 64;
};

// Base for descriptors computed by a network (ONNX, TorchScript) whose
// output length is known only once an image has been through it: dim()
// describes one blank image of the input size the first time it is asked
// (valid after fit(), as the contract says), and the network runs one call
// at a time (neither cv::dnn::Net nor a TorchScript module is re-entrant).
class NetworkDescriptor : public ImageDescriptor {
 public:
  int dim() const final;

 protected:
  // The input size from the `width` and `height` parameters every network descriptor declares.
  explicit NetworkDescriptor(const Params& p)
      : input_size_(static_cast<int>(p.getInt("width")), static_cast<int>(p.getInt("height"))) {}
  // Held while the network runs; preprocessing and pooling may run outside.
  std::mutex& networkMutex() const { return network_mutex_; }
  // What describeImages() returns, its length remembered for dim().
  FeatureMatrix remember(FeatureMatrix out) const {
    dim_ = static_cast<int>(out.cols());
    return out;
  }
  // The length remembered so far; -1 before the first image.
  int knownDim() const { return dim_; }
  // Why the length cannot be known yet (e.g. before fit() learns what sets
  // it); empty when it can.
  virtual std::string dimUnknownBecause() const { return {}; }

 private:
  cv::Size input_size_;
  mutable std::mutex network_mutex_;
  mutable std::atomic<int> dim_{-1};
};

// Grey copy of a BGR or grey image, area-resized to `size` (8-bit).
cv::Mat greyResized(const cv::Mat& image, cv::Size size);

}  // namespace advpr
