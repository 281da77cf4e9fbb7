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
FLOES_ALWAYS_INLINE double separation(const ContactKernel& K, Index i, Index j, double& dx,
                                      double& dy, double& rsum) {
  dx = Box::periodic_delta(K.x[j] - K.x[i], K.Lx);
  dy = Box::periodic_delta(K.y[j] - K.y[i], K.Ly);
  rsum = K.r[i] + K.r[j];
  return dx * dx + dy * dy;
}

/// One candidate pair (i, j): the contact of docs/model.md §3 evaluated whether or not the disks
/// touch (the caller selects). Returns d^2 < (r_i + r_j)^2; xi in: the stored history, out: the
/// new one; fx, fy: the force on i; ta, tb: the z-torques on i and j.
/// OneMaterial: every grain has material 0 (the pair's properties are loop invariants).
template <class Law, bool Increment, bool Limit, bool OneMaterial>
FLOES_ALWAYS_INLINE bool pair_contact(const Law& law, const ContactKernel& K,
                                      const PairMaterial& pm0, Index i, Index j, double& xi,
                                      double& fx, double& fy, double& ta, double& tb) {
  const double* __restrict vx = K.vx;
  const double* __restrict vy = K.vy;
  const double* __restrict wz = K.wz;
  const double* __restrict r = K.r;
  const double* __restrict m = K.m;
  const double* __restrict h = K.h;
  double dx, dy, rsum;
  const double d2 = separation(K, i, j, dx, dy, rsum);
  const bool touch = d2 < rsum * rsum;
  const double d = std::sqrt(d2);
  const double nx = dx / d, ny = dy / d;  // unit normal from i to j
  const double tx = -ny, ty = nx;         // t = z x n
  const double li = d * r[i] / rsum, lj = d * r[j] / rsum;  // lever arms (docs/model.md §2)
  const double rvx = vx[j] - vx[i], rvy = vy[j] - vy[i];
  const double vn = rvx * nx + rvy * ny;
  const double vt = rvx * tx + rvy * ty - (li * wz[i] + lj * wz[j]);
  ContactGeometry geo;
  geo.delta = rsum - d;
  geo.Rstar = r[i] * r[j] / rsum;
  geo.mstar = m[i] * m[j] / (m[i] + m[j]);
  geo.hc = h[i] + h[j];  // DESIgn passes the sum (docs/model.md §3)
  PairMaterial pm = pm0;
  if constexpr (!OneMaterial) pm = K.pairs[K.material[i] * K.n_materials + K.material[j]];
  const ContactForce f = contact_force(law, geo, pm, nx, ny, vn, vt, K.dt, Increment, Limit, xi,
                                       fx, fy);
  ta = li * f.ft;  // M = l n x F_t (z only), the same sign on both grains
  tb = lj * f.ft;
  return touch;
}

/// The pairs [p0, p1), at most kContactBlock; returns how many touch. Dense (most candidates
/// touched at the last evaluation, as in a packed granular layer): one loop evaluates every pair
/// in place. Otherwise (bonded ice: most candidates are bonded neighbours a little apart) first
/// which of them touch (the same test as pair_contact's), then only those are evaluated, from a
/// compacted list, and the rest get zeros. Both give every pair the same bits. Every buffer has
/// 64-bit elements, so that no loop has an 8-bit one (GCC would then vectorise 32 pairs at a time
/// on AVX2, spilling most of its registers).
template <class Law, bool Increment, bool Limit, bool OneMaterial>
std::int64_t loop(const Law& law, const ContactKernel& K, std::int64_t p0, std::int64_t p1) {
  std::int64_t touching[kContactBlock], sel[kContactBlock];
  const Index* __restrict a = K.a;
  const Index* __restrict b = K.b;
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
#pragma GCC ivdep
    for (std::int64_t p = p0; p < p1; ++p) {
      double dx, dy, rsum;
      tbuf[p - p0] = separation(K, a[p], b[p], dx, dy, rsum) < rsum * rsum ? 1 : 0;
    }
    n = 0;
    for (std::int64_t k = 0; k < count; ++k) {
      sel[n] = k;
      n += tbuf[k];
    }
  }
  if (n == count) {
    // the arrays are distinct (GCC does not take __restrict from local pointers)
#pragma GCC ivdep
    for (std::int64_t p = p0; p < p1; ++p) {
      double xi = sxi[p], fx, fy, ta, tb;
      const bool touch = pair_contact<Law, Increment, Limit, OneMaterial>(law, K, pm0, a[p], b[p],
                                                                          xi, fx, fy, ta, tb);
      // a contact's history ends when the disks separate
      sxi[p] = touch ? xi : 0.0;
      ofx[p] = touch ? fx : 0.0;
      ofy[p] = touch ? fy : 0.0;
      ota[p] = touch ? ta : 0.0;
      otb[p] = touch ? tb : 0.0;
      tbuf[p - p0] = touch ? 1 : 0;
    }
    n = 0;
    for (std::int64_t k = 0; k < count; ++k) n += tbuf[k];
  } else {
    double cxi[kContactBlock], cfx[kContactBlock], cfy[kContactBlock], cta[kContactBlock],
        ctb[kContactBlock];
    const std::int64_t* __restrict s = sel;
#pragma GCC ivdep
    for (std::int64_t q = 0; q < n; ++q) {
      const std::int64_t p = p0 + s[q];
      double xi = sxi[p];
      pair_contact<Law, Increment, Limit, OneMaterial>(law, K, pm0, a[p], b[p], xi, cfx[q],
                                                       cfy[q], cta[q], ctb[q]);
      cxi[q] = xi;
    }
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
