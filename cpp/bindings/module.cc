// floes._core: the pybind11 module. One export-*.cc per area; this file registers them and maps
// the core's exceptions onto floes.errors.
#include "bindings/exports.h"

#include "floes/Parameters.h"
#include "floes/common.h"
#include "floes/contact/Registry.h"
#include "floes/integrate/ThreadChoice.h"
#include "floes/forcing/Simd.h"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace py = pybind11;

namespace {
void raise_as(const char* name, const char* what) {
  py::object cls = py::module_::import("floes.errors").attr(name);
  PyErr_SetString(cls.ptr(), what);
}

py::object relative_end(const floes::RelativeEnd& e) {
  if (e.parameter.empty()) return py::none();
  py::dict d;
  d["parameter"] = e.parameter;
  d["factor"] = e.factor;
  return d;
}

// One entry of the parameter table (floes/Parameters.h) as a dict.
py::dict parameter_dict(const floes::Parameter& p) {
  py::dict d;
  d["group"] = p.group;
  d["name"] = p.name;
  d["unit"] = p.unit;
  d["symbol"] = p.symbol;
  d["description"] = p.description;
  d["lo"] = p.lo;
  d["hi"] = p.hi;
  d["lo_open"] = p.lo_open;
  d["hi_open"] = p.hi_open;
  d["lo_of"] = relative_end(p.lo_of);
  d["hi_of"] = relative_end(p.hi_of);
  d["integer"] = p.integer;
  d["choices"] = p.choices;
  d["range"] = p.choices.empty() ? py::object(py::str(p.range_symbolic())) : py::object(py::none());
  return d;
}
}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "floes C++ core (bonded-particle sea-ice model)";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const floes::ParameterError& e) {
      raise_as("ParameterError", e.what());
    } catch (const floes::StabilityError& e) {
      raise_as("StabilityError", e.what());
    } catch (const floes::NonFiniteError& e) {
      raise_as("NonFiniteError", e.what());
    }
  });
  m.def("build_info", []() {
    py::dict d;
    d["version"] = FLOES_VERSION;
    d["compiler"] = FLOES_COMPILER;
#ifdef _OPENMP
    d["openmp"] = true;
    d["max_threads"] = omp_get_max_threads();
#else
    d["openmp"] = false;
    d["max_threads"] = 1;
#endif
    // the instruction-set variant of the forcing kernels in use (FLOES_SIMD limits it)
    static const char* kSimd[] = {"generic", "avx2", "avx512"};
    d["simd"] = kSimd[floes::simd::best_level()];
    d["simd_supported"] = kSimd[floes::simd::supported_level()];
    return d;
  });
  m.def("set_num_threads", [](int n) {
    if (n < 1) throw floes::ParameterError(floes::cat("threads = ", n, " is not allowed; it must be >= 1"));
#ifdef _OPENMP
    omp_set_num_threads(n);
#endif
  });
  m.def("set_adaptive_threads", [](bool on) { floes::adaptive_threads() = on; },
        "Whether run() chooses its thread count (all, half as many, ..., one) by timing "
        "(default on; FLOES_ADAPTIVE_THREADS=0 turns it off).");
  m.def("get_adaptive_threads", []() { return floes::adaptive_threads(); });
  m.def("set_parallel_threshold", [](std::int64_t n) { floes::parallel_min() = n < 0 ? 0 : n; },
        "Loops over fewer items than this run on one thread (default 512; tests set 0).");
  m.def("get_num_threads", []() {
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
  });
  m.def(
      "contact_laws",
      []() {
        py::list out;
        for (const auto& law : floes::contact_laws()) {
          py::list params;
          for (const auto& p : law.parameters) params.append(parameter_dict(p));
          py::dict d;
          d["name"] = law.name;
          d["description"] = law.description;
          d["parameters"] = params;
          out.append(d);
        }
        return out;
      },
      "The contact laws of the core (contact/Registry.h), in order: a list of dicts with name, "
      "description and parameters (each an entry of parameter_ranges()).");
  m.def(
      "parameter_ranges",
      []() {
        py::list out;
        for (const auto& p : floes::parameter_table()) out.append(parameter_dict(p));
        return out;
      },
      "The table of validated parameters (floes/Parameters.h), in documentation order: a list of "
      "dicts with group, name, unit, symbol, description, lo, hi, lo_open, hi_open, lo_of / hi_of "
      "(None, or {parameter, factor}: that end is factor x another parameter of the group), "
      "integer, choices (names allowed; then no numeric range) and range (the docs' text).");
  floes::bindings::export_simulation(m);
  floes::bindings::export_bonds(m);
  floes::bindings::export_state(m);
  floes::bindings::export_forcing(m);
  floes::bindings::export_layout(m);
  floes::bindings::export_profile(m);
}
