// The per-grain forcing terms of a block (see Forcing.h): drag (Eqs. 28-30), Coriolis (Eq. 23)
// and the wave torque (Eq. 34), after the fields and waves were sampled into arrays. Compiled
// once per instruction set by Forcing.cc through SimdVariants.inc (see Simd.h), inside a
// namespace named FLOES_ISA: plain loops that the compiler vectorises for that target (no
// contraction, no reassociation: the same bits on every one). One template per combination of
// terms, so that each loop is branch-free.
// NOLINT(build/header_guard): meant to be included several times.

namespace FLOES_ISA {

template <bool Drag, bool Coriolis, bool LatField, bool Waves, bool SmallTilt>
void block_terms(const DragParams& D, const BlockInputs& in, size_t n, double* __restrict fx,
                 double* __restrict fy, double* __restrict mx, double* __restrict my,
                 double* __restrict mz) {
  const double deg = kPi / 180.0;
  const double inv_rw = 1.0 / D.water_density;
  for (size_t l = 0; l < n; ++l) {
    const double r = in.r[l], h = in.h[l], m = in.m[l];
    double ex = 0.0, ey = 0.0;
    if constexpr (Drag) {
      // Eqs. 28-29 times the area pi r^2, with rho pi r h = m / r (rho = m / (pi r^2 h)):
      //   area c_a = pi r^2 C_ha + pi r h (1 - rho / rho_w) C_va
      //   area c_w = pi r^2 C_hw + pi r h (rho / rho_w) C_vw
      // one division per grain
      const double area = kPi * r * r;
      const double mr_w = (m / r) * inv_rw;  // pi r h rho / rho_w [m^2]
      const double aca = area * D.skin_air + (kPi * r * h - mr_w) * D.form_air;
      const double acw = area * D.skin_water + mr_w * D.form_water;
      const double ua0 = in.uax[l], ua1 = in.uay[l];
      // Eq. 28: skin drag on the top, form drag on the freeboard edge
      const double sa = D.air_density * aca * std::sqrt(ua0 * ua0 + ua1 * ua1);
      // Eq. 29: relative to the water, the orbital current included (Sect. 6.3.2)
      const double dux = in.uwx[l] + in.ox[l] - in.vx[l], duy = in.uwy[l] + in.oy[l] - in.vy[l];
      const double sw = D.water_density * acw * std::sqrt(dux * dux + duy * duy);
      ex += sa * ua0 + sw * dux;
      ey += sa * ua1 + sw * duy;
      // Eq. 30: water drag on the spin, (pi/2) r^4 rho_w c_w = (1/2) r^2 rho_w (area c_w)
      mz[l] -= 0.5 * r * r * D.water_density * acw * in.wz[l];
    }
    if constexpr (Coriolis) {
      double f = in.f_const;
      if constexpr (LatField) {
        double sl, cl;
        fastmath::sincos(in.lat[l] * deg, sl, cl);  // |lat| <= 90 degrees: well inside
        f = 2.0 * Forcing::kEarthRotation * sl;
      }
      // Eq. 23: F = -m f n x u, n x u = (-u_y, u_x)
      ex += m * f * in.vy[l];
      ey -= m * f * in.vx[l];
    }
    if constexpr (Drag || Coriolis) {
      fx[l] += ex;
      fy[l] += ey;
    }
    if constexpr (Waves) {
      // Eq. 34 in rotation angles (docs/model.md §5): M = -c tan(theta - theta_s) with
      // theta_s = (atan s2, -atan s1)
      const double rho = m / (kPi * r * r * h);  // the grain's material density
      const double c = 0.25 * kPi * 0.5 * (rho + in.rw) * in.grav * r * r * r * r;
      const double a1 = in.tx[l], a2 = in.ty[l];
      double sn1, cs1, sn2, cs2;
      if constexpr (SmallTilt) {  // every tilt of the block below kSinCosSmall: the same bits
        fastmath::sincos_small(a1, sn1, cs1);
        fastmath::sincos_small(a2, sn2, cs2);
      } else {
        fastmath::sincos(a1, sn1, cs1);
        fastmath::sincos(a2, sn2, cs2);
      }
      // (tan a - tan b)/(1 + tan a tan b) with tan a = sin a / cos a: one division, not two
      mx[l] -= c * (sn1 - in.s2[l] * cs1) / (cs1 + sn1 * in.s2[l]);
      my[l] -= c * (sn2 + in.s1[l] * cs2) / (cs2 - sn2 * in.s1[l]);
    }
  }
}

/// Whether every tilt of the block is below `limit` in magnitude (NaN fails): 64-bit OR
/// reductions of one comparison per element, which the compiler vectorises.
inline bool tilts_below(const BlockInputs& in, size_t n, double limit) {
  std::int64_t fail = 0;
  for (size_t l = 0; l < n; ++l) fail |= std::abs(in.tx[l]) < limit ? 0 : 1;
  for (size_t l = 0; l < n; ++l) fail |= std::abs(in.ty[l]) < limit ? 0 : 1;
  return fail == 0;
}

using BlockFn = void (*)(const DragParams&, const BlockInputs&, size_t, double*, double*, double*,
                         double*, double*);

template <int Mask>
constexpr BlockFn block_fn() {
  return &block_terms<(Mask & 1) != 0, (Mask & 2) != 0, (Mask & 4) != 0, (Mask & 8) != 0,
                      (Mask & 16) != 0>;
}

template <int... Masks>
constexpr std::array<BlockFn, sizeof...(Masks)> block_fns(std::integer_sequence<int, Masks...>) {
  return {block_fn<Masks>()...};
}

/// Adds the terms of `mask` (1 drag, 2 Coriolis, 4 latitude field, 8 waves, 16 with waves:
/// every tilt below kSinCosSmall) to fx .. mz[0..n) (the torque with the fast sine: tilts
/// beyond its range are the caller's to redo).
inline void terms(int mask, const DragParams& D, const BlockInputs& in, size_t n, double* fx,
                  double* fy, double* mx, double* my, double* mz) {
  static constexpr auto kFns = block_fns(std::make_integer_sequence<int, 32>{});
  kFns[mask](D, in, n, fx, fy, mx, my, mz);
}

}  // namespace FLOES_ISA
