// Surface waves (Sect. 6.3, docs/model.md §5): a sum of linear components
//   xi = S(t/t_ramp) sum_n a_n cos(k_n . x - omega_n t + phi_n)                        (Eq. 31)
// in deep water (omega^2 = g k) or finite depth H (omega^2 = g k tanh kH, solved once per
// component by safeguarded Newton). Per grain it gives the grain-averaged surface slope (for the
// wave torque, Eq. 34), the orbital current (Eqs. 32-33; finite depth: omega a coth(kH), §9.9)
// and the heave rate d(xi_bar)/dt, by one of two averaging rules:
//   diameter: slope_k = (xi(x + r e_k) - xi(x - r e_k)) / 2r, current and heave x sin(kr)/(kr);
//   disk:     slope, current and heave x 2 J1(kr)/(kr) (the exact average over the disk).
//
// Two evaluation paths give the same sums: a direct one for any list of components, and a
// lattice one for spectra discretised on a uniform wavenumber grid k_f = k0 + f dk times a set
// of directions (Waves.jonswap's default), where exp(i k_f s) follows from exp(i k0 s) by the
// recurrence z <- z exp(i dk s): per grain and direction a few sines, per component a few
// multiplications. Both are vectorised across grains (WaveKernels.inc): blocks of grains are
// evaluated lane by lane, each grain's bits independent of its neighbours in the block.
#pragma once

#include "floes/common.h"

#include <limits>
#include <vector>

namespace floes {

enum class WaveAverage { Diameter, Disk };

struct WaveSpec {
  std::vector<double> amplitude;  // a_n [m], >= 0
  std::vector<double> omega;      // angular frequency omega_n [rad/s], > 0
  std::vector<double> direction;  // propagation direction, counter-clockwise from +x [rad]
  std::vector<double> phase;      // phi_n [rad]
  double depth = std::numeric_limits<double>::infinity();  // H [m]; infinite = deep water
  double gravity = 9.81;          // g [m/s^2]
  WaveAverage average = WaveAverage::Diameter;
  double ramp = 0.0;              // t_ramp [s]; 0 = on at t = 0
  // Optional lattice layout (components ordered n = f * nd + d, wavenumber k0 + f dk, direction
  // of d the same for every f): enables the fast path. nf = 0: none.
  int lattice_nf = 0, lattice_nd = 0;
  double lattice_k0 = 0.0, lattice_dk = 0.0;

  void validate() const;
};

/// What a grain sees of the waves (ramp included).
struct WaveSample {
  double s1 = 0, s2 = 0;  // grain-averaged surface slope d(xi)/dx1, d(xi)/dx2 [-]
  double ux = 0, uy = 0;  // grain-averaged orbital current [m/s]
};

/// What the kernels read (views into a Waves, refreshed by Waves::prepare).
struct WaveKernelData {
  size_t n = 0;  // components
  const double *a = nullptr, *w = nullptr, *k = nullptr, *kx = nullptr, *ky = nullptr,
               *ux = nullptr, *uy = nullptr, *orb = nullptr, *c = nullptr, *pr = nullptr,
               *pi = nullptr;
  double S = 1.0, dS = 0.0, kmax = 0.0;
  double kr_max = 0.0;  // bounds every radius factor's argument per unit radius [rad/m]
  size_t nf = 0, nd = 0;  // lattice (nf = 0: none); pr, pi by f * nd + d
  double k0 = 0.0, dk = 0.0;
  long m = 0;  // k0 = m dk (an integer m >= 1), else 0
  const double *kf = nullptr, *wf = nullptr, *cothf = nullptr, *cd = nullptr, *sd = nullptr;
  const double *inv_k = nullptr, *inv_kf = nullptr;  // 1/k per component and per frequency
  bool disk = false;
};

/// Solves omega^2 = g k tanh(k H) for k (H infinite: k = omega^2 / g) [rad/m].
double wavenumber(double omega, double depth, double gravity);

class Waves {
 public:
  Waves() = default;
  explicit Waves(const WaveSpec& spec);

  bool active() const { return !a_.empty(); }
  size_t size() const { return a_.size(); }
  const WaveSpec& spec() const { return spec_; }
  const std::vector<double>& wavenumbers() const { return k_; }
  double gravity() const { return spec_.gravity; }
  bool lattice() const { return nf_ > 0; }

  double ramp_factor(double t) const;  // S(t / t_ramp)
  double ramp_rate(double t) const;    // dS/dt [1/s]

  /// Surface elevation at a point (no averaging), ramp included [m].
  double elevation(double x, double y, double t) const;

  /// Serial per-evaluation set-up at time t (component phases, ramp). Call before sample()
  /// and heave() and their block forms.
  void prepare(double t) const;
  /// Doubles of per-thread scratch that the evaluations need.
  size_t scratch_size() const;
  /// Slope and (if want_current) orbital current seen by n grains of radii r at (x, y): s1, s2
  /// and ux, uy (nullptr unless want_current) are arrays of n. Thread-safe after prepare().
  void sample_block(size_t n, const double* x, const double* y, const double* r,
                    bool want_current, double* scratch, double* s1, double* s2, double* ux,
                    double* uy) const;
  /// d(xi_bar)/dt of n grains, with the averaging rule and the ramp's rate, into zdot[n].
  void heave_block(size_t n, const double* x, const double* y, const double* r, double* scratch,
                   double* zdot) const;
  /// Slope, (if want_current) orbital current and heave rate in one pass: the same bits as
  /// sample_block() and heave_block() give.
  void sample_all_block(size_t n, const double* x, const double* y, const double* r,
                        bool want_current, double* scratch, double* s1, double* s2, double* ux,
                        double* uy, double* zdot) const;
  /// One grain: the same bits as in a block.
  void sample(double x, double y, double r, bool want_current, double* scratch,
              WaveSample& out) const;
  double heave(double x, double y, double r, double* scratch) const;

  /// The instruction-set variant of the kernels: 0 generic (the build's baseline), 1 AVX2,
  /// 2 AVX-512F (x86-64 with GCC or Clang). All give identical results; the default is the best
  /// the CPU supports, or FLOES_SIMD=generic|avx2|avx512 from the environment (Simd.h).
  int isa() const { return isa_; }
  /// Selects a variant (clamped to what the CPU supports); returns the one in use.
  int set_isa(int level);
  static int best_isa();

 private:
  WaveSpec spec_;
  int isa_ = 0;
  // per component
  std::vector<double> a_, w_, k_, kx_, ky_, ux_, uy_, orb_;  // orb_ = omega a coth(kH) [m/s]
  std::vector<double> inv_k_;
  double kmax_ = 0.0;
  // lattice: nf frequencies x nd directions
  int nf_ = 0, nd_ = 0;
  double k0_ = 0.0, dk_ = 0.0;
  long m_ = 0;  // k0 = m dk: exp(i k0 v) = exp(i dk v)^m (m_ = 0: not so)
  std::vector<double> kf_, wf_, cothf_, cd_, sd_, inv_kf_;
  // per evaluation (prepare): phase phi_n - omega_n t reduced to [-pi, pi], and
  // a_n exp(i (phi_n - omega_n t))
  mutable std::vector<double> c_, pr_, pi_;
  mutable double S_ = 1.0, dS_ = 0.0;
  mutable WaveKernelData K_;  // views of the above for the kernels, refreshed by prepare()
};

}  // namespace floes
