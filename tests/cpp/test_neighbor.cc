// Neighbour search (docs/model.md §8): cell list + Verlet list against an O(N^2) minimum-image search
// (periodic images included), the rebuild rule, the gather index, grain-wall pairs, and contact
// histories that survive list rebuilds and re-sorting.
#include <catch2/catch.hpp>

#include "floes/Simulation.h"
#include "floes/neighbor/CellList.h"
#include "floes/neighbor/VerletList.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

using namespace floes;

namespace {

using PairSet = std::set<std::pair<Id, Id>>;

Box periodic_box(double L1, double L2, bool p1 = true, bool p2 = true) {
  Box b;
  b.bounded = true;
  b.lo[0] = -0.5 * L1;
  b.hi[0] = 0.5 * L1;
  b.lo[1] = 10.0;
  b.hi[1] = 10.0 + L2;
  b.periodic[0] = p1;
  b.periodic[1] = p2;
  return b;
}

// Random polydisperse grains in [lo, hi)^2 (radii uniform in [rmin, rmax]); a few exactly on the
// lower edges and just below the upper ones.
Grains random_grains(const Box& box, size_t n, double rmin, double rmax, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Grains g;
  for (size_t k = 0; k < n; ++k) {
    double x = box.lo[0] + u(rng) * box.length(0), y = box.lo[1] + u(rng) * box.length(1);
    if (k == 0) x = box.lo[0];
    if (k == 1) y = box.lo[1];
    if (k == 2) x = std::nextafter(box.hi[0], box.lo[0]);
    if (k == 3) y = std::nextafter(box.hi[1], box.lo[1]);
    g.add(x, y, rmin + (rmax - rmin) * u(rng), 1.0, 0, 910.0, 0, 0, 0, 0, 0);
  }
  return g;
}

double separation(const Box& box, const Grains& g, Index i, Index j) {
  double dx = g.x[j] - g.x[i], dy = g.y[j] - g.y[i];
  // independent minimum image: nearest of the images -1, 0, +1
  auto best = [](double d, double L, bool periodic) {
    if (!periodic) return d;
    double b = d;
    for (int k = -2; k <= 2; ++k)
      if (std::fabs(d + k * L) < std::fabs(b)) b = d + k * L;
    return b;
  };
  dx = best(dx, box.length(0), box.bounded && box.periodic[0]);
  dy = best(dy, box.length(1), box.bounded && box.periodic[1]);
  return std::sqrt(dx * dx + dy * dy);
}

// Brute force: pairs (by id) with distance < r_i + r_j + extra; `near` collects pairs within
// a relative 1e-12 of the cutoff (either answer is right for those).
PairSet brute_pairs(const Box& box, const Grains& g, double extra, PairSet* near = nullptr) {
  PairSet s;
  for (Index i = 0; i < static_cast<Index>(g.size()); ++i)
    for (Index j = 0; j < static_cast<Index>(g.size()); ++j) {
      if (g.id[i] >= g.id[j]) continue;
      const double d = separation(box, g, i, j), cut = g.r[i] + g.r[j] + extra;
      if (d < cut) s.insert({g.id[i], g.id[j]});
      if (near && std::fabs(d - cut) < 1e-12 * cut) near->insert({g.id[i], g.id[j]});
    }
  return s;
}

PairSet list_pairs(const Grains& g, const ContactPairs& P) {
  PairSet s;
  for (size_t p = 0; p < P.size(); ++p) {
    const Id a = g.id[P.a[p]], b = g.id[P.b[p]];
    CHECK(a < b);  // the pair's a has the lower id
    s.insert({std::min(a, b), std::max(a, b)});
  }
  CHECK(s.size() == P.size());  // no pair listed twice
  return s;
}

void build(const Grains& g, const Box& box, double skin, CellList& cells, VerletList& v,
           const std::vector<Wall>& walls = {}) {
  double rmax = 0;
  for (double r : g.r) rmax = std::max(rmax, r);
  cells.build(g, box, 2 * rmax + skin);
  v.skin = skin;
  v.build(g, box, cells, walls, 0.0, {}, {});
}

void check_against_brute(const Box& box, const Grains& g, double skin) {
  CellList cells;
  VerletList v;
  build(g, box, skin, cells, v);
  PairSet near;
  const PairSet want = brute_pairs(box, g, skin, &near);
  const PairSet got = list_pairs(g, v.contacts);
  REQUIRE(want.size() > 0);
  std::vector<std::pair<Id, Id>> missing, extra;
  std::set_difference(want.begin(), want.end(), got.begin(), got.end(),
                      std::back_inserter(missing));
  std::set_difference(got.begin(), got.end(), want.begin(), want.end(), std::back_inserter(extra));
  auto not_near = [&](const std::pair<Id, Id>& p) { return near.count(p) == 0; };
  INFO("pairs: brute " << want.size() << ", list " << got.size() << "; cells " << cells.nx()
                       << " x " << cells.ny());
  CHECK(std::count_if(missing.begin(), missing.end(), not_near) == 0);
  CHECK(std::count_if(extra.begin(), extra.end(), not_near) == 0);

  // the gather index: each grain's pairs, each once, sorted by the partner's id
  const auto& G = v.contacts.gather;
  REQUIRE(G.offsets.size() == g.size() + 1);
  std::vector<int> seen(v.contacts.size(), 0);
  for (size_t i = 0; i < g.size(); ++i) {
    Id last = -1;
    for (auto k = G.offsets[i]; k < G.offsets[i + 1]; ++k) {
      const auto e = G.entries[k], p = e >> 1;
      const Index self = (e & 1) ? v.contacts.b[p] : v.contacts.a[p];
      const Index other = (e & 1) ? v.contacts.a[p] : v.contacts.b[p];
      CHECK(self == static_cast<Index>(i));
      CHECK(g.id[other] > last);
      last = g.id[other];
      ++seen[p];
    }
  }
  CHECK(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 2; }));
}

}  // namespace

