// Allocators for the arrays the hot loops stream: cache-line aligned, staggered across the
// cache-line offsets of a page (see Staggered), and on huge pages where large (see
// allocate_lines).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstring>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace floes {

/// A transparent huge page of x86-64 and most Linux ARM kernels [bytes].
inline constexpr size_t kHugePage = size_t{2} << 20;
/// Arrays of at least this size start on a huge page boundary, advised onto huge pages.
inline constexpr size_t kHugeArray = 2 * kHugePage;

/// `bytes` of 64-byte aligned storage. From kHugeArray on, 2 MiB aligned and advised onto
/// transparent huge pages (Linux, madvise MADV_HUGEPAGE, where the kernel's setting is "madvise"
/// or "always"): a loop that streams many large arrays and gathers from them then misses the
/// TLB far less often (docs/benchmarks.md, "Large arrays on huge pages"). The advice is only
/// advice: where the kernel declines it, the storage is the same, on small pages. Only addresses
/// change, never a value.
inline void* allocate_lines(size_t bytes) {
  if (bytes < kHugeArray) return ::operator new(bytes, std::align_val_t{64});
  void* p = ::operator new(bytes, std::align_val_t{kHugePage});
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  (void)madvise(p, bytes & ~(kHugePage - 1), MADV_HUGEPAGE);
#endif
  return p;
}

/// Frees what allocate_lines(bytes) returned.
inline void free_lines(void* p, size_t bytes) {
  ::operator delete(p, std::align_val_t{bytes < kHugeArray ? size_t{64} : kHugePage});
}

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
  LineAligned() = default;
  template <class U>
  LineAligned(const LineAligned<U, Stagger>&) {}
  T* allocate(size_t n) {
    if constexpr (!Stagger) {
      return static_cast<T*>(allocate_lines(n * sizeof(T)));
    } else {
      static std::atomic<unsigned> next{0};
      const size_t shift = 64 * (1 + next.fetch_add(1, std::memory_order_relaxed) % 64);
      char* base = static_cast<char*>(allocate_lines(n * sizeof(T) + shift));
      char* p = base + shift;
      std::memcpy(p - sizeof(char*), &base, sizeof(char*));  // for deallocate
      return reinterpret_cast<T*>(p);
    }
  }
  void deallocate(T* p, size_t n) {
    if constexpr (!Stagger) {
      free_lines(p, n * sizeof(T));
    } else {
      char* base;
      std::memcpy(&base, reinterpret_cast<char*>(p) - sizeof(char*), sizeof(char*));
      free_lines(base, n * sizeof(T) + static_cast<size_t>(reinterpret_cast<char*>(p) - base));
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
