// The vectorised bond loop (bond/BondKernels.inc): the same bits for every bond on every
// instruction-set variant and for any blocking, for each quasi-3-D variant and with and without
// increments, in a periodic box; broken bonds left untouched; failure modes set. (The bond
// physics itself is tested through Simulation in tests/python/test_bonds.py.)
#include <catch2/catch.hpp>

#include "bits.h"
#include "skips.h"

#include "floes/Simulation.h"
#include "floes/bond/ParallelBond.h"
#include "floes/forcing/Simd.h"
#include "floes/io/BenchmarkCase.h"

#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <set>

using namespace floes;

using floes::test::same_bits;

namespace {

constexpr double kDt = 2e-4;

/// The bonds of both tests: a squeezed periodic lattice of 900 disks bonded to its neighbours,
/// given random velocities and spins (tilting: omega_1 and omega_2 too, else in the plane) and
/// run for 30 steps, so that the bonds are loaded and some failed.
std::unique_ptr<Simulation> loaded_bonds(const BondType& bt, unsigned seed, bool tilting) {
  BenchmarkSpec spec;
  spec.grains = 900;
  spec.packing = "lattice";
  spec.radius = 10.0;
  SimulationOptions opt;
  opt.dt = kDt;
  auto sim = make_benchmark(spec, opt);
  REQUIRE(sim->box().any_periodic());
  const int type = sim->add_bond_type(bt);
  REQUIRE(sim->bond_neighbours(0.5, type) > 1000);
  Grains& g = sim->mutable_grains();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (size_t i = 0; i < g.size(); ++i) {
    g.vx[i] = 0.05 * u(rng);
    g.vy[i] = 0.05 * u(rng);
    if (tilting) {
      g.wx[i] = 1e-3 * u(rng);
      g.wy[i] = 1e-3 * u(rng);
    }
    g.wz[i] = 1e-3 * u(rng);
  }
  sim->run(30);
  return sim;
}

/// The bonds' state, results and failure flags of two evaluations, bit for bit (the moments
/// about the horizontal axes if `tilt`: an in-plane evaluation does not write them).
void check_same_bonds(const Bonds& v, const Bonds& ref, bool tilt = true) {
  CHECK(same_bits(v.fn, ref.fn));
  CHECK(same_bits(v.ft, ref.ft));
  CHECK(same_bits(v.fz, ref.fz));
  CHECK(same_bits(v.mtw, ref.mtw));
  CHECK(same_bits(v.mbt, ref.mbt));
  CHECK(same_bits(v.mbz, ref.mbz));
  CHECK(same_bits(v.result, ref.result));  // the forces and z-moments on i and j
  if (tilt) CHECK(same_bits(v.tilt_result, ref.tilt_result));
  CHECK(same_bits(v.failing, ref.failing));
}

BondType test_bond_type() {
  BondType bt;
  bt.tensile_strength = 3e5;
  bt.shear_strength = 4e5;
  bt.thickness_spread = 0.4;
  bt.retention = 0.99;
  return bt;
}

}  // namespace

