// The wave kernels (see Waves.h): compiled once per instruction set by Waves.cc through
// SimdVariants.inc (see Simd.h), inside a namespace named FLOES_ISA.
//
// The kernels are vectorised across grains: each is written once on a type T that is either a
// double (one grain) or vdouble (kLanes grains, one per lane: FLOES_LANES, the width of the
// instruction set's registers). Lanes never mix and every operation is elementwise IEEE (no
// contraction, no reassociation; fused multiply-adds only where written, correctly rounded on
// every target), so a grain's result is the same bits whatever the instruction set, whichever
// grains share its lanes and however the grains are split among threads.
// NOLINT(build/header_guard): meant to be included several times.

namespace FLOES_ISA {

#include "floes/forcing/SinCos.inc"

constexpr int kLanes = FLOES_LANES;
typedef double vdouble __attribute__((vector_size(kLanes * sizeof(double))));
typedef decltype(vdouble{} < vdouble{}) vmask;  // a comparison's lanes

/// Two registers of lanes as one value. block() evaluates kWide = 2 kLanes grains at a time so
/// that the long dependent chains of the kernels (the sine's polynomials, the lattice's
/// recurrences over frequencies) of two registers interleave instead of waiting on each
/// other's latency. Every operation is the same elementwise operation on each register: a
/// grain's bits do not depend on which of the two registers holds it.
constexpr int kWide = 2 * kLanes;
struct wmask {
  vmask a, b;
};
struct wdouble {
  vdouble a, b;
  FLOES_ALWAYS_INLINE double get(int l) const { return l < kLanes ? a[l] : b[l - kLanes]; }
  FLOES_ALWAYS_INLINE void set(int l, double v) {
    if (l < kLanes) a[l] = v;
    else b[l - kLanes] = v;
  }
};
#define FLOES_WIDE_OP(op)                                                                  \
  FLOES_ALWAYS_INLINE wdouble operator op(const wdouble& x, const wdouble& y) {            \
    return {x.a op y.a, x.b op y.b};                                                       \
  }                                                                                        \
  FLOES_ALWAYS_INLINE wdouble operator op(const wdouble& x, double y) {                    \
    return {x.a op y, x.b op y};                                                           \
  }                                                                                        \
  FLOES_ALWAYS_INLINE wdouble operator op(double x, const wdouble& y) {                    \
    return {x op y.a, x op y.b};                                                           \
  }                                                                                        \
  FLOES_ALWAYS_INLINE wdouble& operator op##=(wdouble& x, const wdouble& y) {              \
    x.a = x.a op y.a;                                                                      \
    x.b = x.b op y.b;                                                                      \
    return x;                                                                              \
  }
FLOES_WIDE_OP(+)
FLOES_WIDE_OP(-)
FLOES_WIDE_OP(*)
FLOES_WIDE_OP(/)
#undef FLOES_WIDE_OP
#define FLOES_WIDE_CMP(op)                                                                 \
  FLOES_ALWAYS_INLINE wmask operator op(const wdouble& x, double y) {                      \
    return {x.a op y, x.b op y};                                                           \
  }
FLOES_WIDE_CMP(<)
FLOES_WIDE_CMP(>)
FLOES_WIDE_CMP(==)
#undef FLOES_WIDE_CMP
FLOES_ALWAYS_INLINE wdouble operator-(const wdouble& x) { return {-x.a, -x.b}; }
FLOES_ALWAYS_INLINE wmask operator|(const wmask& x, const wmask& y) { return {x.a | y.a, x.b | y.b}; }
FLOES_ALWAYS_INLINE wmask operator&(const wmask& x, const wmask& y) { return {x.a & y.a, x.b & y.b}; }
FLOES_ALWAYS_INLINE wdouble select(const wmask& m, const wdouble& x, const wdouble& y) {
  return {m.a ? x.a : y.a, m.b ? x.b : y.b};
}

