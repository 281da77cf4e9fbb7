// The common part of every grain-grain contact law (docs/model.md §3): normal spring-dashpot,
// tangential spring history with Coulomb cap. A law only supplies its coefficients
// (k_n, k_t, c_n, c_t) for an overlap; `resolve` does the rest. One templated pair loop runs any
// law (see Simulation::compute_contacts).
#pragma once

#include "floes/Parameters.h"
#include "floes/state/Material.h"

#include <cmath>
#include <string>
#include <vector>

namespace floes {

/// One parameter of a law: its entry in the parameter table (Parameters.cc, group = the law's name).
using LawParameter = Parameter;

/// What a law needs to know about one contact.
struct ContactGeometry {
  double delta;  // overlap r_i + r_j - d > 0 [m]
  double Rstar;  // effective radius [m]
  double mstar;  // effective mass [kg]
  double hc;     // contact thickness (hertz-disk: h_i + h_j) [m]
};

struct ContactCoefficients {
  double kn, kt;  // normal and tangential stiffness [N/m]
  double cn, ct;  // normal and tangential damping [N s/m]
};

/// The result for one pair: forces on i along n and t, and the new history.
struct ContactForce {
  double fn;  // normal force magnitude on i along -n (positive = repulsive) [N]
  double ft;  // tangential force on i along t [N]
};

/// Normal and tangential force of a contact with relative normal/tangential velocities vn, vt
/// (j w.r.t. i; vn < 0 approaching). Updates the spring history xi when `increment`.
/// Written without branches (every arm computed, then selected; the same bits as branches), so
/// that the grain-contact loop (ContactKernels.inc) vectorises across pairs.
FLOES_ALWAYS_INLINE ContactForce resolve(const ContactCoefficients& c, double delta, double vn,
                                         double vt, double mu, double dt, bool increment,
                                         bool limit_force, double& xi) {
  ContactForce f;
  const double fn = c.kn * delta - c.cn * vn;  // F_n,i = -(k_n delta - c_n v_n) n
  f.fn = limit_force && fn < 0.0 ? 0.0 : fn;
  const double hist = increment ? xi + vt * dt : xi;
  const double ft = c.kt * hist + c.ct * vt;
  const double cap = mu * std::fabs(f.fn);  // Eq. 10
  const bool slip = std::fabs(ft) > cap;
  const double ft_cap = std::copysign(cap, ft);
  const double hist_cap = ft_cap / c.kt;  // |k_t xi| = mu |F_n| (k_t = 0: no spring, xi = 0)
  f.ft = slip ? ft_cap : ft;
  if (increment) xi = slip ? (c.kt > 0.0 ? hist_cap : 0.0) : hist;
  return f;
}

/// One contact of `law` (grain-grain or grain-wall): its coefficients at the overlap, then
/// resolve(); the force on i, F = -f_n n + f_t t with t = z x n, into fx, fy.
template <class Law>
FLOES_ALWAYS_INLINE ContactForce contact_force(const Law& law, const ContactGeometry& geo,
                                  const PairMaterial& pm, double nx, double ny, double vn,
                                  double vt, double dt, bool increment, bool limit_force,
                                  double& xi, double& fx, double& fy) {
  const ContactCoefficients c = law.coefficients(geo, pm);
  const ContactForce f = resolve(c, geo.delta, vn, vt, pm.mu, dt, increment, limit_force, xi);
  const double tx = -ny, ty = nx;
  fx = -f.fn * nx + f.ft * tx;
  fy = -f.fn * ny + f.ft * ty;
  return f;
}

}  // namespace floes