TEST_CASE("box: minimum image and wrap", "[neighbor][box]") {
  const Box b = periodic_box(100.0, 50.0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-400.0, 400.0);
  for (int k = 0; k < 2000; ++k) {
    double dx = u(rng), dy = u(rng), mx = -dx, my = -dy;
    b.minimum_image(dx, dy);
    b.minimum_image(mx, my);
    CHECK(std::fabs(dx) <= 50.0);
    CHECK(std::fabs(dy) <= 25.0);
    CHECK(mx == -dx);  // exactly antisymmetric: pair forces stay equal and opposite
    CHECK(my == -dy);
    double x = u(rng), y = u(rng);
    b.wrap(x, y);
    CHECK(x >= b.lo[0]);
    CHECK(x < b.hi[0]);
    CHECK(y >= b.lo[1]);
    CHECK(y < b.hi[1]);
  }
  // just below the upper edge stays; exactly on it wraps to lo
  double x = std::nextafter(50.0, 0.0), y = 60.0;
  b.wrap(x, y);
  CHECK(x == std::nextafter(50.0, 0.0));
  CHECK(y == 10.0);
  // a tiny negative offset from lo must not round to hi (outside [lo, hi))
  x = -50.0 - 1e-15;
  y = 10.0 - 1e-15;
  b.wrap(x, y);
  CHECK(x < 50.0);
  CHECK(y < 60.0);
}

TEST_CASE("verlet list equals brute force: doubly periodic, polydisperse", "[neighbor]") {
  const Box box = periodic_box(120.0, 90.0);
  check_against_brute(box, random_grains(box, 1500, 0.5, 1.5, 11), 0.3);
}

TEST_CASE("verlet list equals brute force: periodic along one axis", "[neighbor]") {
  Box box = periodic_box(120.0, 90.0, true, false);
  check_against_brute(box, random_grains(box, 1200, 0.4, 1.6, 12), 0.25);
  box = periodic_box(120.0, 90.0, false, true);
  check_against_brute(box, random_grains(box, 1200, 0.4, 1.6, 13), 0.25);
}

TEST_CASE("verlet list equals brute force: unbounded plane", "[neighbor]") {
  const Box box = periodic_box(150.0, 80.0, false, false);  // only where grains are put
  Box open;
  check_against_brute(open, random_grains(box, 1200, 0.3, 2.0, 14), 0.5);
}

TEST_CASE("verlet list equals brute force: the smallest periodic box (two cells)", "[neighbor]") {
  // box length = 2 (2 r_max + skin): the +1 and -1 neighbour cells are the same cell
  const double rmax = 1.0, skin = 0.2, L = 2 * (2 * rmax + skin);
  const Box box = periodic_box(L, L);
  Grains g = random_grains(box, 12, 0.6, rmax, 15);
  check_against_brute(box, g, skin);
  // and a thin periodic strip: many cells along x, two along y
  const Box strip = periodic_box(40 * L, L);
  check_against_brute(strip, random_grains(strip, 300, 0.6, rmax, 16), skin);
}