/// Fused multiply-adds, rounded once: the same bits on every target (the instruction in the SIMD
/// variants, std::fma in the baseline; simd::fma), so the kernels may use them and still agree
/// bitwise.
FLOES_ALWAYS_INLINE double fmadd(double a, double b, double c) { return simd::fma(a, b, c); }
FLOES_ALWAYS_INLINE double fmsub(double a, double b, double c) { return simd::fma(a, b, -c); }
FLOES_ALWAYS_INLINE vdouble fmadd(const vdouble& a, const vdouble& b, const vdouble& c) {
  return FLOES_FMADD(a, b, c);
}
FLOES_ALWAYS_INLINE vdouble fmsub(const vdouble& a, const vdouble& b, const vdouble& c) {
  return FLOES_FMADD(a, b, -c);  // negation is exact
}
FLOES_ALWAYS_INLINE wdouble fmadd(const wdouble& x, const wdouble& y, const wdouble& z) {
  return {fmadd(x.a, y.a, z.a), fmadd(x.b, y.b, z.b)};
}
FLOES_ALWAYS_INLINE wdouble fmsub(const wdouble& x, const wdouble& y, const wdouble& z) {
  return {fmsub(x.a, y.a, z.a), fmsub(x.b, y.b, z.b)};
}
struct FusedMadd {
  template <class T>
  static FLOES_ALWAYS_INLINE T madd(const T& a, const T& b, const T& c) {
    return fmadd(a, b, c);
  }
};

/// The vectorisable sine and cosine (|x| <= kSinCosMax). sc_r and sin_r take the radius
/// factors' arguments (k r, k_x r, ...): here any, in FastTrigSmallR below kSinCosSmall.
struct FastTrig {
  template <class T>
  static FLOES_ALWAYS_INLINE void sc(const T& x, T& s, T& c) {
    sincos_t<T, FusedMadd>(x, s, c);  // this target's copy
  }
  template <class T>
  static FLOES_ALWAYS_INLINE void sc_r(const T& x, T& s, T& c) {
    sincos_t<T, FusedMadd>(x, s, c);
  }
  template <class T>
  static FLOES_ALWAYS_INLINE T sin_r(const T& x) {
    T s, c;
    sincos_t<T, FusedMadd>(x, s, c);
    return s;
  }
};

/// FastTrig where every radius factor's argument is below kSinCosSmall (the grains of a block
/// small against the shortest wave: block() checks k r): the same bits without the reduction.
struct FastTrigSmallR : FastTrig {
  template <class T>
  static FLOES_ALWAYS_INLINE void sc_r(const T& x, T& s, T& c) {
    sincos_small_t<T, FusedMadd>(x, s, c);
  }
  template <class T>
  static FLOES_ALWAYS_INLINE T sin_r(const T& x) {
    return sin_small_t<T, FusedMadd>(x);
  }
};

/// The library's (any x), for the rare grain far from the origin.
struct LibTrig {
  static FLOES_ALWAYS_INLINE void sc(double x, double& s, double& c) {
    s = std::sin(x);
    c = std::cos(x);
  }
  static FLOES_ALWAYS_INLINE void sc_r(double x, double& s, double& c) { sc(x, s, c); }
  static FLOES_ALWAYS_INLINE double sin_r(double x) { return std::sin(x); }
};

/// The disk factor 2 J1(z)/z (a table lookup per lane).
FLOES_ALWAYS_INLINE void disk_factor(const fastmath::DiskFactor& J, double z, double& out) {
  out = J(z);
}
/// v[idx[l]] per lane (idx >= 0): the target's gather instruction where it has one.
FLOES_ALWAYS_INLINE vdouble gather(const double* v, const vdouble& idx) {
#if FLOES_LANES == 8
  // the masked forms: no undefined sources
  const __m256i k = _mm512_maskz_cvttpd_epi32(0xFF, (__m512d)idx);
  return (vdouble)_mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xFF, k, v, 8);
#elif FLOES_LANES == 4
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));  // the masked form: no
  return (vdouble)_mm256_mask_i32gather_pd(_mm256_setzero_pd(), v,   // undefined source
                                           _mm256_cvttpd_epi32((__m256d)idx), all, 8);
#else
  vdouble out;
  for (int l = 0; l < kLanes; ++l) out[l] = v[static_cast<int>(idx[l])];
  return out;
#endif
}

/// Whether every lane of a comparison's result is true (NaN lanes compare false).
FLOES_ALWAYS_INLINE bool all_lanes(const vmask& m) {
#if FLOES_LANES == 8
  return _mm512_movepi64_mask((__m512i)m) == 0xFF;
#elif FLOES_LANES == 4
  return _mm256_movemask_pd(_mm256_castsi256_pd((__m256i)m)) == 0xF;
#else
  return m[0] != 0 && m[1] != 0;
#endif
}
FLOES_ALWAYS_INLINE bool all_lanes(const wmask& w) { return all_lanes(vmask(w.a & w.b)); }

