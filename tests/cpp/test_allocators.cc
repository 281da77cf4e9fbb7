// The allocators of the streamed arrays (state/Allocators.h): cache-line alignment, the stagger
// of equal arrays across a page's cache lines, and large arrays on 2 MiB boundaries advised onto
// transparent huge pages (docs/benchmarks.md, "Large arrays on huge pages"). Only addresses are
// at stake here (that no value depends on them: the final states compared byte for byte between
// builds, in that section).
#include <catch2/catch.hpp>

#include "floes/state/Allocators.h"
#include "floes/state/Grains.h"
#include "skips.h"

#include <cstdint>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using namespace floes;

namespace {

std::uintptr_t address(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }

/// The kernel's transparent-huge-page mode ("always", "madvise", "never"), "" where unknown.
std::string thp_mode() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  if (!std::getline(f, line)) return "";
  const auto a = line.find('['), b = line.find(']');
  return a == std::string::npos || b == std::string::npos ? "" : line.substr(a + 1, b - a - 1);
}

/// The VmFlags of the mapping of this process that holds `p` ("" where none is found).
std::string vm_flags(const void* p) {
  std::ifstream f("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(f, line)) {
    unsigned long lo = 0, hi = 0;
    char dash = 0;
    std::istringstream s(line);
    if (s >> std::hex >> lo >> dash >> hi && dash == '-' && line.find(':') > line.find(' ')) {
      inside = lo <= address(p) && address(p) < hi;
    } else if (inside && line.rfind("VmFlags:", 0) == 0) {
      return line.substr(8);
    }
  }
  return "";
}

bool has_flag(const std::string& flags, const std::string& flag) {
  std::istringstream s(flags);
  for (std::string f; s >> f;)
    if (f == flag) return true;
  return false;
}

}  // namespace

TEST_CASE("small arrays are cache-line aligned, staggered ones each at its own line of a page") {
  std::vector<double, CacheAligned<double>> plain(1000, 1.0);
  CHECK(address(plain.data()) % 64 == 0);
  std::vector<StaggeredVector<double>> arrays;
  for (int k = 0; k < 8; ++k) arrays.emplace_back(1000, 2.0);
  std::set<std::uintptr_t> lines;
  for (const auto& a : arrays) {
    CHECK(address(a.data()) % 64 == 0);
    lines.insert(address(a.data()) % 4096);
  }
  CHECK(lines.size() == arrays.size());  // eight equal arrays, eight different lines of a page
  CHECK(arrays[3][999] == 2.0);
}

TEST_CASE("large arrays start on a huge page and are advised onto huge pages") {
  const size_t n = 3 * kHugeArray / sizeof(double);
  std::vector<double, CacheAligned<double>> plain(n, 1.0);
  StaggeredVector<double> staggered(n, 1.0);
  Grains g;
  g.x.assign(n, 0.5);  // the grains' arrays use the same allocator
  CHECK(address(plain.data()) % kHugePage == 0);
  CHECK(address(g.x.data()) % kHugePage == 0);
  // the stagger moves the start by 1 .. 64 lines from the huge page boundary
  const std::uintptr_t shift = address(staggered.data()) % kHugePage;
  CHECK(shift % 64 == 0);
  CHECK(shift >= 64);
  CHECK(shift <= 4096);
#if defined(__linux__)
  const std::string mode = thp_mode();
  if (mode == "madvise" || mode == "always") {
    for (const void* p : {static_cast<const void*>(plain.data() + n / 2),
                          static_cast<const void*>(staggered.data() + n / 2),
                          static_cast<const void*>(g.x.data() + n / 2)}) {
      const std::string flags = vm_flags(p);
      INFO("VmFlags of the array's mapping: " << flags);
      CHECK(has_flag(flags, "hg"));  // MADV_HUGEPAGE
    }
  } else {
    FLOES_NOT_COMPARED_HARDWARE("transparent huge pages are '" << mode << "' here");
  }
#else
  FLOES_NOT_COMPARED_HARDWARE("huge-page advice is Linux only");
#endif
  // growth reallocates through the same allocator, and frees with the matching alignment
  plain.resize(2 * n, 3.0);
  CHECK(address(plain.data()) % kHugePage == 0);
  CHECK(plain[2 * n - 1] == 3.0);
  plain.clear();
  plain.shrink_to_fit();
}
