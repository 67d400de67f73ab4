// Internal to libadvpr_core: the kernel's side of a black-box attacker's
// oracle (advpr/threat_model.hpp DetectorProbe): it counts each probe of the
// deployed robot against the attack entry's query_budget for one attacked
// step and refuses the probe past it, naming the attack, so no plugin
// exceeds its budget; a candidate that is not a finite vector of the
// descriptor's length is refused by name too.
#pragma once
#include <advpr/error.hpp>
#include <advpr/threat_model.hpp>

#include "describe/descriptor_data.hpp"

#include <cmath>
#include <functional>
#include <utility>

namespace advpr {

class BudgetedProbe final : public DetectorProbe {
 public:
  using Robot = std::function<ProbeOutcome(const FeatureRow&)>;
  BudgetedProbe(const AttackEntry& entry, int step, Eigen::Index dim, Robot robot)
      : entry_(entry), step_(step), dim_(dim), robot_(std::move(robot)) {}
  ProbeOutcome probe(const FeatureRow& query) override {
    if (used_ >= entry_.query_budget)
      fail("attack '{}' (plugin {}) probed the robot a {}th time at step {}; its query_budget is {} per attacked step "
           "-- the attack must stop at remaining() == 0, or the manifest raise query_budget",
           entry_.label, entry_.plugin, used_ + 1, step_, entry_.query_budget);
    if (query.size() != dim_)
      fail("attack '{}' (plugin {}) probed the robot with a vector of {} values; the descriptor has {}", entry_.label,
           entry_.plugin, query.size(), dim_);
    for (Eigen::Index k = 0; k < query.size(); ++k)
      if (!std::isfinite(query[k]))
        fail("attack '{}' (plugin {}) probed the robot with {} at dimension {}; a probe must be finite", entry_.label,
             entry_.plugin, query[k], k);
    ++used_;
    return robot_(query);
  }
  int remaining() const override { return entry_.query_budget - used_; }
  int used() const { return used_; }

 private:
  const AttackEntry& entry_;
  int step_;
  Eigen::Index dim_;
  Robot robot_;
  int used_ = 0;
};

}  // namespace advpr
