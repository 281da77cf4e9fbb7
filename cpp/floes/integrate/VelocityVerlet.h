// Velocity Verlet for translation, Euler rotation (Eqs. 7-8, with the gyroscopic term) and tilt
// (docs/model.md §2): half kick, drift (x, theta, phi), forces, half kick.
#pragma once

#include "floes/state/Box.h"
#include "floes/state/Grains.h"

namespace floes {

struct VelocityVerlet {
  /// u += F/m h; omega from Eqs. 7-8 with the gyroscopic term evaluated explicitly with the
  /// velocities at the start of the kick. Prescribed velocities and angular velocities are skipped.
  /// Returns false if a velocity became non-finite.
  static bool kick(Grains& g, double h);
  /// x += u dt (wrapped into periodic boxes); theta += omega_h dt; phi += omega_z dt.
  /// With reference positions (x0, y0: the last neighbour-list build) it also tells whether some
  /// grain moved farther than sqrt(limit2) from them: returns kMoved | kNonFinite bits.
  static int drift(Grains& g, const Box& box, double dt, const double* x0 = nullptr,
                   const double* y0 = nullptr, double limit2 = 0.0);
  static constexpr int kMoved = 1, kNonFinite = 2;
};

}  // namespace floes
