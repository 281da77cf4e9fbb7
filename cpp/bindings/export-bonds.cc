// Bonds, bond creation and schedules, prescribed motion, stress diagnostics.
#include "bindings/exports.h"

#include "floes/Simulation.h"

#include <pybind11/functional.h>

namespace py = pybind11;

namespace floes::bindings {

namespace {

template <class T>
py::array_t<T> to_array(const std::vector<T>& v) {
  return py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}

TimeFunction make_function(py::object spec) {
  // spec: ("constant", (a, b, c)) | ("ramp", (start3), (end3), t0, t1) | ("callback", f)
  TimeFunction f;
  auto t = spec.cast<py::tuple>();
  const auto kind = t[0].cast<std::string>();
  auto vec = [](py::handle h) {
    auto a = h.cast<std::array<double, 3>>();
    return Eigen::Vector3d(a[0], a[1], a[2]);
  };
  if (kind == "constant") {
    f.kind = TimeFunction::Kind::Constant;
    f.start = vec(t[1]);
  } else if (kind == "ramp") {
    f.kind = TimeFunction::Kind::Ramp;
    f.start = vec(t[1]);
    f.end = vec(t[2]);
    f.t0 = t[3].cast<double>();
    f.t1 = t[4].cast<double>();
  } else if (kind == "callback") {
    f.kind = TimeFunction::Kind::Callback;
    py::function fn = t[1].cast<py::function>();
    f.callback = [fn](double time) {
      py::gil_scoped_acquire gil;
      auto a = fn(time).cast<std::array<double, 3>>();
      for (double x : a)
        if (!std::isfinite(x))
          throw ParameterError(cat("prescribed motion: the callable returned a non-finite value at t = ", time, " s"));
      return Eigen::Vector3d(a[0], a[1], a[2]);
    };
  } else {
    throw ParameterError("unknown time function kind '" + kind + "'");
  }
  return f;
}

}  // namespace

void export_bonds(py::module_& m) {
  auto cls = py::class_<Simulation>(m.attr("Simulation"));
  cls.def("add_bond_type",
          [](Simulation& s, double width_ratio, double length_ratio, double young,
             double stiffness_ratio, double tensile, double compressive, double shear,
             double thickness, double spread, double retention, double relaxation_time) {
            BondType t{width_ratio, length_ratio, young,     stiffness_ratio, tensile,     compressive,
                       shear,       thickness,    spread,    retention,       relaxation_time};
            return s.add_bond_type(t);
          })
      .def("add_bonds", &Simulation::add_bonds)
      .def("bond_neighbours", &Simulation::bond_neighbours)
      .def("schedule_bonding", &Simulation::schedule_bonding)
      .def("bond_count", &Simulation::bond_count)
      .def("bonds_version",
           [](const Simulation& s) {
             // (generation, bond count, failure count, step): the bond table's columns change
             // only when one of these does (python/floes/bonds.py caches its copies by them)
             return py::make_tuple(s.bond_forces().generation(), s.bonds().size(),
                                   s.failures().size(), s.step());
           })
      .def(
          "bonds",
          [](const Simulation& s, const std::vector<std::string>& columns) {
            // copies of the named columns of the bond table (all of them by default), in the
            // table's order (Bonds.h); read-only (floes.Table columns are snapshots)
            const Bonds& B = s.bonds();
            py::dict d;
            for (const std::string& c : columns) {
              py::array a;
              if (c == "i") a = to_array(B.id_table(B.i));
              else if (c == "j") a = to_array(B.id_table(B.j));
              else if (c == "type") a = to_array(B.table(B.type));
              else if (c == "thickness") a = to_array(B.table(B.h));
              else if (c == "created") a = to_array(B.created.rows(0, B.size()));
              else if (c == "normal_force") a = to_array(B.table(B.fn));
              else if (c == "shear_force") a = to_array(B.table(B.ft));
              else if (c == "vertical_shear") a = to_array(B.table(B.fz));
              else if (c == "twist") a = to_array(B.table(B.mtw));
              else if (c == "bend_horizontal") a = to_array(B.table(B.mbt));
              else if (c == "bend_vertical") a = to_array(B.table(B.mbz));
              else if (c == "intact") {
                static_assert(sizeof(bool) == sizeof(std::uint8_t), "bool is one byte");
                py::array_t<bool> ia(static_cast<py::ssize_t>(B.size()));
                auto w = ia.mutable_unchecked<1>();
                for (size_t r = 0; r < B.size(); ++r) w(r) = B.intact[B.stored[r]] != 0;
                a = ia;
              } else if (c == "failure_time") a = to_array(B.table(B.failed));
              else if (c == "failure_mode") a = to_array(B.table(B.mode));
              else throw ParameterError("bonds: unknown column '" + c + "'");
              a.attr("setflags")(py::arg("write") = false);
              d[py::str(c)] = a;
            }
            return d;
          },
          py::arg("columns") =
              std::vector<std::string>{"i", "j", "type", "thickness", "created", "normal_force",
                                       "shear_force", "vertical_shear", "twist",
                                       "bend_horizontal", "bend_vertical", "intact",
                                       "failure_time", "failure_mode"})
      .def("failures",
           [](const Simulation& s) {
             const auto& F = s.failures();
             std::vector<double> t, x, y;
             std::vector<std::int64_t> i, j, bond;
             std::vector<std::int8_t> mode;
             for (const auto& f : F) {
               t.push_back(f.time);
               i.push_back(f.i);
               j.push_back(f.j);
               x.push_back(f.x);
               y.push_back(f.y);
               mode.push_back(static_cast<std::int8_t>(f.mode));
               bond.push_back(f.bond);
             }
             py::dict d;
             d["time"] = to_array(t);
             d["i"] = to_array(i);
             d["j"] = to_array(j);
             d["x"] = to_array(x);
             d["y"] = to_array(y);
             d["mode"] = to_array(mode);
             d["bond"] = to_array(bond);
             for (auto item : d) item.second.attr("setflags")(py::arg("write") = false);
             return d;
           })
      .def("prescribe_motion",
           [](Simulation& s, const std::vector<Id>& ids, py::object vel, py::object omega,
              bool omega_full, bool omega_free) {
             return s.prescribe_motion(ids, make_function(vel), make_function(omega), omega_full,
                                       omega_free);
           })
      .def("release_motion", &Simulation::release_motion)
      .def("group_force",
           [](Simulation& s, const std::vector<Id>& ids) {
             const Vec2 f = s.group_force(ids);
             return std::array<double, 2>{f.x(), f.y()};
           })
      .def("grain_stress", [](Simulation& s, const std::string& source) {
        StressSource src = source == "bonds"      ? StressSource::Bonds
                           : source == "contacts" ? StressSource::Contacts
                                                  : StressSource::All;
        const auto v = s.grain_stress(src);
        const Grains& g = s.grains();
        py::array_t<double> out({static_cast<py::ssize_t>(g.size()), py::ssize_t(2), py::ssize_t(2)});
        auto o = out.mutable_unchecked<3>();
        for (size_t k = 0; k < g.size(); ++k) {
          const Index i = g.index_of[k];
          o(k, 0, 0) = v[4 * i];
          o(k, 0, 1) = v[4 * i + 1];
          o(k, 1, 0) = v[4 * i + 2];
          o(k, 1, 1) = v[4 * i + 3];
        }
        return out;
      });
}

}  // namespace floes::bindings
