// The half kick of velocity Verlet (VelocityVerlet.cc), compiled once per instruction set by
// VelocityVerlet.cc through SimdVariants.inc (see forcing/Simd.h), inside a namespace named
// FLOES_ISA. Written without branches, so that the compiler vectorises it across grains (the
// four divisions of a grain then run on whole vectors); elementwise IEEE operations only, in
// the order of the scalar formulas, so every grain gets the same bits on every variant.
// NOLINT(build/header_guard): meant to be included several times.

namespace FLOES_ISA {

/// Half kicks of grains [i0, i1) (at most kKickBlock): u += F/m h where free_v[k], omega by
/// Eqs. 7-8 where free_w[k] (k = i - i0); bad[k] = 1 where the grain's velocities are not
/// finite afterwards (u alone where its rotation is prescribed), else 0. InPlane: omega_1,
/// omega_2, M_1 and M_2 are +0 (docs/design.md, "In-plane runs"); Eq. 7 then leaves omega_1 and
/// omega_2 at +0 (M_h - gyro omega_h is +0 - (+-0) = +0, and h +0 / I_x = +0), so they are
/// neither read nor written: the same bits.
template <bool InPlane>
void kick_loop(const Arrays& g, std::int64_t i0, std::int64_t i1, double h,
               const std::int64_t* __restrict free_v, const std::int64_t* __restrict free_w,
               std::int64_t* __restrict bad) {
  double* __restrict vx = g.vx;
  double* __restrict vy = g.vy;
  double* __restrict wx = g.wx;
  double* __restrict wy = g.wy;
  double* __restrict wz = g.wz;
  const double* __restrict m = g.m;
  const double* __restrict Ix = g.Ix;
  const double* __restrict Iz = g.Iz;
  const double* __restrict fx = g.fx;
  const double* __restrict fy = g.fy;
  const double* __restrict mx = g.mx;
  const double* __restrict my = g.my;
  const double* __restrict mz = g.mz;
  constexpr double kMax = std::numeric_limits<double>::max();
#pragma GCC ivdep
  for (std::int64_t i = i0; i < i1; ++i) {
    const std::int64_t k = i - i0;
    const double inv_m = 1.0 / m[i];
    const double u0 = vx[i], v0 = vy[i];
    const double u1 = u0 + h * fx[i] * inv_m, v1 = v0 + h * fy[i] * inv_m;
    const double u = free_v[k] ? u1 : u0, v = free_v[k] ? v1 : v0;
    vx[i] = u;
    vy[i] = v;
    // Eq. 7: I_x d(omega_h)/dt = (I_z - I_x) omega_z (n x omega)_h + M_h, n x omega = (-w2, w1)
    const double w3 = wz[i];
    const double n3 = w3 + h * mz[i] / Iz[i];  // Eq. 8
    const double a3 = free_w[k] ? n3 : w3;
    wz[i] = a3;
    double a1 = 0.0, a2 = 0.0;
    if constexpr (!InPlane) {
      const double w1 = wx[i], w2 = wy[i];
      const double gyro = (Iz[i] - Ix[i]) * w3;
      const double n1 = w1 + h * (mx[i] - gyro * w2) / Ix[i];
      const double n2 = w2 + h * (my[i] + gyro * w1) / Ix[i];
      a1 = free_w[k] ? n1 : w1;
      a2 = free_w[k] ? n2 : w2;
      wx[i] = a1;
      wy[i] = a2;
    }
    const double s = free_w[k] ? u + v + a1 + a2 + a3 : u + v;
    bad[k] = std::fabs(s) <= kMax ? 0 : 1;  // NaN and infinities fail the comparison
  }
}

inline void kick_range(const Arrays& g, std::int64_t i0, std::int64_t i1, double h,
                       const std::int64_t* free_v, const std::int64_t* free_w, std::int64_t* bad,
                       bool in_plane) {
  if (in_plane)
    kick_loop<true>(g, i0, i1, h, free_v, free_w, bad);
  else
    kick_loop<false>(g, i0, i1, h, free_v, free_w, bad);
}

/// The drift of grains [i0, i1) (at most kKickBlock) where go[k] (k = i - i0): x += u dt,
/// wrapped along the periodic axes (wrap[a]: axis a is periodic, lo[a], L[a] its range),
/// theta += omega_h dt, phi += omega_z dt; then, if x0 is given, the rebuild test against
/// (x0, y0): out[k] = kMoved where the grain moved farther than sqrt(limit2), | kNonFinite where
/// its position or tilt is not finite (0 where !go[k]). Branch-free, so that it vectorises.
/// InPlane: omega_1 = omega_2 = theta_1 = theta_2 = +0, and theta + omega_h dt = +0 + (+0):
/// the tilts are neither read nor written (kick_loop).
template <bool WrapX, bool WrapY, bool Test, bool InPlane>
void drift_loop(const Arrays& g, std::int64_t i0, std::int64_t i1, double dt, const double* lo,
                const double* L, const double* __restrict x0, const double* __restrict y0,
                double limit2, const std::int64_t* __restrict go, std::int64_t* __restrict out) {
  double* __restrict x = g.x;
  double* __restrict y = g.y;
  double* __restrict tx = g.tx;
  double* __restrict ty = g.ty;
  double* __restrict phi = g.phi;
  const double* __restrict vx = g.vx;
  const double* __restrict vy = g.vy;
  const double* __restrict wx = g.wx;
  const double* __restrict wy = g.wy;
  const double* __restrict wz = g.wz;
  const double lo_x = lo[0], lo_y = lo[1], Lx = L[0], Ly = L[1];
  constexpr double kMax = std::numeric_limits<double>::max();
#pragma GCC ivdep
  for (std::int64_t i = i0; i < i1; ++i) {
    const std::int64_t k = i - i0;
    const bool on = go[k] != 0;
    const double px0 = x[i] + dt * vx[i], py0 = y[i] + dt * vy[i];
    double px1 = px0, py1 = py0;
    if constexpr (WrapX) px1 = Box::wrap_axis(px0, lo_x, Lx);
    if constexpr (WrapY) py1 = Box::wrap_axis(py0, lo_y, Ly);
    const double px = on ? px1 : x[i], py = on ? py1 : y[i];
    x[i] = px;
    y[i] = py;
    double t1 = 0.0, t2 = 0.0;
    if constexpr (!InPlane) {
      t1 = on ? tx[i] + dt * wx[i] : tx[i];  // Eq. 5, once per step
      t2 = on ? ty[i] + dt * wy[i] : ty[i];
      tx[i] = t1;
      ty[i] = t2;
    }
    phi[i] = on ? phi[i] + dt * wz[i] : phi[i];
    if constexpr (Test) {
      double dx = px - x0[i], dy = py - y0[i];
      if constexpr (WrapX) dx = Box::near_image(dx, Lx);
      if constexpr (WrapY) dy = Box::near_image(dy, Ly);
      const double d2 = dx * dx + dy * dy;
      const std::int64_t f = (d2 > limit2 ? std::int64_t{VelocityVerlet::kMoved} : 0) |
                             (std::fabs(d2 + t1 + t2) <= kMax
                                  ? 0
                                  : std::int64_t{VelocityVerlet::kNonFinite});
      out[k] = on ? f : 0;
    } else {
      out[k] = 0;
    }
  }
}

inline void drift_range(const Arrays& g, std::int64_t i0, std::int64_t i1, double dt,
                        const bool* wrap, const double* lo, const double* L, const double* x0,
                        const double* y0, double limit2, const std::int64_t* go,
                        std::int64_t* out, bool in_plane) {
#define FLOES_DRIFT_CASE(wx, wy)                                                              \
  if (wrap[0] == wx && wrap[1] == wy) {                                                       \
    if (x0 && in_plane)                                                                         \
      drift_loop<wx, wy, true, true>(g, i0, i1, dt, lo, L, x0, y0, limit2, go, out);          \
    else if (x0)                                                                              \
      drift_loop<wx, wy, true, false>(g, i0, i1, dt, lo, L, x0, y0, limit2, go, out);         \
    else if (in_plane)                                                                          \
      drift_loop<wx, wy, false, true>(g, i0, i1, dt, lo, L, x0, y0, limit2, go, out);         \
    else                                                                                      \
      drift_loop<wx, wy, false, false>(g, i0, i1, dt, lo, L, x0, y0, limit2, go, out);        \
    return;                                                                                   \
  }
  FLOES_DRIFT_CASE(true, true)
  FLOES_DRIFT_CASE(true, false)
  FLOES_DRIFT_CASE(false, true)
  FLOES_DRIFT_CASE(false, false)
#undef FLOES_DRIFT_CASE
}

}  // namespace FLOES_ISA
