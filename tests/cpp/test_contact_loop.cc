// The vectorised contact loop (contact/ContactKernels.inc): the same bits for every candidate pair
// on every instruction-set variant, for any blocking, on its dense path (every pair evaluated in
// place) and its sparse one (the touching pairs from a compacted list), with and without
// increments and the tensile-force limit, in a periodic box; separated pairs get zeros and lose
// their history. (The contact physics itself is tested through Simulation in
// tests/python/test_contacts.py.)
#include <catch2/catch.hpp>

#include "bits.h"
#include "skips.h"

#include "floes/Simulation.h"
#include "floes/contact/ContactKernel.h"
#include "floes/forcing/Simd.h"
#include "floes/io/BenchmarkCase.h"

#include <cstring>
#include <random>

using namespace floes;

using floes::test::same_bits;

TEST_CASE("the contact loop gives the same bits on every variant, blocking and path") {
  BenchmarkSpec spec;
  spec.grains = 900;
  spec.packing = "lattice";
  spec.radius = 10.0;
  SimulationOptions opt;
  opt.dt = 2e-4;
  auto sim = make_benchmark(spec, opt);  // a squeezed periodic lattice: every candidate touches
  REQUIRE(sim->box().any_periodic());
  {
    Grains& g = sim->mutable_grains();
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (size_t i = 0; i < g.size(); ++i) {
      g.vx[i] = 0.05 * u(rng);
      g.vy[i] = 0.05 * u(rng);
      g.wz[i] = 1e-2 * u(rng);
    }
  }
  sim->run(20);  // tangential histories built up
  Grains g = sim->grains();
  const ContactPairs base = sim->neighbours().contacts;
  const std::int64_t np = static_cast<std::int64_t>(base.size());
  REQUIRE(np > 1000);
  // shrink the grains by up to 3 % of the radius: about a fifth of the candidates still touch
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (size_t i = 0; i < g.size(); ++i) g.r[i] *= 1.0 - 0.03 * u(rng);
  GrainArray<double> shape;  // the loop's records of r, m, h, filled after the change of r
  fill_contact_shape(g, shape);
  for (bool increment : {true, false})
    for (bool limit : {false, true}) {
      // the reference: the baseline variant, sparse path, one pair at a time
      ContactPairs ref = base;
      std::int64_t touching = 0;
      {
        const ContactKernel k(ref, g, shape.data(), sim->box(), sim->materials(), opt.dt,
                              increment, limit, false);
        for (std::int64_t p = 0; p < np; ++p)
          touching += contact_range(0, sim->contact_model(), k, p, p + 1);
      }
      CHECK(touching > np / 10);
      CHECK(touching < np / 2);
      std::int64_t on = 0, cleared = 0;
      for (std::int64_t p = 0; p < np; ++p) {
        on += ref.on[p];
        if (!ref.on[p]) {
          CHECK(ref.fx[p] == 0.0);
          CHECK(ref.tb[p] == 0.0);
          cleared += ref.xi[p] == 0.0 && base.xi[p] != 0.0;
        }
      }
      CHECK(on == touching);
      CHECK(cleared > 0);  // separated pairs lost a history they had
      if (increment) CHECK(!same_bits(ref.xi, base.xi));
      for (int level = 0; level <= 2; ++level)
        for (bool dense : {false, true})
          for (std::int64_t block : {100, 256}) {
            INFO("increment " << increment << ", limit " << limit << ", variant "
                              << simd::clamp_level(level) << ", dense " << dense << ", block "
                              << block);
            if (simd::clamp_level(level) < level) {  // this CPU lacks the variant
              FLOES_NOT_COMPARED_HARDWARE("contact loop, instruction-set variant "
                                          << level << " (this CPU runs at most "
                                          << simd::clamp_level(level) << ")");
              continue;
            }
            ContactPairs v = base;
            const ContactKernel k(v, g, shape.data(), sim->box(), sim->materials(), opt.dt,
                                  increment, limit, dense);
            std::int64_t n = 0;
            for (std::int64_t p0 = 0; p0 < np; p0 += block)  // the last block partial
              n += contact_range(simd::clamp_level(level), sim->contact_model(), k, p0,
                                 std::min(np, p0 + block));
            CHECK(n == touching);
            CHECK(same_bits(v.xi, ref.xi));
            CHECK(same_bits(v.fx, ref.fx));
            CHECK(same_bits(v.fy, ref.fy));
            CHECK(same_bits(v.ta, ref.ta));
            CHECK(same_bits(v.tb, ref.tb));
            CHECK(same_bits(v.on, ref.on));
          }
    }
}