/// Lane l of one register or of two.
FLOES_ALWAYS_INLINE double lane(const vdouble& v, int l) { return v[l]; }
FLOES_ALWAYS_INLINE double lane(const wdouble& v, int l) { return v.get(l); }
FLOES_ALWAYS_INLINE void set_lane(vdouble& v, int l, double x) { v[l] = x; }
FLOES_ALWAYS_INLINE void set_lane(wdouble& v, int l, double x) { v.set(l, x); }

/// The table's lookup on lanes: the same operations as DiskFactor::operator() per lane; lanes
/// beyond the table take the library's Bessel function.
FLOES_ALWAYS_INLINE void disk_factor(const fastmath::DiskFactor& J, const vdouble& z,
                                     vdouble& out) {
  using DF = fastmath::DiskFactor;
  const auto in = z < DF::kZMax;
  const vdouble u = select(in, z * static_cast<double>(DF::kPerUnit), vdouble{});
  vdouble k;  // trunc(u) >= 0, as the scalar lookup's static_cast<int>
  for (int l = 0; l < kLanes; ++l) k[l] = static_cast<double>(static_cast<int>(u[l]));
  const double* f = J.values();
  const double* d = J.derivatives();
  out = DF::hermite<vdouble>(u - k, gather(f, k), gather(f + 1, k), gather(d, k),
                             gather(d + 1, k));
  for (int l = 0; l < kLanes; ++l)
    if (!(z[l] < DF::kZMax)) out[l] = DF::exact(z[l]);
}
FLOES_ALWAYS_INLINE void disk_factor(const fastmath::DiskFactor& J, const wdouble& z,
                                     wdouble& out) {
  disk_factor(J, z.a, out.a);
  disk_factor(J, z.b, out.b);
}

// ------------------------------------------------------------------ lattice path

/// (zr + i zi) = (qr + i qi)^m, m >= 1, by binary powering (about 2 log2 m products).
template <class T>
FLOES_ALWAYS_INLINE void cpow(const T& qr, const T& qi, long m, T& zr, T& zi) {
  T br = qr, bi = qi;
  long e = m;
  for (; !(e & 1); e >>= 1) {  // the trailing zero bits: squarings
    const T t = br * br - bi * bi;
    bi = 2.0 * br * bi;
    br = t;
  }
  zr = br;
  zi = bi;
  for (e >>= 1; e != 0; e >>= 1) {
    const T t = br * br - bi * bi;
    bi = 2.0 * br * bi;
    br = t;
    if (e & 1) {
      const T u = zr * br - zi * bi;
      zi = zr * bi + zi * br;
      zr = u;
    }
  }
}

/// exp(i k0 v) and exp(i dk v): two sines, or one and a power when k0 = m dk. Radius: v is a
/// radius factor's argument (Trig::sc_r).
template <class T, class Trig, bool Radius = false>
FLOES_ALWAYS_INLINE void first_terms(const WaveKernelData& K, const T& v, T& zr, T& zi, T& qr,
                                     T& qi) {
  if constexpr (Radius) Trig::sc_r(K.dk * v, qi, qr);
  else Trig::sc(K.dk * v, qi, qr);
  if (K.m > 0) cpow(qr, qi, K.m, zr, zi);
  else if constexpr (Radius) Trig::sc_r(K.k0 * v, zi, zr);
  else Trig::sc(K.k0 * v, zi, zr);
}

