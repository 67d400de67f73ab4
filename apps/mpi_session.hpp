// MPI for `mpirun -n N advpr run M` (optional: ADVPR_WITH_MPI, found when
// Debian's libopenmpi-dev is installed). The kernel knows nothing of MPI: a
// rank is shard `rank` of `size` with a barrier (RunOptions), so the same
// planner, executor and single writer serve one process, shards and ranks.
#pragma once
#include <advpr/error.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <thread>
#include <functional>
#include <string>

#ifdef ADVPR_WITH_MPI
#include <mpi.h>
#endif

namespace advpr_cli {

// Ranks a launcher started, from its environment (Open MPI, PMIx, MPICH/Slurm PMI); 0 if none.
inline int launcherRanks() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"})
    if (const char* v = std::getenv(var)) return std::atoi(v);
  return 0;
}

class MpiSession {
 public:
  MpiSession(int& argc, char**& argv) {
#ifdef ADVPR_WITH_MPI
    if (launcherRanks() > 0) {
      MPI_Init(&argc, &argv);
      active_ = true;
      MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
      MPI_Comm_size(MPI_COMM_WORLD, &size_);
    }
#else
    (void)argc;
    (void)argv;
#endif
  }
  ~MpiSession() {
#ifdef ADVPR_WITH_MPI
    if (active_) MPI_Finalize();
#endif
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  bool active() const { return active_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  std::function<void()> barrier() const {
#ifdef ADVPR_WITH_MPI
    // MPI_Barrier busy-polls in Open MPI: a rank that finished first would
    // take a core from the ranks (or threads) still working. A non-blocking
    // barrier tested with growing sleeps (1 to 50 ms) waits without spinning.
    if (active_)
      return [] {
        MPI_Request request;
        MPI_Ibarrier(MPI_COMM_WORLD, &request);
        int done = 0;
        for (int wait_ms = 1;; wait_ms = std::min(2 * wait_ms, 50)) {
          MPI_Test(&request, &done, MPI_STATUS_IGNORE);
          if (done) return;
          std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms));
        }
      };
#endif
    return {};
  }
  // A rank that fails ends every rank: the others would wait at the barrier forever.
  void abortAll(int code) const {
#ifdef ADVPR_WITH_MPI
    if (active_ && size_ > 1) MPI_Abort(MPI_COMM_WORLD, code);
#else
    (void)code;
#endif
  }
  // Started by mpirun with several ranks, but built without MPI: every rank
  // would run everything into the same folders.
  static void refuseUnsupportedLaunch() {
#ifndef ADVPR_WITH_MPI
    if (launcherRanks() > 1)
      advpr::fail("this advpr was built without MPI (no libopenmpi-dev at configure time), so {} ranks would each run "
                  "everything; install libopenmpi-dev and rebuild, or run the shards yourself with --shard K/N",
                  launcherRanks());
#endif
  }

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

}  // namespace advpr_cli
