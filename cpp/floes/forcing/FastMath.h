// Small math kernels for the wave forcing: a branch-free sine/cosine that compilers vectorise
// (no library call inside the loop) and the disk-average factor 2 J1(z)/z.
//
// Both are IEEE-reproducible (no fast-math, no contraction): the same inputs give the same bits
// on every thread and, for a given build, on every machine.
#pragma once

#include "floes/forcing/Simd.h"

#include <cmath>
#include <vector>

namespace floes::fastmath {

/// |x| up to which sincos() is accurate (Cody-Waite reduction with a 3-part pi/2 whose first two
/// parts have 33 significant bits, so that q * part is exact for |q| < 2^20). Beyond it callers
/// must use std::sin / std::cos.
constexpr double kSinCosMax = 1.0e6;

// select(), sincos_t() and its small-argument forms: the sine and cosine on a double or on vector lanes. The wave kernels
// include the same text once per instruction set (inside their namespace, so that the vector
// code is compiled for that target, not lowered for the baseline before inlining).
#include "floes/forcing/SinCos.inc"

/// sin and cos of a double (|x| <= kSinCosMax).
FLOES_ALWAYS_INLINE void sincos(double x, double& s, double& c) { sincos_t<double>(x, s, c); }
/// The same bits for |x| < kSinCosSmall, a third of the work (no reduction).
FLOES_ALWAYS_INLINE void sincos_small(double x, double& s, double& c) {
  sincos_small_t<double>(x, s, c);
}

/// The disk average of a plane wave over a disk of radius r: 2 J1(z)/z with z = k r (1 at z = 0).
/// A cubic Hermite table on [0, kZMax] built once from std::cyl_bessel_j (error < 2e-12),
/// std::cyl_bessel_j beyond.
class DiskFactor {
 public:
  static constexpr double kZMax = 32.0;
  static constexpr int kPerUnit = 256;  // nodes per unit of z

  static const DiskFactor& instance() {
    static const DiskFactor table;
    return table;
  }

  /// Exact (library) value, for tests and for z beyond the table.
  static double exact(double z) {
    if (z == 0.0) return 1.0;
    return 2.0 * std::cyl_bessel_j(1.0, z) / z;
  }

  /// Table value; z >= 0.
  double operator()(double z) const {
    if (!(z < kZMax)) return exact(z);
    const double u = z * kPerUnit;
    const int k = static_cast<int>(u);
    return hermite(u - k, f_[k], f_[k + 1], d_[k], d_[k + 1]);
  }

  /// The cubic Hermite interpolant at t in [0, 1] between nodes (f0, d0) and (f1, d1), the
  /// derivatives times the node spacing (on a double or on vector lanes: the same operations).
  template <class T>
  static FLOES_ALWAYS_INLINE T hermite(const T& t, const T& f0, const T& f1, const T& d0,
                                       const T& d1) {
    const T t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * d0 + (-2 * t3 + 3 * t2) * f1 +
           (t3 - t2) * d1;
  }
  /// The node values and scaled derivatives (kZMax kPerUnit + 2 of each).
  const double* values() const { return f_.data(); }
  const double* derivatives() const { return d_.data(); }

 private:
  DiskFactor() {
    const int n = static_cast<int>(kZMax) * kPerUnit + 2;
    f_.resize(n);
    d_.resize(n);
    const double h = 1.0 / kPerUnit;
    for (int k = 0; k < n; ++k) {
      const double z = k * h;
      f_[k] = exact(z);
      // d/dz (2 J1(z)/z) = -2 J2(z)/z
      d_[k] = z == 0.0 ? 0.0 : -2.0 * std::cyl_bessel_j(2.0, z) / z * h;
    }
  }
  std::vector<double> f_, d_;
};

}  // namespace floes::fastmath
