#pragma once
// A std::vector whose resize() leaves new elements of trivial types unwritten. A large array that a
// parallel loop fills whole anyway then has its pages touched for the first time by the loop's
// threads rather than by one thread zeroing them first: on the virtual machines this project runs
// on, the first touch of fresh memory is the dominant cost (huge_pages.hpp).
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

namespace mfcalib {

/// std::allocator, except that value-initialisation (resize(n) without a value) default-initialises.
template <class T>
struct DefaultInitAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() = default;
  template <class U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}

  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

/// resize(n) leaves the new elements indeterminate: every one must be written before it is read.
template <class T>
using UninitVector = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace mfcalib
