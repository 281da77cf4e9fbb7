// The simulation: owns the state (grains, walls, box, materials), the neighbour lists and the
// force components (ForceComponent.h: contacts, walls, bonds, forcing), and runs steps
// (docs/model.md §2, §8, §9). It walks the components and the integrator; the force loops live
// in the components.
#pragma once

#include "floes/ForceComponent.h"
#include "floes/bond/BondForces.h"
#include "floes/contact/Registry.h"
#include "floes/forcing/ExternalForcing.h"
#include "floes/integrate/PrescribedMotion.h"
#include "floes/integrate/ThreadChoice.h"
#include "floes/integrate/VelocityVerlet.h"
#include "floes/neighbor/CellList.h"
#include "floes/neighbor/VerletList.h"
#include "floes/state/Bonds.h"
#include "floes/state/Box.h"
#include "floes/state/Grains.h"
#include "floes/state/Material.h"
#include "floes/state/Walls.h"

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace floes {

struct SimulationOptions {
  double dt = 5e-4;              // time step [s]
  std::string contact = contact_laws().front().name;  // the registry's default law
  double linear_stiffness = 0;   // k_n for contact = "linear" [N/m]
  bool limit_force = false;      // clamp attractive normal damping forces at zero
  bool check_dt = true;          // refuse dt > stable_dt()
  double dt_safety = 0.2;        // s in dt_stable = s min 2/omega (docs/model.md §8)
  double skin = -1.0;            // Verlet skin [m]; < 0: 0.1 x the largest radius at first build
  int sort_every = 20;           // re-sort grains row by row every this many list builds
  // vertical bond shear (docs/model.md §4): one of the table's choices, the first by default
  std::string quasi3d = parameter("simulation", "quasi3d").choices.front();
  std::uint64_t seed = 0;        // seed of the simulation's generator (bond thicknesses)

  void validate() const;
};

enum class StressSource { Contacts, Bonds, All };

/// Wall time of run()'s steps by phase (docs/benchmarks.md, "Where a step goes"). Off by
/// default; when on, one steady_clock read per phase per step (about 10 per step), and with
/// `cpu` also the process's CPU time (all threads; a system call, about 1 us a read).
struct StepProfile {
  enum Phase {
    Kick1,       // the prescribed velocities at the half step (first step of a run())
    Drift,       // first half kick, drift and displacement check: one pass (first step only)
    Neighbours,  // the rebuild rule's wall part and list rebuilds (sort, cells, pairs, gather lists)
    Contacts,    // grain-grain pair stage
    Walls,       // grain-wall pair stage
    Bonds,       // bond pair stage
    Other,       // pair stages of the other components (forcing: none; added components)
    Gather,      // the per-grain sums of all components, with the external forcing
    Kick2,       // second half kick (prescribed velocities, finiteness check) and, but in a
                 // run()'s last step, the next step's first half kick and drift: one pass
    EndOfStep,   // bond failures, scheduled bondings
    kPhases
  };
  static constexpr const char* kNames[kPhases] = {"kick1",  "drift", "neighbours", "contacts",
                                                  "walls",  "bonds", "other",      "gather",
                                                  "kick2",  "end_of_step"};
  bool enabled = false, cpu = false;
  std::array<double, kPhases> seconds{};      // wall time [s], summed over the profiled steps
  std::array<double, kPhases> cpu_seconds{};  // CPU time of all threads [s] (with `cpu`)
  std::int64_t steps = 0;                 // steps profiled
  std::int64_t rebuilds = 0;              // neighbour-list builds in them
  void reset() {
    seconds.fill(0.0);
    cpu_seconds.fill(0.0);
    steps = rebuilds = 0;
  }
};

struct KineticEnergy {
  double translational = 0, rotational = 0;  // [J]
};

class Simulation {
 public:
  explicit Simulation(const SimulationOptions& options, const Box& box = Box{});
  Simulation(const Simulation&) = delete;  // the components hold references into it
  Simulation& operator=(const Simulation&) = delete;

  // ---- set-up
  int add_material(const Material& m) { return materials_.add(m); }
  /// Adds one grain; returns its id. Checks the material index and periodic-box containment.
  Id add_grain(double x, double y, double r, double h, int material, double vx = 0, double vy = 0,
               double wx = 0, double wy = 0, double wz = 0);
  int add_wall(const Wall& w);
  /// Registers one more force term (docs/design.md, "Force components"): a pair term (kind
  /// Contact or Bond) is evaluated and gathered after the bonds, an External one after the
  /// forcing. Returns it.
  ForceComponent& add_force(std::unique_ptr<ForceComponent> c);
  /// The force components in evaluation and gather order.
  const std::vector<ForceComponent*>& components() const { return components_; }

  // ---- bonds (docs/model.md §4)
  int add_bond_type(const BondType& t) { return bonds_.add_bond_type(t); }
  /// Bonds explicit id pairs (each with its own drawn thickness); returns the number made.
  size_t add_bonds(const std::vector<Id>& i, const std::vector<Id>& j, int type);
  /// Bonds every not-yet-bonded pair with gap below max_gap [m]; returns the number made.
  size_t bond_neighbours(double max_gap, int type);
  /// Repeats bond_neighbours at the given times or every `every` seconds (refreezing).
  void schedule_bonding(double max_gap, int type, double every, std::vector<double> at) {
    bonds_.schedule_bonding(max_gap, type, every, std::move(at), time());
  }
  const Bonds& bonds() const { return bonds_.bonds(); }
  Bonds& mutable_bonds() { invalidate(); return bonds_.mutable_bonds(); }
  const std::vector<BondType>& bond_types() const { return bonds_.types(); }
  const std::vector<Failure>& failures() const { return bonds_.failures(); }
  std::vector<Failure>& mutable_failures() { return bonds_.mutable_failures(); }
  const std::vector<BondingSchedule>& schedules() const { return bonds_.schedules(); }
  std::vector<BondingSchedule>& mutable_schedules() { return bonds_.mutable_schedules(); }
  const BondForces& bond_forces() const { return bonds_; }
  Random& rng() { return rng_; }
  const Random& rng() const { return rng_; }

  // ---- prescribed motion (docs/model.md §9.8)
  /// The group's grains get u and omega from the functions instead of integration; a grain
  /// already in another group moves to this one. Returns the group index.
  int prescribe_motion(const std::vector<Id>& ids, const TimeFunction& velocity,
                       const TimeFunction& omega, bool omega_full, bool omega_free = false);
  void release_motion(const std::vector<Id>& ids);
  const std::vector<PrescribedGroup>& groups() const { return groups_; }
  /// Sum of contact, wall and bond forces on the grains (latest evaluation) [N].
  Vec2 group_force(const std::vector<Id>& ids);
  /// Love-Weber stress per grain, by storage position: (sxx, sxy, syx, syy) [Pa], compression
  /// positive (docs/model.md §6).
  std::vector<double> grain_stress(StressSource source);

  // ---- running
  /// Runs `steps` velocity-Verlet steps. Throws StabilityError (dt > stable_dt with check_dt)
  /// and NonFiniteError.
  void run(std::int64_t steps);
  /// Largest stable time step by docs/model.md §8 [s] (infinite with no grains).
  double stable_dt() const;

  // ---- state and diagnostics
  const Grains& grains() const { return grains_; }
  Grains& mutable_grains() { invalidate(); return grains_; }
  const std::vector<Wall>& walls() const { return walls_; }
  const Box& box() const { return box_; }
  const MaterialTable& materials() const { return materials_; }
  const SimulationOptions& options() const { return opt_; }
  const ContactModel& contact_model() const { return model_; }
  double dt() const { return opt_.dt; }
  std::int64_t step() const { return step_; }
  double time() const { return static_cast<double>(step_) * opt_.dt; }  // docs/model.md §9.2

  KineticEnergy kinetic_energy() const;
  Vec2 momentum() const;
  double angular_momentum(const Vec2& origin) const;  // z: orbital + spin [kg m^2/s]
  std::int64_t contact_count() const;                  // touching grain pairs
  std::int64_t bond_count() const { return static_cast<std::int64_t>(bonds().intact_count()); }
  std::int64_t wall_contact_count() const;
  const VerletList& neighbours() const { return verlet_; }
  size_t memory_bytes() const;

  // ---- checkpoint and restart (docs/model.md §8): the complete dynamic state
  /// Contact and wall-contact histories by id (see HistoryTable).
  HistoryTable contact_histories() const { return contacts_->history(grains_); }
  HistoryTable wall_histories() const { return wall_contacts_->history(grains_); }
  /// Restores a checkpointed state after the grains, bonds, groups and schedules have been put
  /// back (mutable_grains / mutable_bonds ...): the step counter, the histories and the forces
  /// of the last evaluation (grain arrays fx .. mz, pfx, pfy as stored), so that the run
  /// continues bitwise.
  void restore(std::int64_t step, const HistoryTable& contacts, const HistoryTable& walls);

  /// Evaluates forces from the stored state without increments if they are not valid (§9.1).
  void ensure_forces();
  void set_num_threads(int n);

  // ---- profile of run() by phase (StepProfile)
  const StepProfile& profile() const { return profile_; }
  /// How run() chose its steps' thread count (ThreadChoice.h).
  const ThreadChoice& thread_choice() const { return threads_; }
  /// In-plane runs (docs/design.md, "In-plane runs"): whether run() may integrate the in-plane
  /// motion alone where nothing tilts (on by default; the same bits either way), and whether the
  /// latest run() did.
  void set_in_plane_allowed(bool on) { in_plane_allowed_ = on; }
  bool in_plane_allowed() const { return in_plane_allowed_; }
  bool last_run_in_plane() const { return last_in_plane_; }
  /// Whether a run starting now may integrate the in-plane motion alone: no force component
  /// tilts (ForceComponent::tilts), no prescribed group sets omega_1 or omega_2, and every
  /// grain's omega_1, omega_2, theta_1, theta_2, M_1, M_2 is +0 (bitwise).
  bool in_plane() const;
  void set_profiling(bool on, bool cpu = false) {
    profile_.enabled = on;
    profile_.cpu = on && cpu;
  }
  void reset_profile() { profile_.reset(); }

  // ---- forcing (docs/model.md §5)
  Forcing& forcing() { invalidate(); return forcing_.forcing(); }
  const Forcing& forcing() const { return forcing_.forcing(); }

 private:
  void invalidate() { forces_valid_ = false; }
  void storage_changed();
  void rebuild_lists(bool force_sort);
  ForceContext context(bool increment) const {
    return ForceContext{grains_, box_, time(), opt_.dt, increment, in_plane_run_};
  }
  void compute_forces(bool increment);
  void gather(const ForceContext& ctx);
  void check_finite() const;
  void apply_prescribed(double t);
  /// The prescribed velocities of every group at time t into `set` and set_omega_ (the
  /// integrator's form of apply_prescribed(t)).
  void prescribed_values(double t, std::vector<double>& set);
  void end_of_step();
  /// Charges the time since the previous mark to phase `p` (only inside a profiled step).
  void mark(int p) {
    if (!timing_) return;
    const auto t = std::chrono::steady_clock::now();
    profile_.seconds[p] += std::chrono::duration<double>(t - mark_).count();
    mark_ = t;
    if (profile_.cpu) {
      const double c = process_cpu_seconds();
      profile_.cpu_seconds[p] += c - cpu_mark_;
      cpu_mark_ = c;
    }
  }
  static double process_cpu_seconds();
  int phase_of(const ForceComponent* c) const;

  SimulationOptions opt_;
  Box box_;
  MaterialTable materials_;
  Grains grains_;
  std::vector<Wall> walls_;
  ContactModel model_;
  Random rng_;
  CellList cells_;
  VerletList verlet_;
  // the force components (their order is the order of evaluation, gather and stress sums)
  ExternalForcing forcing_;
  BondForces bonds_;
  std::unique_ptr<ForceComponent> contacts_, wall_contacts_;
  std::vector<std::unique_ptr<ForceComponent>> added_;
  std::vector<ForceComponent*> components_;  // pair terms first, then the external ones
  std::vector<PrescribedGroup> groups_;
  std::vector<double> set_, set_next_;    // prescribed_values(): 5 per group
  std::vector<std::uint8_t> set_omega_;   // 1 per group
  bool moved_ = false, moved_known_ = false;  // the drift's verdict on the list rebuild rule
  std::int64_t step_ = 0;
  bool forces_valid_ = false;
  bool lists_valid_ = false;
  StepProfile profile_;
  ThreadChoice threads_;  // the steps' thread count, by timing (ThreadChoice.h)
  bool timing_ = false;  // inside a step of run() with profile_.enabled
  bool in_plane_run_ = false;  // inside run(), in_plane(): the in-plane kernels, M_1, M_2 left
  bool in_plane_allowed_ = true, last_in_plane_ = false;
  std::chrono::steady_clock::time_point mark_;
  double cpu_mark_ = 0.0;
};

}  // namespace floes
