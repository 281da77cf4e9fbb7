#include "floes/integrate/VelocityVerlet.h"

namespace floes {

void VelocityVerlet::kick(Grains& g, double h) {
  const std::int64_t n = static_cast<std::int64_t>(g.size());
#pragma omp parallel for schedule(static) if(n > parallel_min())
  for (std::int64_t i = 0; i < n; ++i) {
    if (g.prescribed[i] < 0) {
      const double inv_m = 1.0 / g.m[i];
      g.vx[i] += h * g.fx[i] * inv_m;
      g.vy[i] += h * g.fy[i] * inv_m;
    }
    if (g.prescribed_omega[i]) continue;
    // Eq. 7: I_x d(omega_h)/dt = (I_z - I_x) omega_z (n x omega)_h + M_h, n x omega = (-w2, w1)
    const double w1 = g.wx[i], w2 = g.wy[i], w3 = g.wz[i];
    const double gyro = (g.Iz[i] - g.Ix[i]) * w3;
    g.wx[i] = w1 + h * (g.mx[i] - gyro * w2) / g.Ix[i];
    g.wy[i] = w2 + h * (g.my[i] + gyro * w1) / g.Ix[i];
    g.wz[i] = w3 + h * g.mz[i] / g.Iz[i];  // Eq. 8
  }
}

void VelocityVerlet::drift(Grains& g, const Box& box, double dt) {
  const std::int64_t n = static_cast<std::int64_t>(g.size());
#pragma omp parallel for schedule(static) if(n > parallel_min())
  for (std::int64_t i = 0; i < n; ++i) {
    g.x[i] += dt * g.vx[i];
    g.y[i] += dt * g.vy[i];
    box.wrap(g.x[i], g.y[i]);
    g.tx[i] += dt * g.wx[i];  // Eq. 5: d(theta)/dt = (omega_1, omega_2), once per step
    g.ty[i] += dt * g.wy[i];
    g.phi[i] += dt * g.wz[i];
  }
}

}  // namespace floes
