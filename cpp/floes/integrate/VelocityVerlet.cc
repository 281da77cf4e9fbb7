#include "floes/integrate/VelocityVerlet.h"

#include <algorithm>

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

/// One grain's half kick (u += F/m h; omega by Eqs. 7-8); returns 1 if a velocity is not finite.
inline int kick_one(const Arrays& g, std::int64_t i, double h) {
  if (g.prescribed[i] < 0) {
    const double inv_m = 1.0 / g.m[i];
    g.vx[i] += h * g.fx[i] * inv_m;
    g.vy[i] += h * g.fy[i] * inv_m;
  }
  if (g.prescribed_omega[i]) return std::isfinite(g.vx[i] + g.vy[i]) ? 0 : 1;
  // Eq. 7: I_x d(omega_h)/dt = (I_z - I_x) omega_z (n x omega)_h + M_h, n x omega = (-w2, w1)
  const double w1 = g.wx[i], w2 = g.wy[i], w3 = g.wz[i];
  const double gyro = (g.Iz[i] - g.Ix[i]) * w3;
  g.wx[i] = w1 + h * (g.mx[i] - gyro * w2) / g.Ix[i];
  g.wy[i] = w2 + h * (g.my[i] + gyro * w1) / g.Ix[i];
  g.wz[i] = w3 + h * g.mz[i] / g.Iz[i];  // Eq. 8
  return std::isfinite(g.vx[i] + g.vy[i] + g.wx[i] + g.wy[i] + g.wz[i]) ? 0 : 1;
}

/// One grain's drift and the rebuild test against (x0, y0); returns kMoved | kNonFinite bits.
inline int drift_one(const Arrays& g, const Box& box, std::int64_t i, double dt,
                     const double* x0, const double* y0, double limit2) {
  double px = g.x[i] + dt * g.vx[i], py = g.y[i] + dt * g.vy[i];
  box.wrap(px, py);
  g.x[i] = px;
  g.y[i] = py;
  g.tx[i] += dt * g.wx[i];  // Eq. 5: d(theta)/dt = (omega_1, omega_2), once per step
  g.ty[i] += dt * g.wy[i];
  g.phi[i] += dt * g.wz[i];
  if (!x0) return 0;
  double dx = px - x0[i], dy = py - y0[i];
  box.minimum_image(dx, dy);
  const double d2 = dx * dx + dy * dy;
  return ((d2 > limit2) ? VelocityVerlet::kMoved : 0) |
         (std::isfinite(d2 + g.tx[i] + g.ty[i]) ? 0 : VelocityVerlet::kNonFinite);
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
                                     const double* y0, double limit2, int& flags) {
  // Block by block (the block's arrays stay in the L1 cache between its three loops; each loop
  // over independent grains, so that the divisions of many grains overlap).
  constexpr std::int64_t kB = 128;
  const std::int64_t n = static_cast<std::int64_t>(g.size());
  const std::int64_t nblocks = (n + kB - 1) / kB;
  const Arrays a(g);
  const Box bx = box;  // a local copy: no store to a grain can change it
  int bad = 0, fl = 0;
#pragma omp parallel for schedule(static) reduction(| : bad, fl) if(n > parallel_min())
  for (std::int64_t blk = 0; blk < nblocks; ++blk) {
    const std::int64_t i0 = blk * kB, i1 = std::min(n, i0 + kB);
    int any = 0;
    std::uint8_t b[kB];
    for (std::int64_t i = i0; i < i1; ++i) {
      b[i - i0] = static_cast<std::uint8_t>(kick_one(a, i, h));
      any |= b[i - i0];
      const int k = a.prescribed[i];
      if (set_now && k >= 0) set_one(a, i, k, set_now, set_omega);
    }
    bad |= any;
    for (std::int64_t i = i0; i < i1; ++i) {
      if (any && b[i - i0]) continue;
      kick_one(a, i, h);
      const int k = a.prescribed[i];
      if (set_next && k >= 0) set_one(a, i, k, set_next, set_omega);
    }
    for (std::int64_t i = i0; i < i1; ++i) {
      if (any && b[i - i0]) continue;
      fl |= drift_one(a, bx, i, dt, x0, y0, limit2);
    }
  }
  flags = fl;
  return bad == 0;
}

bool VelocityVerlet::kick(Grains& g, double h) {
  const std::int64_t n = static_cast<std::int64_t>(g.size());
  const Arrays a(g);
  int bad = 0;
#pragma omp parallel for schedule(static) reduction(| : bad) if(n > parallel_min())
  for (std::int64_t i = 0; i < n; ++i) bad |= kick_one(a, i, h);
  return bad == 0;
}

int VelocityVerlet::kick_drift(Grains& g, const Box& box, double h, double dt, const double* set,
                               const std::uint8_t* set_omega, const double* x0, const double* y0,
                               double limit2) {
  constexpr std::int64_t kB = 128;  // as kick_kick_drift
  const std::int64_t n = static_cast<std::int64_t>(g.size());
  const std::int64_t nblocks = (n + kB - 1) / kB;
  const Arrays a(g);
  const Box bx = box;
  int flags = 0;
#pragma omp parallel for schedule(static) reduction(| : flags) if(n > parallel_min())
  for (std::int64_t blk = 0; blk < nblocks; ++blk) {
    const std::int64_t i0 = blk * kB, i1 = std::min(n, i0 + kB);
    for (std::int64_t i = i0; i < i1; ++i) {
      kick_one(a, i, h);
      const int k = a.prescribed[i];
      if (set && k >= 0) set_one(a, i, k, set, set_omega);  // apply_prescribed at the half step
    }
    for (std::int64_t i = i0; i < i1; ++i) flags |= drift_one(a, bx, i, dt, x0, y0, limit2);
  }
  return flags;
}

int VelocityVerlet::drift(Grains& g, const Box& box, double dt, const double* x0, const double* y0,
                          double limit2) {
  const std::int64_t n = static_cast<std::int64_t>(g.size());
  const Arrays a(g);
  const Box bx = box;
  int flags = 0;
#pragma omp parallel for schedule(static) reduction(| : flags) if(n > parallel_min())
  for (std::int64_t i = 0; i < n; ++i) flags |= drift_one(a, bx, i, dt, x0, y0, limit2);
  return flags;
}

}  // namespace floes
