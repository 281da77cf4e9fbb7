#include "floes/integrate/VelocityVerlet.h"

#include "floes/forcing/Simd.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace floes {

namespace {

/// The grain arrays the integrator touches, taken once per pass (restrict: distinct arrays), so
/// that the compiler keeps them in registers across the stores of a fused pass.
struct Arrays {
  double* __restrict x;
  double* __restrict y;
  double* __restrict vx;
  double* __restrict vy;
  double* __restrict wx;
  double* __restrict wy;
  double* __restrict wz;
  double* __restrict tx;
  double* __restrict ty;
  double* __restrict phi;
  const double* __restrict m;
  const double* __restrict Ix;
  const double* __restrict Iz;
  const double* __restrict fx;
  const double* __restrict fy;
  const double* __restrict mx;
  const double* __restrict my;
  const double* __restrict mz;
  const int* __restrict prescribed;
  const std::uint8_t* __restrict prescribed_omega;
  explicit Arrays(Grains& g)
      : x(g.x.data()), y(g.y.data()), vx(g.vx.data()), vy(g.vy.data()), wx(g.wx.data()),
        wy(g.wy.data()), wz(g.wz.data()), tx(g.tx.data()), ty(g.ty.data()), phi(g.phi.data()),
        m(g.m.data()), Ix(g.Ix.data()), Iz(g.Iz.data()), fx(g.fx.data()), fy(g.fy.data()),
        mx(g.mx.data()), my(g.my.data()), mz(g.mz.data()), prescribed(g.prescribed.data()),
        prescribed_omega(g.prescribed_omega.data()) {}
};

constexpr std::int64_t kKickBlock = 128;

}  // namespace

// The half kick, once per instruction set (forcing/Simd.h).
namespace kick_isa {
#define FLOES_SIMD_KERNELS "floes/integrate/KickKernels.inc"
#include "floes/forcing/SimdVariants.inc"
#undef FLOES_SIMD_KERNELS
}  // namespace kick_isa

namespace {

/// Block buffers of the grains [i0, i1): free_v, free_w = 1 where the velocity, the rotation
/// is integrated (not prescribed); 64-bit so that the kick loop has no narrow element.
inline void free_flags(const Arrays& g, std::int64_t i0, std::int64_t i1, std::int64_t* free_v,
                       std::int64_t* free_w) {
  for (std::int64_t i = i0; i < i1; ++i) {
    free_v[i - i0] = g.prescribed[i] < 0;
    free_w[i - i0] = g.prescribed_omega[i] == 0;
  }
}

/// Half kicks of the block [i0, i1) by the variant `level` (in_plane: see kick_loop); returns
/// nonzero where some velocity is not finite (bad[k] = 1 for those grains).
inline std::int64_t kick_block(int level, const Arrays& g, std::int64_t i0, std::int64_t i1,
                               double h, const std::int64_t* free_v, const std::int64_t* free_w,
                               std::int64_t* bad, bool in_plane) {
  using namespace kick_isa;
  FLOES_SIMD_DISPATCH(level, kick_range, g, i0, i1, h, free_v, free_w, bad, in_plane);
  std::int64_t any = 0;
  for (std::int64_t k = 0; k < i1 - i0; ++k) any |= bad[k];
  return any;
}

/// The box as the vectorised drift takes it (drift_range, KickKernels.inc).
struct DriftWrap {
  bool wrap[2];
  double lo[2], L[2];
  explicit DriftWrap(const Box& box) {
    for (int k = 0; k < 2; ++k) {
      wrap[k] = box.bounded && box.periodic[k];
      lo[k] = box.lo[k];
      L[k] = box.length(k);
    }
  }
};

/// The drift of the block [i0, i1) where go[k] by the variant `level`, with the rebuild test
/// against (x0, y0) when given; returns the OR of the grains' kMoved | kNonFinite bits (out:
/// a buffer of the block's size).
inline int drift_block(int level, const Arrays& g, const DriftWrap& w, std::int64_t i0,
                       std::int64_t i1, double dt, const double* x0, const double* y0,
                       double limit2, const std::int64_t* go, std::int64_t* out, bool in_plane) {
  using namespace kick_isa;
  FLOES_SIMD_DISPATCH(level, drift_range, g, i0, i1, dt, w.wrap, w.lo, w.L, x0, y0, limit2, go,
                      out, in_plane);
  std::int64_t f = 0;
  for (std::int64_t k = 0; k < i1 - i0; ++k) f |= out[k];
  return static_cast<int>(f);
}

/// Simulation::apply_prescribed's values for grain i of group k >= 0 (5 doubles per group).
inline void set_one(const Arrays& g, std::int64_t i, int k, const double* set,
                    const std::uint8_t* set_omega) {
  const double* v = set + 5 * k;
  g.vx[i] = v[0];
  g.vy[i] = v[1];
  if (set_omega[k]) {
    g.wx[i] = v[2];
    g.wy[i] = v[3];
    g.wz[i] = v[4];
  }
}

}  // namespace

