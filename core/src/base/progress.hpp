// Internal to libadvpr_core: progress lines for every long stage, each also a
// safe point where SIGINT/SIGTERM stop the run.
#pragma once
#include <advpr/interrupt.hpp>

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <ostream>
#include <string>

namespace advpr {

using Clock = std::chrono::steady_clock;

// On a terminal: one line redrawn in place; in a log file: every 10%.
class ProgressBar {
 public:
  ProgressBar(std::ostream* log, std::string what)
      : log_(log), what_(std::move(what)), tty_(log == &std::cerr && ::isatty(2)), start_(Clock::now()) {}
  void operator()(std::size_t done, std::size_t total) {
    checkInterrupt();  // every long stage reports progress: a signal stops it here
    if (!log_) return;
    if (!tty_) {
      const std::size_t decile = total ? 10 * done / total : 10;
      if (decile == last_decile_ && done < total) return;
      last_decile_ = decile;
      *log_ << fmt::format("  {} {}/{}{}{}\n", what_, done, total, rate(done), eta(done, total)) << std::flush;
      return;
    }
    const auto now = Clock::now();
    if (done < total && now - last_ < std::chrono::milliseconds(500)) return;
    last_ = now;
    // "\033[K" clears to the end of the line: a shorter line leaves nothing of the longer one behind.
    *log_ << fmt::format("\r\033[K  {} {}/{} ({:.0f}%){}{}", what_, done, total,
                         100.0 * done / std::max<std::size_t>(total, 1), rate(done), eta(done, total))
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
    const auto left = static_cast<long long>(elapsed / done * (total - done) + 0.5);
    return left >= 60 ? fmt::format(", ETA {}m {:02d}s", left / 60, left % 60) : fmt::format(", ETA {}s", left);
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
};

}  // namespace advpr
