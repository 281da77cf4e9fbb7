// The branch-free sine and cosine (see FastMath.h), on a double or on GCC vector lanes. Included
// by FastMath.h (namespace floes::fastmath) and by WaveKernels.inc once per instruction set.
// NOLINT(build/header_guard): meant to be included several times.

/// m ? a : b, for a double or elementwise for GCC vector lanes (m from a comparison).
template <class M, class V>
FLOES_ALWAYS_INLINE V select(M m, V a, V b) {
  return m ? a : b;
}

/// a * b + c with two roundings (the default of sincos_t).
struct PlainMadd {
  template <class T>
  static FLOES_ALWAYS_INLINE T madd(const T& a, const T& b, const T& c) {
    return a * b + c;
  }
};

/// The sine's Taylor polynomial on [-pi/4, pi/4] at r (z = r^2), by Horner's rule: the first
/// neglected term is < 5e-17.
template <class T, class M>
FLOES_ALWAYS_INLINE T sin_poly(const T& r, const T& z) {
  const T zero{};
  T ps = M::madd(z, zero + (-1.0 / 1307674368000.0), zero + 1.0 / 6227020800.0);
  ps = M::madd(z, ps, zero + (-1.0 / 39916800.0));
  ps = M::madd(z, ps, zero + 1.0 / 362880.0);
  ps = M::madd(z, ps, zero + (-1.0 / 5040.0));
  ps = M::madd(z, ps, zero + 1.0 / 120.0);
  ps = M::madd(z, ps, zero + (-1.0 / 6.0));
  return M::madd(r * z, ps, r);
}

/// The cosine's Taylor polynomial on [-pi/4, pi/4] at z = r^2.
template <class T, class M>
FLOES_ALWAYS_INLINE T cos_poly(const T& z) {
  const T zero{};
  T pc = M::madd(z, zero + 1.0 / 20922789888000.0, zero + (-1.0 / 87178291200.0));
  pc = M::madd(z, pc, zero + 1.0 / 479001600.0);
  pc = M::madd(z, pc, zero + (-1.0 / 3628800.0));
  pc = M::madd(z, pc, zero + 1.0 / 40320.0);
  pc = M::madd(z, pc, zero + (-1.0 / 720.0));
  pc = M::madd(z, pc, zero + 1.0 / 24.0);
  return M::madd(z * z, pc, 1.0 - 0.5 * z);
}

/// Below this |x| the reduction of sincos_t() is the identity (the nearest multiple of pi/2 is
/// +0, so r = x and the quadrant is 0: 0.78 * 2/pi < 1/2), and sincos_small_t() and
/// sin_small_t() give its bits with a third of the operations.
constexpr double kSinCosSmall = 0.78;

/// sin and cos of x for |x| < kSinCosSmall: the same bits as sincos_t (not checked here).
template <class T, class M = PlainMadd>
FLOES_ALWAYS_INLINE void sincos_small_t(const T& x, T& s, T& c) {
  const T z = x * x;
  s = sin_poly<T, M>(x, z);
  c = cos_poly<T, M>(z);
}

/// sin x for |x| < kSinCosSmall: the same bits as sincos_t's sine (not checked here).
template <class T, class M = PlainMadd>
FLOES_ALWAYS_INLINE T sin_small_t(const T& x) {
  return sin_poly<T, M>(x, x * x);
}

/// sin and cos of x for |x| <= kSinCosMax, to about 1-2 ulp, on a double or on lanes (the same
/// operations either way). Written without branches and library calls so that it vectorises.
/// M::madd(a, b, c) is a * b + c: PlainMadd, or a fused multiply-add where the caller has one
/// that gives the same bits on every target.
template <class T, class M = PlainMadd>
FLOES_ALWAYS_INLINE void sincos_t(T x, T& s, T& c) {
  constexpr double kTwoOverPi = 0.6366197723675814;
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: (v + kRound) - kRound = rint(v)
  constexpr double kP1 = 1.5707963267341256;     // pi/2 = kP1 + kP2 + kP3 (+ 1e-37)
  constexpr double kP2 = 6.077100506303966e-11;
  constexpr double kP3 = 2.0222662487959506e-21;
  const T q = (x * kTwoOverPi + kRound) - kRound;  // nearest multiple of pi/2
  const T r = ((x - q * kP1) - q * kP2) - q * kP3;  // r in [-pi/4, pi/4]
  const T z = r * r;
  const T sp = sin_poly<T, M>(r, z);
  const T cp = cos_poly<T, M>(z);
  // quadrant q mod 4 as a value in {-2, -1, 0, 1, 2}
  const T q4 = q - 4.0 * ((q * 0.25 + kRound) - kRound);
  const auto odd = (q4 == 1.0) | (q4 == -1.0);
  const T ss = select(odd, cp, sp);
  const T cc = select(odd, sp, cp);
  s = select((q4 > 1.5) | (q4 < -0.5), -ss, ss);  // quadrants 2, -2, -1
  c = select((q4 > 0.5) | (q4 < -1.5), -cc, cc);  // quadrants 1, 2, -2
}
