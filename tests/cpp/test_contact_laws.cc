// Contact laws (docs/model.md §3, §9.3-9.4): the evaluator structs' coefficients and the common
// `resolve` against hand-derived values, and the forces and torques of configured grain pairs and
// grain-wall pairs against the golden files in tests/golden (read by the Python tests too).
#include <catch2/catch.hpp>

#include "golden_json.h"

#include "floes/Simulation.h"
#include "floes/contact/Registry.h"

#include <cmath>
#include <string>

using namespace floes;

namespace {

Material material_from(const golden::Json& j) {
  Material m;
  m.density = j["density"].number();
  m.young = j["young"].number();
  m.poisson = j["poisson"].number();
  m.friction = j["friction"].number();
  m.restitution = j["restitution"].number();
  return m;
}

Material ice(double E = 6e9, double nu = 0.33, double mu = 0.7, double e = 0.5) {
  Material m;
  m.young = E;
  m.poisson = nu;
  m.friction = mu;
  m.restitution = e;
  return m;
}

double beta_of(double e) {
  const double l = std::log(e);
  return l / std::sqrt(l * l + kPi * kPi);
}

bool close(double got, double want, double scale, double rel) {
  return std::fabs(got - want) <= rel * scale;
}

// second = false: the first evaluation (`expected`); true: the evaluation after one step of
// `second_dt` (`after_one_step`, with the spring histories).
void check_golden_file(const std::string& file, bool second = false) {
  const golden::Json doc = golden::load(file);
  const golden::Json& opt = doc["options"];
  const double rel = doc["tolerance"]["rel"].number();
  const golden::Json& cases = doc["cases"];
  REQUIRE(cases.size() >= 5);
  for (size_t c = 0; c < cases.size(); ++c) {
    const golden::Json& cs = cases[c];
    SimulationOptions o;
    o.dt = second ? opt["second_dt"].number() : opt["dt"].number();
    o.contact = opt["contact"].str;
    o.linear_stiffness = opt["linear_stiffness"].number();
    o.limit_force = cs.has("limit_force") && cs["limit_force"].boolean();
    o.check_dt = false;
    Simulation sim(o);
    for (size_t m = 0; m < doc["materials"].size(); ++m)
      sim.add_material(material_from(doc["materials"][m]));
    const golden::Json& gs = cs["grains"];
    for (size_t k = 0; k < gs.size(); ++k) {
      const golden::Json& g = gs[k];
      sim.add_grain(g["position"][0].number(), g["position"][1].number(), g["radius"].number(),
                    g["thickness"].number(), static_cast<int>(g["material"].number()),
                    g["velocity"][0].number(), g["velocity"][1].number(), g["omega"][0].number(),
                    g["omega"][1].number(), g["omega"][2].number());
    }
    if (cs.has("walls")) {
      for (size_t w = 0; w < cs["walls"].size(); ++w) {
        const golden::Json& wj = cs["walls"][w];
        Wall wall;
        wall.start = Vec2(wj["start"][0].number(), wj["start"][1].number());
        wall.end = Vec2(wj["end"][0].number(), wj["end"][1].number());
        wall.velocity = Vec2(wj["velocity"][0].number(), wj["velocity"][1].number());
        wall.material = static_cast<int>(wj["material"].number());
        wall.infinite = wj["infinite"].boolean();
        sim.add_wall(wall);
      }
    }
    sim.ensure_forces();
    if (second) sim.run(1);
    const golden::Json& ref = second ? cs["after_one_step"] : cs;
    const Grains& g = sim.grains();
    const double fs = ref["scale"]["force"].number(), ms = ref["scale"]["moment_z"].number();
    for (size_t k = 0; k < gs.size(); ++k) {
      const golden::Json& e = ref["expected"][k];
      const Index i = g.index_of[k];
      INFO(file << ": case '" << cs["name"].str << "', grain id " << k
                << (second ? ", after one step" : ""));
      CHECK(close(g.fx[i], e["force"][0].number(), fs, rel));
      CHECK(close(g.fy[i], e["force"][1].number(), fs, rel));
      CHECK(close(g.mz[i], e["moment_z"].number(), ms, rel));
      CHECK(g.mx[i] == 0.0);  // contacts act in the plane: no horizontal moments (docs/model.md §2)
      CHECK(g.my[i] == 0.0);
    }
  }
}

template <class Law>
void check_coefficients(const std::string& file, const Law& law) {
  const golden::Json doc = golden::load(file);
  const golden::Json& list = doc["coefficients"];
  REQUIRE(list.size() >= 3);
  for (size_t k = 0; k < list.size(); ++k) {
    const golden::Json& c = list[k];
    const auto mat = [&](int k) {
      return material_from(doc["materials"][static_cast<size_t>(c["materials"][k].number())]);
    };
    const Material a = mat(0), b = mat(1);
    const PairMaterial pm = PairMaterial::combine(a, b);
    INFO(file << ": coefficients entry " << k);
    CHECK(pm.Estar == Approx(c["pair"]["Estar"].number()).epsilon(1e-12));
    CHECK(pm.Gstar == Approx(c["pair"]["Gstar"].number()).epsilon(1e-12));
    CHECK(pm.mu == c["pair"]["mu"].number());
    CHECK(pm.beta == Approx(c["pair"]["beta"].number()).epsilon(1e-12));
    const ContactGeometry geo{c["delta"].number(), c["Rstar"].number(), c["mstar"].number(),
                              c["hc"].number()};
    const ContactCoefficients got = law.coefficients(geo, pm);
    CHECK(got.kn == Approx(c["expected"]["kn"].number()).epsilon(1e-12));
    CHECK(got.kt == Approx(c["expected"]["kt"].number()).epsilon(1e-12));
    CHECK(got.cn == Approx(c["expected"]["cn"].number()).epsilon(1e-12));
    CHECK(got.ct == Approx(c["expected"]["ct"].number()).epsilon(1e-12));
  }
}

}  // namespace

