// Allocators for the arrays the hot loops stream: cache-line aligned, and staggered across the
// cache-line offsets of a page (see Staggered).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstring>
#include <new>
#include <vector>

namespace floes {

/// An allocator of 64-byte aligned storage (a cache line on x86-64 and most ARM cores). With
/// Stagger, each allocation also starts at its own cache-line offset within a 4 KB page, cycling
/// through the page's 64 lines: arrays that one loop reads at the same index then fall into
/// different sets of the L1 cache (4 KB-periodic on x86-64). The system allocator places
/// equal-size large arrays 16 bytes apart in the page, so that a bond's constants all shared one
/// set and evicted each other. Only addresses change, never a value.
template <class T, bool Stagger>
struct LineAligned {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = LineAligned<U, Stagger>;
  };
  static constexpr std::align_val_t kAlign{64};
  LineAligned() = default;
  template <class U>
  LineAligned(const LineAligned<U, Stagger>&) {}
  T* allocate(size_t n) {
    if constexpr (!Stagger) {
      return static_cast<T*>(::operator new(n * sizeof(T), kAlign));
    } else {
      static std::atomic<unsigned> next{0};
      const size_t shift = 64 * (1 + next.fetch_add(1, std::memory_order_relaxed) % 64);
      char* base = static_cast<char*>(::operator new(n * sizeof(T) + shift, kAlign));
      char* p = base + shift;
      std::memcpy(p - sizeof(char*), &base, sizeof(char*));  // for deallocate
      return reinterpret_cast<T*>(p);
    }
  }
  void deallocate(T* p, size_t) {
    if constexpr (!Stagger) {
      ::operator delete(p, kAlign);
    } else {
      char* base;
      std::memcpy(&base, reinterpret_cast<char*>(p) - sizeof(char*), sizeof(char*));
      ::operator delete(base, kAlign);
    }
  }
  template <class U>
  bool operator==(const LineAligned<U, Stagger>&) const { return true; }
  template <class U>
  bool operator!=(const LineAligned<U, Stagger>&) const { return false; }
};

template <class T>
using CacheAligned = LineAligned<T, false>;
template <class T>
using Staggered = LineAligned<T, true>;

/// A vector whose storage starts at its own cache-line offset of a page (see Staggered).
template <class T>
using StaggeredVector = std::vector<T, Staggered<T>>;

}  // namespace floes
