// The parallel bonds as a force component (ForceComponent.h, docs/model.md §4): bond types,
// the bonds and their failures, bond creation (explicit pairs, by neighbourhood, on a schedule).
// The pair stage is the vectorised bond loop (BondKernels.inc) over blocks of bonds; the gather
// sums a grain's intact bonds in the order of the partner's id; the end of a step records the
// failures found in it and performs the scheduled bondings.
#pragma once

#include "floes/ForceComponent.h"
#include "floes/bond/BondCreation.h"
#include "floes/bond/BondType.h"
#include "floes/forcing/Forcing.h"
#include "floes/state/Bonds.h"

#include <cstdint>
#include <vector>

namespace floes {

/// One bond failure (docs/model.md §9.6).
struct Failure {
  double time;     // end of the step in which it failed [s]
  Id i, j;         // grain ids
  double x, y;     // the bond point [m]
  int mode;        // FailureMode
  std::int64_t bond;  // the bond's row in the bond table (Bonds.h)
};

class BondForces final : public ForceComponent {
 public:
  /// `forcing` gives the heave rate of the `heave` variant; `rng` draws the bond thicknesses.
  BondForces(const Grains& grains, const Box& box, const Forcing& forcing, Random& rng,
             Quasi3D q3d)
      : g_(grains), box_(box), forcing_(forcing), rng_(rng), q3d_(q3d) {}

  const char* name() const override { return "bonds"; }
  ForceKind kind() const override { return ForceKind::Bond; }

  // ---- configuration (docs/model.md §4, §9.7)
  int add_bond_type(const BondType& t);
  /// Bonds explicit id pairs at time t [s]; returns the number made.
  size_t add_bonds(const std::vector<Id>& i, const std::vector<Id>& j, int type, double t);
  /// Bonds every not-yet-bonded pair with gap below max_gap [m]; returns the number made.
  size_t bond_neighbours(double max_gap, int type, double t);
  void schedule_bonding(double max_gap, int type, double every, std::vector<double> at, double t);

  /// The bonds in storage order; Bonds::table() gives a column in the bond table's order.
  const Bonds& bonds() const { return bonds_; }
  Bonds& mutable_bonds() { dirty_ = true; ++generation_; return bonds_; }
  const std::vector<BondType>& types() const { return types_; }
  const std::vector<Failure>& failures() const { return failures_; }
  std::vector<Failure>& mutable_failures() { ++generation_; return failures_; }
  /// Counts the changes of the bonds and failures from outside (a restore): with the step, the
  /// bond count and the failure count it tells a reader whether a copy it took is current.
  std::uint64_t generation() const { return generation_; }
  const std::vector<BondingSchedule>& schedules() const { return schedules_; }
  std::vector<BondingSchedule>& mutable_schedules() { return schedules_; }

  // ---- the component
  void storage_changed() override { dirty_ = true; }
  void compute(const ForceContext& ctx) override;
  bool gather_block(const Grains& g, size_t i0, size_t m, double* scratch,
                    const GatherBlock& out) const override;
  void end_of_step(const ForceContext& ctx) override;
  double fastest_rate(const Grains& g) const override;
  /// True where some bond's out-of-plane state (f_z, m_tw, m_bt) is not +0. Only that state
  /// gives the grains moments about horizontal axes (Eq. 18), and only the grains' omega_1,
  /// omega_2 and the heave rate (zero without waves) change it (Eqs. 14-17): from +0, with the
  /// grains in the plane, it stays at +0 (gamma (+0) + (+-0) = +0) and the bonds' M_1, M_2 are
  /// +-0, which add +0 to the grains' sums (docs/design.md, "In-plane runs"). New bonds start
  /// from +0.
  bool tilts() const override;
  void add_stress(const Grains& g, const Box& box, double time,
                  std::vector<double>& s) const override;
  size_t bytes() const override;

 private:
  void refresh();
  double draw_thickness(const BondType& t);

  const Grains& g_;
  const Box& box_;
  const Forcing& forcing_;
  Random& rng_;
  Quasi3D q3d_;
  std::vector<BondType> types_;
  Bonds bonds_;
  std::vector<Failure> failures_;
  std::vector<BondingSchedule> schedules_;
  std::vector<double> zdot_;  // the `heave` variant's heave rates of one evaluation
  // per bond type: retention of one step and the three strengths (reused: no allocation a step)
  std::vector<double> gamma_, strengths_;
  bool dirty_ = true;         // storage positions and gather lists to refresh
  // bonds broken in the live range since the last refresh; more than live / kCompactFraction:
  // refresh, which stores them after the intact ones (Bonds::live)
  size_t broken_live_ = 0;
  static constexpr size_t kCompactFraction = 8;
  std::uint64_t generation_ = 0;  // see generation()
  bool any_failing_ = false;  // some intact bond failed in the latest evaluation
  bool tilt_written_ = true;  // the latest evaluation wrote Bonds::tilt_result (not in the plane)
};

}  // namespace floes