TEST_CASE("verlet list equals brute force: sparse grains (capped cell count)", "[neighbor]") {
  const Box box = periodic_box(5000.0, 5000.0);
  Grains g = random_grains(box, 60, 50.0, 200.0, 17);
  // add a few close pairs across the periodic corners so that there is something to find
  g.add(box.lo[0] + 1.0, box.lo[1] + 1.0, 100.0, 1.0, 0, 910.0, 0, 0, 0, 0, 0);
  g.add(box.hi[0] - 1.0, box.hi[1] - 1.0, 100.0, 1.0, 0, 910.0, 0, 0, 0, 0, 0);
  g.add(box.hi[0] - 50.0, box.lo[1] + 30.0, 100.0, 1.0, 0, 910.0, 0, 0, 0, 0, 0);
  check_against_brute(box, g, 20.0);
}

TEST_CASE("rebuild rule: moves under half the skin keep every contact in the list",
          "[neighbor]") {
  const Box box = periodic_box(100.0, 100.0);
  Grains g = random_grains(box, 2500, 0.5, 1.2, 21);
  const double skin = 0.4;
  CellList cells;
  VerletList v;
  build(g, box, skin, cells, v);
  const PairSet listed = list_pairs(g, v.contacts);
  CHECK_FALSE(v.needs_rebuild(g, box, {}, 0.0));
  const Grains g0 = g;
  // every grain moves 0.49 skin in a random direction (some across the periodic edges)
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ang(0.0, 2 * kPi);
  for (size_t i = 0; i < g.size(); ++i) {
    const double a = ang(rng);
    g.x[i] += 0.49 * skin * std::cos(a);
    g.y[i] += 0.49 * skin * std::sin(a);
    box.wrap(g.x[i], g.y[i]);
  }
  CHECK_FALSE(v.needs_rebuild(g, box, {}, 0.0));  // wrapped moves count by minimum image
  const PairSet touching = brute_pairs(box, g, 0.0);
  REQUIRE(touching.size() > 100);
  for (const auto& p : touching) CHECK(listed.count(p) == 1);
  // one grain past half the skin from where it was at the build: rebuild
  Grains h = g0;
  h.x[9] += 0.51 * skin;
  box.wrap(h.x[9], h.y[9]);
  CHECK(v.needs_rebuild(h, box, {}, 0.0));
  h = g0;
  h.x[0] -= 0.49 * skin;  // grain 0 sits on the lower x edge: this move wraps to the upper one
  box.wrap(h.x[0], h.y[0]);
  CHECK(h.x[0] > 0.0);
  CHECK_FALSE(v.needs_rebuild(h, box, {}, 0.0));
  // a different number of grains: rebuild
  Grains more = g;
  more.add(0, 20, 1.0, 1.0, 0, 910.0, 0, 0, 0, 0, 0);
  CHECK(v.needs_rebuild(more, box, {}, 0.0));
  // a wall moving more than half the skin: rebuild
  Wall w;
  w.start = Vec2(-10, 20);
  w.end = Vec2(10, 20);
  w.velocity = Vec2(0.0, 1.0);
  CHECK_FALSE(v.needs_rebuild(g, box, {w}, 0.49 * skin));
  CHECK(v.needs_rebuild(g, box, {w}, 0.51 * skin));
}

