// Velocity Verlet for translation, Euler rotation (Eqs. 7-8, with the gyroscopic term) and tilt
// (SPEC.md §2): half kick, drift (x, theta, phi), forces, half kick.
#pragma once

#include "floes/state/Box.h"
#include "floes/state/Grains.h"

namespace floes {

struct VelocityVerlet {
  /// u += F/m h; omega from Eqs. 7-8 with the gyroscopic term evaluated explicitly with the
  /// velocities at the start of the kick. Prescribed velocities and angular velocities are skipped.
  static void kick(Grains& g, double h);
  /// x += u dt (wrapped into periodic boxes); theta += omega_h dt; phi += omega_z dt.
  static void drift(Grains& g, const Box& box, double dt);
};

}  // namespace floes
