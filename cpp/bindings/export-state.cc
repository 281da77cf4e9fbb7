// The complete dynamic state of a Simulation as NumPy arrays, for checkpoints (docs/model.md §8):
// get_state() and set_state(dict), through floes/io/State.h (shared with floes-sim's case reader).
#include "bindings/exports.h"

#include "floes/io/State.h"

namespace py = pybind11;

namespace floes::bindings {

namespace {

template <class T>
void to_dict(py::dict& d, const std::map<std::string, std::vector<T>>& m) {
  for (const auto& [k, v] : m) d[py::str(k)] = py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}

template <class T>
std::vector<T> from_dict(const py::dict& d, const std::string& key) {
  if (!d.contains(key)) throw ParameterError(cat("set_state: the state has no '", key, "'"));
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(d[py::str(key)]);
  if (!a) throw ParameterError(cat("set_state: '", key, "' is not an array"));
  return std::vector<T>(a.data(), a.data() + a.size());
}

}  // namespace

void export_state(py::module_& m) {
  auto cls = py::class_<Simulation>(m.attr("Simulation"));
  cls.def("get_state", [](Simulation& s) {
    const StateArrays st = capture_state(s);
    py::dict d;
    to_dict(d, st.f64);
    to_dict(d, st.i64);
    to_dict(d, st.i32);
    to_dict(d, st.u8);
    to_dict(d, st.i8);
    to_dict(d, st.u64);
    d["rng_state"] = py::int_(st.rng_state);
    d["step"] = py::int_(st.step);
    return d;
  });
  cls.def("set_state", [](Simulation& s, const py::dict& d) {
    StateArrays st;
    for (const auto& [name, kind] : state_fields()) {
      switch (kind) {
        case StateKind::F64: st.f64[name] = from_dict<double>(d, name); break;
        case StateKind::I64: st.i64[name] = from_dict<std::int64_t>(d, name); break;
        case StateKind::I32: st.i32[name] = from_dict<std::int32_t>(d, name); break;
        case StateKind::U8: st.u8[name] = from_dict<std::uint8_t>(d, name); break;
        case StateKind::I8: st.i8[name] = from_dict<std::int8_t>(d, name); break;
        case StateKind::U64: st.u64[name] = from_dict<std::uint64_t>(d, name); break;
      }
    }
    st.rng_state = d["rng_state"].cast<std::uint64_t>();
    st.step = d["step"].cast<std::int64_t>();
    apply_state(s, st);
  });
}

}  // namespace floes::bindings
