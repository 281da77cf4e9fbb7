// Gridded fields on non-uniform axes (docs/forcing.md, "Wind and current fields"): located by a
// binary search where an axis is not uniform, with the same cover rules as uniform axes; the
// same bits for every instruction-set variant; uniform axes given as nodes agree with the fast
// path to round-off.
#include <catch2/catch.hpp>

#include "floes/forcing/Forcing.h"

#include <cmath>
#include <vector>

using namespace floes;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// data[c][it][iy][ix] of f(c, x, y, t) on the nodes of three axes
template <class F>
std::vector<double> fill(const std::vector<double>& xs, const std::vector<double>& ys,
                         const std::vector<double>& ts, F f) {
  const size_t nx = xs.size(), ny = ys.size(), nt = ts.size();
  std::vector<double> d(2 * nt * ny * nx);
  for (int c = 0; c < 2; ++c)
    for (size_t it = 0; it < nt; ++it)
      for (size_t iy = 0; iy < ny; ++iy)
        for (size_t ix = 0; ix < nx; ++ix)
          d[((c * nt + it) * ny + iy) * nx + ix] = f(c, xs[ix], ys[iy], ts[it]);
  return d;
}

Axis nodes(const std::vector<double>& v) {
  return Axis{v.front(), (v.back() - v.front()) / (v.size() - 1), static_cast<int>(v.size()), v};
}

}  // namespace

TEST_CASE("non-uniform axes: piecewise linear between the nodes, by search") {
  const std::vector<double> xs{0.0, 1.0, 3.0, 7.0}, ys{-2.0, 0.0, 0.5}, ts{0.0, 0.1, 0.3};
  // u = x^2 y-independent, v = t^2: interpolation is linear between neighbouring nodes only
  const auto d = fill(xs, ys, ts, [](int c, double x, double, double t) {
    return c == 0 ? x * x : t * t;
  });
  Field f = Field::grid("wind", 2, nodes(xs), nodes(ys), nodes(ts), d);
  double u = 0, v = 0;
  const double x = 2.0, y = 0.25;
  f.prepare(nullptr, nullptr, 0, 0.2);
  REQUIRE(f.sample_block(0, 1, &x, &y, &u, &v));
  // x = 2 lies half-way between the nodes 1 and 3 (u = 1 and 9); t = 0.2 half-way between 0.1
  // and 0.3 (v = 0.01 and 0.09). A uniform reading of either axis would give other values.
  CHECK_THAT(u, WithinRel(5.0, 1e-15));
  CHECK_THAT(v, WithinRel(0.05, 1e-14));
  const double x2 = 6.0;  // in the last cell [3, 7]: 9 + 0.75 (49 - 9)
  f.prepare(nullptr, nullptr, 0, 0.05);  // first interval: 0.5 of 0.01
  REQUIRE(f.sample_block(0, 1, &x2, &y, &u, &v));
  CHECK_THAT(u, WithinRel(39.0, 1e-15));
  CHECK_THAT(v, WithinRel(0.005, 1e-14));
  // exactly on the nodes, the ends included
  for (size_t k = 0; k < xs.size(); ++k) {
    f.prepare(nullptr, nullptr, 0, 0.3);
    REQUIRE(f.sample_block(0, 1, &xs[k], &ys[2], &u, &v));
    CHECK(u == xs[k] * xs[k]);
    CHECK_THAT(v, WithinRel(0.09, 1e-15));
  }
}

TEST_CASE("non-uniform axes: a field linear in x, y and t is reproduced exactly") {
  const std::vector<double> xs{-10.0, -9.5, -4.0, 0.0, 12.0, 12.5}, ys{0.0, 3.0, 3.1, 40.0},
      ts{0.0, 100.0, 150.0, 1000.0};
  auto lin = [](int c, double x, double y, double t) {
    return c == 0 ? 1.0 + 2.0 * x - 3.0 * y + 0.01 * t : -x + 0.5 * y - 0.002 * t;
  };
  Field f = Field::grid("current", 2, nodes(xs), nodes(ys), nodes(ts), fill(xs, ys, ts, lin));
  for (double t : {0.0, 42.0, 120.0, 999.0}) {
    for (size_t n : {0u, 1000u}) {  // per sample, and the plane interpolated in time once
      f.prepare(nullptr, nullptr, n, t);
      for (double x : {-10.0, -9.7, -1.0, 11.9, 12.5})
        for (double y : {0.0, 3.05, 20.0, 40.0}) {
          double u = 0, v = 0;
          REQUIRE(f.sample_block(0, 1, &x, &y, &u, &v));
          CHECK_THAT(u, WithinAbs(lin(0, x, y, t), 1e-12));
          CHECK_THAT(v, WithinAbs(lin(1, x, y, t), 1e-12));
        }
    }
  }
}

