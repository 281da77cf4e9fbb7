#include "floes/forcing/Waves.h"

#include "floes/forcing/FastMath.h"

#include <algorithm>

namespace floes {

namespace {

constexpr double kTwoPi = 2.0 * kPi;

/// s = sin(x), c = cos(x) elementwise: the vectorised kernel or the library.
template <bool Fast>
void trig_array(const double* __restrict x, double* __restrict s, double* __restrict c, size_t n) {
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
/// w = z P = a exp(i psi); accumulate; z <- z q (the next wavenumber).
template <bool DiameterSlope, bool DiskSlope, bool Current, bool Heave>
inline void lattice_row(size_t nd, double* __restrict zr, double* __restrict zi,
                        const double* __restrict qr, const double* __restrict qi,
                        const double* __restrict Pr, const double* __restrict Pi,
                        const double* __restrict Xi, const double* __restrict Yi,
                        double* __restrict A1, double* __restrict A2, double* __restrict U,
                        double* __restrict Z1, double* __restrict Z2, double Kf, double Hf,
                        double Wf, double Gf) {
  for (size_t d = 0; d < nd; ++d) {
    const double wr = zr[d] * Pr[d] - zi[d] * Pi[d];  // a cos(psi)
    const double wi = zr[d] * Pi[d] + zi[d] * Pr[d];  // a sin(psi)
    if constexpr (DiameterSlope) {
      A1[d] += wi * Xi[d];  // a sin(psi) sin(k_f c_d r)
      A2[d] += wi * Yi[d];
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

/// z <- z q elementwise (complex).
inline void rotate(size_t n, double* __restrict zr, double* __restrict zi,
                   const double* __restrict qr, const double* __restrict qi) {
  for (size_t d = 0; d < n; ++d) {
    const double nzr = zr[d] * qr[d] - zi[d] * qi[d];
    zi[d] = zr[d] * qi[d] + zi[d] * qr[d];
    zr[d] = nzr;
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

}  // namespace

void WaveSpec::validate() const {
  const size_t n = amplitude.size();
  require(n >= 1, "waves: at least one component is needed (amplitude is empty)");
  require(omega.size() == n && direction.size() == n && phase.size() == n,
          cat("waves: amplitude, omega, direction and phase must have the same length (", n, ", ",
              omega.size(), ", ", direction.size(), ", ", phase.size(), ")"));
  for (size_t j = 0; j < n; ++j) {
    if (!(std::isfinite(amplitude[j]) && amplitude[j] >= 0.0)) throw ParameterError(cat("waves: amplitude[", j, "] = ", amplitude[j],
                " m is not allowed; it must be finite and >= 0 m"));
    if (!(std::isfinite(omega[j]) && omega[j] > 0.0)) throw ParameterError(cat("waves: omega[", j, "] = ", omega[j],
                " rad/s is not allowed; it must be finite and > 0 (period > 0 s)"));
    require_finite(direction[j], cat("waves: direction[", j, "] [rad]"));
    require_finite(phase[j], cat("waves: phase[", j, "] [rad]"));
  }
  require(depth > 0.0 && !std::isnan(depth),
          cat("waves: depth = ", depth, " m is not allowed; it must be > 0 m (infinite: deep water)"));
  require_positive(gravity, "waves: gravity", "m/s^2");
  require(std::isfinite(ramp) && ramp >= 0.0,
          cat("waves: ramp = ", ramp, " s is not allowed; it must be finite and >= 0 s"));
  if (lattice_nf > 0) {
    require(lattice_nd >= 1 && static_cast<size_t>(lattice_nf) * lattice_nd == n,
            cat("waves: lattice ", lattice_nf, " x ", lattice_nd, " does not match ", n,
                " components"));
    require(std::isfinite(lattice_k0) && lattice_k0 > 0.0 && std::isfinite(lattice_dk) &&
                lattice_dk >= 0.0,
            cat("waves: lattice k0 = ", lattice_k0, " rad/m and dk = ", lattice_dk,
                " rad/m are not allowed; they must be > 0 and >= 0"));
  }
}

double wavenumber(double omega, double depth, double gravity) {
  const double kdeep = omega * omega / gravity;
  if (!std::isfinite(depth)) return kdeep;
  // F(k) = g k tanh(kH) - omega^2 increases with k; tanh(kH) <= 1 and tanh(kH) <= kH give
  // k >= max(omega^2 / g, omega / sqrt(g H)). Newton from there, kept inside a bracket.
  const double w2 = omega * omega;
  auto F = [&](double k) { return gravity * k * std::tanh(k * depth) - w2; };
  double lo = std::max(kdeep, omega / std::sqrt(gravity * depth));
  double hi = 2.0 * lo;
  while (F(hi) < 0.0) hi *= 2.0;
  if (F(lo) >= 0.0) return lo;
  double k = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    const double f = F(k);
    if (f == 0.0) return k;
    if (f < 0.0) lo = k; else hi = k;
    const double th = std::tanh(k * depth);
    const double df = gravity * (th + k * depth * (1.0 - th * th));
    double next = k - f / df;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - k) <= 1e-15 * k) return next;
    k = next;
  }
  return k;
}

Waves::Waves(const WaveSpec& spec) : spec_(spec) {
  spec_.validate();
  const size_t n = spec_.amplitude.size();
  const double H = spec_.depth, g = spec_.gravity;
  a_ = spec_.amplitude;
  w_ = spec_.omega;
  k_.resize(n);
  kx_.resize(n);
  ky_.resize(n);
  ux_.resize(n);
  uy_.resize(n);
  orb_.resize(n);
  nf_ = spec_.lattice_nf;
  nd_ = spec_.lattice_nd;
  k0_ = spec_.lattice_k0;
  dk_ = spec_.lattice_dk;
  for (size_t j = 0; j < n; ++j) {
    double k = wavenumber(w_[j], H, g);
    if (nf_ > 0) {
      const int f = static_cast<int>(j) / nd_;
      const double kl = k0_ + f * dk_;
      if (!(std::abs(k - kl) <= 1e-8 * kl)) throw ParameterError(cat("waves: component ", j, " has wavenumber ", k,
                  " rad/m by the dispersion relation, not the lattice's ", kl, " rad/m"));
      k = kl;
    }
    const double th = spec_.direction[j];
    k_[j] = k;
    ux_[j] = std::cos(th);
    uy_[j] = std::sin(th);
    kx_[j] = k * ux_[j];
    ky_[j] = k * uy_[j];
    const double coth = std::isfinite(H) ? 1.0 / std::tanh(k * H) : 1.0;
    orb_[j] = w_[j] * a_[j] * coth;  // surface orbital speed (SPEC.md §9.9)
    kmax_ = std::max(kmax_, k);
  }
  if (nf_ > 0) {
    kf_.resize(nf_);
    wf_.resize(nf_);
    cothf_.resize(nf_);
    cd_.resize(nd_);
    sd_.resize(nd_);
    for (int d = 0; d < nd_; ++d) {
      cd_[d] = ux_[d];
      sd_[d] = uy_[d];
    }
    for (int f = 0; f < nf_; ++f) {
      kf_[f] = k_[static_cast<size_t>(f) * nd_];
      wf_[f] = w_[static_cast<size_t>(f) * nd_];
      cothf_[f] = std::isfinite(H) ? 1.0 / std::tanh(kf_[f] * H) : 1.0;
      for (int d = 0; d < nd_; ++d) {
        const size_t j = static_cast<size_t>(f) * nd_ + d;
        if (!(w_[j] == wf_[f] && spec_.direction[j] == spec_.direction[d])) throw ParameterError(cat("waves: component ", j, " does not follow the lattice layout (same omega for "
                    "a frequency, same direction for a direction index)"));
      }
    }
  }
  if (spec_.average == WaveAverage::Disk) (void)fastmath::DiskFactor::instance();
  c_.assign(n, 0.0);
  pr_.assign(n, 0.0);
  pi_.assign(n, 0.0);
}

double Waves::ramp_factor(double t) const {
  if (spec_.ramp <= 0.0) return 1.0;
  const double s = std::min(std::max(t / spec_.ramp, 0.0), 1.0);
  return s * s * (3.0 - 2.0 * s);  // S(s) = 3 s^2 - 2 s^3
}

double Waves::ramp_rate(double t) const {
  if (spec_.ramp <= 0.0) return 0.0;
  const double s = t / spec_.ramp;
  if (!(s > 0.0 && s < 1.0)) return 0.0;
  return 6.0 * s * (1.0 - s) / spec_.ramp;
}

double Waves::elevation(double x, double y, double t) const {
  double xi = 0.0;
  for (size_t j = 0; j < a_.size(); ++j)
    xi += a_[j] * std::cos(kx_[j] * x + ky_[j] * y - w_[j] * t + spec_.phase[j]);
  return ramp_factor(t) * xi;
}

void Waves::prepare(double t) const {
  S_ = ramp_factor(t);
  dS_ = ramp_rate(t);
  for (size_t j = 0; j < a_.size(); ++j) {
    c_[j] = std::remainder(spec_.phase[j] - w_[j] * t, kTwoPi);
    pr_[j] = a_[j] * std::cos(c_[j]);
    pi_[j] = a_[j] * std::sin(c_[j]);
  }
}

size_t Waves::scratch_size() const {
  return std::max<size_t>(13 * a_.size(), 23 * static_cast<size_t>(nd_) + 4 * nf_) + 8;
}

// ------------------------------------------------------------------ direct path

template <bool Disk, bool Slope, bool Current, bool Heave, bool Fast>
void Waves::direct(double x, double y, double r, double* scr, double* out) const {
  const size_t n = a_.size();
  constexpr bool kRadius = !Disk && (Slope || Current || Heave);  // sines of k r needed
  double* __restrict arg = scr;          // 4n: psi, kx r, ky r, k r
  double* __restrict S = scr + 4 * n;    // 4n sines
  double* __restrict C = scr + 8 * n;    // 4n cosines
  double* __restrict fk = scr + 12 * n;  // averaging factor of current and heave
  const double* __restrict kx = kx_.data();
  const double* __restrict ky = ky_.data();
  const double* __restrict k = k_.data();
  const double* __restrict c = c_.data();
  for (size_t j = 0; j < n; ++j) arg[j] = kx[j] * x + ky[j] * y + c[j];
  size_t m = n;
  if constexpr (kRadius) {
    for (size_t j = 0; j < n; ++j) {
      arg[n + j] = kx[j] * r;
      arg[2 * n + j] = ky[j] * r;
      arg[3 * n + j] = k[j] * r;
    }
    m = 4 * n;
  }
  trig_array<Fast>(arg, S, C, m);
  const double* __restrict sp = S;  // sin psi
  const double* __restrict cp = C;  // cos psi
  if constexpr (Disk) {
    const auto& J = fastmath::DiskFactor::instance();
    for (size_t j = 0; j < n; ++j) fk[j] = J(k[j] * r);
  } else if constexpr (kRadius) {
    for (size_t j = 0; j < n; ++j) fk[j] = S[3 * n + j] / arg[3 * n + j];  // sin(kr)/(kr)
  }
  double s1 = 0, s2 = 0, ux = 0, uy = 0, z1 = 0, z2 = 0;
  for (size_t j = 0; j < n; ++j) {  // fixed order
    if constexpr (Slope) {
      if constexpr (!Disk) {
        s1 += a_[j] * sp[j] * S[n + j];  // sin(kx r)
        s2 += a_[j] * sp[j] * S[2 * n + j];
      } else {
        const double t = a_[j] * sp[j] * fk[j];
        s1 += t * kx[j];
        s2 += t * ky[j];
      }
    }
    if constexpr (Current) {
      const double u = orb_[j] * cp[j] * fk[j];
      ux += u * ux_[j];
      uy += u * uy_[j];
    }
    if constexpr (Heave) {
      z1 += a_[j] * w_[j] * sp[j] * fk[j];
      z2 += a_[j] * cp[j] * fk[j];
    }
  }
  // slope: diameter -(1/r) sum a sin(psi) sin(k_x r); disk -sum a k sin(psi) J(kr)
  const double sscale = Disk ? -S_ : -S_ / r;
  out[0] = sscale * s1;
  out[1] = sscale * s2;
  out[2] = S_ * ux;
  out[3] = S_ * uy;
  out[4] = S_ * z1 + dS_ * z2;
}

// ------------------------------------------------------------------ lattice path

template <bool Disk, bool Slope, bool Current, bool Heave, bool Fast>
void Waves::on_lattice(double x, double y, double r, double* scr, double* out) const {
  const size_t nd = static_cast<size_t>(nd_), nf = static_cast<size_t>(nf_);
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
  const double* __restrict cd = cd_.data();
  const double* __restrict sd = sd_.data();
  const double k0 = k0_, dk = dk_;
  // Blocks of arg: [0] k0 s_d, [1] dk s_d, [2] k0 c_d r, [3] dk c_d r, [4] k0 s_d r, [5] dk s_d r,
  // then k_f r; exp(i arg) = C + i S.
  lattice_args(nd, cd, sd, x, y, r, k0, dk, arg);
  std::fill(A1, A1 + 5 * nd, 0.0);
  for (size_t f = 0; f < nf; ++f) arg[6 * nd + f] = kf_[f] * r;
  if constexpr (kXY) {
    trig_array<Fast>(arg, S, C, na);
  } else {
    trig_array<Fast>(arg, S, C, 2 * nd);
    if constexpr (!Disk) trig_array<Fast>(arg + 6 * nd, S + 6 * nd, C + 6 * nd, nf);
  }
  if constexpr (Disk) {
    const auto& J = fastmath::DiskFactor::instance();
    for (size_t f = 0; f < nf; ++f) G[f] = J(arg[6 * nd + f]);
  } else {
    for (size_t f = 0; f < nf; ++f) G[f] = S[6 * nd + f] / arg[6 * nd + f];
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
    const double* __restrict Pr = pr_.data() + f * nd;  // a exp(i (phi - omega t))
    const double* __restrict Pi = pi_.data() + f * nd;
    const double Kf = kf_[f] * G[f];              // disk slope factor
    const double Hf = wf_[f] * cothf_[f] * G[f];  // current factor
    const double Wf = wf_[f] * G[f], Gf = G[f];   // heave factors
    lattice_row<kXY, Disk && Slope, Current, Heave>(nd, zr, zi, qr, qi, Pr, Pi, Xi, Yi, A1, A2, U,
                                                     Z1, Z2, Kf, Hf, Wf, Gf);
    if constexpr (kXY) {
      rotate(nd, Xr, Xi, QXr, QXi);
      rotate(nd, Yr, Yi, QYr, QYi);
    }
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
  const double sscale = Disk ? -S_ : -S_ / r;
  out[0] = sscale * s1;
  out[1] = sscale * s2;
  out[2] = S_ * ux;
  out[3] = S_ * uy;
  out[4] = S_ * z1 + dS_ * z2;
}

template <bool Disk, bool Slope, bool Current, bool Heave>
void Waves::dispatch_rule(double x, double y, double r, double* scr, double* out) const {
  // The fast sine needs |argument| <= kSinCosMax: every argument is bounded by
  // k_max (|x| + |y| + r) + pi.
  const bool fast = kmax_ * (std::abs(x) + std::abs(y) + r) + 4.0 < fastmath::kSinCosMax;
  if (nf_ > 0) {
    if (fast) on_lattice<Disk, Slope, Current, Heave, true>(x, y, r, scr, out);
    else on_lattice<Disk, Slope, Current, Heave, false>(x, y, r, scr, out);
  } else {
    if (fast) direct<Disk, Slope, Current, Heave, true>(x, y, r, scr, out);
    else direct<Disk, Slope, Current, Heave, false>(x, y, r, scr, out);
  }
}

template <bool Slope, bool Current, bool Heave>
void Waves::dispatch(double x, double y, double r, double* scr, double* out) const {
  if (spec_.average == WaveAverage::Disk) dispatch_rule<true, Slope, Current, Heave>(x, y, r, scr, out);
  else dispatch_rule<false, Slope, Current, Heave>(x, y, r, scr, out);
}

void Waves::sample(double x, double y, double r, bool want_current, double* scr,
                   WaveSample& s) const {
  double out[5];
  if (want_current) dispatch<true, true, false>(x, y, r, scr, out);
  else dispatch<true, false, false>(x, y, r, scr, out);
  s.s1 = out[0];
  s.s2 = out[1];
  s.ux = want_current ? out[2] : 0.0;
  s.uy = want_current ? out[3] : 0.0;
}

double Waves::heave(double x, double y, double r, double* scr) const {
  double out[5];
  dispatch<false, false, true>(x, y, r, scr, out);
  return out[4];
}

}  // namespace floes
