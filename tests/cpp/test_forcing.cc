// Forcing (docs/model.md §5): drag, Coriolis and wave torque of one grain against hand-computed values;
// the fast sine, the disk-average table, the dispersion relation, gridded fields, the lattice
// path against the direct path, and the heave rate against a finite difference in time.
#include <catch2/catch.hpp>

#include "bits.h"
#include "skips.h"

#include "floes/forcing/FastMath.h"
#include "floes/forcing/Forcing.h"

#include <cmath>
#include <random>
#include <vector>

using namespace floes;
using Catch::Matchers::WithinRel;

namespace {

Grains one_grain(double x, double y, double r, double h, double rho, double vx = 0,
                 double vy = 0, double wz = 0) {
  Grains g;
  g.add(x, y, r, h, 0, rho, vx, vy, 0.0, 0.0, wz);
  return g;
}

DragParams table_drag() {
  DragParams d;
  d.air_density = 1.3;
  d.water_density = 1025.0;
  d.skin_air = 1.7e-3;
  d.skin_water = 5.5e-3;
  d.form_air = 0.1;
  d.form_water = 0.1;
  return d;
}

WaveSpec one_wave(double a, double T, double dir, double phase) {
  WaveSpec w;
  w.amplitude = {a};
  w.omega = {2 * kPi / T};
  w.direction = {dir};
  w.phase = {phase};
  return w;
}

}  // namespace

TEST_CASE("drag force and spin torque of one grain (Eqs. 28-30)") {
  // r = 10 m, h = 1 m, rho = 900, u = (0.3, -0.1) m/s, omega_z = 0.01 rad/s,
  // wind (10, -4) m/s, current (0.1, 0.2) m/s; values computed by hand (Python, double).
  Grains g = one_grain(0, 0, 10.0, 1.0, 900.0, 0.3, -0.1, 0.01);
  Forcing F;
  F.set_drag(table_drag());
  F.set_wind(Field::constant("wind", {10.0, -4.0}));
  F.set_current(Field::constant("current", {0.1, 0.2}));
  F.apply(g, 0.0);
  CHECK_THAT(g.fx[0], WithinRel(-203.18304628848767, 1e-12));
  CHECK_THAT(g.fy[0], WithinRel(446.0365199011681, 1e-12));
  CHECK_THAT(g.mz[0], WithinRel(-2299.25312334603, 1e-12));
  CHECK(g.mx[0] == 0.0);
  CHECK(g.my[0] == 0.0);
}

TEST_CASE("Coriolis force of one grain (Eq. 23)") {
  Grains g = one_grain(0, 0, 10.0, 1.0, 900.0, 0.3, -0.1);
  Forcing F;
  F.set_latitude(Field::constant("latitude", {75.0}));
  F.apply(g, 0.0);
  // F = m f (u_y, -u_x), f = 2 Omega sin(75 deg), m = pi rho h r^2
  CHECK_THAT(g.fx[0], WithinRel(-3.9830776367618066, 1e-12));
  CHECK_THAT(g.fy[0], WithinRel(-11.949232910285419, 1e-12));
  CHECK(g.mz[0] == 0.0);
  REQUIRE_THROWS_AS(F.set_latitude(Field::constant("latitude", {91.0})), ParameterError);
}

TEST_CASE("wave torque of one grain (Eq. 34 in rotation angles, diameter rule)") {
  // a = 1 m, T = 10 s, direction 30 deg, phase 0.3, t = 2 s, grain at (5, 3), r = 2 m,
  // rho = 910, tilt (0.01, -0.02); slopes by the central difference across the diameter.
  Grains g = one_grain(5.0, 3.0, 2.0, 1.0, 910.0);
  g.tx[0] = 0.01;
  g.ty[0] = -0.02;
  Forcing F;
  F.set_waves(Waves(one_wave(1.0, 10.0, 30.0 * kPi / 180.0, 0.3)));
  F.apply(g, 2.0);
  CHECK_THAT(g.mx[0], WithinRel(392.86407155659197, 1e-11));
  CHECK_THAT(g.my[0], WithinRel(-359.0719331590863, 1e-11));
  CHECK(g.fx[0] == 0.0);  // no drag: waves act through their torque alone
  CHECK(g.fy[0] == 0.0);
  // the tilt mode for stable_dt: sqrt(c / I_x), c = (pi/4) ((rho + rho_w)/2) g r^4
  const double c = 0.25 * kPi * 0.5 * (910.0 + 1025.0) * 9.81 * 16.0;
  CHECK_THAT(F.fastest_rate(g), WithinRel(std::sqrt(c / g.Ix[0]), 1e-14));
}

