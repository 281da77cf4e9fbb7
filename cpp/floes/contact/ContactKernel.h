// The arrays of a step's grain-grain contact evaluation (GrainContacts.h): raw pointers taken
// once, so that the per-pair work (contact_range(), ContactKernels.inc: the arithmetic of
// docs/model.md §3 for one law) is nothing else.
#pragma once

#include "floes/common.h"
#include "floes/contact/ContactModel.h"
#include "floes/neighbor/VerletList.h"
#include "floes/state/Box.h"
#include "floes/state/Grains.h"
#include "floes/state/Material.h"

#include <algorithm>
#include <cstdint>

namespace floes {

/// Pairs per block of the vectorised loop (and of the threads' work in GrainContacts).
constexpr std::int64_t kContactBlock = 256;

/// The grains' fixed properties the contact loop reads, one 32-byte record per grain: r, m, h
/// and a pad (docs/design.md, "Memory layout for the hot loops"). Each side of a pair then
/// gathers them from one stream of cache lines instead of three (at 10^6 grains 3-5 ns per
/// grain-step less; docs/benchmarks.md, "Fewer streams"). The values are the grains' own:
/// the same bits.
enum ContactShape : int { kShapeR, kShapeM, kShapeH, kShapePad, kShape };

/// Fills `shape` (kShape per grain, in storage order) from the grains: after every change of
/// storage (grains added, re-sorted), r, m and h being fixed otherwise.
inline void fill_contact_shape(const Grains& g, GrainArray<double>& shape) {
  const size_t n = g.size();
  shape.resize(kShape * n);
  for (size_t i = 0; i < n; ++i) {
    double* s = shape.data() + kShape * i;
    s[kShapeR] = g.r[i];
    s[kShapeM] = g.m[i];
    s[kShapeH] = g.h[i];
    s[kShapePad] = 0.0;
  }
}

struct ContactKernel {
  /// `shape`: fill_contact_shape()'s records of the same grains.
  ContactKernel(ContactPairs& P, const Grains& g, const double* shape, const Box& box,
                const MaterialTable& materials, double dt, bool increment, bool limit_force,
                bool dense)
      : Lx(box.period(0)), Ly(box.period(1)), dt(dt), increment(increment),
        limit_force(limit_force), dense(dense), n_materials(materials.size()), pairs(materials.pairs()),
        a(P.a.data()), b(P.b.data()), material(g.material.data()),
        x(g.x.data()), y(g.y.data()), vx(g.vx.data()), vy(g.vy.data()), wz(g.wz.data()),
        r(shape + kShapeR), m(shape + kShapeM), h(shape + kShapeH),
        xi(P.xi.data()), fx(P.fx.data()), fy(P.fy.data()), ta(P.ta.data()), tb(P.tb.data()),
        on(P.on.data()) {}

  const double Lx, Ly;  // periodic lengths (infinity along an open axis)
  const double dt;
  const bool increment, limit_force;
  const bool dense;  // most candidates touch: evaluate all of them (else the touching ones only)
  const int n_materials;
  const PairMaterial* pairs;  // n_materials^2, row material[i] * n + material[j]
  const Index *a, *b;
  const int* material;
  const double *x, *y, *vx, *vy, *wz;
  const double *r, *m, *h;  // grain i's at r[kShape * i] .. (fill_contact_shape)
  double *xi, *fx, *fy, *ta, *tb;
  std::uint8_t* on;
};

/// Evaluates the candidate pairs [p0, p1) of the Verlet list with the contact law `model` and
/// the instruction-set variant `level` (forcing/Simd.h): for a touching pair its force on a
/// (fx, fy), the z-torques on a and b, on = 1 and (if `increment`) the new spring history; for a
/// separated pair zeros, on = 0 and the history cleared. Each pair's bits depend neither on the
/// variant nor on the blocking nor on `dense`. Returns the number of touching pairs.
std::int64_t contact_range(int level, const ContactModel& model, const ContactKernel& K,
                   std::int64_t p0, std::int64_t p1);

}  // namespace floes