/// Spectra on a wavenumber lattice k_f = k0 + f dk (f < nf) times nd directions (c_d, s_d):
/// per grain and direction, exp(i k_f s) (s = x c_d + y s_d) follows from its first term by
/// complex multiplication, and for the diameter slope sin(k_f c_d r) and sin(k_f s_d r) by the
/// Chebyshev recurrence sin(k_{f+1} b) = 2 cos(dk b) sin(k_f b) - sin(k_{f-1} b) (absolute
/// error below 1e-12 for 20 or so terms, whatever dk b). A few sines per direction (half as
/// many when k0 = m dk, as Waves.jonswap lays the lattice out), a few products per component. G: scratch of 4 nf T. out: s1, s2, ux, uy, zdot.
template <class T, class Trig, bool Disk, bool Slope, bool Current, bool Heave>
void lattice(const WaveKernelData& K, const T& x, const T& y, const T& r, T* __restrict G,
             T* __restrict out) {
  const size_t nd = K.nd, nf = K.nf;
  constexpr bool kXY = Slope && !Disk;  // the diameter slope needs exp(i k_f c_d r), ...s_d r
  T* __restrict KG = G + nf;            // k_f G_f            (disk slope)
  T* __restrict HG = G + 2 * nf;        // omega_f coth_f G_f (current)
  T* __restrict WG = G + 3 * nf;        // omega_f G_f        (heave)
  // the averaging factor per frequency: diameter sin(k_f r)/(k_f r), disk 2 J1(k_f r)/(k_f r)
  if constexpr (Disk) {
    const auto& J = fastmath::DiskFactor::instance();
    for (size_t f = 0; f < nf; ++f) disk_factor(J, K.kf[f] * r, G[f]);
  } else if constexpr (Current || Heave) {
    T ps, pc, qs, qc;
    first_terms<T, Trig, true>(K, r, pc, ps, qc, qs);
    const T inv_r = 1.0 / r;  // products, not divisions, per frequency
    for (size_t f = 0; f < nf; ++f) {
      G[f] = (ps * inv_r) * K.inv_kf[f];
      const T npc = pc * qc - ps * qs;
      ps = pc * qs + ps * qc;
      pc = npc;
    }
  }
  for (size_t f = 0; f < nf; ++f) {
    if constexpr (Disk && Slope) KG[f] = K.kf[f] * G[f];
    if constexpr (Current) HG[f] = (K.wf[f] * K.cothf[f]) * G[f];
    if constexpr (Heave) WG[f] = K.wf[f] * G[f];
  }
  T s1{}, s2{}, ux{}, uy{}, z1{}, z2{};
  for (size_t d = 0; d < nd; ++d) {
    const double cd = K.cd[d], sd = K.sd[d];
    const T s = x * cd + y * sd;
    T zr, zi, qr, qi;  // exp(i k0 s), exp(i dk s)
    first_terms<T, Trig>(K, s, zr, zi, qr, qi);
    // sin(k_f a) for a = c_d r, s_d r: X1 the current term, X0 the previous, CX = 2 cos(dk a)
    T X0{}, X1{}, CX{}, Y0{}, Y1{}, CY{};
    if constexpr (kXY) {
      const T a = cd * r, b = sd * r;
      T sa, ca, sq, cq;
      first_terms<T, Trig, true>(K, a, ca, sa, cq, sq);
      X1 = sa;
      X0 = sa * cq - ca * sq;  // sin(k_{-1} a)
      CX = 2.0 * cq;
      first_terms<T, Trig, true>(K, b, ca, sa, cq, sq);
      Y1 = sa;
      Y0 = sa * cq - ca * sq;
      CY = 2.0 * cq;
    }
    T A1{}, A2{}, U{}, Z1{}, Z2{};
    for (size_t f = 0; f < nf; ++f) {
      const T Pr = T{} + K.pr[f * nd + d], Pi = T{} + K.pi[f * nd + d];  // a exp(i(phi - w t))
      const T wr = fmsub(zr, Pr, zi * Pi);  // a cos(psi)
      const T wi = fmadd(zr, Pi, zi * Pr);  // a sin(psi)
      if constexpr (kXY) {
        A1 = fmadd(wi, X1, A1);  // a sin(psi) sin(k_f c_d r)
        A2 = fmadd(wi, Y1, A2);
        const T nx = fmsub(CX, X1, X0);
        X0 = X1;
        X1 = nx;
        const T ny = fmsub(CY, Y1, Y0);
        Y0 = Y1;
        Y1 = ny;
      }
      if constexpr (Disk && Slope) A1 = fmadd(wi, KG[f], A1);
      if constexpr (Current) U = fmadd(wr, HG[f], U);
      if constexpr (Heave) {
        Z1 = fmadd(wi, WG[f], Z1);
        Z2 = fmadd(wr, G[f], Z2);
      }
      const T nzr = fmsub(zr, qr, zi * qi);
      zi = fmadd(zr, qi, zi * qr);
      zr = nzr;
    }
    if constexpr (kXY) {
      s1 += A1;
      s2 += A2;
    } else if constexpr (Slope) {
      s1 += cd * A1;
      s2 += sd * A1;
    }
    if constexpr (Current) {
      ux += cd * U;
      uy += sd * U;
    }
    if constexpr (Heave) {
      z1 += Z1;
      z2 += Z2;
    }
  }
  // slope: diameter -(1/r) sum a sin(psi) sin(k_x r); disk -sum a k_x sin(psi) J(kr)
  T sscale;
  if constexpr (Disk) sscale = T{} - K.S;
  else sscale = (-K.S) / r;
  out[0] = sscale * s1;
  out[1] = sscale * s2;
  out[2] = K.S * ux;
  out[3] = K.S * uy;
  out[4] = K.S * z1 + K.dS * z2;
}