TEST_CASE("non-uniform axes: out of cover as for uniform axes") {
  const std::vector<double> xs{0.0, 1.0, 3.0}, ys{0.0, 2.0, 2.5}, ts{10.0, 11.0, 20.0};
  Field f = Field::grid("wind", 2, nodes(xs), nodes(ys), nodes(ts),
                        fill(xs, ys, ts, [](int, double, double, double) { return 1.0; }));
  double u = 0, v = 0;
  f.prepare(nullptr, nullptr, 0, 15.0);
  const double in_x = 3.0, in_y = 2.5, out_x = 3.001, out_y = -0.001;
  CHECK(f.sample_block(0, 1, &in_x, &in_y, &u, &v));
  CHECK(!f.sample_block(0, 1, &out_x, &in_y, &u, &v));
  CHECK(!f.sample_block(0, 1, &in_x, &out_y, &u, &v));
  REQUIRE_THROWS_AS(f.prepare(nullptr, nullptr, 0, 9.9), ParameterError);
  REQUIRE_THROWS_AS(f.prepare(nullptr, nullptr, 0, 20.1), ParameterError);
  REQUIRE_NOTHROW(f.prepare(nullptr, nullptr, 0, 20.0));
  REQUIRE_NOTHROW(f.check_time_cover(10.0, 20.0));
  REQUIRE_THROWS_AS(f.check_time_cover(10.0, 21.0), ParameterError);
  REQUIRE_THROWS_AS(f.check_time_cover(9.0, 20.0), ParameterError);
  CHECK(f.extent() == "x in [0, 3] m, y in [0, 2.5] m, t in [10, 20] s");
  // a grain outside: the error names it, as for uniform grids
  Grains g;
  g.add(3.5, 1.0, 0.1, 0.1, 0, 900.0, 0.0, 0.0, 0.0, 0.0, 0.0);
  Forcing F;
  DragParams p;
  p.skin_air = p.skin_water = 1e-3;
  p.form_air = p.form_water = 0.1;
  F.set_drag(p);
  F.set_wind(f);
  try {
    F.apply(g, 12.0);
    FAIL("no error for a grain outside the grid");
  } catch (const ParameterError& e) {
    const std::string m = e.what();
    CHECK(m.find("grain id 0") != std::string::npos);
    CHECK(m.find("x in [0, 3] m") != std::string::npos);
  }
  // bad nodes
  const auto d = fill(xs, ys, ts, [](int, double, double, double) { return 1.0; });
  REQUIRE_THROWS_AS(Field::grid("wind", 2, nodes({0.0, 2.0, 1.0}), nodes(ys), nodes(ts), d),
                    ParameterError);
  Axis short_axis = nodes(xs);
  short_axis.nodes.pop_back();
  REQUIRE_THROWS_AS(Field::grid("wind", 2, short_axis, nodes(ys), nodes(ts), d), ParameterError);
  REQUIRE_THROWS_AS(Field::grid("wind", 2, nodes({0.0, NAN, 3.0}), nodes(ys), nodes(ts), d),
                    ParameterError);
}

