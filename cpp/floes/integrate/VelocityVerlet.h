// Velocity Verlet for translation, Euler rotation (Eqs. 7-8, with the gyroscopic term) and tilt
// (docs/model.md §2): half kick, drift (x, theta, phi), forces, half kick.
#pragma once

#include "floes/state/Box.h"
#include "floes/state/Grains.h"

#include <cstdint>

namespace floes {

struct VelocityVerlet {
  /// u += F/m h; omega from Eqs. 7-8 with the gyroscopic term evaluated explicitly with the
  /// velocities at the start of the kick. Prescribed velocities and angular velocities are skipped.
  /// Returns false if a velocity became non-finite. `in_plane` (here and below): the grains'
  /// omega_1, omega_2, theta_1, theta_2, M_1 and M_2 are all +0 and stay so (no force component
  /// tilts, Simulation::run): they are left as they are, which gives the same bits as integrating
  /// them (docs/design.md, "In-plane runs").
  static bool kick(Grains& g, double h, bool in_plane = false);
  /// x += u dt (wrapped into periodic boxes); theta += omega_h dt; phi += omega_z dt.
  /// With reference positions (x0, y0: the last neighbour-list build) it also tells whether some
  /// grain moved farther than sqrt(limit2) from them: returns kMoved | kNonFinite bits.
  static int drift(Grains& g, const Box& box, double dt, const double* x0 = nullptr,
                   const double* y0 = nullptr, double limit2 = 0.0);
  /// The first half kick, the prescribed values at the half step and the drift in one pass over
  /// the grains: the same operations per grain as kick(g, h), then setting the prescribed
  /// velocities (Simulation::apply_prescribed), then drift(), so the same bits. `set`: per
  /// prescribed group, its velocity (u_x, u_y) and angular velocity (omega_1, omega_2, omega_z)
  /// to set and whether omega is set (5 doubles and a flag per group); null without groups.
  static int kick_drift(Grains& g, const Box& box, double h, double dt, const double* set,
                        const std::uint8_t* set_omega, const double* x0, const double* y0,
                        double limit2, bool in_plane = false);
  /// The second half kick of one step, its prescribed values (`set_now`), then kick_drift() of
  /// the next step (`set_next`) in one pass over the grains: the same operations per grain as
  /// kick(), setting the prescribed velocities, kick_drift() in turn, so the same bits. A grain
  /// whose velocities after the first kick are not finite is left there (for check_finite's
  /// message). Returns false if some grain was; `flags`: kick_drift()'s result.
  static bool kick_kick_drift(Grains& g, const Box& box, double h, double dt,
                              const double* set_now, const double* set_next,
                              const std::uint8_t* set_omega, const double* x0, const double* y0,
                              double limit2, int& flags, bool in_plane = false);
  static constexpr int kMoved = 1, kNonFinite = 2;
};

}  // namespace floes
