// Small math kernels for the wave forcing: a branch-free sine/cosine that compilers vectorise
// (no library call inside the loop) and the disk-average factor 2 J1(z)/z.
//
// Both are IEEE-reproducible (no fast-math, no contraction): the same inputs give the same bits
// on every thread and, for a given build, on every machine.
#pragma once

#include <cmath>
#include <vector>

namespace floes::fastmath {

/// |x| up to which sincos() is accurate (Cody-Waite reduction with a 3-part pi/2 whose first two
/// parts have 33 significant bits, so that q * part is exact for |q| < 2^20). Beyond it callers
/// must use std::sin / std::cos.
constexpr double kSinCosMax = 1.0e6;

/// sin and cos of x for |x| <= kSinCosMax, to about 1-2 ulp. Written without branches and
/// library calls so that a loop over it vectorises.
inline void sincos(double x, double& s, double& c) {
  constexpr double kTwoOverPi = 0.6366197723675814;
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: (v + kRound) - kRound = rint(v)
  constexpr double kP1 = 1.5707963267341256;     // pi/2 = kP1 + kP2 + kP3 (+ 1e-37)
  constexpr double kP2 = 6.077100506303966e-11;
  constexpr double kP3 = 2.0222662487959506e-21;
  const double q = (x * kTwoOverPi + kRound) - kRound;  // nearest multiple of pi/2
  const double r = ((x - q * kP1) - q * kP2) - q * kP3;  // r in [-pi/4, pi/4]
  const double z = r * r;
  // Taylor series on [-pi/4, pi/4]: the first neglected terms are < 5e-17.
  const double sp =
      r + r * z *
              (-1.0 / 6.0 +
               z * (1.0 / 120.0 +
                    z * (-1.0 / 5040.0 +
                         z * (1.0 / 362880.0 +
                              z * (-1.0 / 39916800.0 +
                                   z * (1.0 / 6227020800.0 + z * (-1.0 / 1307674368000.0)))))));
  const double cp =
      1.0 - 0.5 * z +
      z * z *
          (1.0 / 24.0 +
           z * (-1.0 / 720.0 +
                z * (1.0 / 40320.0 +
                     z * (-1.0 / 3628800.0 +
                          z * (1.0 / 479001600.0 +
                               z * (-1.0 / 87178291200.0 + z * (1.0 / 20922789888000.0)))))));
  // quadrant q mod 4 as a value in {-2, -1, 0, 1, 2}
  const double q4 = q - 4.0 * ((q * 0.25 + kRound) - kRound);
  const bool odd = (q4 == 1.0) | (q4 == -1.0);
  const double ss = odd ? cp : sp;
  const double cc = odd ? sp : cp;
  s = (q4 > 1.5) | (q4 < -0.5) ? -ss : ss;  // quadrants 2, -2, -1
  c = (q4 > 0.5) | (q4 < -1.5) ? -cc : cc;  // quadrants 1, 2, -2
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
    const double t = u - k;
    const double f0 = f_[k], f1 = f_[k + 1];
    const double d0 = d_[k], d1 = d_[k + 1];  // derivatives times the node spacing
    const double t2 = t * t, t3 = t2 * t;
    return (2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * d0 + (-2 * t3 + 3 * t2) * f1 +
           (t3 - t2) * d1;
  }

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