TEST_CASE("pair materials: E*, G*, min friction and restitution, beta", "[contact]") {
  const Material a = ice(6e9, 0.33, 0.7, 0.5), b = ice(9e9, 0.30, 0.2, 0.9);
  const PairMaterial p = PairMaterial::combine(a, b);
  CHECK(p.Estar == Approx(1.0 / ((1 - 0.33 * 0.33) / 6e9 + (1 - 0.09) / 9e9)).epsilon(1e-14));
  CHECK(p.Gstar ==
        Approx(1.0 / (2 * 1.67 * 1.33 / 6e9 + 2 * 1.70 * 1.30 / 9e9)).epsilon(1e-14));
  CHECK(p.mu == 0.2);
  CHECK(p.beta == Approx(beta_of(0.5)).epsilon(1e-14));
  CHECK(p.beta == Approx(-0.21545376197).epsilon(1e-10));  // ln 0.5 / sqrt(ln^2 0.5 + pi^2)
  // symmetric in a, b
  const PairMaterial q = PairMaterial::combine(b, a);
  CHECK(q.Estar == p.Estar);
  CHECK(q.Gstar == p.Gstar);
  // e = 1: no damping
  CHECK(PairMaterial::combine(ice(6e9, 0.33, 0.7, 1.0), ice(6e9, 0.33, 0.7, 1.0)).beta == 0.0);
}

TEST_CASE("linear law coefficients, hand-derived", "[contact][linear]") {
  Linear law;
  law.params.stiffness = 1e8;
  const PairMaterial pm = PairMaterial::combine(ice(), ice());
  const ContactGeometry geo{0.01, 0.5, 1000.0, 2.0};
  const ContactCoefficients c = law.coefficients(geo, pm);
  CHECK(c.kn == 1e8);
  CHECK(c.kt == Approx(1e8 * 2 * (1 - 0.33) / (2 - 0.33)).epsilon(1e-14));  // docs/model.md §9.3
  CHECK(c.cn == Approx(2 * 0.21545376197 * std::sqrt(1e8 * 1000.0)).epsilon(1e-10));
  CHECK(c.ct == Approx(2 * 0.21545376197 * std::sqrt(c.kt * 1000.0)).epsilon(1e-10));
  // independent of the overlap
  const ContactCoefficients c2 = law.coefficients({0.5, 0.5, 1000.0, 2.0}, pm);
  CHECK(c2.kn == c.kn);
  CHECK(c2.cn == c.cn);
}

