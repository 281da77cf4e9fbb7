// The parallel bond (SPEC.md §4; Eqs. 11-22): geometry, the six-scalar incremental state in the
// co-rotating bond frame, forces and moments with the lever arms of SPEC.md §2, stresses and
// the failure rule.
#pragma once

#include "floes/bond/BondType.h"
#include "floes/state/Bonds.h"
#include "floes/state/Box.h"
#include "floes/state/Grains.h"

namespace floes {

/// Eqs. 11-13: the bond's section properties.
struct BondGeometry {
  double R, b, S;   // half-width, length [m]; cross-section [m^2]
  double kn, kt;    // normal and shear stiffness per unit area [Pa/m]
  double Ix, Iz, J; // second moments [m^4]

  static BondGeometry make(const BondType& t, double ri, double rj, double h) {
    BondGeometry q;
    q.R = t.width_ratio * std::min(ri, rj);
    q.b = t.length_ratio * (ri + rj);
    q.S = 2.0 * q.R * h;
    q.kn = t.young / q.b;
    q.kt = q.kn / t.stiffness_ratio;
    q.Ix = h * h * h * q.R / 6.0;
    q.Iz = 2.0 * h * q.R * q.R * q.R / 3.0;
    q.J = q.Ix + q.Iz;
    return q;
  }
};

/// Stresses of Eqs. 19-21 [Pa].
struct BondStress {
  double tau, sigma_t, sigma_c;
};

inline BondStress bond_stress(const BondGeometry& q, double h, double fn, double ft, double fz,
                              double mtw, double mbt, double mbz) {
  BondStress s;
  s.tau = std::sqrt(ft * ft + fz * fz) / q.S + std::fabs(mtw) * q.R / q.J;  // Eq. 19
  const double bend = std::fabs(mbt) * h / q.Ix + std::fabs(mbz) * q.R / q.Iz;  // lever h as printed
  s.sigma_t = -fn / q.S + bend;  // Eq. 20
  s.sigma_c = fn / q.S + bend;   // Eq. 21
  return s;
}

/// Eq. 22: the failure mode by the largest stress/strength ratio (None if intact).
inline FailureMode failure_mode(const BondType& t, const BondStress& s) {
  const double rt = s.sigma_t / t.tensile_strength, rc = s.sigma_c / t.compressive_strength,
               rs = s.tau / t.shear_strength;
  if (!(rt > 1.0 || rc > 1.0 || rs > 1.0)) return FailureMode::None;
  if (rt >= rc && rt >= rs) return FailureMode::Tension;
  if (rc >= rs) return FailureMode::Compression;
  return FailureMode::Shear;
}

struct ParallelBond {
  /// Fills bond p's precomputed constants (Bonds::kSn ..) from its geometry.
  static void prepare(Bonds& B, size_t p, const Grains& g, const BondType& type) {
    const Index i = B.a[p], j = B.b[p];
    const double h = B.h[p];
    const BondGeometry q = BondGeometry::make(type, g.r[i], g.r[j], h);
    B.kSn[p] = q.kn * q.S;
    B.kSt[p] = q.kt * q.S;
    B.kJ[p] = q.kt * q.J;
    B.kIx[p] = q.kn * q.Ix;
    B.kIz[p] = q.kn * q.Iz;
    B.invS[p] = 1.0 / q.S;
    B.RJ[p] = q.R / q.J;
    B.hIx[p] = h / q.Ix;
    B.RIz[p] = q.R / q.Iz;
    B.lfrac[p] = g.r[i] / (g.r[i] + g.r[j]);
  }

  /// Updates bond p's state (if `increment`), its forces/moments on both grains and its
  /// failure flag. zdot: vertical velocities of the grain centres (heave variant) or null.
  /// Needs prepare() after creation and after every re-sort.
  static void eval(Bonds& B, size_t p, const Grains& g, const Box& box, const BondType& type,
                   double gamma, double dt, Quasi3D q3d, const double* zdot, bool increment) {
    const Index i = B.a[p], j = B.b[p];
    double dx = g.x[j] - g.x[i], dy = g.y[j] - g.y[i];
    box.minimum_image(dx, dy);
    const double d = std::sqrt(dx * dx + dy * dy);
    const double nx = dx / d, ny = dy / d, tx = -ny, ty = nx;
    const double li = d * B.lfrac[p], lj = d - li;
    if (increment) {
      // relative velocity of j's bond point w.r.t. i's (Eqs. 14-15)
      const double rvx = g.vx[j] - g.vx[i], rvy = g.vy[j] - g.vy[i];
      const double du_n = rvx * nx + rvy * ny;
      const double du_t = rvx * tx + rvy * ty - (li * g.wz[i] + lj * g.wz[j]);
      const double dwx = g.wx[j] - g.wx[i], dwy = g.wy[j] - g.wy[i], dwz = g.wz[j] - g.wz[i];
      const double dw_n = dwx * nx + dwy * ny, dw_t = dwx * tx + dwy * ty;
      B.fn[p] = gamma * B.fn[p] - B.kSn[p] * dt * du_n;  // Eqs. 14-17
      B.ft[p] = gamma * B.ft[p] + B.kSt[p] * dt * du_t;
      if (q3d != Quasi3D::Planar) {
        double du_z = li * (g.wx[i] * tx + g.wy[i] * ty) + lj * (g.wx[j] * tx + g.wy[j] * ty);
        if (zdot) du_z += zdot[j] - zdot[i];
        B.fz[p] = gamma * B.fz[p] + B.kSt[p] * dt * du_z;
      }
      B.mtw[p] = gamma * B.mtw[p] + B.kJ[p] * dt * dw_n;
      B.mbt[p] = gamma * B.mbt[p] + B.kIx[p] * dt * dw_t;
      B.mbz[p] = gamma * B.mbz[p] + B.kIz[p] * dt * dwz;
    }
    const double fn = B.fn[p], ft = B.ft[p], fz = B.fz[p];
    const double mtw = B.mtw[p], mbt = B.mbt[p], mbz = B.mbz[p];
    // force on i: -f_n n + f_t t (in the plane); on j the negative
    B.fx[p] = -fn * nx + ft * tx;
    B.fy[p] = -fn * ny + ft * ty;
    // moment on i (Eq. 18): l_i f_t z - l_i f_z t + m_tw n + m_bt t + m_bz z
    const double own_x = mtw * nx + mbt * tx, own_y = mtw * ny + mbt * ty;
    B.mix[p] = -li * fz * tx + own_x;
    B.miy[p] = -li * fz * ty + own_y;
    B.miz[p] = li * ft + mbz;
    // on j: l_j f_t z - l_j f_z t - (m_tw n + m_bt t + m_bz z)
    B.mjx[p] = -lj * fz * tx - own_x;
    B.mjy[p] = -lj * fz * ty - own_y;
    B.mjz[p] = lj * ft - mbz;
    // Eqs. 19-21 with the precomputed section constants
    BondStress s;
    s.tau = std::sqrt(ft * ft + fz * fz) * B.invS[p] + std::fabs(mtw) * B.RJ[p];
    const double bend = std::fabs(mbt) * B.hIx[p] + std::fabs(mbz) * B.RIz[p];
    s.sigma_t = -fn * B.invS[p] + bend;
    s.sigma_c = fn * B.invS[p] + bend;
    B.failing[p] = static_cast<std::int8_t>(failure_mode(type, s));
  }
};

}  // namespace floes
