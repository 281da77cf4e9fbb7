// Compiles the kernel file FLOES_SIMD_KERNELS (a quoted path, defined by the includer) once per
// instruction set (see Simd.h), each copy inside a namespace named by FLOES_ISA (generic, avx2,
// avx512) with FLOES_LANES (doubles per register) and FLOES_FMADD(a, b, c) (a fused
// multiply-add on vdouble lanes) defined. Include it inside the includer's namespace; then
// FLOES_SIMD_MULTI is defined where the SIMD variants exist.
// NOLINT(build/header_guard): meant to be included once per kernel file.

#define FLOES_ISA generic
#define FLOES_LANES 2
#define FLOES_FMADD(a, b, c) ::floes::simd::lanes_fma(a, b, c)
#include FLOES_SIMD_KERNELS
#undef FLOES_ISA
#undef FLOES_LANES
#undef FLOES_FMADD

#ifdef FLOES_SIMD_VARIANTS
#define FLOES_SIMD_MULTI 1
#pragma GCC push_options
#pragma GCC target("avx2,fma")
#define FLOES_ISA avx2
#define FLOES_LANES 4
#define FLOES_FMADD(a, b, c) (vdouble) _mm256_fmadd_pd((__m256d)(a), (__m256d)(b), (__m256d)(c))
#include FLOES_SIMD_KERNELS
#undef FLOES_ISA
#undef FLOES_LANES
#undef FLOES_FMADD
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx2,fma,avx512f,avx512dq")
#define FLOES_ISA avx512
#define FLOES_LANES 8
#define FLOES_FMADD(a, b, c) (vdouble) _mm512_fmadd_pd((__m512d)(a), (__m512d)(b), (__m512d)(c))
#include FLOES_SIMD_KERNELS
#undef FLOES_ISA
#undef FLOES_LANES
#undef FLOES_FMADD
#pragma GCC pop_options
#endif

/// Calls FLOES_ISA::fn(args...) of the variant `level` (0, 1, 2) selected at run time.
#ifdef FLOES_SIMD_MULTI
#define FLOES_SIMD_DISPATCH(level, fn, ...)                      \
  ((level) == 2   ? avx512::fn(__VA_ARGS__)                      \
   : (level) == 1 ? avx2::fn(__VA_ARGS__)                        \
                  : generic::fn(__VA_ARGS__))
#else
#define FLOES_SIMD_DISPATCH(level, fn, ...) generic::fn(__VA_ARGS__)
#endif
