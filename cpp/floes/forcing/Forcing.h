// External forcing of the grains (docs/model.md §5): air and water drag (Eqs. 28-30), Coriolis
// (Eq. 23), wind and current fields, surface waves (Sect. 6.3: orbital current and wave torque,
// Eq. 34 in rotation angles). Evaluated per block of grains inside the loop that gathers the
// pair forces (Simulation::gather), so that the forces are written once per step: each grain's
// external force depends on its own state only, so results stay bitwise identical for any
// number of threads and any blocking. With no terms set it adds nothing.
#pragma once

#include "floes/forcing/Fields.h"
#include "floes/forcing/Simd.h"
#include "floes/forcing/Waves.h"
#include "floes/state/Grains.h"

#include <vector>

namespace floes {

/// Drag parameters (Eqs. 28-30). The coefficients have no default: drag exists once set.
struct DragParams {
  double air_density = 1.3;       // rho_a [kg m^-3]
  double water_density = 1025.0;  // rho_w [kg m^-3]
  double skin_air = 0.0;          // C_ha [-]
  double skin_water = 0.0;        // C_hw [-]
  double form_air = 0.0;          // C_va [-]
  double form_water = 0.0;        // C_vw [-]

  void validate() const;
};

/// The waves' effect on every grain at one evaluation, by storage position: slope [-], orbital
/// current [m/s] (zero without drag) and heave rate [m/s] (Forcing::sample_waves).
struct WaveFields {
  std::vector<double> s1, s2, ux, uy, zdot;
};

class Forcing {
 public:
  static constexpr double kEarthRotation = 7.2921e-5;  // Omega [rad/s] (docs/model.md §5)
  static constexpr double kDefaultWaterDensity = 1025.0;

  // ---- configuration
  void set_drag(const DragParams& p);
  void clear_drag() { has_drag_ = false; }
  bool has_drag() const { return has_drag_; }
  const DragParams& drag() const { return drag_; }
  /// Water density used by the wave torque: the drag's, else 1025 kg m^-3 [kg m^-3].
  double water_density() const { return has_drag_ ? drag_.water_density : kDefaultWaterDensity; }

  /// Wind u_a and current u_w (two components, [m/s]); an inactive Field clears them.
  void set_wind(Field f);
  void set_current(Field f);
  /// Latitude [degrees] for Coriolis (one component, values in [-90, 90]); inactive: no Coriolis.
  void set_latitude(Field f);
  const Field& wind() const { return wind_; }
  const Field& current() const { return current_; }
  const Field& latitude() const { return latitude_; }

  void set_waves(Waves w) { waves_ = std::move(w); }
  void clear_waves() { waves_ = Waves(); }
  const Waves& waves() const { return waves_; }

  bool any() const {
    return has_drag_ || wind_.active() || current_.active() || latitude_.active() ||
           waves_.active();
  }

  // ---- running
  /// Checks before a run over times [t0, t1] [s]: wind or current without drag (ParameterError),
  /// grid time cover, floating grains (density <= water density) when drag is set.
  void validate_for_run(const Grains& g, double t0, double t1) const;

  /// Grains per block of add_block().
  static constexpr size_t kBlock = 64;

  /// An evaluation at time t [s] is prepare(g, t) (serial: grid time weights, callbacks, wave
  /// phases), then add_block() over the grains (from any threads), then report_uncovered() if a
  /// block returned false. Uses the current (half-step) velocities.
  void prepare(const Grains& g, double t) const;
  /// Doubles of per-thread scratch for add_block().
  size_t scratch_size() const;
  /// Adds the external forces and moments of the grains in storage positions [i0, i0 + n)
  /// (n <= kBlock) to fx, fy, mx, my, mz [0..n). False if a grid does not cover one of them.
  /// pre: the waves of this evaluation sampled beforehand (sample_waves), or nullptr.
  bool add_block(const Grains& g, size_t i0, size_t n, double* scratch, double* fx, double* fy,
                 double* mx, double* my, double* mz, const WaveFields* pre = nullptr) const;
  /// Throws ParameterError naming the first grain (lowest id) that a grid does not cover, its
  /// position and the grid's extent.
  [[noreturn]] void report_uncovered(const Grains& g, double t) const;

  /// The instruction-set variant of the per-grain kernels (Simd.h; the waves' is their own):
  /// all give identical bits. set_isa clamps to what the CPU supports and returns the one used.
  int isa() const { return isa_; }
  int set_isa(int level) {
    isa_ = simd::clamp_level(level);
    return isa_;
  }

  /// prepare + add_block over all grains, adding to g.fx, fy, mx, my, mz (for direct users).
  void apply(Grains& g, double t) const;

  /// The fastest forcing mode [rad/s] for the stable time step: the wave tilt mode sqrt(c/I_x)
  /// with c = (pi/4) ((rho + rho_w)/2) g r^4 (docs/model.md §8); 0 without waves.
  double fastest_rate(const Grains& g) const;

  /// Vertical velocity of the grain centres (the `heave` variant, docs/model.md §4), by storage
  /// position: d(xi_bar)/dt at x_i with the waves' averaging rule and the ramp's rate; zero
  /// without waves. zdot is sized by the caller (g.size()).
  void heave_rate(const Grains& g, double t, std::vector<double>& zdot) const;
  /// Slope, orbital current and heave rate of every grain at time t in one pass (the `heave`
  /// variant needs the heave rate before the bonds; the gather then reuses the rest through
  /// add_block's `pre`). Requires waves; the same bits as heave_rate() and add_block() alone.
  void sample_waves(const Grains& g, double t, WaveFields& out) const;

 private:
  bool has_drag_ = false;
  DragParams drag_;
  Field wind_, current_, latitude_;
  Waves waves_;
  int isa_ = simd::best_level();
  // a block's rows of zeros, of the constant wind (u, v) and of the constant current (prepare)
  alignas(64) mutable double rows_[3][2 * kBlock] = {};
};

}  // namespace floes
