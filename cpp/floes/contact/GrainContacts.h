// Grain-grain contacts as a force component (ForceComponent.h), templated on the contact law
// (an evaluator struct of contact/, HOOMD's PotentialPair<Evaluator> cut): the pair loop over
// the Verlet candidates writes each pair's force once; the gather sums a grain's pairs in the
// order of the partner's id.
#pragma once

#include "floes/ForceComponent.h"
#include "floes/contact/ContactKernel.h"
#include "floes/contact/ContactLaw.h"
#include "floes/forcing/Simd.h"
#include "floes/neighbor/VerletList.h"
#include "floes/state/Material.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace floes {

template <class Law>
class GrainContacts final : public ForceComponent {
 public:
  /// The pairs live in the Verlet list (rebuilt by Simulation); materials are looked up per pair.
  GrainContacts(const Law& law, VerletList& verlet, const MaterialTable& materials,
                bool limit_force)
      : law_(law), model_(law), verlet_(verlet), materials_(materials), limit_(limit_force) {}

  const char* name() const override { return "contacts"; }
  ForceKind kind() const override { return ForceKind::Contact; }
  const Law& law() const { return law_; }

  void compute(const ForceContext& ctx) override {
    auto& P = verlet_.contacts;
    const std::int64_t np = static_cast<std::int64_t>(P.size());
    if (np == 0) return;
    // dense when more than 3/4 of the candidates touched at the last evaluation (the choice
    // changes no bit, only the cost)
    const bool dense = 4 * touching_ > 3 * np;
    if (shape_dirty_ || shape_.size() != kShape * ctx.grains.size()) {
      fill_contact_shape(ctx.grains, shape_);
      shape_dirty_ = false;
    }
    const ContactKernel kernel(P, ctx.grains, shape_.data(), ctx.box, materials_, ctx.dt,
                               ctx.increment, limit_, dense);
    const int level = simd::best_level();
    // blocks of pairs: vectorised across the pairs of a block (ContactKernels.inc)
    constexpr std::int64_t kB = kContactBlock;
    const std::int64_t nblocks = (np + kB - 1) / kB;
    std::int64_t touching = 0;
#pragma omp parallel for schedule(static) reduction(+ : touching) if(np > parallel_min())
    for (std::int64_t blk = 0; blk < nblocks; ++blk) {
      const std::int64_t p0 = blk * kB;
      touching += contact_range(level, model_, kernel, p0, std::min(np, p0 + kB));
    }
    touching_ = touching;
    dense_ = 4 * touching > 3 * np;  // for the gather
  }

  bool gather_block(const Grains&, size_t i0, size_t m, double*,
                    const GatherBlock& out) const override {
    const auto& P = verlet_.contacts;
    if (P.size() == 0) return true;  // no candidate pair: nothing to add
    for (size_t l = 0; l < m; ++l) {
      const size_t i = i0 + l;
      double fx = out.fx[l], fy = out.fy[l], mz = out.mz[l];
      const std::int64_t k0 = P.gather.offsets[i], k1 = P.gather.offsets[i + 1];
      if (dense_) {
        // Branch-free where most pairs touch: a separated pair's results are +0 (compute), and
        // adding +0 or -0 to a sum that starts at +0 changes no bit (such a sum is never -0
        // under rounding to nearest), so every pair is added; x - y is x + (-y) exactly.
        for (std::int64_t k = k0; k < k1; ++k) {
          const std::int64_t e = P.gather.entries[k], p = e >> 1;
          const bool second = (e & 1) != 0;  // the grain is b of the pair
          const double sign = second ? -1.0 : 1.0;
          fx += sign * P.fx[p];
          fy += sign * P.fy[p];
          mz += second ? P.tb[p] : P.ta[p];
        }
      } else {
        // few touch (bonded ice): skip the others' results, the same sums
        for (std::int64_t k = k0; k < k1; ++k) {
          const std::int64_t e = P.gather.entries[k], p = e >> 1;
          if (!P.on[p]) continue;
          if (e & 1) {
            fx -= P.fx[p];
            fy -= P.fy[p];
            mz += P.tb[p];
          } else {
            fx += P.fx[p];
            fy += P.fy[p];
            mz += P.ta[p];
          }
        }
      }
      out.fx[l] = fx;
      out.fy[l] = fy;
      out.mz[l] = mz;
    }
    return true;
  }

  bool tilts() const override { return false; }  // forces in the plane, moments about z
  void storage_changed() override { shape_dirty_ = true; }

  double fastest_rate(const Grains& g) const override {
    double wmax = 0.0;
    for (size_t i = 0; i < g.size(); ++i) {
      // contact with an equal grain at an overlap of 1 % of the radius (docs/model.md §8)
      const PairMaterial& pm = materials_.pair(g.material[i], g.material[i]);
      ContactGeometry geo{0.01 * g.r[i], 0.5 * g.r[i], 0.5 * g.m[i], 2.0 * g.h[i]};
      const ContactCoefficients c = law_.coefficients(geo, pm);
      const double lever = 0.5 * (2.0 * g.r[i] - geo.delta);
      const double wt = std::sqrt(c.kn / geo.mstar);
      const double wr = std::sqrt(c.kt * lever * lever / (0.5 * g.Iz[i]));
      wmax = std::max(wmax, std::max(wt, wr));
    }
    return wmax;
  }

  void add_stress(const Grains& g, const Box& box, double, std::vector<double>& s) const override {
    const auto& P = verlet_.contacts;
    for (size_t p = 0; p < P.size(); ++p) {
      if (!P.on[p]) continue;
      double nx, ny, li, lj;
      pair_geometry(g, box, P.a[p], P.b[p], nx, ny, li, lj);
      add_pair_stress(g, P.a[p], li, nx, ny, P.fx[p], P.fy[p], s);
      add_pair_stress(g, P.b[p], lj, -nx, -ny, -P.fx[p], -P.fy[p], s);
    }
  }

  HistoryTable history(const Grains& g) const override { return verlet_.contact_history(g); }
  void restore_history(const Grains& g, const HistoryTable& t) override {
    auto& P = verlet_.contacts;
    for (size_t p = 0; p < P.size(); ++p)
      P.xi[p] = lookup(t, pair_key(g.id[P.a[p]], g.id[P.b[p]]));
  }
  size_t bytes() const override {
    return verlet_.contacts.bytes() + shape_.capacity() * sizeof(double);
  }

 private:
  Law law_;
  ContactModel model_;  // the same law, for the compiled pair loop (ContactKernel.h)
  VerletList& verlet_;
  const MaterialTable& materials_;
  bool limit_;
  std::int64_t touching_ = 0;  // touching pairs at the last evaluation
  bool dense_ = false;         // more than 3/4 of the candidates touch (the gather's choice)
  GrainArray<double> shape_;   // the grains' r, m, h for the pair loop (ContactKernel.h)
  bool shape_dirty_ = true;    // storage changed since shape_ was filled
};

}  // namespace floes
