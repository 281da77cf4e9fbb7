// The build of floes-sim as JSON (version, compiler, OpenMP, SIMD level): `floes-sim --version`
// and the outputs' h5md/creator/build_info, the same keys as floes.build_info().
#pragma once

#include "floes/common.h"
#include "floes/forcing/Simd.h"

#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace floes::app {

inline std::string build_info_json() {
  auto esc = [](const std::string& s) {
    std::string out;
    for (char c : s) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    return out;
  };
#ifdef _OPENMP
  const bool omp = true;
  const int threads = omp_get_max_threads();
#else
  const bool omp = false;
  const int threads = 1;
#endif
  static const char* kSimd[] = {"generic", "avx2", "avx512"};
  return cat("{\"compiler\": \"", esc(FLOES_COMPILER), "\", \"max_threads\": ", threads, ", \"openmp\": ",
             omp ? "true" : "false", ", \"simd\": \"", kSimd[simd::best_level()], "\", \"simd_supported\": \"",
             kSimd[simd::supported_level()], "\", \"version\": \"", FLOES_VERSION, "\"}");
}

}  // namespace floes::app
