// External forcing of the grains (SPEC.md §5): drag, Coriolis, waves. Applied per grain after the
// pair forces are gathered, so it keeps pair-first-then-gather determinism.
// (Owned by the forcing work: issue "Forcing and waves". With no terms set it adds nothing.)
#pragma once

#include "floes/state/Grains.h"

#include <vector>

namespace floes {

class Forcing {
 public:
  /// Adds the external forces and moments at time t [s] to g.fx, fy, mx, my, mz, using the
  /// current (half-step) velocities.
  void apply(Grains& g, double t) const { (void)g; (void)t; }
  /// The fastest forcing mode [rad/s] for the stable time step (e.g. the wave tilt mode); 0 if none.
  double fastest_rate(const Grains& g) const { (void)g; return 0.0; }
  /// Vertical velocity of the grain centres (the `heave` variant, SPEC.md §4), by storage
  /// position; zdot is sized by the caller and zero without waves.
  void heave_rate(const Grains& g, double t, std::vector<double>& zdot) const {
    (void)g; (void)t; (void)zdot;
  }
};

}  // namespace floes
