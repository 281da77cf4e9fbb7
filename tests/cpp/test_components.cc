// Force components (cpp/floes/ForceComponent.h, docs/design.md "Force components"): a term
// registered with Simulation::add_force is evaluated once per force evaluation, gathered into
// the grains and asked for its fastest rate; a term that adds nothing changes no bit of the
// others; an external term adds to the total force but neither to the pair force (pfx,
// group_force) nor to the stresses. And the spatial sort (neighbor/SpatialSort.h) is the banded
// row order of the positions with ids breaking ties.
#include <catch2/catch.hpp>

#include "floes/Simulation.h"
#include "floes/neighbor/SpatialSort.h"

#include <array>
#include <cstring>
#include <memory>
#include <vector>

using namespace floes;

namespace {

/// A constant force on every grain (External), or nothing (kind Bond, zero force).
class ConstantPush final : public ForceComponent {
 public:
  ConstantPush(ForceKind kind, double fx, double fy, double rate)
      : kind_(kind), fx_(fx), fy_(fy), rate_(rate) {}
  const char* name() const override { return "push"; }
  ForceKind kind() const override { return kind_; }
  void compute(const ForceContext& ctx) override {
    ++computes;
    increments += ctx.increment ? 1 : 0;
  }
  bool gather_block(const Grains&, size_t, size_t m, double*, const GatherBlock& out) const override {
    for (size_t l = 0; l < m; ++l) {
      out.fx[l] += fx_;
      out.fy[l] += fy_;
    }
    return true;
  }
  double fastest_rate(const Grains&) const override { return rate_; }
  int computes = 0, increments = 0;