TEST_CASE("hertz-disk coefficients, hand-derived", "[contact][hertz-disk]") {
  HertzDisk law;
  const PairMaterial pm = PairMaterial::combine(ice(), ice());
  const double E = 6e9 / (2 * (1 - 0.33 * 0.33)), G = 6e9 / (4 * 1.67 * 1.33);
  // x = delta R* / (2 h_c^2) = 1: f = (0.9117 + 0.2722 + 0.003324) / (1 + 1.524 + 0.03159)
  const ContactCoefficients c = law.coefficients({1.0, 2.0, 500.0, 1.0}, pm);
  const double f1 = 1.187224 / 2.55559;
  CHECK(c.kn == Approx(kPi * E * 1.0 * f1).epsilon(1e-12));
  CHECK(c.kt == Approx(6 * G / E * c.kn).epsilon(1e-12));
  CHECK(c.cn == Approx(std::sqrt(5.0) * 0.21545376197 * std::sqrt(c.kn * 500.0)).epsilon(1e-10));
  CHECK(c.ct ==
        Approx(2 * std::sqrt(5.0) * 0.21545376197 * std::sqrt(c.kn * 500.0) * std::sqrt(G / E))
            .epsilon(1e-10));
  // x -> 0: f -> 0.003324 / 0.03159; h_c enters linearly (the sum h_i + h_j is passed)
  const ContactCoefficients c0 = law.coefficients({1e-12, 1.0, 500.0, 3.0}, pm);
  CHECK(c0.kn == Approx(kPi * E * 3.0 * 0.003324 / 0.03159).epsilon(1e-9));
  // large x: f -> 0.9117
  const ContactCoefficients cl = law.coefficients({2e6, 1.0, 500.0, 1.0}, pm);
  CHECK(cl.kn == Approx(kPi * E * 0.9117).epsilon(1e-5));
}

TEST_CASE("hertz (sphere) coefficients, hand-derived", "[contact][hertz]") {
  HertzSphere law;
  const PairMaterial pm = PairMaterial::combine(ice(), ice());
  const double E = 6e9 / (2 * (1 - 0.33 * 0.33)), G = 6e9 / (4 * 1.67 * 1.33);
  // sqrt(R* delta) = 2
  const ContactCoefficients c = law.coefficients({1.0, 4.0, 800.0, 1.0}, pm);
  CHECK(c.kn == Approx(4.0 / 3.0 * E * 2).epsilon(1e-14));  // secant: F = k_n delta
  CHECK(c.kt == Approx(8 * G * 2).epsilon(1e-14));           // S_t
  const double k = 2 * std::sqrt(5.0 / 6.0) * 0.21545376197;
  CHECK(c.cn == Approx(k * std::sqrt(2 * E * 2 * 800.0)).epsilon(1e-10));
  CHECK(c.ct == Approx(k * std::sqrt(8 * G * 2 * 800.0)).epsilon(1e-10));
  // force ~ delta^(3/2)
  const double f1 = law.coefficients({1e-3, 4.0, 800.0, 1.0}, pm).kn * 1e-3;
  const double f2 = law.coefficients({4e-3, 4.0, 800.0, 1.0}, pm).kn * 4e-3;
  CHECK(f2 / f1 == Approx(8.0).epsilon(1e-12));
}

TEST_CASE("no damping when e = 1, for every law", "[contact]") {
  const PairMaterial pm = PairMaterial::combine(ice(6e9, 0.33, 0.7, 1.0), ice(6e9, 0.33, 0.7, 1.0));
  const ContactGeometry geo{0.1, 10.0, 1e5, 2.0};
  Linear lin;
  for (const ContactCoefficients& c :
       {HertzDisk{}.coefficients(geo, pm), HertzSphere{}.coefficients(geo, pm),
        lin.coefficients(geo, pm)}) {
    CHECK(c.kn > 0.0);
    CHECK(c.cn == 0.0);
    CHECK(c.ct == 0.0);
  }
}

TEST_CASE("resolve: normal spring-dashpot and limit_force", "[contact][resolve]") {
  const ContactCoefficients c{1e6, 8e5, 2e3, 1e3};
  double xi = 0.0;
  // approaching (vn < 0): the dashpot adds repulsion
  ContactForce f = resolve(c, 0.01, -0.5, 0.0, 0.7, 1e-3, true, false, xi);
  CHECK(f.fn == Approx(1e6 * 0.01 + 2e3 * 0.5).epsilon(1e-15));
  CHECK(f.ft == 0.0);
  // separating fast: attractive without limit_force, zero with it
  f = resolve(c, 1e-4, 1.0, 0.0, 0.7, 1e-3, true, false, xi);
  CHECK(f.fn == Approx(100.0 - 2000.0).epsilon(1e-15));
  f = resolve(c, 1e-4, 1.0, 0.3, 0.7, 1e-3, false, true, xi);
  CHECK(f.fn == 0.0);
  CHECK(f.ft == 0.0);  // no normal force, no friction
}