TEST_CASE("the bond loop gives the same bits on every instruction-set variant and blocking") {
  const BondType bt = test_bond_type();
  auto sim = loaded_bonds(bt, 7, true);
  const Grains g = sim->grains();
  Bonds ref0 = sim->bonds();
  // broken bonds with values that must survive
  for (size_t p = 0; p < ref0.size(); p += 17) {
    ref0.intact[p] = 0;
    ref0.fn[p] = 123.0;
    ref0.result[floes::kBondResults * p + floes::kFx] = -7.0;
    ref0.tilt_result[floes::kTiltResults * p + floes::kMjy] = 5.0;
    ref0.failing[p] = 2;
  }
  std::vector<double> zdot(g.size());
  for (size_t i = 0; i < g.size(); ++i) zdot[i] = 1e-3 * std::sin(0.1 * i);
  const Box& box = sim->box();
  // evaluated with weaker bonds, so that some are over a strength and get a failure mode
  BondType weak = bt;
  weak.tensile_strength = 2e3;
  weak.compressive_strength = 5e3;
  weak.shear_strength = 3e3;
  const std::vector<BondType> types{weak};
  const double gamma = weak.gamma(kDt);
  const double strengths[3] = {weak.tensile_strength, weak.compressive_strength,
                               weak.shear_strength};
  int classified = 0;
  std::set<int> modes;  // the failure modes met (more than one: the classification is tested)
  for (Quasi3D q : {Quasi3D::Planar, Quasi3D::Design, Quasi3D::Heave})
    for (bool increment : {true, false}) {
      const double* zd = q == Quasi3D::Heave ? zdot.data() : nullptr;
      // the reference: the baseline variant, one bond at a time
      Bonds ref = ref0;
      {
        const ParallelBondKernel k(ref, g, box, kDt, q, zd, increment);
        const BondLoopArgs args{ref.intact.data(), ref.type.data(), &gamma, &strengths[0],
                                &strengths[1], &strengths[2]};
        for (std::int64_t p = 0; p < static_cast<std::int64_t>(ref.size()); ++p)
          if (bond_range(0, k, args, p, p + 1)) classify_failures(ref, types.data(), p, p + 1);
        for (size_t p = 0; p < ref.size(); ++p)
          if (ref.intact[p] && ref.failing[p]) modes.insert(ref.failing[p]);
        for (size_t p = 0; p < ref.size(); p += 17) {  // the broken bonds kept their values
          CHECK(ref.fn[p] == 123.0);
          CHECK(ref.result[floes::kBondResults * p + floes::kFx] == -7.0);
          CHECK(ref.tilt_result[floes::kTiltResults * p + floes::kMjy] == 5.0);
          CHECK(ref.failing[p] == 2);
        }
        if (increment) CHECK(!same_bits(ref.fn, ref0.fn));
      }
      for (int level = 0; level <= 2; ++level) {
        INFO("quasi3d " << static_cast<int>(q) << ", increment " << increment << ", variant "
                        << simd::clamp_level(level));
        if (simd::clamp_level(level) < level) {  // this CPU lacks the variant
          FLOES_NOT_COMPARED_HARDWARE("bond loop, instruction-set variant "
                                      << level << " (this CPU runs at most "
                                      << simd::clamp_level(level) << ")");
          continue;
        }
        Bonds v = ref0;
        const ParallelBondKernel k(v, g, box, kDt, q, zd, increment);
        const BondLoopArgs args{v.intact.data(), v.type.data(), &gamma, &strengths[0],
                                &strengths[1], &strengths[2]};
        const std::int64_t nb = static_cast<std::int64_t>(v.size());
        for (std::int64_t p0 = 0; p0 < nb; p0 += 100) {  // blocks, the last one partial
          const std::int64_t p1 = std::min(nb, p0 + 100);
          if (bond_range(simd::clamp_level(level), k, args, p0, p1)) {
            classify_failures(v, types.data(), p0, p1);
            ++classified;
          }
        }
        check_same_bonds(v, ref);
      }
    }
  CHECK(classified > 0);  // some bonds were over a strength: the modes were compared too
  CHECK(modes.size() >= 2);
}

