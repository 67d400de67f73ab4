// Which process is advpr's. advpr forks for work of its own -- the
// conformance suite's isolated checks, the first read of a plugin library --
// and marks each such child as its own; a process a plugin forks
// (multiprocessing, os.fork) is not, and the Python plugin loader ends it when
// it comes back into advpr's code, so it never goes on with the run.
#pragma once

namespace advpr {

// Is the calling process advpr's own (not a child a plugin forked)?
bool inAdvprProcess();
// Called by advpr in a child it forked for its own work.
void adoptForkedChild();

}  // namespace advpr
