// Internal to libadvpr_core: the kernel's side of a black-box attacker's
// oracle (advpr/threat_model.hpp DetectorProbe): it counts each probe of the
// deployed robot against the attack entry's query_budget for one attacked
// step and refuses the probe past it, naming the attack, so no plugin
// exceeds its budget; a candidate that is not a finite vector of the
// descriptor's length (or an image not of the camera's size and type) is
// refused by name too.
#pragma once
#include <advpr/error.hpp>
#include <advpr/threat_model.hpp>

#include "describe/descriptor_data.hpp"

#include <cmath>
#include <functional>
#include <limits>
#include <utility>

namespace advpr {

class BudgetedProbe final : public DetectorProbe {
 public:
  using Robot = std::function<ProbeOutcome(const FeatureRow&)>;
  using ImageRobot = std::function<ProbeOutcome(const cv::Mat&)>;
  // `image_robot` (with the camera image's `image_like`): the robot's front
  // end for image probes, in an image-space run; empty in a feature-space one.
  BudgetedProbe(const AttackEntry& entry, int step, Eigen::Index dim, Robot robot, ImageRobot image_robot = {},
                const cv::Mat* image_like = nullptr)
      : entry_(entry), step_(step), dim_(dim), robot_(std::move(robot)), image_robot_(std::move(image_robot)),
        image_like_(image_like) {}
  ProbeOutcome probe(const FeatureRow& query) override {
    spend();
    if (query.size() != dim_)
      fail("attack '{}' (plugin {}) probed the robot with a vector of {} values; the descriptor has {}", entry_.label,
           entry_.plugin, query.size(), dim_);
    for (Eigen::Index k = 0; k < query.size(); ++k)
      if (!std::isfinite(query[k]))
        fail("attack '{}' (plugin {}) probed the robot with {} at dimension {}; a probe must be finite", entry_.label,
             entry_.plugin, query[k], k);
    return robot_(query);
  }
  ProbeOutcome probeImage(const cv::Mat& image) override {
    spend();
    if (!image_robot_ || !image_like_)
      fail("attack '{}' (plugin {}) probed the robot with an image in a feature-space run; image probes need "
           "attacks.space: image", entry_.label, entry_.plugin);
    if (image.size() != image_like_->size() || image.type() != image_like_->type())
      fail("attack '{}' (plugin {}) probed the robot with a {}x{} image of type {}; the camera gives {}x{} of type {}",
           entry_.label, entry_.plugin, image.cols, image.rows, image.type(), image_like_->cols, image_like_->rows,
           image_like_->type());
    return image_robot_(image);
  }
  int remaining() const override { return uncounted_ ? std::numeric_limits<int>::max() : entry_.query_budget - used_; }
  int used() const { return used_; }
  // A white box's replica (AdaptiveAttackContext::replica): the same checks
  // and the same robot, offline -- no budget, and nothing it does is a probe.
  BudgetedProbe& uncounted() {
    uncounted_ = true;
    return *this;
  }

 private:
  void spend() {
    if (uncounted_) return;
    if (used_ >= entry_.query_budget)
      fail("attack '{}' (plugin {}) probed the robot a {}th time at step {}; its query_budget is {} per attacked step "
           "-- the attack must stop at remaining() == 0, or the manifest raise query_budget",
           entry_.label, entry_.plugin, used_ + 1, step_, entry_.query_budget);
    ++used_;
  }

  const AttackEntry& entry_;
  int step_;
  Eigen::Index dim_;
  Robot robot_;
  ImageRobot image_robot_;
  const cv::Mat* image_like_;
  int used_ = 0;
  bool uncounted_ = false;
};

}  // namespace advpr