// ------------------------------------------------------------------ direct path

/// Any list of components: per grain and component the phase's sine and cosine and the radius
/// factors Fx, Fy (slope: diameter sin(k_x r)/r, sin(k_y r)/r; disk k_x J, k_y J) and G
/// (current and heave: diameter sin(kr)/(kr), disk J = 2 J1(kr)/(kr)). No division per
/// component: 1/r per grain and 1/k per component (divisions cost ten products in SIMD).
template <class T, class Trig, bool Disk, bool Slope, bool Current, bool Heave>
void direct(const WaveKernelData& K, const T& x, const T& y, const T& r, T* __restrict out) {
  const size_t n = K.n;
  [[maybe_unused]] const fastmath::DiskFactor* J =
      Disk ? &fastmath::DiskFactor::instance() : nullptr;
  [[maybe_unused]] const T inv_r = 1.0 / r;  // products, not divisions, per component
  T s1{}, s2{}, ux{}, uy{}, z1{}, z2{};
  for (size_t j = 0; j < n; ++j) {  // fixed order
    T S, C;
    Trig::sc(K.kx[j] * x + K.ky[j] * y + K.c[j], S, C);
    T Fx{}, Fy{}, Gk{};
    if constexpr (Disk) {
      disk_factor(*J, K.k[j] * r, Gk);
      Fx = K.kx[j] * Gk;
      Fy = K.ky[j] * Gk;
    } else {
      if constexpr (Slope) {
        Fx = Trig::sin_r(K.kx[j] * r) * inv_r;
        Fy = Trig::sin_r(K.ky[j] * r) * inv_r;
      }
      if constexpr (Current || Heave) Gk = (Trig::sin_r(K.k[j] * r) * inv_r) * K.inv_k[j];
    }
    if constexpr (Slope) {
      const T as = K.a[j] * S;
      s1 += as * Fx;
      s2 += as * Fy;
    }
    if constexpr (Current) {
      const T u = K.orb[j] * C * Gk;
      ux += u * K.ux[j];
      uy += u * K.uy[j];
    }
    if constexpr (Heave) {
      z1 += K.a[j] * K.w[j] * S * Gk;
      z2 += K.a[j] * C * Gk;
    }
  }
  out[0] = -K.S * s1;
  out[1] = -K.S * s2;
  out[2] = K.S * ux;
  out[3] = K.S * uy;
  out[4] = K.S * z1 + K.dS * z2;
}

// ------------------------------------------------------------------ blocks of grains

template <class T, class Trig, bool Disk, bool Slope, bool Current, bool Heave>
FLOES_ALWAYS_INLINE void one(const WaveKernelData& K, const T& x, const T& y, const T& r, T* G,
                             T* out) {
  if (K.nf > 0) lattice<T, Trig, Disk, Slope, Current, Heave>(K, x, y, r, G, out);
  else direct<T, Trig, Disk, Slope, Current, Heave>(K, x, y, r, out);
}

