// The grain-grain contact loop (ContactKernel.h: contact_range), compiled once per instruction
// set by GrainContacts.cc through SimdVariants.inc (see forcing/Simd.h), inside a namespace
// named FLOES_ISA. The contact of docs/model.md §3 (geometry, the law's coefficients,
// resolve()) is written without branches: a separated pair is evaluated as well and its results
// selected away, so that the compiler vectorises the loop across pairs (gathers of the grains'
// states). Elementwise IEEE operations only, in the order of the scalar definitions, so every
// pair gets the same bits on every variant.
// NOLINT(build/header_guard): meant to be included several times.

namespace FLOES_ISA {

/// The minimum-image separation (dx, dy) from i to j, r_i + r_j and d^2 (the pair touches when
/// d^2 < (r_i + r_j)^2).
FLOES_ALWAYS_INLINE double separation(const ContactKernel& K, std::int64_t i, std::int64_t j,
                                      double& dx, double& dy, double& rsum) {
  dx = Box::near_image(K.x[j] - K.x[i], K.Lx);
  dy = Box::near_image(K.y[j] - K.y[i], K.Ly);
  rsum = K.r[kShape * i] + K.r[kShape * j];
  return dx * dx + dy * dy;
}

/// The rows a pair's stages leave for the next (kStage pairs each): stage 1 the geometry and
/// the touch test, stage 2 the law's coefficients.
enum StageRow {
  sNX, sNY, sLI, sLJ, sVN, sVT, sDELTA, sRSTAR, sMSTAR, sHC, sTOUCH,
  sKN, sKT, sCN, sCT,
  kStageRows
};
constexpr std::int64_t kStage = 64;  // pairs per stage: the rows stay in L1

/// Stage 1 of one candidate pair (i, j) of docs/model.md §3: the gathers of both grains, the
/// geometry and the relative velocities, into row q of `S`. Evaluated whether or not the disks
/// touch (the caller selects); S[sTOUCH][q] = d^2 < (r_i + r_j)^2 ? 1 : 0.
FLOES_ALWAYS_INLINE void pair_geometry(const ContactKernel& K, std::int64_t i, std::int64_t j,
                                       double (*__restrict S)[kStage], std::int64_t q) {
  const double* __restrict vx = K.vx;
  const double* __restrict vy = K.vy;
  const double* __restrict wz = K.wz;
  const double* __restrict r = K.r;
  const double* __restrict m = K.m;
  const double* __restrict h = K.h;
  double dx, dy, rsum;
  const double d2 = separation(K, i, j, dx, dy, rsum);
  S[sTOUCH][q] = d2 < rsum * rsum ? 1.0 : 0.0;
  const double d = std::sqrt(d2);
  const double nx = dx / d, ny = dy / d;  // unit normal from i to j
  const double tx = -ny, ty = nx;         // t = z x n
  const double ri = r[kShape * i], rj = r[kShape * j];  // the grains' records (ContactKernel.h)
  const double li = d * ri / rsum, lj = d * rj / rsum;  // lever arms (docs/model.md §2)
  const double rvx = vx[j] - vx[i], rvy = vy[j] - vy[i];
  S[sNX][q] = nx;
  S[sNY][q] = ny;
  S[sLI][q] = li;
  S[sLJ][q] = lj;
  S[sVN][q] = rvx * nx + rvy * ny;
  S[sVT][q] = rvx * tx + rvy * ty - (li * wz[i] + lj * wz[j]);
  S[sDELTA][q] = rsum - d;
  S[sRSTAR][q] = ri * rj / rsum;
  const double mi = m[kShape * i], mj = m[kShape * j];
  S[sMSTAR][q] = mi * mj / (mi + mj);
  S[sHC][q] = h[kShape * i] + h[kShape * j];  // DESIgn passes the sum (docs/model.md §3)
}

/// Stage 2 of row q: the law's coefficients (k_n, k_t, c_n, c_t) at the geometry of stage 1.
template <class Law, bool OneMaterial>
FLOES_ALWAYS_INLINE void pair_coefficients(const Law& law, const ContactKernel& K,
                                           const PairMaterial& pm0, std::int64_t i,
                                           std::int64_t j, double (*__restrict S)[kStage],
                                           std::int64_t q) {
  ContactGeometry geo;
  geo.delta = S[sDELTA][q];
  geo.Rstar = S[sRSTAR][q];
  geo.mstar = S[sMSTAR][q];
  geo.hc = S[sHC][q];
  PairMaterial pm = pm0;
  if constexpr (!OneMaterial) pm = K.pairs[K.material[i] * K.n_materials + K.material[j]];
  const ContactCoefficients c = law.coefficients(geo, pm);
  S[sKN][q] = c.kn;
  S[sKT][q] = c.kt;
  S[sCN][q] = c.cn;
  S[sCT][q] = c.ct;
}

/// Stage 3 of row q: the force from the coefficients (resolve()). xi in: the stored history,
/// out: the new one; fx, fy: the force on i; ta, tb: the z-torques on i and j.
template <bool Increment, bool Limit, bool OneMaterial>
FLOES_ALWAYS_INLINE void pair_force(const ContactKernel& K, const PairMaterial& pm0,
                                    std::int64_t i, std::int64_t j,
                                    const double (*__restrict S)[kStage], std::int64_t q,
                                    double& xi, double& fx, double& fy, double& ta, double& tb) {
  double mu = pm0.mu;
  if constexpr (!OneMaterial) mu = K.pairs[K.material[i] * K.n_materials + K.material[j]].mu;
  const ContactCoefficients c{S[sKN][q], S[sKT][q], S[sCN][q], S[sCT][q]};
  const double nx = S[sNX][q], ny = S[sNY][q];
  const ContactForce f =
      resolve(c, S[sDELTA][q], S[sVN][q], S[sVT][q], mu, K.dt, Increment, Limit, xi);
  const double tx = -ny, ty = nx;
  fx = -f.fn * nx + f.ft * tx;
  fy = -f.fn * ny + f.ft * ty;
  ta = S[sLI][q] * f.ft;  // M = l n x F_t (z only), the same sign on both grains
  tb = S[sLJ][q] * f.ft;
}

/// The pairs [p0, p1), at most kContactBlock; returns how many touch. Dense (most candidates
/// touched at the last evaluation, as in a packed granular layer): every pair is evaluated in
/// place. Otherwise (bonded ice: most candidates are bonded neighbours a little apart) first
/// which of them touch (the same test as pair_geometry's), then only those are evaluated, from a
/// compacted list, and the rest get zeros. Both give every pair the same bits. Each pair runs in
/// three stages (geometry, the law's coefficients, the force), each a loop over kStage pairs: one
/// loop doing it all was bound by the latency of its chain of square roots and divisions (the
/// out-of-order window held little more than one iteration; docs/benchmarks.md, "The contact
/// loop in stages"). Every buffer has 64-bit elements, so that no loop has
/// an 8-bit or 32-bit one (GCC would then vectorise 32 or 8 pairs at a time on AVX2, spilling
/// most of its registers).
template <class Law, bool Increment, bool Limit, bool OneMaterial>
std::int64_t loop(const Law& law, const ContactKernel& K, std::int64_t p0, std::int64_t p1) {
  std::int64_t touching[kContactBlock], sel[kContactBlock];
  std::int64_t ia[kContactBlock], ib[kContactBlock];  // the block's storage positions
  for (std::int64_t p = p0; p < p1; ++p) {
    ia[p - p0] = K.a[p];
    ib[p - p0] = K.b[p];
  }
  double* __restrict sxi = K.xi;
  double* __restrict ofx = K.fx;
  double* __restrict ofy = K.fy;
  double* __restrict ota = K.ta;
  double* __restrict otb = K.tb;
  std::int64_t* __restrict tbuf = touching;
  const PairMaterial pm0 = K.pairs[0];
  const std::int64_t count = p1 - p0;
  std::int64_t n = count;
  if (!K.dense) {
    const std::int64_t* __restrict a = ia;
    const std::int64_t* __restrict b = ib;
#pragma GCC ivdep
    for (std::int64_t k = 0; k < count; ++k) {
      double dx, dy, rsum;
      tbuf[k] = separation(K, a[k], b[k], dx, dy, rsum) < rsum * rsum ? 1 : 0;
    }
    n = 0;
    for (std::int64_t k = 0; k < count; ++k) {
      sel[n] = k;
      n += tbuf[k];
    }
  }
  alignas(64) double S[kStageRows][kStage];
  if (n == count) {
    for (std::int64_t c0 = 0; c0 < count; c0 += kStage) {
      const std::int64_t c1 = std::min(count, c0 + kStage);
      const std::int64_t* __restrict a = ia + c0;
      const std::int64_t* __restrict b = ib + c0;
#pragma GCC ivdep
      for (std::int64_t q = 0; q < c1 - c0; ++q) pair_geometry(K, a[q], b[q], S, q);
#pragma GCC ivdep
      for (std::int64_t q = 0; q < c1 - c0; ++q)
        pair_coefficients<Law, OneMaterial>(law, K, pm0, a[q], b[q], S, q);
      // the arrays are distinct (GCC does not take __restrict from local pointers)
#pragma GCC ivdep
      for (std::int64_t q = 0; q < c1 - c0; ++q) {
        const std::int64_t p = p0 + c0 + q;
        double xi = sxi[p], fx, fy, ta, tb;
        pair_force<Increment, Limit, OneMaterial>(K, pm0, a[q], b[q], S, q, xi, fx, fy, ta, tb);
        const bool touch = S[sTOUCH][q] != 0.0;
        // a contact's history ends when the disks separate
        sxi[p] = touch ? xi : 0.0;
        ofx[p] = touch ? fx : 0.0;
        ofy[p] = touch ? fy : 0.0;
        ota[p] = touch ? ta : 0.0;
        otb[p] = touch ? tb : 0.0;
        tbuf[c0 + q] = touch ? 1 : 0;
      }
    }
    n = 0;
    for (std::int64_t k = 0; k < count; ++k) n += tbuf[k];
  } else {
    double cxi[kContactBlock], cfx[kContactBlock], cfy[kContactBlock], cta[kContactBlock],
        ctb[kContactBlock];
    for (std::int64_t c0 = 0; c0 < n; c0 += kStage) {
      const std::int64_t c1 = std::min(n, c0 + kStage);
      const std::int64_t* __restrict s = sel + c0;
#pragma GCC ivdep
      for (std::int64_t q = 0; q < c1 - c0; ++q) pair_geometry(K, ia[s[q]], ib[s[q]], S, q);
#pragma GCC ivdep
      for (std::int64_t q = 0; q < c1 - c0; ++q)
        pair_coefficients<Law, OneMaterial>(law, K, pm0, ia[s[q]], ib[s[q]], S, q);
#pragma GCC ivdep
      for (std::int64_t q = 0; q < c1 - c0; ++q) {
        double xi = sxi[p0 + s[q]];
        pair_force<Increment, Limit, OneMaterial>(K, pm0, ia[s[q]], ib[s[q]], S, q, xi,
                                                  cfx[c0 + q], cfy[c0 + q], cta[c0 + q],
                                                  ctb[c0 + q]);
        cxi[c0 + q] = xi;
      }
    }
    const std::int64_t* __restrict s = sel;
    for (std::int64_t p = p0; p < p1; ++p)  // a contact's history ends when the disks separate
      sxi[p] = ofx[p] = ofy[p] = ota[p] = otb[p] = 0.0;
    for (std::int64_t q = 0; q < n; ++q) {
      const std::int64_t p = p0 + s[q];
      sxi[p] = cxi[q];
      ofx[p] = cfx[q];
      ofy[p] = cfy[q];
      ota[p] = cta[q];
      otb[p] = ctb[q];
    }
  }
  for (std::int64_t p = p0; p < p1; ++p) K.on[p] = static_cast<std::uint8_t>(tbuf[p - p0]);
  return n;
}

template <class Law>
std::int64_t contact_block(const Law& law, const ContactKernel& K, std::int64_t p0,
                           std::int64_t p1) {
  const bool one = K.n_materials == 1;
#define FLOES_CONTACT_CASE(inc, lim)                          \
  if (K.increment == inc && K.limit_force == lim) {           \
    if (one) return loop<Law, inc, lim, true>(law, K, p0, p1); \
    return loop<Law, inc, lim, false>(law, K, p0, p1);         \
  }
  FLOES_CONTACT_CASE(true, true)
  FLOES_CONTACT_CASE(true, false)
  FLOES_CONTACT_CASE(false, true)
#undef FLOES_CONTACT_CASE
  if (one) return loop<Law, false, false, true>(law, K, p0, p1);
  return loop<Law, false, false, false>(law, K, p0, p1);
}

template <class Law>
std::int64_t contact_range(const Law& law, const ContactKernel& K, std::int64_t p0,
                           std::int64_t p1) {
  std::int64_t n = 0;
  for (std::int64_t q = p0; q < p1; q += kContactBlock)
    n += contact_block(law, K, q, std::min(p1, q + kContactBlock));
  return n;
}

}  // namespace FLOES_ISA