bool VelocityVerlet::kick_kick_drift(Grains& g, const Box& box, double h, double dt,
                                     const double* set_now, const double* set_next,
                                     const std::uint8_t* set_omega, const double* x0,
                                     const double* y0, double limit2, int& flags, bool in_plane) {
  // Block by block (the block's arrays stay in the L1 cache between its passes: two kicks, each
  // vectorised across the grains, the prescribed values, the drift).
  constexpr std::int64_t kB = kKickBlock;
  const std::int64_t n = static_cast<std::int64_t>(g.size());
  const std::int64_t nblocks = (n + kB - 1) / kB;
  const Arrays a(g);
  const DriftWrap dw(box);  // a copy: no store to a grain can change it
  const int level = simd::best_level();
  int bad = 0, fl = 0;
#pragma omp parallel for schedule(static) reduction(| : bad, fl) if(n > parallel_min())
  for (std::int64_t blk = 0; blk < nblocks; ++blk) {
    const std::int64_t i0 = blk * kB, i1 = std::min(n, i0 + kB);
    std::int64_t free_v[kB], free_w[kB], b[kB], b2[kB];
    free_flags(a, i0, i1, free_v, free_w);
    const std::int64_t any = kick_block(level, a, i0, i1, h, free_v, free_w, b, in_plane);
    if (set_now)
      for (std::int64_t i = i0; i < i1; ++i)
        if (a.prescribed[i] >= 0) set_one(a, i, a.prescribed[i], set_now, set_omega);
    bad |= any != 0;
    if (any)  // a grain that is not finite stays as it is (reported by the caller)
      for (std::int64_t k = 0; k < i1 - i0; ++k)
        if (b[k]) free_v[k] = free_w[k] = 0;
    kick_block(level, a, i0, i1, h, free_v, free_w, b2, in_plane);
    if (set_next)
      for (std::int64_t i = i0; i < i1; ++i)
        if (a.prescribed[i] >= 0 && !(any && b[i - i0]))
          set_one(a, i, a.prescribed[i], set_next, set_omega);
    std::int64_t go[kB];  // drift all but the grains that are not finite
    for (std::int64_t k = 0; k < i1 - i0; ++k) go[k] = any && b[k] ? 0 : 1;
    fl |= drift_block(level, a, dw, i0, i1, dt, x0, y0, limit2, go, b2, in_plane);
  }
  flags = fl;
  return bad == 0;
}

bool VelocityVerlet::kick(Grains& g, double h, bool in_plane) {
  constexpr std::int64_t kB = kKickBlock;
  const std::int64_t n = static_cast<std::int64_t>(g.size());
  const std::int64_t nblocks = (n + kB - 1) / kB;
  const Arrays a(g);
  const int level = simd::best_level();
  int bad = 0;
#pragma omp parallel for schedule(static) reduction(| : bad) if(n > parallel_min())
  for (std::int64_t blk = 0; blk < nblocks; ++blk) {
    const std::int64_t i0 = blk * kB, i1 = std::min(n, i0 + kB);
    std::int64_t free_v[kB], free_w[kB], b[kB];
    free_flags(a, i0, i1, free_v, free_w);
    bad |= kick_block(level, a, i0, i1, h, free_v, free_w, b, in_plane) != 0;
  }
  return bad == 0;
}

int VelocityVerlet::kick_drift(Grains& g, const Box& box, double h, double dt, const double* set,
                               const std::uint8_t* set_omega, const double* x0, const double* y0,
                               double limit2, bool in_plane) {
  constexpr std::int64_t kB = kKickBlock;  // as kick_kick_drift
  const std::int64_t n = static_cast<std::int64_t>(g.size());
  const std::int64_t nblocks = (n + kB - 1) / kB;
  const Arrays a(g);
  const DriftWrap dw(box);
  const int level = simd::best_level();
  int flags = 0;
#pragma omp parallel for schedule(static) reduction(| : flags) if(n > parallel_min())
  for (std::int64_t blk = 0; blk < nblocks; ++blk) {
    const std::int64_t i0 = blk * kB, i1 = std::min(n, i0 + kB);
    std::int64_t free_v[kB], free_w[kB], b[kB];
    free_flags(a, i0, i1, free_v, free_w);
    kick_block(level, a, i0, i1, h, free_v, free_w, b, in_plane);
    if (set)  // apply_prescribed at the half step
      for (std::int64_t i = i0; i < i1; ++i)
        if (a.prescribed[i] >= 0) set_one(a, i, a.prescribed[i], set, set_omega);
    std::int64_t go[kB];
    std::fill_n(go, i1 - i0, std::int64_t{1});
    flags |= drift_block(level, a, dw, i0, i1, dt, x0, y0, limit2, go, b, in_plane);
  }
  return flags;
}

int VelocityVerlet::drift(Grains& g, const Box& box, double dt, const double* x0, const double* y0,
                          double limit2) {
  constexpr std::int64_t kB = kKickBlock;
  const std::int64_t n = static_cast<std::int64_t>(g.size());
  const std::int64_t nblocks = (n + kB - 1) / kB;
  const Arrays a(g);
  const DriftWrap dw(box);
  const int level = simd::best_level();
  int flags = 0;
#pragma omp parallel for schedule(static) reduction(| : flags) if(n > parallel_min())
  for (std::int64_t blk = 0; blk < nblocks; ++blk) {
    const std::int64_t i0 = blk * kB, i1 = std::min(n, i0 + kB);
    std::int64_t go[kB], b[kB];
    std::fill_n(go, i1 - i0, std::int64_t{1});
    flags |= drift_block(level, a, dw, i0, i1, dt, x0, y0, limit2, go, b, false);
  }
  return flags;
}

}  // namespace floes
