#include "floes/forcing/Waves.h"

#include "floes/Parameters.h"
#include "floes/forcing/FastMath.h"
#include "floes/forcing/Simd.h"

#include <algorithm>

#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace floes {

namespace {

constexpr double kTwoPi = 2.0 * kPi;

}  // namespace

// The kernels, once per instruction set (Simd.h).
namespace wave_isa {
#define FLOES_SIMD_KERNELS "floes/forcing/WaveKernels.inc"
#include "floes/forcing/SimdVariants.inc"
#undef FLOES_SIMD_KERNELS
}  // namespace wave_isa

int Waves::best_isa() { return simd::best_level(); }

int Waves::set_isa(int level) {
  isa_ = simd::clamp_level(level);
  return isa_;
}

void WaveSpec::validate() const {
  const size_t n = amplitude.size();
  require(n >= 1, "waves: at least one component is needed (amplitude is empty)");
  require(omega.size() == n && direction.size() == n && phase.size() == n,
          cat("waves: amplitude, omega, direction and phase must have the same length (", n, ", ",
              omega.size(), ", ", direction.size(), ", ", phase.size(), ")"));
  // the ranges are the parameter table's (Parameters.cc, groups "waves" and "wave_spec")
  const Parameter& pa = parameter("waves", "amplitude");
  const Parameter& pw = parameter("wave_spec", "omega");
  const Parameter& pd = parameter("waves", "direction");
  const Parameter& pp = parameter("waves", "phase");
  for (size_t j = 0; j < n; ++j) {
    if (!pa.contains(amplitude[j])) pa.check(amplitude[j], 0.0, cat("waves: amplitude[", j, "]"));
    if (!pw.contains(omega[j])) pw.check(omega[j], 0.0, cat("waves: omega[", j, "]"));
    if (!pd.contains(direction[j])) pd.check(direction[j], 0.0, cat("waves: direction[", j, "]"));
    if (!pp.contains(phase[j])) pp.check(phase[j], 0.0, cat("waves: phase[", j, "]"));
  }
  if (!(std::isinf(depth) && depth > 0.0))  // infinite: deep water
    parameter("waves", "depth").check(depth);
  parameter("waves", "gravity").check(gravity);
  parameter("waves", "ramp").check(ramp);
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

Waves::Waves(const WaveSpec& spec) : spec_(spec), isa_(best_isa()) {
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
      if (!(std::abs(k - kl) <= 1e-8 * kl))
        throw ParameterError(cat("waves: component ", j, " has wavenumber ", k,
                                 " rad/m by the dispersion relation, not the lattice's ", kl,
                                 " rad/m"));
      k = kl;
    }
    const double th = spec_.direction[j];
    k_[j] = k;
    ux_[j] = std::cos(th);
    uy_[j] = std::sin(th);
    kx_[j] = k * ux_[j];
    ky_[j] = k * uy_[j];
    const double coth = std::isfinite(H) ? 1.0 / std::tanh(k * H) : 1.0;
    orb_[j] = w_[j] * a_[j] * coth;  // surface orbital speed (docs/model.md §9.9)
    kmax_ = std::max(kmax_, k);
  }
  inv_k_.resize(n);
  for (size_t j = 0; j < n; ++j) inv_k_[j] = 1.0 / k_[j];
  if (nf_ > 0) {
    kf_.resize(nf_);
    wf_.resize(nf_);
    cothf_.resize(nf_);
    cd_.assign(ux_.begin(), ux_.begin() + nd_);
    sd_.assign(uy_.begin(), uy_.begin() + nd_);
    for (int f = 0; f < nf_; ++f) {
      kf_[f] = k_[static_cast<size_t>(f) * nd_];
      wf_[f] = w_[static_cast<size_t>(f) * nd_];
      cothf_[f] = std::isfinite(H) ? 1.0 / std::tanh(kf_[f] * H) : 1.0;
      inv_kf_.push_back(1.0 / kf_[f]);
      for (int d = 0; d < nd_; ++d) {
        const size_t j = static_cast<size_t>(f) * nd_ + d;
        if (!(w_[j] == wf_[f] && spec_.direction[j] == spec_.direction[d]))
          throw ParameterError(cat("waves: component ", j,
                                   " does not follow the lattice layout (same omega for a "
                                   "frequency, same direction for a direction index)"));
      }
    }
  }
  if (nf_ > 0 && dk_ > 0.0) {
    const double m = std::round(k0_ / dk_);
    if (m >= 1.0 && m <= 1024.0 && std::abs(k0_ - m * dk_) <= 1e-12 * k0_) m_ = static_cast<long>(m);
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
  K_.n = a_.size();
  K_.a = a_.data();
  K_.w = w_.data();
  K_.k = k_.data();
  K_.kx = kx_.data();
  K_.ky = ky_.data();
  K_.ux = ux_.data();
  K_.uy = uy_.data();
  K_.orb = orb_.data();
  K_.c = c_.data();
  K_.pr = pr_.data();
  K_.pi = pi_.data();
  K_.S = S_;
  K_.dS = dS_;
  K_.kmax = kmax_;
  K_.kr_max = std::max({kmax_, k0_, dk_});  // |k_x|, |k_y| <= k; lattice: k0, dk (a = c_d r)
  K_.nf = static_cast<size_t>(nf_);
  K_.nd = static_cast<size_t>(nd_);
  K_.k0 = k0_;
  K_.dk = dk_;
  K_.m = m_;
  K_.kf = kf_.data();
  K_.wf = wf_.data();
  K_.cothf = cothf_.data();
  K_.cd = cd_.data();
  K_.sd = sd_.data();
  K_.inv_k = inv_k_.data();
  K_.inv_kf = inv_kf_.data();
  K_.disk = spec_.average == WaveAverage::Disk;
}

