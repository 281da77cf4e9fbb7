// Grain-wall contacts as a force component (ForceComponent.h), templated on the contact law:
// the wall has infinite radius and mass (docs/model.md §9.4). Candidates come from the Verlet
// list; the gather adds a grain's walls in the order of the wall index.
#pragma once

#include "floes/ForceComponent.h"
#include "floes/contact/ContactLaw.h"
#include "floes/neighbor/VerletList.h"
#include "floes/state/Material.h"
#include "floes/state/Walls.h"

#include <cmath>
#include <cstdint>
#include <vector>

namespace floes {

template <class Law>
class WallContacts final : public ForceComponent {
 public:
  WallContacts(const Law& law, VerletList& verlet, const std::vector<Wall>& walls,
               const MaterialTable& materials, bool limit_force)
      : law_(law), verlet_(verlet), walls_(walls), materials_(materials), limit_(limit_force) {}

  const char* name() const override { return "walls"; }
  ForceKind kind() const override { return ForceKind::Contact; }

  void compute(const ForceContext& ctx) override {
    auto& W = verlet_.wall_pairs;
    const auto& g = ctx.grains;
    const std::int64_t np = static_cast<std::int64_t>(W.size());
    const double dt = ctx.dt, t = ctx.time;
    const bool increment = ctx.increment;
    const bool limit = limit_;
#pragma omp parallel for schedule(static) if(np > parallel_min())
    for (std::int64_t p = 0; p < np; ++p) {
      const Index i = W.grain[p];
      const Wall& wall = walls_[W.wall[p]];
      const Vec2 pos(g.x[i], g.y[i]);
      const Vec2 dvec = wall.closest_point(pos, t) - pos;  // docs/model.md §9.4
      const double d = dvec.norm();
      if (d >= g.r[i] || d == 0.0) {
        W.on[p] = 0;
        W.xi[p] = 0.0;
        W.fx[p] = W.fy[p] = W.tz[p] = 0.0;
        continue;
      }
      const double nx = dvec.x() / d, ny = dvec.y() / d;
      const double tx = -ny, ty = nx;
      const double rvx = wall.velocity.x() - g.vx[i], rvy = wall.velocity.y() - g.vy[i];
      const double vn = rvx * nx + rvy * ny;
      const double vt = rvx * tx + rvy * ty - d * g.wz[i];
      ContactGeometry geo;
      geo.delta = g.r[i] - d;
      geo.Rstar = g.r[i];  // the wall: infinite radius and mass
      geo.mstar = g.m[i];
      geo.hc = 2.0 * g.h[i];
      const PairMaterial& pm = materials_.pair(g.material[i], wall.material);
      const ContactForce f = contact_force(law_, geo, pm, nx, ny, vn, vt, dt, increment, limit,
                                           W.xi[p], W.fx[p], W.fy[p]);
      W.on[p] = 1;
      W.tz[p] = d * f.ft;
    }
  }

  bool gather_block(const Grains&, size_t i0, size_t m, double*,
                    const GatherBlock& out) const override {
    const auto& W = verlet_.wall_pairs;
    if (W.size() == 0) return true;  // no wall near any grain: nothing to add
    for (size_t l = 0; l < m; ++l) {
      const size_t i = i0 + l;
      double fx = out.fx[l], fy = out.fy[l], mz = out.mz[l];
      for (std::int64_t k = W.gather.offsets[i]; k < W.gather.offsets[i + 1]; ++k) {
        const std::int64_t p = W.gather.entries[k] >> 1;
        if (!W.on[p]) continue;
        fx += W.fx[p];
        fy += W.fy[p];
        mz += W.tz[p];
      }
      out.fx[l] = fx;
      out.fy[l] = fy;
      out.mz[l] = mz;
    }
    return true;
  }

  bool tilts() const override { return false; }  // forces in the plane, moments about z

  void add_stress(const Grains& g, const Box&, double time, std::vector<double>& s) const override {
    const auto& W = verlet_.wall_pairs;
    for (size_t p = 0; p < W.size(); ++p) {
      if (!W.on[p]) continue;
      const Index i = W.grain[p];
      const Vec2 pos(g.x[i], g.y[i]);
      const Vec2 dv = walls_[W.wall[p]].closest_point(pos, time) - pos;
      const double d = dv.norm();
      add_pair_stress(g, i, d, dv.x() / d, dv.y() / d, W.fx[p], W.fy[p], s);
    }
  }

  HistoryTable history(const Grains& g) const override { return verlet_.wall_history(g); }
  void restore_history(const Grains& g, const HistoryTable& t) override {
    auto& W = verlet_.wall_pairs;
    for (size_t p = 0; p < W.size(); ++p)
      W.xi[p] = lookup(t, pair_key(g.id[W.grain[p]], static_cast<Id>(W.wall[p])));
  }
  // The wall pairs are not counted (as before the components): memory_bytes() unchanged.
  size_t bytes() const override { return 0; }

 private:
  Law law_;
  VerletList& verlet_;
  const std::vector<Wall>& walls_;
  const MaterialTable& materials_;
  bool limit_;
};

}  // namespace floes
