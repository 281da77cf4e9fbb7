// Forcing (docs/model.md §5): drag, wind/current/latitude fields, waves. Adds forcing_* methods to
// floes._core.Simulation; python/floes/forcing.py validates first and forwards here.
#include "bindings/exports.h"

#include "floes/Parameters.h"
#include "floes/Simulation.h"

#include <memory>

namespace py = pybind11;

namespace floes::bindings {

namespace {

using Arr = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::vector<double> to_vec(const Arr& a) {
  return std::vector<double>(a.data(), a.data() + a.size());
}

void set_field(Simulation& s, const std::string& which, Field f) {
  Forcing& F = s.forcing();
  if (which == "wind") F.set_wind(std::move(f));
  else if (which == "current") F.set_current(std::move(f));
  else if (which == "latitude") F.set_latitude(std::move(f));
  else
    throw ParameterError(
        cat("field = '", which, "' is not allowed; choose 'wind', 'current' or 'latitude'"));
}

int components_of(const std::string& which) { return which == "latitude" ? 1 : 2; }

/// A Python callable f(x, y, t) -> array (components, n) called with the GIL held (Simulation.run
/// releases it). The reference is dropped under the GIL too.
Field::Callback python_callback(py::function fn, int ncomp, const std::string& name) {
  std::shared_ptr<py::object> holder(new py::object(std::move(fn)), [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
  return [holder, ncomp, name](const std::vector<double>& x, const std::vector<double>& y,
                               double t, std::vector<double>& out) {
    py::gil_scoped_acquire gil;
    const py::ssize_t n = static_cast<py::ssize_t>(x.size());
    py::array_t<double> X(n, x.data()), Y(n, y.data());
    py::object res = (*holder)(X, Y, t);
    Arr a = Arr::ensure(res);
    if (!a || a.ndim() != 2 || a.shape(0) != ncomp || a.shape(1) != n)
      throw ParameterError(cat(name, " function: the result is not an array of shape (", ncomp,
                               ", ", n, ")"));
    out.assign(a.data(), a.data() + a.size());
  };
}

py::array_t<double> by_id(const Grains& g, const std::vector<double>& v) {
  py::array_t<double> out(static_cast<py::ssize_t>(g.size()));
  auto o = out.mutable_unchecked<1>();
  for (size_t k = 0; k < g.size(); ++k) o(k) = v[g.index_of[k]];
  return out;
}

}  // namespace

void export_forcing(py::module_& m) {
  m.def("wave_number", &wavenumber, py::arg("omega"), py::arg("depth"), py::arg("gravity"),
        "k [rad/m] solving omega^2 = g k tanh(k H) (H = inf: deep water)");
  auto cls = py::class_<Simulation>(m.attr("Simulation"));
  cls.def("forcing_set_drag",
          [](Simulation& s, double ra, double rw, double cha, double chw, double cva, double cvw) {
            DragParams p;
            p.air_density = ra;
            p.water_density = rw;
            p.skin_air = cha;
            p.skin_water = chw;
            p.form_air = cva;
            p.form_water = cvw;
            s.forcing().set_drag(p);
          },
          py::arg("air_density"), py::arg("water_density"), py::arg("skin_air"),
          py::arg("skin_water"), py::arg("form_air"), py::arg("form_water"))
      .def("forcing_clear_drag", [](Simulation& s) { s.forcing().clear_drag(); })
      .def("forcing_set_constant",
           [](Simulation& s, const std::string& which, std::vector<double> v) {
             if (static_cast<int>(v.size()) != components_of(which))
               throw ParameterError(cat(which, ": ", v.size(), " values given; it needs ",
                                        components_of(which)));
             set_field(s, which, Field::constant(which, v));
           })
      .def("forcing_set_grid",
           [](Simulation& s, const std::string& which, double x0, double dx, int nx, double y0,
              double dy, int ny, double t0, double dt, int nt, Arr data,
              std::vector<double> x_nodes, std::vector<double> y_nodes,
              std::vector<double> t_nodes) {
             // an axis with nodes is non-uniform (located by search); without: start + k step
             Axis ax{x0, dx, nx, std::move(x_nodes)}, ay{y0, dy, ny, std::move(y_nodes)},
                 at{t0, dt, nt, std::move(t_nodes)};
             set_field(s, which,
                       Field::grid(which, components_of(which), ax, ay, at, to_vec(data)));
           },
           py::arg("which"), py::arg("x0"), py::arg("dx"), py::arg("nx"), py::arg("y0"),
           py::arg("dy"), py::arg("ny"), py::arg("t0"), py::arg("dt"), py::arg("nt"),
           py::arg("data"), py::arg("x_nodes") = std::vector<double>{},
           py::arg("y_nodes") = std::vector<double>{}, py::arg("t_nodes") = std::vector<double>{})
      .def("forcing_set_function",
           [](Simulation& s, const std::string& which, py::function fn) {
             const int nc = components_of(which);
             set_field(s, which,
                       Field::function(which, nc, python_callback(std::move(fn), nc, which)));
           })
      .def("forcing_clear_field",
           [](Simulation& s, const std::string& which) { set_field(s, which, Field()); })
      .def("forcing_set_waves",
           [](Simulation& s, Arr a, Arr omega, Arr direction, Arr phase, double depth,
              double gravity, const std::string& average, double ramp, int nf, int nd, double k0,
              double dk) {
             WaveSpec w;
             w.amplitude = to_vec(a);
             w.omega = to_vec(omega);
             w.direction = to_vec(direction);
             w.phase = to_vec(phase);
             w.depth = depth;
             w.gravity = gravity;
             // the choices are the parameter table's, in WaveAverage's order
             const Parameter& pav = parameter("waves", "average");
             pav.check_choice(average);
             w.average = average == pav.choices[0] ? WaveAverage::Diameter : WaveAverage::Disk;
             w.ramp = ramp;
             w.lattice_nf = nf;
             w.lattice_nd = nd;
             w.lattice_k0 = k0;
             w.lattice_dk = dk;
             s.forcing().set_waves(Waves(w));
           })
      .def("forcing_clear_waves", [](Simulation& s) { s.forcing().clear_waves(); })
      .def("forcing_wavenumbers",
           [](const Simulation& s) {
             const auto& k = s.forcing().waves().wavenumbers();
             return py::array_t<double>(static_cast<py::ssize_t>(k.size()), k.data());
           })
      .def("forcing_surface_elevation",
           [](const Simulation& s, Arr x, Arr y, Arr t) {
             const Waves& w = s.forcing().waves();
             const py::ssize_t n = x.size();
             if (y.size() != n || t.size() != n)
               throw ParameterError("surface_elevation: x, y and t must have the same size");
             py::array_t<double> out(n);
             auto o = out.mutable_unchecked<1>();
             const double *px = x.data(), *py_ = y.data(), *pt = t.data();
             for (py::ssize_t k = 0; k < n; ++k)
               o(k) = w.active() ? w.elevation(px[k], py_[k], pt[k]) : 0.0;
             return out;
           })
      .def("forcing_heave_rate",
           [](const Simulation& s) {
             const Grains& g = s.grains();
             std::vector<double> z(g.size(), 0.0);
             s.forcing().heave_rate(g, s.time(), z);
             return by_id(g, z);
           })
      .def("forcing_fastest_rate",
           [](const Simulation& s) { return s.forcing().fastest_rate(s.grains()); })
      .def("forcing_check_run",
           [](const Simulation& s, double t1) {
             s.forcing().validate_for_run(s.grains(), s.time(), t1);
           });
}

}  // namespace floes::bindings
