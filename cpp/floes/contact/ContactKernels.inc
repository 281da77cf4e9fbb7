// The grain-grain contact loop (ContactKernel.h: contact_range), compiled once per instruction
// set by GrainContacts.cc through SimdVariants.inc (see forcing/Simd.h), inside a namespace
// named FLOES_ISA. The contact of docs/model.md §3 (geometry, the law's coefficients,
// resolve()) is written without branches: a separated pair is evaluated as well and its results
// selected away, so that the compiler vectorises the loop across pairs (gathers of the grains'
// states). Elementwise IEEE operations only, in the order of the scalar definitions, so every
// pair gets the same bits on every variant.
// NOLINT(build/header_guard): meant to be included several times.

namespace FLOES_ISA {

/// OneMaterial: every grain has material 0 (the pair's properties are loop invariants).
/// At most kContactBlock pairs: the touching flags go through a 64-bit buffer, so that the loop
/// has no 8-bit element (GCC would then vectorise 32 pairs at a time on AVX2, spilling most of
/// its registers).
template <class Law, bool Increment, bool Limit, bool OneMaterial>
void loop(const Law& law, const ContactKernel& K, std::int64_t p0, std::int64_t p1) {
  std::int64_t touching[kContactBlock];
  const Index* __restrict a = K.a;
  const Index* __restrict b = K.b;
  const int* __restrict mat = K.material;
  const double* __restrict x = K.x;
  const double* __restrict y = K.y;
  const double* __restrict vx = K.vx;
  const double* __restrict vy = K.vy;
  const double* __restrict wz = K.wz;
  const double* __restrict r = K.r;
  const double* __restrict m = K.m;
  const double* __restrict h = K.h;
  double* __restrict sxi = K.xi;
  double* __restrict ofx = K.fx;
  double* __restrict ofy = K.fy;
  double* __restrict ota = K.ta;
  double* __restrict otb = K.tb;
  std::int64_t* __restrict tbuf = touching;
  const PairMaterial* __restrict table = K.pairs;
  const int nm = K.n_materials;
  const double dt = K.dt, Lx = K.Lx, Ly = K.Ly;
  const PairMaterial pm0 = table[0];
  // the arrays are distinct (GCC does not take __restrict from local pointers)
#pragma GCC ivdep
  for (std::int64_t p = p0; p < p1; ++p) {
    const Index i = a[p], j = b[p];
    const double dx = Box::periodic_delta(x[j] - x[i], Lx);
    const double dy = Box::periodic_delta(y[j] - y[i], Ly);
    const double rsum = r[i] + r[j];
    const double d2 = dx * dx + dy * dy;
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
    if constexpr (!OneMaterial) pm = table[mat[i] * nm + mat[j]];
    const double xi0 = sxi[p];
    double xi = xi0;
    double fx, fy;
    const ContactForce f = contact_force(law, geo, pm, nx, ny, vn, vt, dt, Increment, Limit, xi,
                                         fx, fy);
    // a contact's history ends when the disks separate
    sxi[p] = touch ? xi : 0.0;
    ofx[p] = touch ? fx : 0.0;
    ofy[p] = touch ? fy : 0.0;
    ota[p] = touch ? li * f.ft : 0.0;  // M = l n x F_t (z only), the same sign on both grains
    otb[p] = touch ? lj * f.ft : 0.0;
    tbuf[p - p0] = touch ? 1 : 0;
  }
  for (std::int64_t p = p0; p < p1; ++p) K.on[p] = static_cast<std::uint8_t>(tbuf[p - p0]);
}

template <class Law>
void contact_block(const Law& law, const ContactKernel& K, std::int64_t p0, std::int64_t p1) {
  const bool one = K.n_materials == 1;
#define FLOES_CONTACT_CASE(inc, lim)                          \
  if (K.increment == inc && K.limit_force == lim) {           \
    if (one) return loop<Law, inc, lim, true>(law, K, p0, p1); \
    return loop<Law, inc, lim, false>(law, K, p0, p1);         \
  }
  FLOES_CONTACT_CASE(true, true)
  FLOES_CONTACT_CASE(true, false)
  FLOES_CONTACT_CASE(false, true)
  FLOES_CONTACT_CASE(false, false)
#undef FLOES_CONTACT_CASE
}

template <class Law>
void contact_range(const Law& law, const ContactKernel& K, std::int64_t p0, std::int64_t p1) {
  for (std::int64_t q = p0; q < p1; q += kContactBlock)
    contact_block(law, K, q, std::min(p1, q + kContactBlock));
}

}  // namespace FLOES_ISA