TEST_CASE("wave torque at small and large tilts: M = -c tan(theta - theta_s)") {
  // Eq. 34 in rotation angles with theta_s = (atan s2, -atan s1), for tilts on both sides of
  // the small-angle sines' range (the block's kernel takes them below kSinCosSmall only).
  const Waves W(one_wave(1.0, 10.0, 30.0 * kPi / 180.0, 0.3));
  std::vector<double> scr(W.scratch_size());
  W.prepare(2.0);
  WaveSample s;
  W.sample(5.0, 3.0, 2.0, false, scr.data(), s);
  const double c = 0.25 * kPi * 0.5 * (910.0 + 1025.0) * 9.81 * 16.0;
  for (auto [t1, t2] : {std::pair{0.01, -0.02}, {0.5, 0.77}, {-0.79, 0.3}, {2.5, -3.0}}) {
    Grains g = one_grain(5.0, 3.0, 2.0, 1.0, 910.0);
    g.tx[0] = t1;
    g.ty[0] = t2;
    Forcing F;
    F.set_waves(Waves(one_wave(1.0, 10.0, 30.0 * kPi / 180.0, 0.3)));
    F.apply(g, 2.0);
    INFO("tilt (" << t1 << ", " << t2 << ")");
    CHECK_THAT(g.mx[0], WithinRel(-c * std::tan(t1 - std::atan(s.s2)), 1e-12));
    CHECK_THAT(g.my[0], WithinRel(-c * std::tan(t2 + std::atan(s.s1)), 1e-12));
  }
}

