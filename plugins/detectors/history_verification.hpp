// Claxton et al.'s history-based verification ("Improving visual place
// recognition based robot navigation by verifying localization estimates",
// RA-L 2024, second experiment): the robot accepts an estimate only once
// its integrity monitor has accepted `needed` in a row, this one included;
// any rejection starts the run again. needed = 1 judges each on its own.
#pragma once
#include <advpr/params.hpp>

namespace advpr {

class AcceptanceRun {
 public:
  explicit AcceptanceRun(int needed) : needed_(needed) {}
  // The flag the robot acts on, given the monitor's own flag this step.
  bool flag(bool monitor_flags) {
    run_ = monitor_flags ? 0 : run_ + 1;
    return run_ < needed_;
  }
  void reset() { run_ = 0; }

 private:
  int needed_;
  int run_ = 0;  // the monitor's accepted verdicts in a row
};

inline ParamSpec acceptAfterParam() {
  return intParam("accept_after", 1, 1, 1000000,
                  "history-based verification: accept only after this many accepted verdicts in a row (1: each on its own)");
}

}  // namespace advpr
