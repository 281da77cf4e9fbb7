// Instruction-set variants of the forcing kernels (waves, grids, drag and torque). Each kernel
// file is compiled once per variant (SimdVariants.inc): the baseline ("generic", whatever the
// build targets), AVX2 + FMA and AVX-512 (F + DQ) on x86-64 with GCC. A variant is only
// called after a CPU check, so the library still runs on a baseline CPU.
//
// Every variant performs the same IEEE operations per grain in the same order (no contraction,
// no reassociation; fused multiply-adds only where written, and then correctly rounded on every
// target), so all give identical bits; only the vector width differs.
#pragma once

#include "floes/common.h"  // FLOES_ALWAYS_INLINE

#include <cmath>

// The SIMD variants need GCC's #pragma GCC target (Clang ignores it); elsewhere only the
// baseline variant exists, compiled for whatever the build targets (FLOES_NATIVE=ON: this CPU).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define FLOES_SIMD_VARIANTS 1
#include <immintrin.h>  // the SIMD variants' fused multiply-adds and gathers
#endif


namespace floes::simd {

/// 0 generic, 1 AVX2 + FMA, 2 AVX-512: the best the CPU supports, limited by
/// FLOES_SIMD=generic|avx2|avx512 from the environment (read once).
int best_level();
/// The best level the CPU supports (ignoring FLOES_SIMD).
int supported_level();
/// level clamped to [0, supported_level()].
int clamp_level(int level);

/// Whether the CPU has a fused multiply-add instruction (x86-64: FMA3, since 2013; elsewhere
/// assumed, as on ARMv8).
bool hardware_fma();

/// a * b + c rounded once (std::fma, the same bits as the SIMD variants' instruction) where the
/// CPU has the instruction; on an x86-64 CPU without it, where std::fma is a slow software
/// routine, rounded twice (that machine's results then differ in the last bits from others').
FLOES_ALWAYS_INLINE double fma(double a, double b, double c) {
  return hardware_fma() ? std::fma(a, b, c) : a * b + c;
}

/// The baseline's fused multiply-add on vector lanes: fma() per lane.
template <class V>
FLOES_ALWAYS_INLINE V lanes_fma(const V& a, const V& b, const V& c) {
  if (!hardware_fma()) return a * b + c;
  V out;
  for (int l = 0; l < static_cast<int>(sizeof(V) / sizeof(double)); ++l)
    out[l] = std::fma(a[l], b[l], c[l]);
  return out;
}

}  // namespace floes::simd
