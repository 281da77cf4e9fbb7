// Bilinear sampling of gridded fields (see Fields.h): compiled once per instruction set by
// Fields.cc through SimdVariants.inc (see Simd.h), inside a namespace named FLOES_ISA. The loops
// are written without branches or calls, so that the compiler vectorises them (gathers where the
// target has them); every variant does the same operations per point.
// NOLINT(build/header_guard): meant to be included several times.

namespace FLOES_ISA {

/// NC components; Interp: linear in time between the records p0 and p1 at each node.
template <int NC, bool Interp>
bool grid_block(const GridView& G, size_t n, const double* __restrict x,
                const double* __restrict y, double* __restrict o0, double* __restrict o1) {
  const size_t nx = static_cast<size_t>(G.nx);
  const double topx = static_cast<double>(G.nx - 1), topy = static_cast<double>(G.ny - 1);
  const double tw = G.tw, tu = 1.0 - G.tw;
  const double* __restrict p0 = G.p0;
  const double* __restrict p1 = G.p1;
  int ok = 1;
  for (size_t l = 0; l < n; ++l) {
    const double u = (x[l] - G.x0) * G.inv_dx, v = (y[l] - G.y0) * G.inv_dy;
    // a relative tolerance of 1e-12 of the spacing absorbs round-off at the edges
    const bool in = (u >= -1e-12) & (u <= topx + 1e-12) & (v >= -1e-12) & (v <= topy + 1e-12);
    ok &= in ? 1 : 0;
    const double uc = in ? (u < 0.0 ? 0.0 : (u > topx ? topx : u)) : 0.0;
    const double vc = in ? (v < 0.0 ? 0.0 : (v > topy ? topy : v)) : 0.0;
    const int kx = std::min(static_cast<int>(uc), G.nx - 2);
    const int ky = std::min(static_cast<int>(vc), G.ny - 2);
    const double wx = uc - kx, wy = vc - ky;
    const size_t base = static_cast<size_t>(ky) * nx + static_cast<size_t>(kx);
    for (int c = 0; c < NC; ++c) {
      const size_t b = base + static_cast<size_t>(c) * G.cstride;
      double q0 = p0[b], q1 = p0[b + 1], q2 = p0[b + nx], q3 = p0[b + nx + 1];
      if constexpr (Interp) {
        q0 = tu * q0 + tw * p1[b];
        q1 = tu * q1 + tw * p1[b + 1];
        q2 = tu * q2 + tw * p1[b + nx];
        q3 = tu * q3 + tw * p1[b + nx + 1];
      }
      const double lo = (1.0 - wx) * q0 + wx * q1;
      const double hi = (1.0 - wx) * q2 + wx * q3;
      const double val = (1.0 - wy) * lo + wy * hi;
      if (c == 0) o0[l] = val;
      else o1[l] = val;
    }
  }
  return ok != 0;
}

inline bool sample(const GridView& G, int nc, size_t n, const double* x, const double* y,
                   double* const* out) {
  if (G.p1 != nullptr)
    return nc == 1 ? grid_block<1, true>(G, n, x, y, out[0], nullptr)
                   : grid_block<2, true>(G, n, x, y, out[0], out[1]);
  return nc == 1 ? grid_block<1, false>(G, n, x, y, out[0], nullptr)
                 : grid_block<2, false>(G, n, x, y, out[0], out[1]);
}

}  // namespace FLOES_ISA
