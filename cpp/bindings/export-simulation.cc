// Simulation, materials, walls: set-up, running and read-only state by id.
#include "bindings/exports.h"

#include "floes/Parameters.h"
#include "floes/Simulation.h"
#include "floes/contact/Registry.h"

namespace py = pybind11;
using floes::Id;
using floes::Index;

namespace floes::bindings {

namespace {

using Arr = py::array_t<double, py::array::c_style | py::array::forcecast>;

py::array_t<double> by_id(const Grains& g, const GrainArray<double>& v) {
  py::array_t<double> out(static_cast<py::ssize_t>(g.size()));
  auto o = out.mutable_unchecked<1>();
  for (size_t k = 0; k < g.size(); ++k) o(k) = v[g.index_of[k]];
  return out;
}

py::array_t<double> by_id(const Grains& g, const GrainArray<double>& a,
                          const GrainArray<double>& b) {
  py::array_t<double> out({static_cast<py::ssize_t>(g.size()), py::ssize_t(2)});
  auto o = out.mutable_unchecked<2>();
  for (size_t k = 0; k < g.size(); ++k) {
    o(k, 0) = a[g.index_of[k]];
    o(k, 1) = b[g.index_of[k]];
  }
  return out;
}

py::array_t<double> by_id(const Grains& g, const GrainArray<double>& a,
                          const GrainArray<double>& b, const GrainArray<double>& c) {
  py::array_t<double> out({static_cast<py::ssize_t>(g.size()), py::ssize_t(3)});
  auto o = out.mutable_unchecked<2>();
  for (size_t k = 0; k < g.size(); ++k) {
    o(k, 0) = a[g.index_of[k]];
    o(k, 1) = b[g.index_of[k]];
    o(k, 2) = c[g.index_of[k]];
  }
  return out;
}

template <class T>
py::array read_only(py::array_t<T> a) {
  a.attr("setflags")(py::arg("write") = false);
  return a;
}

py::dict grain_arrays(const Simulation& s) {
  const Grains& g = s.grains();
  py::dict d;
  py::array_t<std::int64_t> ids(static_cast<py::ssize_t>(g.size()));
  py::array_t<std::int32_t> mat(static_cast<py::ssize_t>(g.size()));
  auto pi = ids.mutable_unchecked<1>();
  auto pm = mat.mutable_unchecked<1>();
  for (size_t k = 0; k < g.size(); ++k) {
    pi(k) = static_cast<std::int64_t>(k);
    pm(k) = g.material[g.index_of[k]];
  }
  d["id"] = read_only(ids);
  d["material"] = read_only(mat);
  d["position"] = read_only(by_id(g, g.x, g.y));
  d["velocity"] = read_only(by_id(g, g.vx, g.vy));
  d["omega"] = read_only(by_id(g, g.wx, g.wy, g.wz));
  d["tilt"] = read_only(by_id(g, g.tx, g.ty));
  d["angle"] = read_only(by_id(g, g.phi));
  d["radius"] = read_only(by_id(g, g.r));
  d["thickness"] = read_only(by_id(g, g.h));
  d["mass"] = read_only(by_id(g, g.m));
  d["inertia"] = read_only(by_id(g, g.Ix, g.Ix, g.Iz));
  d["force"] = read_only(by_id(g, g.fx, g.fy));
  d["moment"] = read_only(by_id(g, g.mx, g.my, g.mz));
  return d;
}

}  // namespace

void export_simulation(py::module_& m) {
  py::class_<Simulation>(m, "Simulation")
      .def(py::init([](double dt, const std::string& contact, double linear_stiffness,
                       bool limit_force, bool check_dt, double dt_safety, double skin,
                       int sort_every, bool bounded, std::array<double, 2> lo,
                       std::array<double, 2> hi, std::array<bool, 2> periodic,
                       const std::string& quasi3d, std::uint64_t seed) {
             SimulationOptions o;
             o.dt = dt;
             o.contact = contact;
             o.linear_stiffness = linear_stiffness;
             o.limit_force = limit_force;
             o.check_dt = check_dt;
             o.dt_safety = dt_safety;
             o.skin = skin;
             o.sort_every = sort_every;
             o.quasi3d = quasi3d;
             o.seed = seed;
             Box b;
             b.bounded = bounded;
             for (int k = 0; k < 2; ++k) {
               b.lo[k] = lo[k];
               b.hi[k] = hi[k];
               b.periodic[k] = periodic[k];
             }
             return std::make_unique<Simulation>(o, b);
           }),
           py::arg("dt"), py::arg("contact") = contact_laws().front().name,  // the default law
           py::arg("linear_stiffness") = 0.0,
           py::arg("limit_force") = false, py::arg("check_dt") = true, py::arg("dt_safety") = 0.2,
           py::arg("skin") = -1.0, py::arg("sort_every") = 20, py::arg("bounded") = false,
           py::arg("lo") = std::array<double, 2>{0, 0}, py::arg("hi") = std::array<double, 2>{0, 0},
           py::arg("periodic") = std::array<bool, 2>{false, false},
           py::arg("quasi3d") = parameter("simulation", "quasi3d").choices.front(),
           py::arg("seed") = 0)
      .def("add_material",
           [](Simulation& s, double density, double young, double poisson, double friction,
              double restitution) {
             Material mt{density, young, poisson, friction, restitution};
             return s.add_material(mt);
           },
           py::arg("density"), py::arg("young"), py::arg("poisson"), py::arg("friction"),
           py::arg("restitution"))
      .def("add_grains",
           [](Simulation& s, Arr pos, Arr radius, Arr thickness, py::array_t<int> material, Arr vel,
              Arr omega) {
             const auto P = pos.unchecked<2>();
             const auto R = radius.unchecked<1>();
             const auto H = thickness.unchecked<1>();
             const auto M = material.unchecked<1>();
             const auto V = vel.unchecked<2>();
             const auto W = omega.unchecked<2>();
             const py::ssize_t n = P.shape(0);
             if (P.shape(1) != 2 || R.shape(0) != n || H.shape(0) != n || M.shape(0) != n ||
                 V.shape(0) != n || V.shape(1) != 2 || W.shape(0) != n || W.shape(1) != 3)
               throw ParameterError("add_grains: array shapes disagree (need position (N, 2), radius (N,), thickness (N,), material (N,), velocity (N, 2), omega (N, 3))");
             py::array_t<std::int64_t> ids(n);
             auto out = ids.mutable_unchecked<1>();
             for (py::ssize_t k = 0; k < n; ++k)
               out(k) = s.add_grain(P(k, 0), P(k, 1), R(k), H(k), M(k), V(k, 0), V(k, 1), W(k, 0),
                                    W(k, 1), W(k, 2));
             return ids;
           })
      .def("add_wall",
           [](Simulation& s, std::array<double, 2> a, std::array<double, 2> b,
              std::array<double, 2> v, int material, bool infinite) {
             Wall w;
             w.start = Vec2(a[0], a[1]);
             w.end = Vec2(b[0], b[1]);
             w.velocity = Vec2(v[0], v[1]);
             w.material = material;
             w.infinite = infinite;
             return s.add_wall(w);
           },
           py::arg("start"), py::arg("end"), py::arg("velocity"), py::arg("material"),
           py::arg("infinite"))
      .def("run", &Simulation::run, py::arg("steps"), py::call_guard<py::gil_scoped_release>())
      .def("stable_dt", &Simulation::stable_dt)
      .def("ensure_forces", &Simulation::ensure_forces)
      .def_property_readonly("time", &Simulation::time)
      .def_property_readonly("step", &Simulation::step)
      .def_property_readonly("dt", &Simulation::dt)
      .def_property_readonly("n_grains", [](const Simulation& s) { return s.grains().size(); })
      .def("grains", &grain_arrays)
      .def("kinetic_energy",
           [](const Simulation& s) {
             const auto e = s.kinetic_energy();
             py::dict d;
             d["translational"] = e.translational;
             d["rotational"] = e.rotational;
             return d;
           })
      .def("momentum",
           [](const Simulation& s) {
             const Vec2 p = s.momentum();
             return std::array<double, 2>{p.x(), p.y()};
           })
      .def("angular_momentum",
           [](const Simulation& s, std::array<double, 2> o) {
             return s.angular_momentum(Vec2(o[0], o[1]));
           })
      .def("contact_count", &Simulation::contact_count)
      .def("wall_contact_count", &Simulation::wall_contact_count)
      .def("list_builds", [](const Simulation& s) { return s.neighbours().builds; })
      .def("memory_bytes", &Simulation::memory_bytes)
      .def("contact_pairs", [](const Simulation& s) {
        // touching grain pairs by id, with the force on the first and the spring history
        const auto& P = s.neighbours().contacts;
        const auto& g = s.grains();
        std::vector<std::int64_t> i, j;
        std::vector<double> fx, fy, xi;
        for (size_t p = 0; p < P.size(); ++p) {
          if (!P.on[p]) continue;
          i.push_back(g.id[P.a[p]]);
          j.push_back(g.id[P.b[p]]);
          fx.push_back(P.fx[p]);
          fy.push_back(P.fy[p]);
          xi.push_back(P.xi[p]);
        }
        py::dict d;
        d["i"] = py::array_t<std::int64_t>(i.size(), i.data());
        d["j"] = py::array_t<std::int64_t>(j.size(), j.data());
        d["fx"] = py::array_t<double>(fx.size(), fx.data());
        d["fy"] = py::array_t<double>(fy.size(), fy.data());
        d["xi"] = py::array_t<double>(xi.size(), xi.data());
        return d;
      });
}

}  // namespace floes::bindings
