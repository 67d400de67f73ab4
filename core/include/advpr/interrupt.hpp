// SIGINT / SIGTERM as a request to stop at the next safe point. The handler
// only records the signal; long stages poll checkInterrupt() (between trials,
// images, ablation jobs, examples) and unwind with Interrupted, so no result
// file is left half-written: a run writes its results only after computing
// them, and record.json last. A second signal ends the process at once; so
// does the first once it has waited ADVPR_STOP_GRACE_S seconds (default 10)
// for a safe point -- a plugin that loops, sleeps or blocks, or a read that
// blocks, cannot keep advpr alive -- and a plugin that replaces advpr's
// handlers has them put back within 0.1 s.
#pragma once
#include <advpr/error.hpp>

namespace advpr {

class Interrupted : public Error {
 public:
  explicit Interrupted(int signal);
  ~Interrupted() override;
  int signal() const { return signal_; }

 private:
  int signal_;
};

void installInterruptHandlers();
// The handlers are someone else's again (the Python door restores Python's after a call): no re-installing, no grace exit.
void releaseInterruptHandlers();
// The signal received (0 if none).
int interruptSignal();
// Records a signal seen by a child process (the report renderer).
void noteInterrupt(int signal);
// Throws Interrupted once a signal has been received.
void checkInterrupt();
// Forgets a signal handled by the caller: a process that goes on after an
// interrupted run (Python, having raised KeyboardInterrupt) can run again.
void clearInterrupt();

}  // namespace advpr
