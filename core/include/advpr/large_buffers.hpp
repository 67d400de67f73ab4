// Large buffers mapped in before they are written. A 4 KiB page fault costs
// ~15 us on the 2-core VM (a paravirtualised MMU): filling a fresh 7 MB
// matrix took 25 ms of faults, copying the cached 51 MB dot products 0.2 s.
// Asking for transparent huge pages (Debian's default THP mode is
// "madvise") and populating the rest in one call takes 3-7 ms and 12 ms.
#pragma once
#include <cstddef>

namespace advpr {

// Maps [data, data + bytes) in: huge pages over its 2 MiB-aligned part,
// everything else populated by one system call. For a buffer just
// allocated; contents are unchanged. A no-op for small buffers and off Linux.
void prefault(void* data, std::size_t bytes);

// An Eigen matrix (or anything with resize/data/size) sized and prefaulted,
// ready to be assigned without a fault per page.
template <typename Matrix>
void resizePrefaulted(Matrix& m, long rows, long cols) {
  m.resize(rows, cols);
  prefault(m.data(), sizeof(*m.data()) * static_cast<std::size_t>(m.size()));
}

// glibc keeps freed memory for reuse (mmap threshold 32 MB, trim threshold
// 1 GB) instead of returning it and faulting it in again on the next
// allocation: LibTorch's tensors, the paradigm's per-trial buffers.
// Process-wide; the first call sets it.
void keepFreedMemory();

}  // namespace advpr
