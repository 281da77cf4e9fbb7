// One force term behind one small interface (docs/design.md, "Force components"): grain
// contacts (templated on the contact law), wall contacts, bonds and the external forcing are
// components; Simulation walks them and the integrator. Each evaluation has two stages:
//   compute      the per-pair (or per-term) results, written once per pair into the component's
//                own arrays, with or without history increments (docs/model.md §9.1);
//   gather_block each grain's sum over its pairs in a fixed order (by partner id), block by
//                block, in component order: pair first, then gather, so the result does not
//                depend on the number of threads (docs/model.md §8).
// Besides: the fastest rate for the stable time step, the stress contribution, the checkpoint
// state that the grain and bond arrays do not hold (pair histories by id), and the bytes held.
#pragma once

#include "floes/neighbor/VerletList.h"
#include "floes/state/Box.h"
#include "floes/state/Grains.h"

#include <cmath>
#include <cstddef>
#include <vector>

namespace floes {

/// What every component sees of one force evaluation.
struct ForceContext {
  const Grains& grains;
  const Box& box;
  double time;     // the force time [s] (t + dt inside a step)
  double dt;       // [s]
  bool increment;  // a step: advance the histories; otherwise evaluate the stored state only
  // inside an in-plane run (Simulation::in_plane, docs/design.md "In-plane runs"): every grain's
  // omega_1, omega_2, theta_1, theta_2 and every bond's f_z, m_tw, m_bt are +0
  bool in_plane = false;
};

/// The per-block sums of the gather (at most Forcing::kBlock grains from storage position i0).
struct GatherBlock {
  double *fx, *fy, *mx, *my, *mz;
};

/// Where a component's forces count: pair forces of contacts or bonds (the grains' pfx, pfy,
/// group_force and the Love-Weber stresses) or external forcing (added after them).
enum class ForceKind { Contact, Bond, External };

class ForceComponent {
 public:
  virtual ~ForceComponent() = default;
  virtual const char* name() const = 0;
  virtual ForceKind kind() const = 0;

  /// The grains' storage order or number changed (sorting, added grains, restore).
  virtual void storage_changed() {}
  /// Pair stage of one evaluation.
  virtual void compute(const ForceContext& ctx) = 0;
  /// Serial set-up of the gather stage (time weights, wave phases).
  virtual void prepare_gather(const ForceContext&) {}
  /// Doubles of per-thread scratch that gather_block needs.
  virtual size_t scratch_size() const { return 0; }
  /// Adds the forces and moments on the grains in storage positions [i0, i0 + m) to out[0 .. m).
  /// False if some grain could not be evaluated (finish_gather then reports it).
  virtual bool gather_block(const Grains& g, size_t i0, size_t m, double* scratch,
                            const GatherBlock& out) const = 0;
  /// After the blocks; `failed`: some gather_block returned false.
  virtual void finish_gather(const ForceContext&, bool /*failed*/) {}
  /// At the end of a step, after the second kick (bond failures, scheduled bondings).
  virtual void end_of_step(const ForceContext&) {}
  /// Whether the component may give a grain a moment about a horizontal axis (M_1, M_2) in the
  /// coming run. Where none may, no prescribed group sets omega_1 or omega_2 and every grain's
  /// omega_1, omega_2, theta_1, theta_2, M_1 and M_2 are +0, the run integrates the in-plane
  /// motion alone (docs/design.md, "In-plane runs"): the same bits. A component that writes M_1
  /// or M_2 must return true (the default).
  virtual bool tilts() const { return true; }
  /// The fastest mode [rad/s] for the stable time step (docs/model.md §8); 0 if none.
  virtual double fastest_rate(const Grains&) const { return 0.0; }
  /// Adds the Love-Weber stress of the latest evaluation (docs/model.md §6) to s, 4 entries
  /// (sxx, sxy, syx, syy) per grain by storage position.
  virtual void add_stress(const Grains&, const Box&, double /*time*/, std::vector<double>&) const {}
  /// Checkpoint state by id that the grain and bond arrays do not hold (pair histories).
  virtual HistoryTable history(const Grains&) const { return {}; }
  virtual void restore_history(const Grains&, const HistoryTable&) {}
  virtual size_t bytes() const { return 0; }
};

/// sigma_i += -(l_i/(pi r_i^2 h_i)) sym(n (x) F) for a pair force F on grain i (docs/model.md §6).
inline void add_pair_stress(const Grains& g, Index i, double l, double nx, double ny, double fx,
                            double fy, std::vector<double>& s) {
  const double c = -l / (kPi * g.r[i] * g.r[i] * g.h[i]);
  const double off = 0.5 * (nx * fy + ny * fx);
  s[4 * i + 0] += c * nx * fx;
  s[4 * i + 1] += c * off;
  s[4 * i + 2] += c * off;
  s[4 * i + 3] += c * ny * fy;
}

/// The unit normal from i to j and the lever arms of a grain pair (docs/model.md §2).
inline void pair_geometry(const Grains& g, const Box& box, Index i, Index j, double& nx,
                          double& ny, double& li, double& lj) {
  double dx = g.x[j] - g.x[i], dy = g.y[j] - g.y[i];
  box.minimum_image(dx, dy);
  const double d = std::sqrt(dx * dx + dy * dy);
  nx = dx / d;
  ny = dy / d;
  li = d * g.r[i] / (g.r[i] + g.r[j]);
  lj = d * g.r[j] / (g.r[i] + g.r[j]);
}

}  // namespace floes