TEST_CASE("resolve: tangential history and the Coulomb cap", "[contact][resolve]") {
  const ContactCoefficients c{1e6, 8e5, 2e3, 1e3};
  const double dt = 1e-3, mu = 0.5, delta = 0.01;  // F_n = 1e4 N, cap 5e3 N
  double xi = 0.0;
  // a stuck contact: xi grows by vt dt each increment, F_t = k_t xi + c_t vt
  ContactForce f = resolve(c, delta, 0.0, 0.2, mu, dt, true, false, xi);
  CHECK(xi == Approx(0.2 * dt).epsilon(1e-15));
  CHECK(f.ft == Approx(8e5 * 2e-4 + 1e3 * 0.2).epsilon(1e-15));
  f = resolve(c, delta, 0.0, 0.2, mu, dt, true, false, xi);
  CHECK(xi == Approx(4e-4).epsilon(1e-15));
  CHECK(f.ft == Approx(8e5 * 4e-4 + 200.0).epsilon(1e-15));
  // without increment: same xi, no change of state
  const double kept = xi;
  f = resolve(c, delta, 0.0, -0.1, mu, dt, false, false, xi);
  CHECK(xi == kept);
  CHECK(f.ft == Approx(8e5 * kept - 100.0).epsilon(1e-15));
  // sliding: |F_t| capped at mu F_n, xi reset so that |k_t xi| = mu |F_n|, sign kept
  xi = 0.0;
  f = resolve(c, delta, 0.0, -10.0, mu, dt, true, false, xi);
  CHECK(f.ft == Approx(-5e3).epsilon(1e-15));
  CHECK(xi == Approx(-5e3 / 8e5).epsilon(1e-15));
  // a capped evaluation without increment leaves xi as it was
  double xi2 = 1e-2;  // k_t xi = 8e3 N > cap
  f = resolve(c, delta, 0.0, 0.0, mu, dt, false, false, xi2);
  CHECK(f.ft == Approx(5e3).epsilon(1e-15));
  CHECK(xi2 == 1e-2);
  // the cap uses |F_n| (attractive damping still carries friction, as docs/model.md §3 writes mu|F_n|)
  xi = 0.0;
  f = resolve(c, 1e-4, 1.0, 5.0, mu, dt, true, false, xi);
  CHECK(f.fn == Approx(-1900.0).epsilon(1e-14));
  CHECK(f.ft == Approx(0.5 * 1900.0).epsilon(1e-14));
  // no friction: no tangential force and no history
  xi = 0.0;
  f = resolve(c, delta, 0.0, 3.0, 0.0, dt, true, false, xi);
  CHECK(f.ft == 0.0);
  CHECK(xi == 0.0);
}

TEST_CASE("registry: names and bad names", "[contact]") {
  CHECK(contact_model_name(make_contact_model("hertz-disk")) == "hertz-disk");
  CHECK(contact_model_name(make_contact_model("hertz")) == "hertz");
  CHECK(contact_model_name(make_contact_model("linear", 1e7)) == "linear");
  CHECK_THROWS_AS(make_contact_model("linear", 0.0), ParameterError);
  CHECK_THROWS_AS(make_contact_model("hooke"), ParameterError);
}

TEST_CASE("golden coefficients of the evaluator structs", "[contact][golden]") {
  Linear lin;
  lin.params.stiffness = golden::load("linear.json")["options"]["linear_stiffness"].number();
  check_coefficients("linear.json", lin);
  check_coefficients("hertz-disk.json", HertzDisk{});
  check_coefficients("hertz.json", HertzSphere{});
}

TEST_CASE("golden pair and wall forces: linear", "[contact][golden][linear]") {
  check_golden_file("linear.json");
  check_golden_file("linear.json", true);
}
TEST_CASE("golden pair and wall forces: hertz-disk", "[contact][golden][hertz-disk]") {
  check_golden_file("hertz-disk.json");
  check_golden_file("hertz-disk.json", true);
}
TEST_CASE("golden pair and wall forces: hertz", "[contact][golden][hertz]") {
  check_golden_file("hertz.json");
  check_golden_file("hertz.json", true);
}

