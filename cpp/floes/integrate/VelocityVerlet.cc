#include "floes/integrate/VelocityVerlet.h"

namespace floes {

bool VelocityVerlet::kick(Grains& g, double h) {
  const std::int64_t n = static_cast<std::int64_t>(g.size());
  int bad = 0;
#pragma omp parallel for schedule(static) reduction(| : bad) if(n > parallel_min())
  for (std::int64_t i = 0; i < n; ++i) {
    if (g.prescribed[i] < 0) {
      const double inv_m = 1.0 / g.m[i];
      g.vx[i] += h * g.fx[i] * inv_m;
      g.vy[i] += h * g.fy[i] * inv_m;
    }
    if (g.prescribed_omega[i]) {
      bad |= std::isfinite(g.vx[i] + g.vy[i]) ? 0 : 1;
      continue;
    }
    // Eq. 7: I_x d(omega_h)/dt = (I_z - I_x) omega_z (n x omega)_h + M_h, n x omega = (-w2, w1)
    const double w1 = g.wx[i], w2 = g.wy[i], w3 = g.wz[i];
    const double gyro = (g.Iz[i] - g.Ix[i]) * w3;
    g.wx[i] = w1 + h * (g.mx[i] - gyro * w2) / g.Ix[i];
    g.wy[i] = w2 + h * (g.my[i] + gyro * w1) / g.Ix[i];
    g.wz[i] = w3 + h * g.mz[i] / g.Iz[i];  // Eq. 8
    bad |= std::isfinite(g.vx[i] + g.vy[i] + g.wx[i] + g.wy[i] + g.wz[i]) ? 0 : 1;
  }
  return bad == 0;
}

int VelocityVerlet::drift(Grains& g, const Box& box, double dt, const double* x0, const double* y0,
                          double limit2) {
  const std::int64_t n = static_cast<std::int64_t>(g.size());
  int flags = 0;
#pragma omp parallel for schedule(static) reduction(| : flags) if(n > parallel_min())
  for (std::int64_t i = 0; i < n; ++i) {
    g.x[i] += dt * g.vx[i];
    g.y[i] += dt * g.vy[i];
    box.wrap(g.x[i], g.y[i]);
    g.tx[i] += dt * g.wx[i];  // Eq. 5: d(theta)/dt = (omega_1, omega_2), once per step
    g.ty[i] += dt * g.wy[i];
    g.phi[i] += dt * g.wz[i];
    if (x0) {
      double dx = g.x[i] - x0[i], dy = g.y[i] - y0[i];
      box.minimum_image(dx, dy);
      const double d2 = dx * dx + dy * dy;
      flags |= (d2 > limit2) ? kMoved : 0;
      flags |= std::isfinite(d2 + g.tx[i] + g.ty[i]) ? 0 : kNonFinite;
    }
  }
  return flags;
}

}  // namespace floes
