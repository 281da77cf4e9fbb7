#include "floes/forcing/Simd.h"

#include <algorithm>
#include <cstdlib>
#include <cstring>

namespace floes::simd {

int supported_level() {
  static const int level = [] {
    int l = 0;
#ifdef FLOES_SIMD_VARIANTS
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) l = 1;
    if (l == 1 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq")) l = 2;
#endif
    return l;
  }();
  return level;
}

int best_level() {
  static const int best = [] {
    int level = supported_level();
    if (const char* e = std::getenv("FLOES_SIMD")) {
      const int want = !std::strcmp(e, "generic") ? 0 : !std::strcmp(e, "avx2") ? 1 : 2;
      level = std::min(level, want);
    }
    return level;
  }();
  return best;
}

bool hardware_fma() {
  static const bool has = [] {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
    __builtin_cpu_init();
    return __builtin_cpu_supports("fma") != 0;
#else
    return true;
#endif
  }();
  return has;
}

int clamp_level(int level) { return std::max(0, std::min(level, supported_level())); }

}  // namespace floes::simd
