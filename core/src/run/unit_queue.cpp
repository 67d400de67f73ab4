#include "run/unit_queue.hpp"

#include "base/file_lock.hpp"

#include <advpr/atomic_file.hpp>
#include <advpr/error.hpp>

#include <algorithm>

namespace advpr {

namespace fs = std::filesystem;

std::vector<std::pair<std::size_t, std::size_t>> queueOrder(const Plan& plan) {
  std::vector<std::pair<std::size_t, std::size_t>> order;
  for (std::size_t r = 0; r < plan.runs.size(); ++r)
    for (std::size_t u = 0; u < plan.runs[r].units.size(); ++u) order.emplace_back(r, u);
  auto cost = [&](const std::pair<std::size_t, std::size_t>& ru) { return plan.runs[ru.first].units[ru.second].cost; };
  std::stable_sort(order.begin(), order.end(), [&](const auto& a, const auto& b) { return cost(a) > cost(b); });
  return order;
}

UnitQueue::UnitQueue(const fs::path& base_output)
    : counter_(base_output / ".queue"), lock_(base_output / ".queue.lock") {}

void UnitQueue::reset() const {
  const FileLock lock(lock_, "the work queue", nullptr);
  writeFileAtomic(counter_, "0");
}

std::size_t UnitQueue::take() const {
  const FileLock lock(lock_, "the work queue", nullptr);
  const std::string text = readFile(counter_);
  std::size_t next = 0;
  try {
    next = static_cast<std::size_t>(std::stoull(text));
  } catch (const std::exception&) {
    fail("{} holds '{}', not a unit number: another advpr is using this output folder", counter_.string(), text);
  }
  writeFileAtomic(counter_, std::to_string(next + 1));
  return next;
}

void UnitQueue::remove() const {
  std::error_code ec;
  fs::remove(counter_, ec);
  fs::remove(lock_, ec);
}

}  // namespace advpr
