// Large buffers backed by 2 MiB pages where the kernel allows it
// (transparent huge pages in "madvise" mode, Debian's default). Faulting in
// 4 KiB pages one by one is slow on virtual machines: copying a cached 51 MB
// dot-product file into a fresh matrix took 0.2 s on the 2-core VM, 0.03 s
// with huge pages.
#pragma once
#include <cstddef>

namespace advpr {

// Asks for huge pages over the whole 2 MiB-aligned part of [data, data +
// bytes) before it is first written; a no-op below 4 MiB, where the system
// refuses, and off Linux. Contents are unchanged.
void adviseHugePages(void* data, std::size_t bytes);

}  // namespace advpr
