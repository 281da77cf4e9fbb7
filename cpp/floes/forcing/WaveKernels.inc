// The wave kernels (see Waves.h): included once per instruction set by Waves.cc, inside a
// namespace named FLOES_WAVE_ISA and, for the SIMD variants, under #pragma GCC target. Every
// variant performs the same IEEE operations in the same order (no contraction, no reassociation),
// so they give identical bits; only the vector width differs.
// NOLINT(build/header_guard): meant to be included several times.

namespace FLOES_WAVE_ISA {

/// s = sin(x), c = cos(x) elementwise: the vectorised kernel or the library.
template <bool Fast>
inline void trig_array(const double* __restrict x, double* __restrict s, double* __restrict c,
                       size_t n) {
  if constexpr (Fast) {
    for (size_t j = 0; j < n; ++j) fastmath::sincos(x[j], s[j], c[j]);
  } else {
    for (size_t j = 0; j < n; ++j) {
      s[j] = std::sin(x[j]);
      c[j] = std::cos(x[j]);
    }
  }
}

/// One frequency row of the lattice sums, over the directions d (vectorised over d):
/// w = z P = a exp(i psi); accumulate; z <- z q (the next wavenumber), and for the diameter slope
/// X <- X qx, Y <- Y qy.
template <bool DiameterSlope, bool DiskSlope, bool Current, bool Heave>
inline void lattice_row(size_t nd, double* __restrict zr, double* __restrict zi,
                        const double* __restrict qr, const double* __restrict qi,
                        const double* __restrict Pr, const double* __restrict Pi,
                        double* __restrict Xr, double* __restrict Xi,
                        const double* __restrict QXr, const double* __restrict QXi,
                        double* __restrict Yr, double* __restrict Yi,
                        const double* __restrict QYr, const double* __restrict QYi,
                        double* __restrict A1, double* __restrict A2, double* __restrict U,
                        double* __restrict Z1, double* __restrict Z2, double Kf, double Hf,
                        double Wf, double Gf) {
  for (size_t d = 0; d < nd; ++d) {
    const double wr = zr[d] * Pr[d] - zi[d] * Pi[d];  // a cos(psi)
    const double wi = zr[d] * Pi[d] + zi[d] * Pr[d];  // a sin(psi)
    if constexpr (DiameterSlope) {
      A1[d] += wi * Xi[d];  // a sin(psi) sin(k_f c_d r)
      A2[d] += wi * Yi[d];
      const double nxr = Xr[d] * QXr[d] - Xi[d] * QXi[d];
      Xi[d] = Xr[d] * QXi[d] + Xi[d] * QXr[d];
      Xr[d] = nxr;
      const double nyr = Yr[d] * QYr[d] - Yi[d] * QYi[d];
      Yi[d] = Yr[d] * QYi[d] + Yi[d] * QYr[d];
      Yr[d] = nyr;
    }
    if constexpr (DiskSlope) A1[d] += wi * Kf;
    if constexpr (Current) U[d] += wr * Hf;
    if constexpr (Heave) {
      Z1[d] += wi * Wf;
      Z2[d] += wr * Gf;
    }
    const double nzr = zr[d] * qr[d] - zi[d] * qi[d];
    zi[d] = zr[d] * qi[d] + zi[d] * qr[d];
    zr[d] = nzr;
  }
}

/// z = q^m elementwise (complex, m >= 1) by binary powering: about 2 log2(m) multiplications.
inline void cpow_array(size_t n, const double* __restrict qr, const double* __restrict qi, long m,
                       double* __restrict zr, double* __restrict zi) {
  for (size_t d = 0; d < n; ++d) {
    double br = qr[d], bi = qi[d], rr = 1.0, ri = 0.0;
    for (long e = m;;) {
      if (e & 1) {
        const double t = rr * br - ri * bi;
        ri = rr * bi + ri * br;
        rr = t;
      }
      e >>= 1;
      if (e == 0) break;
      const double t = br * br - bi * bi;
      bi = 2.0 * br * bi;
      br = t;
    }
    zr[d] = rr;
    zi[d] = ri;
  }
}

/// The lattice's per-direction arguments: k0 s_d, dk s_d, k0 c_d r, dk c_d r, k0 s_d r, dk s_d r.
inline void lattice_args(size_t nd, const double* __restrict cd, const double* __restrict sd,
                         double x, double y, double r, double k0, double dk,
                         double* __restrict arg) {
  for (size_t d = 0; d < nd; ++d) {
    const double s = x * cd[d] + y * sd[d];
    arg[d] = k0 * s;
    arg[nd + d] = dk * s;
    arg[2 * nd + d] = k0 * (cd[d] * r);
    arg[3 * nd + d] = dk * (cd[d] * r);
    arg[4 * nd + d] = k0 * (sd[d] * r);
    arg[5 * nd + d] = dk * (sd[d] * r);
  }
}


// ------------------------------------------------------------------ direct path

/// The time-independent factors of a grain of radius r, per component j (rows of n):
/// Fx, Fy (slope: diameter sin(k_x r)/r, sin(k_y r)/r; disk k_x J, k_y J) and G (current and
/// heave: diameter sin(kr)/(kr), disk J = 2 J1(kr)/(kr)).
template <bool Disk>
void radius_row(const WaveKernelData& K, double r, double* __restrict row, double* __restrict tmp) {
  const size_t n = K.n;
  double* __restrict Fx = row;
  double* __restrict Fy = row + n;
  double* __restrict Gk = row + 2 * n;
  if constexpr (Disk) {
    const auto& J = fastmath::DiskFactor::instance();
    for (size_t j = 0; j < n; ++j) {
      Gk[j] = J(K.k[j] * r);
      Fx[j] = K.kx[j] * Gk[j];
      Fy[j] = K.ky[j] * Gk[j];
    }
  } else {
    double* __restrict arg = tmp;  // kx r, ky r, k r
    double* __restrict S = tmp + 3 * n;
    double* __restrict C = tmp + 6 * n;
    for (size_t j = 0; j < n; ++j) {
      arg[j] = K.kx[j] * r;
      arg[n + j] = K.ky[j] * r;
      arg[2 * n + j] = K.k[j] * r;
    }
    // a pure function of r (not of the position), so a cached row is what a fresh one would be
    if (K.kmax * r < fastmath::kSinCosMax) trig_array<true>(arg, S, C, 3 * n);
    else trig_array<false>(arg, S, C, 3 * n);
    for (size_t j = 0; j < n; ++j) {
      Fx[j] = S[j] / r;
      Fy[j] = S[n + j] / r;
      Gk[j] = S[2 * n + j] / arg[2 * n + j];
    }
  }
}

template <bool Disk, bool Slope, bool Current, bool Heave, bool Fast>
void direct(const WaveKernelData& K, size_t slot, double x, double y, double r, double* scr,
            double* out) {
  const size_t n = K.n;
  double* __restrict arg = scr;           // n: psi
  double* __restrict S = scr + n;         // sin psi
  double* __restrict C = scr + 2 * n;     // cos psi
  const double* row = scr + 3 * n;        // radius factors (3 n)
  if (K.use_rcache) {
    const size_t stride = 3 * n + 1;
    // by storage position: a row is a pure function of r, so after a re-sort a slot whose
    // radius differs is simply recomputed
    double* cached = K.rcache + slot * stride;
    if (cached[stride - 1] != r) {  // first use, or the radius changed
      radius_row<Disk>(K, r, cached, scr + 3 * n);
      cached[stride - 1] = r;
    }
    row = cached;
  } else {
    radius_row<Disk>(K, r, scr + 3 * n, scr + 6 * n);
  }
  const double* __restrict kx = K.kx;
  const double* __restrict ky = K.ky;
  const double* __restrict c = K.c;
  for (size_t j = 0; j < n; ++j) arg[j] = kx[j] * x + ky[j] * y + c[j];
  trig_array<Fast>(arg, S, C, n);
  const double* __restrict Fx = row;
  const double* __restrict Fy = row + n;
  const double* __restrict Gk = row + 2 * n;
  double s1 = 0, s2 = 0, ux = 0, uy = 0, z1 = 0, z2 = 0;
  for (size_t j = 0; j < n; ++j) {  // fixed order
    if constexpr (Slope) {
      const double as = K.a[j] * S[j];
      s1 += as * Fx[j];
      s2 += as * Fy[j];
    }
    if constexpr (Current) {
      const double u = K.orb[j] * C[j] * Gk[j];
      ux += u * K.ux[j];
      uy += u * K.uy[j];
    }
    if constexpr (Heave) {
      z1 += K.a[j] * K.w[j] * S[j] * Gk[j];
      z2 += K.a[j] * C[j] * Gk[j];
    }
  }
  // slope: diameter -(1/r) sum a sin(psi) sin(k_x r); disk -sum a k_x sin(psi) J(kr)
  out[0] = -K.S * s1;
  out[1] = -K.S * s2;
  out[2] = K.S * ux;
  out[3] = K.S * uy;
  out[4] = K.S * z1 + K.dS * z2;
}

// ------------------------------------------------------------------ lattice path

template <bool Disk, bool Slope, bool Current, bool Heave, bool Fast>
void on_lattice(const WaveKernelData& K, double x, double y, double r, double* scr, double* out) {
  const size_t nd = K.nd, nf = K.nf;
  constexpr bool kXY = Slope && !Disk;  // the diameter slope needs exp(i k_f c_d r), ...s_d r
  const size_t na = 6 * nd + nf;
  double* __restrict arg = scr;
  double* __restrict S = scr + na;
  double* __restrict C = scr + 2 * na;
  double* __restrict A1 = scr + 3 * na;  // accumulators per direction
  double* __restrict A2 = A1 + nd;
  double* __restrict U = A1 + 2 * nd;
  double* __restrict Z1 = A1 + 3 * nd;
  double* __restrict Z2 = A1 + 4 * nd;
  double* __restrict G = A1 + 5 * nd;  // averaging factor per frequency
  const double* __restrict cd = K.cd;
  const double* __restrict sd = K.sd;
  const double k0 = K.k0, dk = K.dk;
  // exp(i arg) = C + i S in blocks of nd: [0] k0 s_d, [1] dk s_d, [2] k0 c_d r, [3] dk c_d r,
  // [4] k0 s_d r, [5] dk s_d r; then nf values k_f r.
  lattice_args(nd, cd, sd, x, y, r, k0, dk, arg);
  std::fill(A1, A1 + 5 * nd, 0.0);
  for (size_t f = 0; f < nf; ++f) arg[6 * nd + f] = K.kf[f] * r;
  if (K.m > 0) {
    // k0 = m dk: exp(i k0 v) = exp(i dk v)^m, 3 sines per direction instead of 6
    const size_t nb = kXY ? 3 : 1;
    for (size_t b = 0; b < nb; ++b)
      trig_array<Fast>(arg + (2 * b + 1) * nd, S + (2 * b + 1) * nd, C + (2 * b + 1) * nd, nd);
    for (size_t b = 0; b < nb; ++b)
      cpow_array(nd, C + (2 * b + 1) * nd, S + (2 * b + 1) * nd, K.m, C + 2 * b * nd,
                 S + 2 * b * nd);
    if constexpr (!Disk) {
      // exp(i k_f r) = exp(i dk r)^(m + f)
      double qs, qc;
      double one = dk * r;
      trig_array<Fast>(&one, &qs, &qc, 1);
      double pr, pi;
      cpow_array(1, &qc, &qs, K.m, &pr, &pi);
      for (size_t f = 0; f < nf; ++f) {
        G[f] = pi / arg[6 * nd + f];
        const double npr = pr * qc - pi * qs;
        pi = pr * qs + pi * qc;
        pr = npr;
      }
    }
  } else {
    if constexpr (kXY) {
      trig_array<Fast>(arg, S, C, na);
    } else {
      trig_array<Fast>(arg, S, C, 2 * nd);
      if constexpr (!Disk) trig_array<Fast>(arg + 6 * nd, S + 6 * nd, C + 6 * nd, nf);
    }
    if constexpr (!Disk)
      for (size_t f = 0; f < nf; ++f) G[f] = S[6 * nd + f] / arg[6 * nd + f];
  }
  if constexpr (Disk) {
    const auto& J = fastmath::DiskFactor::instance();
    for (size_t f = 0; f < nf; ++f) G[f] = J(arg[6 * nd + f]);
  }
  double* __restrict zr = C;
  double* __restrict zi = S;
  const double* __restrict qr = C + nd;
  const double* __restrict qi = S + nd;
  double* __restrict Xr = C + 2 * nd;
  double* __restrict Xi = S + 2 * nd;
  const double* __restrict QXr = C + 3 * nd;
  const double* __restrict QXi = S + 3 * nd;
  double* __restrict Yr = C + 4 * nd;
  double* __restrict Yi = S + 4 * nd;
  const double* __restrict QYr = C + 5 * nd;
  const double* __restrict QYi = S + 5 * nd;
  for (size_t f = 0; f < nf; ++f) {
    const double* __restrict Pr = K.pr + f * nd;  // a exp(i (phi - omega t))
    const double* __restrict Pi = K.pi + f * nd;
    const double Kf = K.kf[f] * G[f];              // disk slope factor
    const double Hf = K.wf[f] * K.cothf[f] * G[f];  // current factor
    const double Wf = K.wf[f] * G[f], Gf = G[f];   // heave factors
    lattice_row<kXY, Disk && Slope, Current, Heave>(nd, zr, zi, qr, qi, Pr, Pi, Xr, Xi, QXr, QXi,
                                                     Yr, Yi, QYr, QYi, A1, A2, U, Z1, Z2, Kf, Hf,
                                                     Wf, Gf);
  }
  double s1 = 0, s2 = 0, ux = 0, uy = 0, z1 = 0, z2 = 0;
  for (size_t d = 0; d < nd; ++d) {  // fixed order
    if constexpr (kXY) {
      s1 += A1[d];
      s2 += A2[d];
    } else if constexpr (Slope) {
      s1 += cd[d] * A1[d];
      s2 += sd[d] * A1[d];
    }
    if constexpr (Current) {
      ux += cd[d] * U[d];
      uy += sd[d] * U[d];
    }
    if constexpr (Heave) {
      z1 += Z1[d];
      z2 += Z2[d];
    }
  }
  const double sscale = Disk ? -K.S : -K.S / r;
  out[0] = sscale * s1;
  out[1] = sscale * s2;
  out[2] = K.S * ux;
  out[3] = K.S * uy;
  out[4] = K.S * z1 + K.dS * z2;
}

template <bool Disk, bool Slope, bool Current, bool Heave>
void dispatch_rule(const WaveKernelData& K, size_t slot, double x, double y, double r,
                   double* scr, double* out) {
  // The fast sine needs |argument| <= kSinCosMax: every argument is bounded by
  // k_max (|x| + |y| + r) + pi.
  const bool fast = K.kmax * (std::abs(x) + std::abs(y) + r) + 4.0 < fastmath::kSinCosMax;
  if (K.nf > 0) {
    if (fast) on_lattice<Disk, Slope, Current, Heave, true>(K, x, y, r, scr, out);
    else on_lattice<Disk, Slope, Current, Heave, false>(K, x, y, r, scr, out);
  } else {
    if (fast) direct<Disk, Slope, Current, Heave, true>(K, slot, x, y, r, scr, out);
    else direct<Disk, Slope, Current, Heave, false>(K, slot, x, y, r, scr, out);
  }
}

template <bool Slope, bool Current, bool Heave>
void dispatch(const WaveKernelData& K, size_t slot, double x, double y, double r, double* scr,
              double* out) {
  if (K.disk)
    dispatch_rule<true, Slope, Current, Heave>(K, slot, x, y, r, scr, out);
  else
    dispatch_rule<false, Slope, Current, Heave>(K, slot, x, y, r, scr, out);
}

/// The entry point of this variant: mode 0 slope, 1 slope and current, 2 heave; out[5] =
/// (s1, s2, ux, uy, zdot).
inline void evaluate(const WaveKernelData& K, int mode, size_t slot, double x, double y, double r,
                     double* scr, double* out) {
  if (mode == 0) dispatch<true, false, false>(K, slot, x, y, r, scr, out);
  else if (mode == 1) dispatch<true, true, false>(K, slot, x, y, r, scr, out);
  else dispatch<false, false, true>(K, slot, x, y, r, scr, out);
}

}  // namespace FLOES_WAVE_ISA
