// Determinism (docs/model.md §8, §9.1): bitwise-identical trajectories for 1 and 2 OpenMP threads in a
// dense squeezed system (every loop threaded: the parallel threshold lowered to 0), run(a); run(b)
// == run(a + b), and forces before the first step evaluated without history increments.
#include <catch2/catch.hpp>

#include "skips.h"

#include "floes/Simulation.h"
#include "floes/io/BenchmarkCase.h"

#include <cstring>
#include <random>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace floes;

namespace {

struct Snapshot {
  std::vector<double> v;  // by id: x, y, vx, vy, wz, fx, fy, mz
  bool operator==(const Snapshot& o) const {
    return v.size() == o.v.size() &&
           std::memcmp(v.data(), o.v.data(), v.size() * sizeof(double)) == 0;
  }
};

Snapshot snapshot(const Simulation& s) {
  const Grains& g = s.grains();
  Snapshot out;
  for (size_t k = 0; k < g.size(); ++k) {
    const Index i = g.index_of[k];
    for (double q : {g.x[i], g.y[i], g.vx[i], g.vy[i], g.wz[i], g.fx[i], g.fy[i], g.mz[i]})
      out.v.push_back(q);
  }
  return out;
}

// The benchmark system (squeezed periodic triangular lattice or polydisperse pack, Table 1 ice),
// stirred: velocities and spins large enough that contacts slide, open and close.
std::unique_ptr<Simulation> dense_system(const std::string& packing, std::int64_t n) {
  BenchmarkSpec spec;
  spec.grains = n;
  spec.packing = packing;
  spec.radius = 10.0;
  SimulationOptions opt;
  opt.dt = 2e-4;
  opt.skin = 0.005;  // small, so that the lists are rebuilt (and re-sorted) during the runs
  auto sim = make_benchmark(spec, opt);
  Grains& g = sim->mutable_grains();
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (size_t i = 0; i < g.size(); ++i) {
    g.vx[i] = 1.0 * u(rng);
    g.vy[i] = 1.0 * u(rng);
    g.wz[i] = 0.1 * u(rng);
  }
  return sim;
}

int threads_in_parallel_region() {
#ifdef _OPENMP
  int n = 0;
#pragma omp parallel
  {
#pragma omp single
    n = omp_get_num_threads();
  }
  return n;
#else
  return 1;
#endif
}

void set_threads(int n) {
#ifdef _OPENMP
  omp_set_num_threads(n);
#else
  (void)n;
#endif
}

}  // namespace

// Loops below the parallel threshold run on one thread (docs/design.md): the comparison lowers it
// to 0 so that every loop of these 2000-grain systems is threaded; restored however the test ends.
// The thread count is fixed too (run() would otherwise choose between one thread and two by
// timing: docs/design.md, "Threads on a loaded machine"), so that two threads run every step.
struct EveryLoopParallel {
  std::int64_t saved = parallel_min();
  bool adaptive = adaptive_threads();
  EveryLoopParallel() {
    parallel_min() = 0;
    adaptive_threads() = false;
  }
  ~EveryLoopParallel() {
    parallel_min() = saved;
    adaptive_threads() = adaptive;
  }
};

TEST_CASE("bitwise identical for 1 and 2 threads: dense squeezed systems", "[determinism]") {
#ifndef _OPENMP
  FLOES_NOT_COMPARED("built without OpenMP: one thread only, 1 and 2 threads not compared");
  return;
#endif
  const EveryLoopParallel parallel;
  REQUIRE(parallel_min() == 0);
  // (Kept small: on a busy machine libgomp's spin-waiting makes each 2-thread step slow.)
  for (const std::string packing : {"lattice", "poly"}) {
    INFO("packing " << packing);
    set_threads(1);
    REQUIRE(threads_in_parallel_region() == 1);
    auto one = dense_system(packing, 2000);
    one->run(200);
    set_threads(2);
#ifdef _OPENMP
    REQUIRE(threads_in_parallel_region() == 2);
#endif
    auto two = dense_system(packing, 2000);
    two->run(200);
    CHECK(one->contact_count() > 2 * static_cast<std::int64_t>(one->grains().size()));
    CHECK(one->neighbours().builds >= 3);  // the lists were rebuilt (and re-sorted) on the way
    CHECK(one->contact_count() == two->contact_count());
    CHECK(snapshot(*one) == snapshot(*two));
    if (packing == "poly") {
      // a thread switch in the middle of a run changes nothing either
      set_threads(1);
      auto mixed = dense_system(packing, 2000);
      mixed->run(120);
      set_threads(2);
      mixed->run(80);
      CHECK(snapshot(*mixed) == snapshot(*one));
    }
  }
  set_threads(1);
}

TEST_CASE("run(a); run(b) is bitwise run(a + b) (docs/model.md §9.1)", "[determinism]") {
  set_threads(1);
  auto whole = dense_system("poly", 1000);
  whole->run(250);
  auto parts = dense_system("poly", 1000);
  parts->run(0);
  parts->run(100);
  parts->ensure_forces();  // reading forces between runs must not change them
  parts->run(1);
  parts->run(149);
  CHECK(parts->step() == 250);
  CHECK(snapshot(*whole) == snapshot(*parts));
}

TEST_CASE("forces before the first step are evaluated without history increments",
          "[determinism]") {
  set_threads(1);
  auto sim = dense_system("lattice", 500);
  sim->ensure_forces();
  const auto& P = sim->neighbours().contacts;
  REQUIRE(sim->contact_count() > 0);
  for (size_t p = 0; p < P.size(); ++p) CHECK(P.xi[p] == 0.0);
  sim->ensure_forces();  // idempotent
  for (size_t p = 0; p < P.size(); ++p) CHECK(P.xi[p] == 0.0);
  sim->run(1);
  size_t nonzero = 0;
  for (size_t p = 0; p < P.size(); ++p) nonzero += P.on[p] && P.xi[p] != 0.0;
  CHECK(nonzero > P.size() / 4);
}
