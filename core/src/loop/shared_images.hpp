// Internal to libadvpr_core: image space, the attacked images one
// descriptor's work units made, kept for the run's other descriptors. An
// attack that does not query the descriptor makes the same image for every
// descriptor (its draw and content streams depend on the trial and query
// alone), but each descriptor is its own work unit: without this store three
// descriptors attacked every image three times.
//
// Bounded: once `budget` bytes are held nothing more is kept -- first come,
// so the later descriptors reuse the first trials' images and make the rest
// again (identically). A batch (one attack's queries of one trial, attacked
// together) is kept and reused whole: a batch's pixels may differ within the
// attack's tolerance from the same images attacked in another grouping.
#pragma once
#include <opencv2/core.hpp>

#include <cstddef>
#include <map>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

namespace advpr {

class SharedAttackedImages {
 public:
  explicit SharedAttackedImages(std::size_t budget_bytes) : budget_(budget_bytes) {}

  // Query `query`'s attacked image in trial `trial`, made one at a time.
  std::optional<cv::Mat> image(int trial, int query) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = images_.find({trial, query});
    if (it == images_.end()) return std::nullopt;
    ++reused_;
    return it->second;
  }
  void keepImage(int trial, int query, const cv::Mat& image) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!fits(bytesOf(image))) return;
    images_.emplace(std::make_pair(trial, query), image);
  }

  // The images attack `attack` made in one batch in trial `trial`, in the order it made them.
  std::optional<std::vector<cv::Mat>> batch(int trial, int attack) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = batches_.find({trial, attack});
    if (it == batches_.end()) return std::nullopt;
    reused_ += static_cast<long long>(it->second.size());
    return it->second;
  }
  void keepBatch(int trial, int attack, const std::vector<cv::Mat>& images) {
    std::size_t bytes = 0;
    for (const auto& image : images) bytes += bytesOf(image);
    std::lock_guard<std::mutex> lock(mutex_);
    if (!fits(bytes)) return;
    batches_.emplace(std::make_pair(trial, attack), images);
  }

  // How many images lookups returned instead of attacking again.
  long long reused() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return reused_;
  }

 private:
  static std::size_t bytesOf(const cv::Mat& image) { return image.total() * image.elemSize(); }
  bool fits(std::size_t bytes) {
    if (held_ + bytes > budget_) return false;
    held_ += bytes;
    return true;
  }

  const std::size_t budget_;
  mutable std::mutex mutex_;
  std::size_t held_ = 0;
  long long reused_ = 0;
  std::map<std::pair<int, int>, cv::Mat> images_;                 // (trial, query)
  std::map<std::pair<int, int>, std::vector<cv::Mat>> batches_;   // (trial, attack)
};

}  // namespace advpr
