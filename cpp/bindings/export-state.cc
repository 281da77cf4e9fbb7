// The complete dynamic state of a Simulation as NumPy arrays, for checkpoints (SPEC.md §8):
// get_state() and set_state(dict). Configuration (options, box, materials, bond types, walls,
// forcing, prescribed groups) is not part of it: a restart rebuilds that from the case.
#include "bindings/exports.h"

#include "floes/Simulation.h"

namespace py = pybind11;

namespace floes::bindings {

namespace {

template <class T>
py::array_t<T> arr(const std::vector<T>& v) {
  return py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}

template <class T>
std::vector<T> vec(const py::dict& d, const char* key) {
  if (!d.contains(key)) throw ParameterError(cat("set_state: the state has no '", key, "'"));
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(d[key]);
  if (!a) throw ParameterError(cat("set_state: '", key, "' is not an array"));
  return std::vector<T>(a.data(), a.data() + a.size());
}

// grain arrays by id
const char* kGrainDoubles[] = {"x",  "y",  "vx", "vy", "wx", "wy", "wz",  "tx",  "ty", "phi",
                               "fx", "fy", "mx", "my", "mz", "pfx", "pfy"};

std::vector<double>* grain_field(Grains& g, const std::string& k) {
  std::vector<double>* f[] = {&g.x,  &g.y,  &g.vx, &g.vy, &g.wx, &g.wy, &g.wz,  &g.tx,  &g.ty,
                              &g.phi, &g.fx, &g.fy, &g.mx, &g.my, &g.mz, &g.pfx, &g.pfy};
  for (size_t q = 0; q < sizeof(kGrainDoubles) / sizeof(*kGrainDoubles); ++q)
    if (k == kGrainDoubles[q]) return f[q];
  return nullptr;
}

}  // namespace

void export_state(py::module_& m) {
  auto cls = py::class_<Simulation>(m.attr("Simulation"));
  cls.def("get_state", [](Simulation& s) {
    s.ensure_forces();
    py::dict d;
    const Grains& g0 = s.grains();
    Grains& g = const_cast<Grains&>(g0);
    const size_t n = g.size();
    for (const char* k : kGrainDoubles) {
      const auto* f = grain_field(g, k);
      std::vector<double> out(n);
      for (size_t i = 0; i < n; ++i) out[i] = (*f)[g.index_of[i]];
      d[k] = arr(out);
    }
    const Bonds& B = s.bonds();
    d["bond_i"] = arr(B.i);
    d["bond_j"] = arr(B.j);
    d["bond_type"] = arr(B.type);
    d["bond_h"] = arr(B.h);
    d["bond_created"] = arr(B.created);
    d["bond_fn"] = arr(B.fn);
    d["bond_ft"] = arr(B.ft);
    d["bond_fz"] = arr(B.fz);
    d["bond_mtw"] = arr(B.mtw);
    d["bond_mbt"] = arr(B.mbt);
    d["bond_mbz"] = arr(B.mbz);
    d["bond_intact"] = arr(B.intact);
    d["bond_failed"] = arr(B.failed);
    d["bond_mode"] = arr(B.mode);
    d["bond_failing"] = arr(B.failing);
    const auto& F = s.failures();
    std::vector<double> ft, fxv, fyv;
    std::vector<std::int64_t> fi, fj, fb, fm;
    for (const auto& f : F) {
      ft.push_back(f.time);
      fi.push_back(f.i);
      fj.push_back(f.j);
      fxv.push_back(f.x);
      fyv.push_back(f.y);
      fm.push_back(f.mode);
      fb.push_back(f.bond);
    }
    d["failure_time"] = arr(ft);
    d["failure_i"] = arr(fi);
    d["failure_j"] = arr(fj);
    d["failure_x"] = arr(fxv);
    d["failure_y"] = arr(fyv);
    d["failure_mode"] = arr(fm);
    d["failure_bond"] = arr(fb);
    std::vector<std::int64_t> done;
    for (const auto& sc : s.schedules()) done.push_back(sc.done);
    d["schedule_done"] = arr(done);
    auto split = [&](const HistoryTable& t, const char* kk, const char* kv) {
      std::vector<std::uint64_t> keys;
      std::vector<double> vals;
      for (const auto& e : t) {
        keys.push_back(e.first);
        vals.push_back(e.second);
      }
      d[kk] = arr(keys);
      d[kv] = arr(vals);
    };
    split(s.contact_histories(), "contact_keys", "contact_xi");
    split(s.wall_histories(), "wall_keys", "wall_xi");
    d["rng_state"] = py::int_(s.rng().state);
    d["step"] = py::int_(s.step());
    return d;
  });
  cls.def("set_state", [](Simulation& s, const py::dict& d) {
    Grains& g = s.mutable_grains();
    const size_t n = g.size();
    for (const char* k : kGrainDoubles) {
      const auto v = vec<double>(d, k);
      if (v.size() != n)
        throw ParameterError(cat("set_state: '", k, "' has ", v.size(), " values for ", n, " grains"));
      auto* f = grain_field(g, k);
      for (size_t i = 0; i < n; ++i) (*f)[g.index_of[i]] = v[i];
    }
    Bonds B;
    const auto bi = vec<Id>(d, "bond_i"), bj = vec<Id>(d, "bond_j");
    const auto bt = vec<int>(d, "bond_type");
    const auto bh = vec<double>(d, "bond_h"), bc = vec<double>(d, "bond_created");
    for (size_t p = 0; p < bi.size(); ++p) {
      if (bt[p] < 0 || bt[p] >= static_cast<int>(s.bond_types().size()))
        throw ParameterError(cat("set_state: bond ", p, " has an unknown type ", bt[p]));
      g.at(bi[p]);
      g.at(bj[p]);
      B.add(bi[p], bj[p], bt[p], bh[p], bc[p]);
    }
    B.fn = vec<double>(d, "bond_fn");
    B.ft = vec<double>(d, "bond_ft");
    B.fz = vec<double>(d, "bond_fz");
    B.mtw = vec<double>(d, "bond_mtw");
    B.mbt = vec<double>(d, "bond_mbt");
    B.mbz = vec<double>(d, "bond_mbz");
    B.intact = vec<std::uint8_t>(d, "bond_intact");
    B.failed = vec<double>(d, "bond_failed");
    B.mode = vec<std::int8_t>(d, "bond_mode");
    B.failing = vec<std::int8_t>(d, "bond_failing");
    for (auto* v : {&B.fn, &B.ft, &B.fz, &B.mtw, &B.mbt, &B.mbz, &B.failed})
      if (v->size() != bi.size()) throw ParameterError("set_state: bond arrays differ in length");
    s.mutable_bonds() = std::move(B);
    auto& F = s.mutable_failures();
    F.clear();
    const auto ft = vec<double>(d, "failure_time"), fx = vec<double>(d, "failure_x"),
               fy = vec<double>(d, "failure_y");
    const auto fi = vec<Id>(d, "failure_i"), fj = vec<Id>(d, "failure_j"),
               fb = vec<std::int64_t>(d, "failure_bond"), fm = vec<std::int64_t>(d, "failure_mode");
    for (size_t k = 0; k < ft.size(); ++k)
      F.push_back(Failure{ft[k], fi[k], fj[k], fx[k], fy[k], static_cast<int>(fm[k]), fb[k]});
    const auto done = vec<std::int64_t>(d, "schedule_done");
    auto& sch = s.mutable_schedules();
    if (done.size() != sch.size())
      throw ParameterError(cat("set_state: the state has ", done.size(), " bonding schedules, the simulation ",
                               sch.size()));
    for (size_t k = 0; k < sch.size(); ++k) sch[k].done = done[k];
    s.rng().state = d["rng_state"].cast<std::uint64_t>();
    auto table = [&](const char* kk, const char* kv) {
      const auto keys = vec<std::uint64_t>(d, kk);
      const auto vals = vec<double>(d, kv);
      HistoryTable t;
      for (size_t k = 0; k < keys.size(); ++k) t.emplace_back(keys[k], vals[k]);
      std::sort(t.begin(), t.end());
      return t;
    };
    s.restore(d["step"].cast<std::int64_t>(), table("contact_keys", "contact_xi"),
              table("wall_keys", "wall_xi"));
  });
}

}  // namespace floes::bindings