TEST_CASE("grain-wall pairs equal brute force", "[neighbor][wall]") {
  Box open;
  const Box area = periodic_box(200.0, 200.0, false, false);
  Grains g = random_grains(area, 800, 0.5, 3.0, 31);
  std::vector<Wall> walls(3);
  walls[0].start = Vec2(-60, 30);
  walls[0].end = Vec2(40, 80);  // a segment
  walls[1].start = Vec2(0, 0);
  walls[1].end = Vec2(1, 1);  // an infinite line
  walls[1].infinite = true;
  walls[2].start = Vec2(90, 10);
  walls[2].end = Vec2(90, 200);
  const double skin = 0.7;
  CellList cells;
  VerletList v;
  build(g, open, skin, cells, v, walls);
  std::set<std::pair<Id, int>> want, got;
  for (size_t i = 0; i < g.size(); ++i)
    for (int w = 0; w < 3; ++w) {
      const Vec2 p(g.x[i], g.y[i]);
      if ((walls[w].closest_point(p, 0.0) - p).norm() < g.r[i] + skin) want.insert({g.id[i], w});
    }
  const auto& W = v.wall_pairs;
  for (size_t p = 0; p < W.size(); ++p) got.insert({g.id[W.grain[p]], W.wall[p]});
  CHECK(got.size() == W.size());
  CHECK(want.size() > 20);
  CHECK(got == want);
  // closest point of a segment is clamped to its ends; of a line it is not
  CHECK((walls[0].closest_point(Vec2(-200, 0), 0.0) - Vec2(-60, 30)).norm() < 1e-12);
  CHECK((walls[1].closest_point(Vec2(-200, 0), 0.0) - Vec2(-100, -100)).norm() < 1e-12);
  // a moving wall: at time t its points are shifted by velocity t
  Wall mv = walls[0];
  mv.velocity = Vec2(2.0, -1.0);
  CHECK((mv.closest_point(Vec2(-200, 0), 3.0) - Vec2(-54, 27)).norm() < 1e-12);
}

namespace {

// A dense, moving, frictional periodic packing: contacts persist, slide and break across many list
// rebuilds and re-sorts.
std::unique_ptr<Simulation> churning_system(double skin, int sort_every, std::uint64_t seed) {
  SimulationOptions o;
  o.dt = 2e-5;
  o.contact = "hertz-disk";
  o.skin = skin;
  o.sort_every = sort_every;
  Box box = periodic_box(60.0, 60.0);
  auto sim = std::make_unique<Simulation>(o, box);
  Material m;
  m.friction = 0.5;
  m.restitution = 0.7;
  const int mat = sim->add_material(m);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // a jittered square lattice of spacing 2 with radii 0.9 .. 1.1: a dense, overlapping pack
  for (int r = 0; r < 30; ++r)
    for (int c = 0; c < 30; ++c) {
      double x = box.lo[0] + 2.0 * c + 0.1 * u(rng), y = box.lo[1] + 2.0 * r + 0.1 * u(rng);
      box.wrap(x, y);
      sim->add_grain(x, y, 1.0 + 0.08 * u(rng), 0.5, mat, 3.0 * u(rng), 3.0 * u(rng), 0, 0,
                     2.0 * u(rng));
    }
  return sim;
}

}  // namespace

TEST_CASE("histories survive rebuilds and re-sorting: results independent of skin and sorting",
          "[neighbor][history]") {
  // Per-pair forces do not depend on storage order or on which non-touching pairs are listed, and
  // each grain sums its pairs by partner id: so the trajectory must be bitwise the same for any
  // skin and sorting period, as long as no contact is missed and no history is lost.
#ifdef _OPENMP
  omp_set_num_threads(1);  // thread independence is test_determinism's; keep this one fast
#endif
  auto a = churning_system(0.02, 1, 7);    // rebuild and re-sort very often
  auto b = churning_system(0.5, 1000, 7);  // rarely
  a->run(1500);
  b->run(1500);
  INFO("list builds: " << a->neighbours().builds << " vs " << b->neighbours().builds);
  CHECK(a->neighbours().builds > 10 * b->neighbours().builds);
  CHECK(a->contact_count() > 500);  // still a dense, touching pack
  const Grains& ga = a->grains();
  const Grains& gb = b->grains();
  REQUIRE(ga.size() == gb.size());
  size_t differ = 0;
  for (size_t k = 0; k < ga.size(); ++k) {
    const Index i = ga.index_of[k], j = gb.index_of[k];
    differ += (ga.x[i] != gb.x[j] || ga.y[i] != gb.y[j] || ga.vx[i] != gb.vx[j] ||
               ga.vy[i] != gb.vy[j] || ga.wz[i] != gb.wz[j]);
  }
  CHECK(differ == 0);
  // storage was really permuted (ids differ from positions) in the often-sorted run
  size_t moved = 0;
  for (size_t k = 0; k < ga.size(); ++k) moved += ga.index_of[k] != static_cast<Index>(k);
  CHECK(moved > ga.size() / 2);
  // and some tangential histories were carried: touching pairs with a nonzero spring
  size_t with_history = 0;
  const auto& P = a->neighbours().contacts;
  for (size_t p = 0; p < P.size(); ++p) with_history += P.on[p] && P.xi[p] != 0.0;
  CHECK(with_history > 100);
}