TEST_CASE("fast sincos matches the library") {
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> small(-10.0, 10.0), big(-9.9e5, 9.9e5);
  double err = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double x = k % 2 ? small(gen) : big(gen);
    double s, c;
    fastmath::sincos(x, s, c);
    err = std::max({err, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  CHECK(err < 1e-15);
  for (double x : {0.0, kPi / 4, kPi / 2, kPi, -kPi / 2, 3 * kPi / 4, 1e-300}) {
    double s, c;
    fastmath::sincos(x, s, c);
    CHECK(std::abs(s - std::sin(x)) < 1e-16);
    CHECK(std::abs(c - std::cos(x)) < 1e-16);
  }
}

namespace {
struct StdFma {  // the fused form the wave kernels use (one rounding on every target)
  template <class T>
  static T madd(const T& a, const T& b, const T& c) {
    return std::fma(a, b, c);
  }
};

/// Every x: sincos_small_t and sin_small_t give sincos_t's bits (madd M) below kSinCosSmall.
template <class M>
void check_small_forms(const std::vector<double>& xs) {
  size_t differ = 0;
  double first = 0.0;
  for (double x : xs) {
    double s, c, s1, c1;
    fastmath::sincos_t<double, M>(x, s, c);
    fastmath::sincos_small_t<double, M>(x, s1, c1);
    const double s2 = fastmath::sin_small_t<double, M>(x);
    const bool same =
        test::same_bits(s1, s) && test::same_bits(c1, c) && test::same_bits(s2, s);
    if (!same && differ++ == 0) first = x;
  }
  INFO("first x that differs: " << first);
  CHECK(differ == 0);
}
}  // namespace

TEST_CASE("small-argument sine and cosine: the bits of the general form") {
  // the reduction is the identity below kSinCosSmall (nearest multiple of pi/2 is 0)
  static_assert(fastmath::kSinCosSmall * 0.6366197723675814 < 0.5);
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(-fastmath::kSinCosSmall, fastmath::kSinCosSmall);
  std::vector<double> xs{0.0, -0.0, 1e-310, -1e-310, 1e-8, -3e-5};
  for (double x = fastmath::kSinCosSmall, k = 0; k < 50; ++k) {  // the last doubles below it
    x = std::nextafter(x, 0.0);
    xs.push_back(x);
    xs.push_back(-x);
  }
  for (int k = 0; k < 100000; ++k) xs.push_back(u(gen));
  check_small_forms<fastmath::PlainMadd>(xs);  // the wave torque's
  check_small_forms<StdFma>(xs);              // the wave kernels'
}

TEST_CASE("disk factor 2 J1(z)/z: table against the library") {
  const auto& J = fastmath::DiskFactor::instance();
  double err = 0.0;
  for (int k = 0; k <= 40000; ++k) {
    const double z = k * 1e-3 * 1.0001;
    err = std::max(err, std::abs(J(z) - fastmath::DiskFactor::exact(z)));
  }
  CHECK(err < 5e-12);
  CHECK(J(0.0) == 1.0);
  CHECK(std::abs(J(3.8317059702075125)) < 1e-11);  // the first zero of J1
}

TEST_CASE("dispersion relation: deep, finite and shallow water") {
  const double g = 9.81, w = 2 * kPi / 12.0;
  CHECK(wavenumber(w, std::numeric_limits<double>::infinity(), g) == w * w / g);
  for (double H : {1.0, 10.0, 50.0, 1000.0}) {
    const double k = wavenumber(w, H, g);
    CHECK_THAT(g * k * std::tanh(k * H), WithinRel(w * w, 1e-14));
  }
  CHECK_THAT(wavenumber(w, 0.01, g), WithinRel(w / std::sqrt(g * 0.01), 1e-4));  // shallow
  CHECK_THAT(wavenumber(w, 1e4, g), WithinRel(w * w / g, 1e-14));                // deep
}

TEST_CASE("gridded field: bilinear in space, linear in time, refuses outside its cover") {
  // u = 1 + 2x - 3y + 0.5 t, v = -x + 4 y t on x in [0, 10], y in [-5, 5], t in [0, 20]
  Axis ax{0.0, 2.5, 5}, ay{-5.0, 1.0, 11}, at{0.0, 10.0, 3};
  std::vector<double> d(2 * 3 * 11 * 5);
  for (int c = 0; c < 2; ++c)
    for (int it = 0; it < 3; ++it)
      for (int iy = 0; iy < 11; ++iy)
        for (int ix = 0; ix < 5; ++ix) {
          const double x = ax.start + ix * ax.step, y = ay.start + iy * ay.step,
                       t = at.start + it * at.step;
          d[((c * 3 + it) * 11 + iy) * 5 + ix] = c == 0 ? 1 + 2 * x - 3 * y + 0.5 * t : -x + 4 * y;
        }
  Field f = Field::grid("current", 2, ax, ay, at, d);
  auto sample = [&f](double x, double y, double* out) {
    return f.sample_block(0, 1, &x, &y, &out[0], &out[1]);
  };
  double out[2];
  f.prepare(nullptr, nullptr, 0, 7.3);
  REQUIRE(sample(3.7, -1.2, out));
  CHECK_THAT(out[0], WithinRel(1 + 2 * 3.7 + 3 * 1.2 + 0.5 * 7.3, 1e-14));
  CHECK_THAT(out[1], WithinRel(-3.7 - 4 * 1.2, 1e-14));
  double per_sample[2], whole_plane[2];
  REQUIRE(sample(7.1, 2.2, per_sample));
  f.prepare(nullptr, nullptr, 1000, 7.3);  // more samples than nodes: the plane, once
  REQUIRE(sample(7.1, 2.2, whole_plane));
  CHECK(per_sample[0] == whole_plane[0]);  // the same bits either way
  CHECK(per_sample[1] == whole_plane[1]);
  {
    // points sharing one cell (nodes read once) and the same points with one in another cell
    // (nodes gathered per point): the same bits
    std::vector<double> px, py;
    for (int i = 0; i < 40; ++i) {
      px.push_back(5.1 + 0.05 * i);
      py.push_back(0.2 + 0.02 * i);
    }
    std::vector<double> u1(41), v1(41), u2(41), v2(41);
    REQUIRE(f.sample_block(0, 40, px.data(), py.data(), u1.data(), v1.data()));
    px.push_back(0.3);
    py.push_back(-4.0);
    REQUIRE(f.sample_block(0, 41, px.data(), py.data(), u2.data(), v2.data()));
    for (int i = 0; i < 40; ++i) {
      CHECK(u1[i] == u2[i]);
      CHECK(v1[i] == v2[i]);
    }
    CHECK_THAT(u2[40], WithinRel(1 + 2 * 0.3 + 3 * 4.0 + 0.5 * 7.3, 1e-14));
  }
  REQUIRE(sample(10.0, 5.0, out));  // the far corner is covered
  CHECK(!sample(10.001, 0.0, out));
  CHECK(!sample(5.0, -5.001, out));
  REQUIRE_THROWS_AS(f.prepare(nullptr, nullptr, 0, 20.5), ParameterError);
  REQUIRE_THROWS_AS(f.check_time_cover(0.0, 21.0), ParameterError);
  REQUIRE_NOTHROW(f.check_time_cover(0.0, 20.0));

  // a grain outside the cover: the error names the grain id, its position and the extent
  Grains g = one_grain(12.0, 0.0, 1.0, 1.0, 900.0);
  Forcing F;
  F.set_drag(table_drag());
  F.set_current(f);
  try {
    F.apply(g, 1.0);
    FAIL("no error for a grain outside the grid");
  } catch (const ParameterError& e) {
    const std::string m = e.what();
    CHECK(m.find("grain id 0") != std::string::npos);
    CHECK(m.find("(12, 0)") != std::string::npos);
    CHECK(m.find("x in [0, 10] m") != std::string::npos);
  }
  // bad grids
  REQUIRE_THROWS_AS(Field::grid("wind", 2, ax, ay, at, std::vector<double>(7)), ParameterError);
  std::vector<double> bad = d;
  bad[17] = std::nan("");
  REQUIRE_THROWS_AS(Field::grid("wind", 2, ax, ay, at, bad), ParameterError);
  REQUIRE_THROWS_AS(Field::grid("wind", 2, Axis{0.0, -1.0, 5}, ay, at, d), ParameterError);
}

TEST_CASE("wind without drag is refused at run") {
  Grains g = one_grain(0, 0, 1.0, 1.0, 900.0);
  Forcing F;
  F.set_wind(Field::constant("wind", {5.0, 0.0}));
  REQUIRE_THROWS_AS(F.validate_for_run(g, 0.0, 1.0), ParameterError);
  F.set_drag(table_drag());
  REQUIRE_NOTHROW(F.validate_for_run(g, 0.0, 1.0));
  Grains heavy = one_grain(0, 0, 1.0, 1.0, 1100.0);  // would sink
  REQUIRE_THROWS_AS(F.validate_for_run(heavy, 0.0, 1.0), ParameterError);
}

namespace {
// A 3-frequency x 4-direction spectrum, given as a lattice and as a plain list.
WaveSpec lattice_spec(bool lattice, WaveAverage avg, double depth, bool integer_k0 = false) {
  WaveSpec w;
  const int nf = 3, nd = 4;
  const double dk = 0.013, k0 = integer_k0 ? 7 * dk : 0.02, g = 9.81;
  for (int f = 0; f < nf; ++f)
    for (int d = 0; d < nd; ++d) {
      const double k = k0 + f * dk;
      w.amplitude.push_back(0.3 + 0.1 * f + 0.05 * d);
      w.omega.push_back(std::sqrt(g * k * (std::isfinite(depth) ? std::tanh(k * depth) : 1.0)));
      w.direction.push_back(-0.7 + 0.45 * d);
      w.phase.push_back(0.37 * (f * nd + d));
    }
  w.depth = depth;
  w.average = avg;
  w.ramp = 30.0;
  if (lattice) {
    w.lattice_nf = nf;
    w.lattice_nd = nd;
    w.lattice_k0 = k0;
    w.lattice_dk = dk;
  }
  return w;
}
}  // namespace

TEST_CASE("lattice path equals the direct path") {
  for (bool integer_k0 : {false, true})  // k0 = 7 dk or not
  for (WaveAverage avg : {WaveAverage::Diameter, WaveAverage::Disk}) {
    for (double H : {std::numeric_limits<double>::infinity(), 40.0}) {
      Waves L(lattice_spec(true, avg, H, integer_k0)), D(lattice_spec(false, avg, H, integer_k0));
      REQUIRE(L.lattice());
      REQUIRE(!D.lattice());
      std::vector<double> s1(L.scratch_size()), s2(D.scratch_size());
      for (double t : {3.0, 17.0, 45.0}) {
        L.prepare(t);
        D.prepare(t);
        for (double x : {-300.0, 12.5, 4000.0})
          for (double r : {0.5, 20.0, 70.0}) {
            WaveSample a, b;
            L.sample(x, 0.3 * x + 5, r, true, s1.data(), a);
            D.sample(x, 0.3 * x + 5, r, true, s2.data(), b);
            CHECK(std::abs(a.s1 - b.s1) < 1e-13);
            CHECK(std::abs(a.s2 - b.s2) < 1e-13);
            CHECK(std::abs(a.ux - b.ux) < 1e-13);
            CHECK(std::abs(a.uy - b.uy) < 1e-13);
            const double hl = L.heave(x, 2.0, r, s1.data());
            CHECK(std::abs(hl - D.heave(x, 2.0, r, s2.data())) < 1e-13);
          }
      }
    }
  }
}

TEST_CASE("direct path: slopes are the central difference across the diameter") {
  Waves D(lattice_spec(false, WaveAverage::Diameter, 40.0));
  std::vector<double> s(D.scratch_size());
  const double t = 50.0, x = 31.0, y = -7.0;  // after the ramp
  D.prepare(t);
  // k_max r = 0.41, 1.4, 5.5: the radius factors' sines without and with the reduction
  for (double r : {9.0, 30.0, 120.0}) {
    WaveSample a;
    D.sample(x, y, r, false, s.data(), a);
    const double d1 = (D.elevation(x + r, y, t) - D.elevation(x - r, y, t)) / (2 * r);
    const double d2 = (D.elevation(x, y + r, t) - D.elevation(x, y - r, t)) / (2 * r);
    INFO("r = " << r);
    CHECK_THAT(a.s1, WithinRel(d1, 1e-11));
    CHECK_THAT(a.s2, WithinRel(d2, 1e-11));
  }
}

TEST_CASE("disk rule: slope, current and heave are averages over the disk") {
  // Independent check: polar quadrature of the elevation over the disk.
  Waves D(lattice_spec(true, WaveAverage::Disk, std::numeric_limits<double>::infinity()));
  std::vector<double> s(D.scratch_size());
  const double x = 40.0, y = 10.0, r = 30.0;
  auto disk_mean_at = [&](double cx, double cy, double t) {
    // a fine midpoint rule in r^2 and angle (equal-area cells)
    const int nr = 200, na = 256;
    double sum = 0.0;
    for (int i = 0; i < nr; ++i) {
      const double rr = r * std::sqrt((i + 0.5) / nr);
      for (int j = 0; j < na; ++j) {
        const double a = 2 * kPi * (j + 0.5) / na;
        sum += D.elevation(cx + rr * std::cos(a), cy + rr * std::sin(a), t);
      }
    }
    return sum / (nr * na);
  };
  auto disk_mean = [&](double t) { return disk_mean_at(x, y, t); };
  for (double t : {10.0, 40.0}) {  // inside the ramp and after it
    const double h = 1e-3;
    const double fd = (disk_mean(t + h) - disk_mean(t - h)) / (2 * h);
    D.prepare(t);
    CHECK(std::abs(D.heave(x, y, r, s.data()) - fd) < 1e-6);  // |heave| ~ 0.5 m/s
    // the slope is the disk mean of the gradient: the mean elevation shifted by +-e
    const double e = 1e-3;
    const double dmx = (disk_mean_at(x + e, y, t) - disk_mean_at(x - e, y, t)) / (2 * e);
    const double dmy = (disk_mean_at(x, y + e, t) - disk_mean_at(x, y - e, t)) / (2 * e);
    WaveSample a;
    D.sample(x, y, r, false, s.data(), a);
    CHECK(std::abs(a.s1 - dmx) < 1e-7);  // |slope| ~ 0.03
    CHECK(std::abs(a.s2 - dmy) < 1e-7);
  }
}

TEST_CASE("heave rate (diameter rule) is the time derivative of the averaged elevation") {
  WaveSpec w = one_wave(1.5, 25.0, 0.4, 0.2);
  w.ramp = 30.0;
  Waves W(w);
  std::vector<double> s(W.scratch_size());
  const double k = W.wavenumbers()[0], x = 100.0, y = 20.0, r = 25.0;
  auto xi_bar = [&](double t) {
    return W.elevation(x, y, t) * std::sin(k * r) / (k * r);  // ramp included in elevation
  };
  for (double t : {5.0, 15.0, 29.0, 40.0}) {
    const double h = 1e-4;
    const double fd = (xi_bar(t + h) - xi_bar(t - h)) / (2 * h);
    W.prepare(t);
    CHECK(std::abs(W.heave(x, y, r, s.data()) - fd) < 1e-8);
  }
  Grains g = one_grain(x, y, r, 1.0, 910.0);
  Forcing none;
  std::vector<double> z(1, 7.0);
  none.heave_rate(g, 3.0, z);
  CHECK(z[0] == 0.0);  // zero without waves
}

TEST_CASE("every instruction-set variant of the wave kernels gives identical bits") {
  const int best = Waves::best_isa();
  INFO("best variant on this CPU: " << best);
  for (bool lattice : {true, false})
    for (WaveAverage avg : {WaveAverage::Diameter, WaveAverage::Disk}) {
      Waves ref(lattice_spec(lattice, avg, 40.0, true));
      ref.set_isa(0);
      std::vector<double> s0(ref.scratch_size()), s1(ref.scratch_size());
      for (int level = 1; level <= 2; ++level) {
        Waves w(lattice_spec(lattice, avg, 40.0, true));
        const int used = w.set_isa(level);
        CHECK(used <= level);
        if (used < level) {  // this CPU lacks the variant: it would compare a lower one again
          FLOES_NOT_COMPARED_HARDWARE("wave kernels, instruction-set variant " << level
                                      << " (this CPU runs at most " << used << ")");
          continue;
        }
        ref.prepare(12.5);
        w.prepare(12.5);
        for (double x : {-300.0, 12.5, 4000.0}) {
          WaveSample a, b;
          ref.sample(x, 7.0, 17.0, true, s0.data(), a);
          w.sample(x, 7.0, 17.0, true, s1.data(), b);
          CHECK(a.s1 == b.s1);
          CHECK(a.s2 == b.s2);
          CHECK(a.ux == b.ux);
          CHECK(a.uy == b.uy);
          CHECK(ref.heave(x, 7.0, 17.0, s0.data()) == w.heave(x, 7.0, 17.0, s1.data()));
        }
      }
    }
}

TEST_CASE("a block of grains gives each grain the bits it gets alone") {
  // 21 grains (two full lanes and a partial one), one beyond the fast sine's range (the
  // library's path), for both paths, both rules, every mode and every instruction set.
  std::vector<double> x, y, r;
  for (int i = 0; i < 21; ++i) {
    x.push_back(-500.0 + 97.3 * i);
    y.push_back(30.0 - 41.7 * i);
    r.push_back(0.5 + 3.1 * i);
  }
  x[13] = 3.0e7;  // k_max |x| > kSinCosMax
  r[5] = 900.0;    // k r > 32: the disk factor beyond its table (the library's Bessel function)
  for (bool lattice : {true, false})
    for (WaveAverage avg : {WaveAverage::Diameter, WaveAverage::Disk})
      for (int level = 0; level <= 2; ++level) {
        Waves w(lattice_spec(lattice, avg, 40.0));
        w.set_isa(level);
        w.prepare(12.5);
        std::vector<double> s(w.scratch_size());
        const size_t n = x.size();
        std::vector<double> s1(n), s2(n), ux(n), uy(n), zd(n);
        w.sample_block(n, x.data(), y.data(), r.data(), true, s.data(), s1.data(), s2.data(),
                       ux.data(), uy.data());
        w.heave_block(n, x.data(), y.data(), r.data(), s.data(), zd.data());
        // all three in one pass (the heave variant's): the same bits
        std::vector<double> a1(n), a2(n), au(n), av(n), az(n);
        w.sample_all_block(n, x.data(), y.data(), r.data(), true, s.data(), a1.data(), a2.data(),
                           au.data(), av.data(), az.data());
        CHECK(a1 == s1);
        CHECK(a2 == s2);
        CHECK(au == ux);
        CHECK(av == uy);
        CHECK(az == zd);
        for (size_t i = 0; i < n; ++i) {
          WaveSample a;
          w.sample(x[i], y[i], r[i], true, s.data(), a);
          CHECK(a.s1 == s1[i]);
          CHECK(a.s2 == s2[i]);
          CHECK(a.ux == ux[i]);
          CHECK(a.uy == uy[i]);
          CHECK(w.heave(x[i], y[i], r[i], s.data()) == zd[i]);
        }
        // the far grain: the library's sines, close to the direct sum with std::sin
        Waves ref(lattice_spec(false, avg, 40.0));
        ref.set_isa(0);
        ref.prepare(12.5);
        std::vector<double> sr(ref.scratch_size());
        WaveSample b;
        ref.sample(x[13], y[13], r[13], true, sr.data(), b);
        CHECK(std::abs(b.s1 - s1[13]) < 1e-9);
        CHECK(std::abs(b.ux - ux[13]) < 1e-9);
      }
}

TEST_CASE("every instruction-set variant of the forcing kernels gives identical bits") {
  // 150 grains (two blocks and a part) with every term on: drag, gridded wind and current
  // (linear in time between records), a latitude field, waves with the orbital current.
  Grains g;
  for (int i = 0; i < 150; ++i)
    g.add(37.0 * (i % 15) + 3.0, 29.0 * (i / 15) - 140.0, 5.0 + 0.07 * i, 1.0 + 0.01 * i, 0,
          880.0 + i, 0.01 * std::sin(i), -0.02 * std::cos(i), 0.0, 0.0, 1e-3 * (i % 7 - 3));
  for (int i = 0; i < 150; ++i) {
    g.tx[i] = 0.02 * std::sin(0.3 * i);
    g.ty[i] = -0.01 * std::cos(0.7 * i);
  }
  Axis ax{-50.0, 25.0, 30}, ay{-200.0, 20.0, 20}, at{0.0, 60.0, 3};
  std::vector<double> d(2 * 3 * 20 * 30);
  for (size_t k = 0; k < d.size(); ++k) d[k] = 5.0 + std::sin(0.37 * k);
  std::vector<double> lat(20 * 30);
  for (size_t k = 0; k < lat.size(); ++k) lat[k] = 70.0 + 0.01 * k;
  auto make = [&](int level) {
    Forcing F;
    F.set_drag(table_drag());
    F.set_wind(Field::grid("wind", 2, ax, ay, at, d));
    std::vector<double> dc(d);
    for (double& v : dc) v *= 0.02;
    F.set_current(Field::grid("current", 2, ax, ay, at, dc));
    F.set_latitude(Field::grid("latitude", 1, ax, ay, Axis{0.0, 1.0, 1}, lat));
    WaveSpec w = lattice_spec(true, WaveAverage::Diameter, 40.0);
    Waves W(w);
    W.set_isa(level);
    F.set_waves(W);
    F.set_isa(level);
    return F;
  };
  Grains ref = g;
  Forcing F0 = make(0);
  REQUIRE(F0.isa() == 0);
  F0.apply(ref, 75.0);
  for (int level = 1; level <= 2; ++level) {
    Grains h = g;
    Forcing F = make(level);
    INFO("variant " << F.isa());
    if (F.isa() < level) {
      FLOES_NOT_COMPARED_HARDWARE("forcing, instruction-set variant " << level
                                  << " (this CPU runs at most " << F.isa() << ")");
      continue;
    }
    F.apply(h, 75.0);
    for (size_t i = 0; i < g.size(); ++i) {
      CHECK(h.fx[i] == ref.fx[i]);
      CHECK(h.fy[i] == ref.fy[i]);
      CHECK(h.mx[i] == ref.mx[i]);
      CHECK(h.my[i] == ref.my[i]);
      CHECK(h.mz[i] == ref.mz[i]);
    }
  }
  CHECK(ref.fx[0] != 0.0);
  CHECK(ref.mx[0] != 0.0);
}