namespace {
inline void evaluate(int isa, const WaveKernelData& K, int mode, size_t n, const double* x,
                     const double* y, const double* r, double* scr, double* const* out) {
  using namespace wave_isa;
  FLOES_SIMD_DISPATCH(isa, evaluate, K, mode, n, x, y, r, scr, out);
}
}  // namespace

size_t Waves::scratch_size() const {
  return 4 * static_cast<size_t>(nf_) * (16 + 1) + 8;  // up to 16 lanes (two registers), + 8: alignment
}

void Waves::sample_block(size_t n, const double* x, const double* y, const double* r,
                         bool want_current, double* scr, double* s1, double* s2, double* ux,
                         double* uy) const {
  double* const out[5] = {s1, s2, want_current ? ux : nullptr, want_current ? uy : nullptr,
                          nullptr};
  evaluate(isa_, K_, want_current ? 1 : 0, n, x, y, r, scr, out);
}

void Waves::heave_block(size_t n, const double* x, const double* y, const double* r,
                        double* scr, double* zdot) const {
  double* const out[5] = {nullptr, nullptr, nullptr, nullptr, zdot};
  evaluate(isa_, K_, 2, n, x, y, r, scr, out);
}

void Waves::sample_all_block(size_t n, const double* x, const double* y, const double* r,
                             bool want_current, double* scr, double* s1, double* s2, double* ux,
                             double* uy, double* zdot) const {
  double* const out[5] = {s1, s2, want_current ? ux : nullptr, want_current ? uy : nullptr, zdot};
  evaluate(isa_, K_, want_current ? 4 : 3, n, x, y, r, scr, out);
}

void Waves::sample(double x, double y, double r, bool want_current, double* scr,
                   WaveSample& s) const {
  s = WaveSample();
  sample_block(1, &x, &y, &r, want_current, scr, &s.s1, &s.s2, &s.ux, &s.uy);
}

double Waves::heave(double x, double y, double r, double* scr) const {
  double z = 0.0;
  heave_block(1, &x, &y, &r, scr, &z);
  return z;
}

}  // namespace floes