TEST_CASE("pair forces are objective and independent of the grains' order", "[contact]") {
  // The same oblique pair, rotated by an angle and added in the other order: rotated forces,
  // the same z-moments.
  auto forces = [](double angle, bool reversed, double out[6]) {
    SimulationOptions o;
    o.dt = 1e-5;
    o.check_dt = false;
    Simulation sim(o);
    const int m = sim.add_material(ice());
    const double c = std::cos(angle), s = std::sin(angle);
    auto rot = [&](double x, double y) { return Vec2(c * x - s * y, s * x + c * y); };
    const Vec2 p0 = rot(0, 0), p1 = rot(59.7, 7.0), v0 = rot(0.3, -0.1), v1 = rot(-0.2, 0.4);
    if (!reversed) {
      sim.add_grain(p0.x(), p0.y(), 40, 1.5, m, v0.x(), v0.y(), 0, 0, 0.01);
      sim.add_grain(p1.x(), p1.y(), 20.2, 1.0, m, v1.x(), v1.y(), 0, 0, -0.03);
    } else {
      sim.add_grain(p1.x(), p1.y(), 20.2, 1.0, m, v1.x(), v1.y(), 0, 0, -0.03);
      sim.add_grain(p0.x(), p0.y(), 40, 1.5, m, v0.x(), v0.y(), 0, 0, 0.01);
    }
    sim.ensure_forces();
    const Grains& g = sim.grains();
    for (int k = 0; k < 2; ++k) {
      const Index i = g.index_of[reversed ? 1 - k : k];
      // rotate back
      out[3 * k + 0] = c * g.fx[i] + s * g.fy[i];
      out[3 * k + 1] = -s * g.fx[i] + c * g.fy[i];
      out[3 * k + 2] = g.mz[i];
    }
  };
  double ref[6], rot[6], rev[6];
  forces(0.0, false, ref);
  forces(1.234, false, rot);
  forces(0.0, true, rev);
  REQUIRE(std::fabs(ref[0]) > 1e6);
  REQUIRE(std::fabs(ref[2]) > 1e3);
  for (int k = 0; k < 6; ++k) {
    const double scale = (k % 3 == 2) ? std::fabs(ref[2]) + std::fabs(ref[5]) : std::fabs(ref[0]);
    CHECK(std::fabs(rot[k] - ref[k]) <= 1e-10 * scale);
    CHECK(std::fabs(rev[k] - ref[k]) <= 1e-12 * scale);
  }
  // Newton's third law exactly; moments with the same sign and in the ratio of the lever arms
  CHECK(ref[0] == -ref[3]);
  CHECK(ref[1] == -ref[4]);
  CHECK(ref[2] / ref[5] == Approx(40.0 / 20.2).epsilon(1e-12));
}

TEST_CASE("stable time step: the rule of docs/model.md §8 for the linear law", "[contact][stability]") {
  SimulationOptions o;
  o.dt = 1e-5;
  o.contact = "linear";
  o.linear_stiffness = 1e8;
  Simulation sim(o);
  const int m = sim.add_material(ice());
  sim.add_grain(0, 0, 2.0, 1.0, m);
  sim.add_grain(10, 0, 1.0, 1.0, m);  // the smaller grain is the faster one
  const double r = 1.0, mass = kPi * 910.0 * 1.0 * r * r, Iz = 0.5 * mass * r * r;
  const double kt = 1e8 * 2 * (1 - 0.33) / (2 - 0.33);
  const double lever = 0.5 * (2 * r - 0.01 * r);
  const double w_trans = std::sqrt(1e8 / (0.5 * mass));
  const double w_rot = std::sqrt(kt * lever * lever / (0.5 * Iz));
  CHECK(sim.stable_dt() == Approx(0.2 * 2.0 / std::max(w_trans, w_rot)).epsilon(1e-12));
  // a dt above it is refused
  SimulationOptions bad = o;
  bad.dt = 1.01 * sim.stable_dt();
  Simulation sim2(bad);
  const int m2 = sim2.add_material(ice());
  sim2.add_grain(0, 0, 2.0, 1.0, m2);
  sim2.add_grain(10, 0, 1.0, 1.0, m2);
  CHECK_THROWS_AS(sim2.run(1), StabilityError);
}
