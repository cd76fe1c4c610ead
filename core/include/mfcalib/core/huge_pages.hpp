#pragma once
// Transparent huge pages for large arrays about to be filled. On the virtual machines this project
// runs on, the first touch of a fresh 4 KB page costs about 25 us: a 7.2 M point cloud's arrays of
// ~100 MB each cost ~0.6 s of page faults apiece in 4 KB pages, a few ms in 2 MB ones. Only advice:
// where THP is off, or on other systems, nothing changes; the values are the same either way.
#include <cstddef>
#include <cstdint>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace mfcalib {

/// Asks for huge pages on the capacity of `v` (only 8 MB and more: smaller arrays gain nothing).
/// Call it after reserve() and before the elements are written.
template <class T, class A>
void adviseHugePages(std::vector<T, A>& v) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const std::size_t bytes = v.capacity() * sizeof(T);
  if (bytes < 4 * kHuge) return;
  const auto begin = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1), last = (begin + bytes) & ~(kHuge - 1);
  if (last > first) ::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);  // failure is harmless
#else
  (void)v;
#endif
}

/// An empty `v` with room for n elements on huge pages: fill it with resize/assign/push_back.
template <class T, class A>
void reserveHugePages(std::vector<T, A>& v, std::size_t n) {
  v.clear();
  v.shrink_to_fit();
  v.reserve(n);
  adviseHugePages(v);
}

}  // namespace mfcalib
