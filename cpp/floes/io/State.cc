#include "floes/io/State.h"

#include <algorithm>
#include <array>
#include <utility>

namespace floes {

namespace {

const char* const kGrainFields[] = {"x",  "y",  "vx", "vy", "wx", "wy", "wz",  "tx",  "ty",
                                    "phi", "fx", "fy", "mx", "my", "mz", "pfx", "pfy"};

std::vector<GrainArray<double>*> grain_fields(Grains& g) {
  return {&g.x,  &g.y,  &g.vx, &g.vy, &g.wx, &g.wy, &g.wz,  &g.tx,  &g.ty,
          &g.phi, &g.fx, &g.fy, &g.mx, &g.my, &g.mz, &g.pfx, &g.pfy};
}

template <class T>
const std::vector<T>& get(const std::map<std::string, std::vector<T>>& m, const std::string& k,
                          size_t n = static_cast<size_t>(-1)) {
  auto it = m.find(k);
  if (it == m.end()) throw ParameterError(cat("state: the array '", k, "' is missing"));
  if (n != static_cast<size_t>(-1) && it->second.size() != n)
    throw ParameterError(cat("state: '", k, "' has ", it->second.size(), " values, expected ", n));
  return it->second;
}

}  // namespace

const std::vector<std::pair<std::string, StateKind>>& state_fields() {
  static const std::vector<std::pair<std::string, StateKind>> fields = [] {
    std::vector<std::pair<std::string, StateKind>> f;
    for (const char* k : kGrainFields) f.emplace_back(k, StateKind::F64);
    for (const char* k : {"bond_h", "bond_created", "bond_fn", "bond_ft", "bond_fz", "bond_mtw",
                          "bond_mbt", "bond_mbz", "bond_failed", "failure_time", "failure_x",
                          "failure_y", "contact_xi", "wall_xi"})
      f.emplace_back(k, StateKind::F64);
    for (const char* k : {"bond_i", "bond_j", "failure_i", "failure_j", "failure_mode",
                          "failure_bond", "schedule_done"})
      f.emplace_back(k, StateKind::I64);
    f.emplace_back("bond_type", StateKind::I32);
    f.emplace_back("bond_intact", StateKind::U8);
    f.emplace_back("bond_mode", StateKind::I8);
    f.emplace_back("bond_failing", StateKind::I8);
    f.emplace_back("contact_keys", StateKind::U64);
    f.emplace_back("wall_keys", StateKind::U64);
    return f;
  }();
  return fields;
}

namespace {
/// The bond table's six state columns (Eqs. 14-17) by their names in a state.
template <class B>
auto bond_state_columns(B& b) {
  using Column = std::pair<const char*, decltype(&b.fn)>;
  return std::array<Column, 6>{{{"bond_fn", &b.fn},
                                {"bond_ft", &b.ft},
                                {"bond_fz", &b.fz},
                                {"bond_mtw", &b.mtw},
                                {"bond_mbt", &b.mbt},
                                {"bond_mbz", &b.mbz}}};
}
}  // namespace

StateArrays capture_state(Simulation& s) {
  s.ensure_forces();
  StateArrays st;
  Grains& g = const_cast<Grains&>(s.grains());
  const size_t n = g.size();
  const auto fields = grain_fields(g);
  for (size_t q = 0; q < fields.size(); ++q) {
    auto& out = st.f64[kGrainFields[q]];
    out.resize(n);
    for (size_t i = 0; i < n; ++i) out[i] = (*fields[q])[g.index_of[i]];
  }
  const Bonds& B = s.bonds();
  // the bond table's order (Bonds.h): a restored simulation stores them anew
  st.i64["bond_i"] = B.id_table(B.i);
  st.i64["bond_j"] = B.id_table(B.j);
  const auto type = B.table(B.type);
  st.i32["bond_type"] = std::vector<std::int32_t>(type.begin(), type.end());
  st.f64["bond_h"] = B.table(B.h);
  st.f64["bond_created"] = B.created.rows(0, B.size());
  for (const auto& [name, column] : bond_state_columns(B)) st.f64[name] = B.table(*column);
  st.u8["bond_intact"] = B.table(B.intact);
  st.f64["bond_failed"] = B.table(B.failed);
  st.i8["bond_mode"] = B.table(B.mode);
  st.i8["bond_failing"] = B.table(B.failing);
  for (const char* k : {"failure_time", "failure_x", "failure_y"}) st.f64[k];
  for (const char* k : {"failure_i", "failure_j", "failure_mode", "failure_bond"}) st.i64[k];
  for (const auto& f : s.failures()) {
    st.f64["failure_time"].push_back(f.time);
    st.f64["failure_x"].push_back(f.x);
    st.f64["failure_y"].push_back(f.y);
    st.i64["failure_i"].push_back(f.i);
    st.i64["failure_j"].push_back(f.j);
    st.i64["failure_mode"].push_back(f.mode);
    st.i64["failure_bond"].push_back(f.bond);
  }
  auto& done = st.i64["schedule_done"];
  for (const auto& sc : s.schedules()) done.push_back(sc.done);
  auto split = [&](const HistoryTable& t, const char* kk, const char* kv) {
    auto& keys = st.u64[kk];
    auto& vals = st.f64[kv];
    for (const auto& e : t) {
      keys.push_back(e.first);
      vals.push_back(e.second);
    }
  };
  split(s.contact_histories(), "contact_keys", "contact_xi");
  split(s.wall_histories(), "wall_keys", "wall_xi");
  st.rng_state = s.rng().state;
  st.step = s.step();
  return st;
}

void apply_state(Simulation& s, const StateArrays& st) {
  Grains& g = s.mutable_grains();
  const size_t n = g.size();
  const auto fields = grain_fields(g);
  // positions along a periodic axis lie in [lo, hi), as Simulation::add_grain requires and the
  // drift keeps (the pair loops rely on it: Box::near_image)
  const Box& box = s.box();
  for (int k = 0; k < 2; ++k) {
    if (!(box.bounded && box.periodic[k])) continue;
    const auto& v = get(st.f64, kGrainFields[k], n);
    for (size_t i = 0; i < n; ++i)
      if (!(v[i] >= box.lo[k] && v[i] < box.hi[k]))
        throw ParameterError(cat("state: ", kGrainFields[k], "[", i, "] = ", v[i],
                                 " m lies outside the periodic box [", box.lo[k], ", ",
                                 box.hi[k], ")"));
  }
  for (size_t q = 0; q < fields.size(); ++q) {
    const auto& v = get(st.f64, kGrainFields[q], n);
    for (size_t i = 0; i < n; ++i) (*fields[q])[g.index_of[i]] = v[i];
  }
  const auto& bi = get(st.i64, "bond_i");
  const size_t nb = bi.size();
  const auto& bj = get(st.i64, "bond_j", nb);
  const auto& bt = get(st.i32, "bond_type", nb);
  const auto& bh = get(st.f64, "bond_h", nb);
  const auto& bc = get(st.f64, "bond_created", nb);
  Bonds B;
  for (size_t p = 0; p < nb; ++p) {
    if (bt[p] < 0 || bt[p] >= static_cast<int>(s.bond_types().size()))
      throw ParameterError(cat("state: bond ", p, " has an unknown type ", bt[p]));
    g.at(bi[p]);
    g.at(bj[p]);
    B.add(bi[p], bj[p], bt[p], bh[p], bc[p]);
  }
  for (const auto& [name, column] : bond_state_columns(B)) {
    const auto& v = get(st.f64, name, nb);
    column->assign(v.begin(), v.end());
  }
  B.intact = get(st.u8, "bond_intact", nb);
  B.failed = get(st.f64, "bond_failed", nb);
  B.mode = get(st.i8, "bond_mode", nb);
  B.failing = get(st.i8, "bond_failing", nb);
  s.mutable_bonds() = std::move(B);
  auto& F = s.mutable_failures();
  F.clear();
  const auto& ft = get(st.f64, "failure_time");
  const size_t nf = ft.size();
  const auto& fx = get(st.f64, "failure_x", nf);
  const auto& fy = get(st.f64, "failure_y", nf);
  const auto& fi = get(st.i64, "failure_i", nf);
  const auto& fj = get(st.i64, "failure_j", nf);
  const auto& fm = get(st.i64, "failure_mode", nf);
  const auto& fb = get(st.i64, "failure_bond", nf);
  for (size_t k = 0; k < nf; ++k)
    F.push_back(Failure{ft[k], fi[k], fj[k], fx[k], fy[k], static_cast<int>(fm[k]), fb[k]});
  auto& sch = s.mutable_schedules();
  const auto& done = get(st.i64, "schedule_done", sch.size());
  for (size_t k = 0; k < sch.size(); ++k) sch[k].done = done[k];
  s.rng().state = st.rng_state;
  auto table = [&](const char* kk, const char* kv) {
    const auto& keys = get(st.u64, kk);
    const auto& vals = get(st.f64, kv, keys.size());
    HistoryTable t;
    for (size_t k = 0; k < keys.size(); ++k) t.emplace_back(keys[k], vals[k]);
    std::sort(t.begin(), t.end());
    return t;
  };
  s.restore(st.step, table("contact_keys", "contact_xi"), table("wall_keys", "wall_xi"));
}

}  // namespace floes