 private:
  ForceKind kind_;
  double fx_, fy_, rate_;
};

/// 4 x 4 grains overlapping by 1 % of the radius, bonded to their neighbours, moving.
std::unique_ptr<Simulation> bonded_pack() {
  SimulationOptions o;
  o.dt = 5e-5;
  o.quasi3d = "design";
  auto s = std::make_unique<Simulation>(o);
  const int mat = s->add_material(Material{});
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      s->add_grain(1.98 * a, 1.98 * b, 1.0, 0.5, mat, 0.01 * (a - b), 0.02 * b, 0.001 * a, 0.0,
                   0.01 * a);
  BondType t;
  t.tensile_strength = 2e5;
  const int type = s->add_bond_type(t);
  REQUIRE(s->bond_neighbours(0.05, type) == 24);
  return s;
}

std::vector<double> by_id(const Simulation& s) {
  const Grains& g = s.grains();
  std::vector<double> v;
  for (size_t k = 0; k < g.size(); ++k) {
    const Index i = g.index_of[k];
    for (double q : {g.x[i], g.y[i], g.vx[i], g.vy[i], g.wx[i], g.wy[i], g.wz[i], g.tx[i], g.ty[i],
                     g.fx[i], g.fy[i], g.mx[i], g.my[i], g.mz[i], g.pfx[i], g.pfy[i]})
      v.push_back(q);
  }
  return v;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("components that add nothing change no bit of the others") {
  auto ref = bonded_pack();
  ref->run(300);
  auto s = bonded_pack();
  auto& pair = static_cast<ConstantPush&>(
      s->add_force(std::make_unique<ConstantPush>(ForceKind::Bond, 0.0, 0.0, 0.0)));
  auto& ext = static_cast<ConstantPush&>(
      s->add_force(std::make_unique<ConstantPush>(ForceKind::External, 0.0, 0.0, 0.0)));
  // the pair term goes before the forcing, the external one after it
  const auto& c = s->components();
  REQUIRE(c.size() == 6);
  CHECK(c[3] == &pair);
  CHECK(c[4]->kind() == ForceKind::External);
  CHECK(c[5] == &ext);
  s->run(300);
  CHECK(ref->failures().size() == s->failures().size());
  CHECK(same_bits(by_id(*ref), by_id(*s)));
  // one evaluation without increments before the first step, then one with per step
  CHECK(pair.computes == 301);
  CHECK(pair.increments == 300);
  CHECK(ext.computes == 301);
}

TEST_CASE("an external term adds to the total force only; its rate bounds the time step") {
  auto ref = bonded_pack();
  ref->run(50);
  auto s = bonded_pack();
  s->run(50);
  const double dt_ref = ref->stable_dt();
  // both re-evaluated without increments from the same state (add_force invalidates the forces)
  ref->add_force(std::make_unique<ConstantPush>(ForceKind::External, 0.0, 0.0, 0.0));
  s->add_force(std::make_unique<ConstantPush>(ForceKind::External, 3.0, -2.0, 1e9));
  s->ensure_forces();
  ref->ensure_forces();
  const Grains &g = s->grains(), &r = ref->grains();
  for (size_t k = 0; k < g.size(); ++k) {
    const Index i = g.index_of[k], j = r.index_of[k];
    CHECK(g.fx[i] == r.fx[j] + 3.0);
    CHECK(g.fy[i] == r.fy[j] + -2.0);
    CHECK(g.pfx[i] == r.pfx[j]);
    CHECK(g.pfy[i] == r.pfy[j]);
    CHECK(g.mz[i] == r.mz[j]);
  }
  const std::vector<Id> all = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
  CHECK(s->group_force(all) == ref->group_force(all));
  const auto sa = s->grain_stress(StressSource::All), sr = ref->grain_stress(StressSource::All);
  CHECK(same_bits(sa, sr));
  CHECK(dt_ref > s->options().dt_safety * 2.0 / 1e9);
  CHECK(s->stable_dt() == s->options().dt_safety * 2.0 / 1e9);
}

namespace {
Grains grains_at(const std::vector<std::array<double, 2>>& at) {
  Grains g;
  for (const auto& p : at) g.add(p[0], p[1], 0.1, 1.0, 0, 900.0, 0, 0, 0, 0, 0);
  return g;
}
std::vector<Id> sorted_ids(const Grains& g, double row) {
  std::vector<Id> ids;
  for (Index i : row_order(g, row)) ids.push_back(g.id[i]);
  return ids;
}
}  // namespace

TEST_CASE("the spatial sort: rows along the shorter side, bands, ids breaking ties") {
  // a box 3 m across (x) and 10 m along (y): rows of 1 m run along x and follow each other in y
  const Grains g = grains_at({{0.5, 9.5},   // id 0: row 9
                              {2.5, 0.2},   // id 1: row 0, right
                              {0.1, 0.9},   // id 2: row 0, left
                              {1.0, 1.0},   // id 3: row 1 (a row's lower edge belongs to it)
                              {3.0, 0.0},   // id 4: row 0, the right edge
                              {0.0, 10.0},  // id 5: row 10, the top edge
                              {1.0, 1.0}});  // id 6: at the place of id 3
  CHECK(sorted_ids(g, 1.0) == std::vector<Id>{2, 1, 4, 3, 6, 0, 5});
  // the same grains turned by 90 degrees: the rows now run along y
  Grains t;
  for (size_t i = 0; i < g.size(); ++i) t.add(g.y[i], g.x[i], 0.1, 1.0, 0, 900.0, 0, 0, 0, 0, 0);
  CHECK(sorted_ids(t, 1.0) == std::vector<Id>{2, 1, 4, 3, 6, 0, 5});
  // the order depends on positions and ids only, not on the storage order
  Grains p = g;
  p.permute(std::vector<Index>{6, 5, 4, 3, 2, 1, 0});
  CHECK(sorted_ids(p, 1.0) == sorted_ids(g, 1.0));
  // bands: across a side wider than kRowsPerBand rows, the first band's rows come first
  const double w = kRowsPerBand;  // one band [m] for rows of 1 m
  const Grains b = grains_at({{w + 0.5, 0.5},       // id 0: band 1, row 0
                              {0.5, 3.0 * w - 1.0},  // id 1: band 0, the last row
                              {w - 0.5, 2.0},        // id 2: band 0, row 2
                              {0.0, 3.0 * w}});      // id 3: band 0, the top edge
  CHECK(sorted_ids(b, 1.0) == std::vector<Id>{2, 1, 3, 0});
  CHECK_THROWS_AS(row_order(g, 0.0), ParameterError);
}
