// The domain: unbounded, or periodic along either axis (docs/model.md §1).
#pragma once

#include "floes/common.h"

#include <cmath>
#include <limits>

namespace floes {

struct Box {
  bool bounded = false;           // false: unbounded plane (lo, hi unused)
  double lo[2] = {0.0, 0.0};      // [m]
  double hi[2] = {0.0, 0.0};      // [m]
  bool periodic[2] = {false, false};

  double length(int k) const { return hi[k] - lo[k]; }
  bool any_periodic() const { return bounded && (periodic[0] || periodic[1]); }

  void validate() const;

  /// Minimum-image displacement along periodic axes (exact negation symmetric: f(-d) = -f(d)).
  void minimum_image(double& dx, double& dy) const {
    if (!bounded) return;
    if (periodic[0]) dx = periodic_delta(dx, length(0));
    if (periodic[1]) dy = periodic_delta(dy, length(1));
  }

  /// The minimum image of a displacement d along an axis of length L (L = infinity: not
  /// periodic, d is returned). Both arms are computed and then selected, so that the pair loops
  /// that call it vectorise: under -ftrapping-math (the default) the compiler may not speculate
  /// a division, so a conditional one would keep a loop scalar. The same bits as the branches.
  static FLOES_ALWAYS_INLINE double periodic_delta(double d, double L) {
    const double h = 0.5 * L;
    const double up = d - L * std::floor((d + h) / L), down = d + L * std::floor((h - d) / L);
    return d > h ? up : (d < -h ? down : d);
  }

  /// The minimum image of a displacement d = x_j - x_i between two positions inside a periodic
  /// axis of length L (so |d| < L; any |d| < 1.5 L will do), without a division: d - L where
  /// d > L/2, d + L where d < -L/2, else d. In that range periodic_delta's floor is 1 in the
  /// arm it selects, so both give the same bits (L = infinity: d is returned). The pair loops
  /// use it: the drift wraps every position into the box (VelocityVerlet), and grains and
  /// states are refused outside it, so every pair of stored positions qualifies.
  static FLOES_ALWAYS_INLINE double near_image(double d, double L) {
    const double h = 0.5 * L;
    return d > h ? d - L : (d < -h ? d + L : d);
  }

  /// The periodic length along axis k, infinity along an open axis (for periodic_delta).
  double period(int k) const {
    return bounded && periodic[k] ? length(k) : std::numeric_limits<double>::infinity();
  }

  /// Puts a position back into [lo, hi) along periodic axes.
  void wrap(double& x, double& y) const {
    if (!bounded) return;
    if (periodic[0]) x = wrap_axis(x, lo[0], length(0));
    if (periodic[1]) y = wrap_axis(y, lo[1], length(1));
  }

  /// A coordinate put back into [lo, lo + L) along a periodic axis of length L. Every arm is
  /// computed and then selected (no branch), so that the vectorised drift (KickKernels.inc)
  /// uses it too.
  static FLOES_ALWAYS_INLINE double wrap_axis(double x, double lo, double L) {
    const double y0 = x - L * std::floor((x - lo) / L);
    const double y1 = y0 >= lo + L ? y0 - L : y0;  // round-off at the upper edge
    const double y = y1 < lo ? lo : y1;
    return x >= lo && x < lo + L ? x : y;
  }
};

}  // namespace floes
