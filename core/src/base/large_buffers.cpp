#include <advpr/large_buffers.hpp>

#include <cstdint>
#include <mutex>

#ifdef __linux__
#include <sys/mman.h>
#endif
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace advpr {

void prefault(void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kPage = 4096, kHuge = std::uintptr_t{2} << 20;
#ifndef MADV_POPULATE_WRITE
  constexpr int MADV_POPULATE_WRITE = 23;  // Linux 5.14; older kernels refuse it and the pages fault as before
#endif
  if (bytes < 16 * kPage) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(data), end = begin + bytes;
  // Advice only: where THP is off or refused, the memory stays in small pages.
  const std::uintptr_t huge_first = (begin + kHuge - 1) & ~(kHuge - 1), huge_last = end & ~(kHuge - 1);
  if (huge_last > huge_first)
    ::madvise(reinterpret_cast<void*>(huge_first), huge_last - huge_first, MADV_HUGEPAGE);
  // Whole pages only: the first and last may be shared with other allocations,
  // which populating leaves as they are anyway.
  const std::uintptr_t first = begin & ~(kPage - 1), last = (end + kPage - 1) & ~(kPage - 1);
  ::madvise(reinterpret_cast<void*>(first), last - first, MADV_POPULATE_WRITE);
#else
  (void)data;
  (void)bytes;
#endif
}

void keepFreedMemory() {
#if defined(__GLIBC__)
  static std::once_flag once;
  std::call_once(once, [] {
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
  });
#endif
}

}  // namespace advpr
