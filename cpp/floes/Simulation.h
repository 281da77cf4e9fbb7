// The simulation: owns the state (grains, walls, box, materials), the neighbour lists and the
// force models, and runs steps (SPEC.md §2, §8, §9).
#pragma once

#include "floes/contact/Registry.h"
#include "floes/forcing/Forcing.h"
#include "floes/integrate/VelocityVerlet.h"
#include "floes/neighbor/CellList.h"
#include "floes/neighbor/VerletList.h"
#include "floes/state/Box.h"
#include "floes/state/Grains.h"
#include "floes/state/Material.h"
#include "floes/state/Walls.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace floes {

struct SimulationOptions {
  double dt = 5e-4;              // time step [s]
  std::string contact = "hertz-disk";
  double linear_stiffness = 0;   // k_n for contact = "linear" [N/m]
  bool limit_force = false;      // clamp attractive normal damping forces at zero
  bool check_dt = true;          // refuse dt > stable_dt()
  double dt_safety = 0.2;        // s in dt_stable = s min 2/omega (SPEC.md §8)
  double skin = -1.0;            // Verlet skin [m]; < 0: 0.1 x the largest radius at first build
  int sort_every = 20;           // re-sort grains along a Morton curve every this many list builds

  void validate() const;
};

struct KineticEnergy {
  double translational = 0, rotational = 0;  // [J]
};

class Simulation {
 public:
  explicit Simulation(const SimulationOptions& options, const Box& box = Box{});

  // ---- set-up
  int add_material(const Material& m) { return materials_.add(m); }
  /// Adds one grain; returns its id. Checks the material index and periodic-box containment.
  Id add_grain(double x, double y, double r, double h, int material, double vx = 0, double vy = 0,
               double wx = 0, double wy = 0, double wz = 0);
  int add_wall(const Wall& w);

  // ---- running
  /// Runs `steps` velocity-Verlet steps. Throws StabilityError (dt > stable_dt with check_dt)
  /// and NonFiniteError.
  void run(std::int64_t steps);
  /// Largest stable time step by SPEC.md §8 [s] (infinite with no grains).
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
  double time() const { return static_cast<double>(step_) * opt_.dt; }  // SPEC.md §9.2

  KineticEnergy kinetic_energy() const;
  Vec2 momentum() const;
  double angular_momentum(const Vec2& origin) const;  // z: orbital + spin [kg m^2/s]
  std::int64_t contact_count() const;                  // touching grain pairs
  std::int64_t wall_contact_count() const;
  const VerletList& neighbours() const { return verlet_; }
  size_t memory_bytes() const;

  /// Evaluates forces from the stored state without increments if they are not valid (§9.1).
  void ensure_forces();
  void set_num_threads(int n);

  // ---- forcing (SPEC.md §5)
  Forcing& forcing() { invalidate(); return forcing_; }
  const Forcing& forcing() const { return forcing_; }

 private:
  void invalidate() { forces_valid_ = false; }
  void rebuild_lists(bool force_sort);
  void compute_forces(bool increment);
  template <class Law>
  void compute_contacts(const Law& law, bool increment);
  template <class Law>
  void compute_wall_contacts(const Law& law, bool increment);
  void gather();
  void check_finite() const;

  SimulationOptions opt_;
  Box box_;
  MaterialTable materials_;
  Grains grains_;
  std::vector<Wall> walls_;
  ContactModel model_;
  Forcing forcing_;
  CellList cells_;
  VerletList verlet_;
  std::int64_t step_ = 0;
  bool forces_valid_ = false;
  bool lists_valid_ = false;
};

}  // namespace floes
