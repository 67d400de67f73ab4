// Internal to libadvpr_core: progress lines for every long stage, each also a
// safe point where SIGINT/SIGTERM stop the run.
#pragma once
#include <advpr/interrupt.hpp>

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <iostream>
#include <ostream>
#include <string>

namespace advpr {

using Clock = std::chrono::steady_clock;

// On a terminal: one line redrawn in place; in a log file: every 10%.
class ProgressBar {
 public:
  // `overall`: appended to every line (the whole run's or sweep's share and ETA), may be empty.
  ProgressBar(std::ostream* log, std::string what, std::function<std::string()> overall = {})
      : log_(log), what_(std::move(what)), tty_(log == &std::cerr && ::isatty(2)), start_(Clock::now()),
        overall_(std::move(overall)) {}
  void operator()(std::size_t done, std::size_t total) {
    checkInterrupt();  // every long stage reports progress: a signal stops it here
    if (!log_) return;
    if (!tty_) {
      const std::size_t decile = total ? 10 * done / total : 10;
      if (decile == last_decile_ && done < total) return;
      last_decile_ = decile;
      *log_ << fmt::format("  {} {}/{}{}{}{}\n", what_, done, total, rate(done), eta(done, total),
                           overall_ ? overall_() : "") << std::flush;
      return;
    }
    const auto now = Clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(500)) return;
    last_ = now;
    // "\033[K" clears to the end of the line: a shorter line leaves nothing of the longer one behind.
    *log_ << fmt::format("\r\033[K  {} {}/{} ({:.0f}%){}{}{}", what_, done, total,
                         100.0 * done / std::max<std::size_t>(total, 1), rate(done), eta(done, total),
                         overall_ ? overall_() : "")
          << (done >= total ? "\n" : "") << std::flush;
  }

 private:
  std::ostream* log_;
  std::string what_;
  bool tty_;
  // ", ETA 1m 20s" from the mean time per item so far; "" at the start and the end.
  std::string eta(std::size_t done, std::size_t total) const {
    if (done == 0 || done >= total) return "";
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    return ", ETA " + duration(elapsed / done * (total - done));
  }

  // ", 840/s" (", 2.5/s" below 10 a second); "" before the first item is done.
  std::string rate(std::size_t done) const {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    if (done == 0 || elapsed <= 0) return "";
    const double per_second = done / elapsed;
    return per_second >= 10 ? fmt::format(", {:.0f}/s", per_second) : fmt::format(", {:.2g}/s", per_second);
  }

  std::size_t last_decile_ = 99;
  Clock::time_point start_, last_{};
  std::function<std::string()> overall_;

 public:
  // "1m 05s", "12s".
  static std::string duration(double seconds) {
    const auto left = static_cast<long long>(seconds + 0.5);
    return left >= 60 ? fmt::format("{}m {:02d}s", left / 60, left % 60) : fmt::format("{}s", left);
  }
};

// The whole of a run's (or a sweep's) pending work, in the planner's cost
// units: what the progress lines append as "; all 35%, ETA 1m 05s".
class WorkProgress {
 public:
  explicit WorkProgress(double total_cost) : total_(total_cost), start_(Clock::now()) {}
  void skip(double cost) { total_ = std::max(0.0, total_ - cost); }  // a unit that had its part already
  void finish(double cost) { done_ += cost; }
  // With the current unit of `cost` `fraction` done.
  std::string line(double cost, double fraction) const {
    if (total_ <= 0) return "";
    const double done = std::min(total_, done_ + cost * std::clamp(fraction, 0.0, 1.0));
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    std::string out = fmt::format("; all {:.0f}%", 100.0 * done / total_);
    if (done > 0 && done < total_ && elapsed > 1.0) out += ", ETA " + ProgressBar::duration(elapsed / done * (total_ - done));
    return out;
  }

 private:
  double total_, done_ = 0;
  Clock::time_point start_;
};

}  // namespace advpr