/// The grains [0, n) by V = vdouble (one register of lanes at a time) or wdouble (two): the
/// same bits either way.
template <class V, bool Disk, bool Slope, bool Current, bool Heave>
void block(const WaveKernelData& K, size_t n, const double* x, const double* y, const double* r,
           double* scr, double* const* out) {
  constexpr int kL = sizeof(V) / sizeof(double);
  // scratch: 4 nf V (64-byte aligned) and 4 nf doubles
  double* base = reinterpret_cast<double*>((reinterpret_cast<std::uintptr_t>(scr) + 63) & ~std::uintptr_t(63));
  V* G = reinterpret_cast<V*>(base);
  double* Gs = base + 4 * K.nf * kL;
  for (size_t i0 = 0; i0 < n; i0 += kL) {
    const size_t m = std::min<size_t>(kL, n - i0);
    V vx{}, vy{}, vr = V{} + 1.0;  // idle lanes: a harmless grain at the origin
    if (m == static_cast<size_t>(kL)) {
      std::memcpy(&vx, x + i0, sizeof(V));
      std::memcpy(&vy, y + i0, sizeof(V));
      std::memcpy(&vr, r + i0, sizeof(V));
    } else {
      for (size_t l = 0; l < m; ++l) {
        set_lane(vx, static_cast<int>(l), x[i0 + l]);
        set_lane(vy, static_cast<int>(l), y[i0 + l]);
        set_lane(vr, static_cast<int>(l), r[i0 + l]);
      }
    }
    // every argument of the fast sine is bounded by k_max (|x| + |y| + r) + pi
    const V bound = K.kmax * (select(vx < 0.0, -vx, vx) + select(vy < 0.0, -vy, vy) + vr);
    // (idle lanes, a grain of radius 1 at the origin, pass both tests)
    const bool slow = !all_lanes(bound + 4.0 < fastmath::kSinCosMax);
    V o[5];
    // the diameter rule's radius factors: every argument is bounded by kr_max r
    bool small_r = false;
    if constexpr (!Disk) small_r = all_lanes(K.kr_max * vr < kSinCosSmall);
    if (small_r) one<V, FastTrigSmallR, Disk, Slope, Current, Heave>(K, vx, vy, vr, G, o);
    else one<V, FastTrig, Disk, Slope, Current, Heave>(K, vx, vy, vr, G, o);
    for (int q = 0; q < 5; ++q) {
      if (out[q] == nullptr) continue;
      if (m == static_cast<size_t>(kL)) std::memcpy(out[q] + i0, &o[q], sizeof(V));
      else
        for (size_t l = 0; l < m; ++l) out[q][i0 + l] = lane(o[q], static_cast<int>(l));
    }
    if (!slow) continue;
    for (size_t l = 0; l < m; ++l) {  // lanes beyond the fast sine's range: the library
      const size_t i = i0 + l;
      if (K.kmax * (std::abs(x[i]) + std::abs(y[i]) + r[i]) + 4.0 < fastmath::kSinCosMax)
        continue;
      double so[5];
      one<double, LibTrig, Disk, Slope, Current, Heave>(K, x[i], y[i], r[i], Gs, so);
      for (int q = 0; q < 5; ++q)
        if (out[q] != nullptr) out[q][i] = so[q];
    }
  }
}

/// Two registers at a time where the work per grain is long (a lattice, or many components:
/// 11-15 % and 6-11 % faster), one where it is short (one regular component took 30 % longer
/// on two registers). docs/benchmarks.md, "The wave kernels' small-argument sines and two
/// registers".
constexpr size_t kWideComponents = 8;

template <bool Disk, bool Slope, bool Current, bool Heave>
void block(const WaveKernelData& K, size_t n, const double* x, const double* y, const double* r,
           double* scr, double* const* out) {
  if (K.nf > 0 || K.n >= kWideComponents)
    block<wdouble, Disk, Slope, Current, Heave>(K, n, x, y, r, scr, out);
  else
    block<vdouble, Disk, Slope, Current, Heave>(K, n, x, y, r, scr, out);
}

template <bool Slope, bool Current, bool Heave>
void by_rule(const WaveKernelData& K, size_t n, const double* x, const double* y,
             const double* r, double* scr, double* const* out) {
  if (K.disk) block<true, Slope, Current, Heave>(K, n, x, y, r, scr, out);
  else block<false, Slope, Current, Heave>(K, n, x, y, r, scr, out);
}

/// The entry point of this variant, for n grains: mode 0 slope, 1 slope and current, 2 heave,
/// 3 slope and heave, 4 all three; out[5] = (s1, s2, ux, uy, zdot) arrays of n (nullptr: not
/// wanted). Each quantity gets the same bits whichever others are evaluated with it.
inline void evaluate(const WaveKernelData& K, int mode, size_t n, const double* x,
                     const double* y, const double* r, double* scr, double* const* out) {
  switch (mode) {
    case 0: return by_rule<true, false, false>(K, n, x, y, r, scr, out);
    case 1: return by_rule<true, true, false>(K, n, x, y, r, scr, out);
    case 2: return by_rule<false, false, true>(K, n, x, y, r, scr, out);
    case 3: return by_rule<true, false, true>(K, n, x, y, r, scr, out);
    default: return by_rule<true, true, true>(K, n, x, y, r, scr, out);
  }
}

}  // namespace FLOES_ISA