TEST_CASE("the in-plane bond loop gives the bits of the full one") {
  // An in-plane state (docs/design.md, "In-plane runs"): the grains' omega_1, omega_2 and the
  // bonds' f_z, m_tw, m_bt at +0, in-plane motion and spin. The in-plane loop takes that state
  // as +0 without reading or writing it; the full loop must leave it at +0 and give the same
  // in-plane state, results and failure flags, for every quasi-3-D variant and instruction set.
  const BondType bt = test_bond_type();
  auto sim = loaded_bonds(bt, 11, false);
  REQUIRE(sim->last_run_in_plane());
  const Grains g = sim->grains();
  const Bonds ref0 = sim->bonds();
  const std::int64_t nb0 = static_cast<std::int64_t>(ref0.size());
  REQUIRE(all_plus_zero(ref0.fz.data(), nb0));
  REQUIRE(all_plus_zero(ref0.mtw.data(), nb0));
  REQUIRE(all_plus_zero(ref0.mbt.data(), nb0));
  const std::vector<double> zdot(g.size(), 0.0);  // the heave rate without waves
  const Box& box = sim->box();
  BondType weak = bt;  // some bonds over a strength: the failure flags are compared too
  weak.tensile_strength = 2e3;
  weak.compressive_strength = 5e3;
  weak.shear_strength = 3e3;
  const double gamma = weak.gamma(kDt);
  const double strengths[3] = {weak.tensile_strength, weak.compressive_strength,
                               weak.shear_strength};
  int flagged = 0;
  for (Quasi3D q : {Quasi3D::Planar, Quasi3D::Design, Quasi3D::Heave})
    for (int level = 0; level <= 2; ++level) {
      INFO("quasi3d " << static_cast<int>(q) << ", variant " << simd::clamp_level(level));
      if (simd::clamp_level(level) < level) {
        FLOES_NOT_COMPARED_HARDWARE("in-plane bond loop, instruction-set variant "
                                    << level << " (this CPU runs at most "
                                    << simd::clamp_level(level) << ")");
        continue;
      }
      const double* zd = q == Quasi3D::Heave ? zdot.data() : nullptr;
      Bonds full = ref0, plane = ref0;
      for (bool in_plane : {false, true}) {
        Bonds& v = in_plane ? plane : full;
        const ParallelBondKernel k(v, g, box, kDt, q, zd, true, in_plane);
        const BondLoopArgs args{v.intact.data(), v.type.data(), &gamma, &strengths[0],
                                &strengths[1], &strengths[2]};
        const std::int64_t nb = static_cast<std::int64_t>(v.size());
        for (std::int64_t p0 = 0; p0 < nb; p0 += 100)
          bond_range(simd::clamp_level(level), k, args, p0, std::min(nb, p0 + 100));
      }
      CHECK(!same_bits(full.fn, ref0.fn));  // the state advanced
      CHECK(same_bits(full.fz, ref0.fz));    // and stayed +0 out of the plane
      CHECK(same_bits(full.mtw, ref0.mtw));
      CHECK(same_bits(full.mbt, ref0.mbt));
      check_same_bonds(plane, full, false);
      // the full loop's moments about the horizontal axes, which the in-plane one does not
      // write, are +-0: they add nothing to the grains' sums (which start at +0)
      for (double t : full.tilt_result) CHECK(t == 0.0);
      CHECK(same_bits(plane.tilt_result, ref0.tilt_result));  // not written
      for (auto f : full.failing) flagged += f != 0;
    }
  CHECK(flagged > 0);
}

TEST_CASE("a bond stores its grain ids as 32-bit ends, the lower first") {
  Bonds B;
  B.add(7, 3, 0, 0.5, 0.0);
  REQUIRE(B.i[0] == 3);
  REQUIRE(B.j[0] == 7);
  const Id largest = std::numeric_limits<BondEnd>::max();
  B.add(largest, 0, 0, 0.5, 0.0);
  REQUIRE(B.id_table(B.j) == std::vector<Id>{7, largest});
  // an id beyond 32 bits cannot be stored: refused by name, not wrapped
  REQUIRE_THROWS_AS(B.add(0, largest + 1, 0, 0.5, 0.0), ParameterError);
  REQUIRE_THROWS_AS(B.add(-1, 2, 0, 0.5, 0.0), ParameterError);
  REQUIRE(B.size() == 2);
}

TEST_CASE("creation times are kept by runs of rows and read back row by row") {
  RowRuns c;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> t = {0.0, 0.0, 0.0, 2.5, 2.5, -0.0, -0.0, 0.0, nan, nan, 7.0};
  for (double v : t) c.push_back(v);
  REQUIRE(c.size() == t.size());
  REQUIRE(c.runs() == 6);  // 0 | 2.5 | -0 | 0 | NaN | 7: +0 and -0 are different bits
  for (size_t r = 0; r < t.size(); ++r) REQUIRE(same_bits(c[r], t[r]));
  for (size_t r0 = 0; r0 <= t.size(); ++r0)
    for (size_t r1 = r0; r1 <= t.size(); ++r1) {
      const std::vector<double> got = c.rows(r0, r1);
      REQUIRE(got.size() == r1 - r0);
      for (size_t r = r0; r < r1; ++r) REQUIRE(same_bits(got[r - r0], t[r]));
    }
}
