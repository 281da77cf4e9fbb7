// Bilinear sampling of gridded fields (see Fields.h): compiled once per instruction set by
// Fields.cc through SimdVariants.inc (see Simd.h), inside a namespace named FLOES_ISA. Two
// phases, each a loop without branches or calls that the compiler vectorises (gathers where
// the target has them): locate the points in the grid (shared by fields on the same axes), then
// interpolate each component. Every variant does the same operations per point.
// NOLINT(build/header_guard): meant to be included several times.

namespace FLOES_ISA {

/// The lower-left node (as an offset into a component's plane) and the weights of the n points;
/// false if one is outside the grid (it is then placed at the first node).
inline bool locate(const GridView& G, size_t n, const double* __restrict x,
                   const double* __restrict y, std::int64_t* __restrict base,
                   double* __restrict wx, double* __restrict wy) {
  const double topx = static_cast<double>(G.nx - 1), topy = static_cast<double>(G.ny - 1);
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
    wx[l] = uc - kx;
    wy[l] = vc - ky;
    base[l] = static_cast<std::int64_t>(ky) * G.nx + kx;
  }
  return ok != 0;
}

/// The four nodes of the cell at offset b, linear in time between p0 and p1 if Interp.
template <bool Interp>
FLOES_ALWAYS_INLINE void nodes(const double* __restrict p0, const double* __restrict p1,
                               std::int64_t b, std::int64_t nx, double tu, double tw,
                               double& q0, double& q1, double& q2, double& q3) {
  q0 = p0[b], q1 = p0[b + 1], q2 = p0[b + nx], q3 = p0[b + nx + 1];
  if constexpr (Interp) {
    q0 = tu * q0 + tw * p1[b];
    q1 = tu * q1 + tw * p1[b + 1];
    q2 = tu * q2 + tw * p1[b + nx];
    q3 = tu * q3 + tw * p1[b + nx + 1];
  }
}

/// Interp: linear in time between the records p0 and p1 at each node. Grains stored close
/// together (the Morton order) usually share a cell of a forcing grid, which is coarse against
/// them: then the four nodes are read once for the whole block, with no gathers (the same
/// arithmetic, so the same bits).
template <bool Interp>
void interp_t(const GridView& G, int c, size_t n, const std::int64_t* __restrict base,
              const double* __restrict wx, const double* __restrict wy, double* __restrict out) {
  if (n == 0) return;
  const std::int64_t nx = G.nx;
  const double tw = G.tw, tu = 1.0 - G.tw;
  const double* __restrict p0 = G.p0 + static_cast<size_t>(c) * G.cstride;
  const double* __restrict p1 = Interp ? G.p1 + static_cast<size_t>(c) * G.cstride : nullptr;
  std::int64_t differ = 0;
  for (size_t l = 0; l < n; ++l) differ |= base[l] ^ base[0];
  if (differ == 0) {
    double q0, q1, q2, q3;
    nodes<Interp>(p0, p1, base[0], nx, tu, tw, q0, q1, q2, q3);
    for (size_t l = 0; l < n; ++l) {
      const double lo = (1.0 - wx[l]) * q0 + wx[l] * q1;
      const double hi = (1.0 - wx[l]) * q2 + wx[l] * q3;
      out[l] = (1.0 - wy[l]) * lo + wy[l] * hi;
    }
    return;
  }
  for (size_t l = 0; l < n; ++l) {
    const std::int64_t b = base[l];
    double q0 = p0[b], q1 = p0[b + 1], q2 = p0[b + nx], q3 = p0[b + nx + 1];
    if constexpr (Interp) {  // as nodes(), written out: the loop then vectorises (gathers)
      q0 = tu * q0 + tw * p1[b];
      q1 = tu * q1 + tw * p1[b + 1];
      q2 = tu * q2 + tw * p1[b + nx];
      q3 = tu * q3 + tw * p1[b + nx + 1];
    }
    const double lo = (1.0 - wx[l]) * q0 + wx[l] * q1;
    const double hi = (1.0 - wx[l]) * q2 + wx[l] * q3;
    out[l] = (1.0 - wy[l]) * lo + wy[l] * hi;
  }
}

inline void interp(const GridView& G, int c, size_t n, const std::int64_t* base,
                   const double* wx, const double* wy, double* out) {
  if (G.p1 != nullptr) interp_t<true>(G, c, n, base, wx, wy, out);
  else interp_t<false>(G, c, n, base, wx, wy, out);
}

}  // namespace FLOES_ISA
