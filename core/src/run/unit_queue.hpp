// Internal to libadvpr_core: work units handed out to processes that run
// together (MPI ranks, RunOptions::barrier) instead of a fixed split: each
// process takes the next unit when it finishes one, costliest first, so a
// rank never idles while another has a long tail of units. The queue is a
// counter in a file on the (already shared) output folder, taken under a
// POSIX lock: no rank serves it, none spins, and it works across nodes.
#pragma once
#include "run/plan.hpp"

#include <filesystem>
#include <utility>
#include <vector>

namespace advpr {

// The plan's (run, unit) pairs by estimated cost, highest first; ties in plan order
// (a descriptor's equal trial blocks stay together, so a rank keeps its features loaded).
std::vector<std::pair<std::size_t, std::size_t>> queueOrder(const Plan& plan);

class UnitQueue {
 public:
  explicit UnitQueue(const std::filesystem::path& base_output);
  // Starts the queue at 0: by one process, before the others take (the planning barrier).
  void reset() const;
  // The next position in queueOrder, the same number to no two processes.
  std::size_t take() const;
  // Removes the queue's files (after the merge).
  void remove() const;

 private:
  std::filesystem::path counter_, lock_;
};

}  // namespace advpr