TEST_CASE("non-uniform axes: every instruction-set variant gives identical bits") {
  const std::vector<double> xs{0.0, 0.7, 3.0, 3.2, 9.0}, ys{0.0, 1.0, 4.0, 4.5},
      ts{0.0, 0.1, 0.3, 0.35};
  auto fn = [](int c, double x, double y, double t) {
    return c == 0 ? std::sin(x) * std::cos(y) + t : std::exp(-0.1 * x * y) - t * t;
  };
  const auto d = fill(xs, ys, ts, fn);
  // mixed: x non-uniform and y uniform (4 nodes at 1.5 spacing), and both non-uniform
  const std::vector<double> yu{0.0, 1.5, 3.0, 4.5};
  const Axis yuni{0.0, 1.5, 4};
  for (int variant = 0; variant < 2; ++variant) {
    Field f = variant == 0 ? Field::grid("wind", 2, nodes(xs), nodes(ys), nodes(ts), d)
                           : Field::grid("wind", 2, nodes(xs), yuni, nodes(ts),
                                         fill(xs, yu, ts, fn));
    std::vector<double> px, py;
    for (int i = 0; i < 301; ++i) {
      px.push_back(9.0 * ((i * 37) % 301) / 300.0);
      py.push_back(4.5 * ((i * 91) % 301) / 300.0);
    }
    const size_t n = px.size();
    std::vector<std::vector<double>> u(3, std::vector<double>(n)), v = u;
    f.prepare(nullptr, nullptr, 0, 0.2);
    int levels = 0;
    for (int level = 0; level <= 2; ++level) {
      if (simd::clamp_level(level) != level) continue;
      ++levels;
      REQUIRE(f.sample_block(0, n, px.data(), py.data(), u[level].data(), v[level].data(),
                             level));
      for (size_t i = 0; i < n; ++i) {
        CHECK(u[level][i] == u[0][i]);
        CHECK(v[level][i] == v[0][i]);
      }
    }
    CHECK(levels >= 1);
  }
}

TEST_CASE("uniform axes given as nodes agree with the fast path") {
  const std::vector<double> xs{0.0, 2.5, 5.0, 7.5, 10.0}, ys{-5.0, -4.0, -3.0}, ts{0.0, 10.0};
  auto fn = [](int c, double x, double y, double t) {
    return c == 0 ? std::cos(0.3 * x) + y * y + t : x * y - t;
  };
  const auto d = fill(xs, ys, ts, fn);
  Field fast = Field::grid("wind", 2, Axis{0.0, 2.5, 5}, Axis{-5.0, 1.0, 3}, Axis{0.0, 10.0, 2}, d);
  Field search = Field::grid("wind", 2, nodes(xs), nodes(ys), nodes(ts), d);
  fast.prepare(nullptr, nullptr, 0, 3.3);
  search.prepare(nullptr, nullptr, 0, 3.3);
  for (double x : {0.0, 1.1, 4.99, 5.0, 9.3, 10.0})
    for (double y : {-5.0, -4.2, -3.0}) {
      double u1, v1, u2, v2;
      REQUIRE(fast.sample_block(0, 1, &x, &y, &u1, &v1));
      REQUIRE(search.sample_block(0, 1, &x, &y, &u2, &v2));
      CHECK_THAT(u2, WithinAbs(u1, 1e-13));
      CHECK_THAT(v2, WithinAbs(v1, 1e-13));
    }
}

TEST_CASE("grids on equal non-uniform nodes share one location, others do not") {
  const std::vector<double> xs{0.0, 1.0, 3.0}, ys{0.0, 2.0}, ts{0.0};
  auto one = [](int, double, double, double) { return 1.0; };
  const auto d = fill(xs, ys, ts, one);
  Field a = Field::grid("wind", 2, nodes(xs), nodes(ys), Axis{0.0, 1.0, 1}, d);
  Field b = Field::grid("current", 2, nodes(xs), nodes(ys), Axis{0.0, 1.0, 1}, d);
  Field c = Field::grid("current", 2, nodes({0.0, 2.0, 3.0}), nodes(ys), Axis{0.0, 1.0, 1}, d);
  Field u = Field::grid("current", 2, Axis{0.0, 1.5, 3}, nodes(ys), Axis{0.0, 1.0, 1}, d);
  for (Field* f : {&a, &b, &c, &u}) f->prepare(nullptr, nullptr, 0, 0.0);
  CHECK(a.grid_view().xs != b.grid_view().xs);  // separate copies of the nodes
  CHECK(same_axes(a.grid_view(), b.grid_view()));
  CHECK(!same_axes(a.grid_view(), c.grid_view()));  // same start, mean step and n, other nodes
  CHECK(!same_axes(a.grid_view(), u.grid_view()));  // the uniform axis of the same extent
}
