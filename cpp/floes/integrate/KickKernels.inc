// The half kick of velocity Verlet (VelocityVerlet.cc), compiled once per instruction set by
// VelocityVerlet.cc through SimdVariants.inc (see forcing/Simd.h), inside a namespace named
// FLOES_ISA. Written without branches, so that the compiler vectorises it across grains (the
// four divisions of a grain then run on whole vectors); elementwise IEEE operations only, in
// the order of the scalar formulas, so every grain gets the same bits on every variant.
// NOLINT(build/header_guard): meant to be included several times.

namespace FLOES_ISA {

/// Half kicks of grains [i0, i1) (at most kKickBlock): u += F/m h where free_v[k], omega by
/// Eqs. 7-8 where free_w[k] (k = i - i0); bad[k] = 1 where the grain's velocities are not
/// finite afterwards (u alone where its rotation is prescribed), else 0.
inline void kick_range(const Arrays& g, std::int64_t i0, std::int64_t i1, double h,
                       const std::int64_t* __restrict free_v,
                       const std::int64_t* __restrict free_w, std::int64_t* __restrict bad) {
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
    const double w1 = wx[i], w2 = wy[i], w3 = wz[i];
    const double gyro = (Iz[i] - Ix[i]) * w3;
    const double n1 = w1 + h * (mx[i] - gyro * w2) / Ix[i];
    const double n2 = w2 + h * (my[i] + gyro * w1) / Ix[i];
    const double n3 = w3 + h * mz[i] / Iz[i];  // Eq. 8
    const double a1 = free_w[k] ? n1 : w1, a2 = free_w[k] ? n2 : w2, a3 = free_w[k] ? n3 : w3;
    wx[i] = a1;
    wy[i] = a2;
    wz[i] = a3;
    const double s = free_w[k] ? u + v + a1 + a2 + a3 : u + v;
    bad[k] = std::fabs(s) <= kMax ? 0 : 1;  // NaN and infinities fail the comparison
  }
}

}  // namespace FLOES_ISA
