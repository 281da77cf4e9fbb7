// Reads a prepared case (floes prepare) and builds the simulation through the C++ API, then puts
// the stored state back exactly as the Python binding's set_state does, so that floes-sim and
// `floes run` step bitwise identical states.
#include "case_file.h"

#include "hdf5_util.h"

#include "floes/io/State.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

namespace floes::app {

namespace {

TimeFunction time_function(hid_t g, const std::string& prefix) {
  TimeFunction f;
  const auto kind = read_attr<std::int64_t>(g, prefix + "_kind");
  const auto s = read_attr_vector<double>(g, prefix + "_start");
  const auto e = read_attr_vector<double>(g, prefix + "_end");
  if (s.size() != 3 || e.size() != 3)
    throw ParameterError("prepared case: " + prefix + "_start and _end must hold 3 values");
  f.start = Eigen::Vector3d(s[0], s[1], s[2]);
  f.end = Eigen::Vector3d(e[0], e[1], e[2]);
  f.t0 = read_attr<double>(g, prefix + "_t0");
  f.t1 = read_attr<double>(g, prefix + "_t1");
  if (kind == 0) f.kind = TimeFunction::Kind::Constant;
  else if (kind == 1) f.kind = TimeFunction::Kind::Ramp;
  else throw ParameterError(cat("prepared case: ", prefix, "_kind = ", kind, " is not a constant (0) or ramp (1)"));
  return f;
}

template <class T>
void need_size(const std::vector<T>& v, size_t n, const std::string& what) {
  if (v.size() != n)
    throw ParameterError(cat("prepared case: state/", what, " has ", v.size(), " values, expected ", n));
}

// The state arrays of sim._cpp.get_state() (python/floes/io/checkpoint.py) put back through the
// core's apply_state (floes/io/State.h), as the Python binding's set_state does.
void restore_state(Simulation& s, hid_t f) {
  StateArrays st;
  for (const auto& [name, kind] : state_fields()) {
    const std::string path = "state/" + name;
    switch (kind) {
      case StateKind::F64: st.f64[name] = read_vector<double>(f, path); break;
      case StateKind::I64: st.i64[name] = read_vector<std::int64_t>(f, path); break;
      case StateKind::I32: st.i32[name] = read_vector<std::int32_t>(f, path); break;
      case StateKind::U8: st.u8[name] = read_vector<std::uint8_t>(f, path); break;
      case StateKind::I8: st.i8[name] = read_vector<std::int8_t>(f, path); break;
      case StateKind::U64: st.u64[name] = read_vector<std::uint64_t>(f, path); break;
    }
  }
  Handle group(H5Gopen2(f, "state", H5P_DEFAULT), "group state");
  st.rng_state = read_attr<std::uint64_t>(group, "rng_state");
  st.step = read_attr<std::int64_t>(group, "step");
  apply_state(s, st);
}

// A grid axis: the attribute [start, step, n], and for a non-uniform axis (format 2) the dataset
// NAME_nodes with its n values.
Axis axis(hid_t g, const std::string& name) {
  const auto a = read_attr_vector<double>(g, name);
  if (a.size() != 3) throw ParameterError("prepared case: a grid axis needs [start, step, n]");
  Axis out{a[0], a[1], static_cast<int>(a[2])};
  if (exists(g, name + "_nodes")) out.nodes = read_vector<double>(g, name + "_nodes");
  return out;
}

// config/forcing/ (python/floes/io/prepared.py) through the C++ Forcing API, as the Python binding
// (cpp/bindings/export-forcing.cc) sets it.
void apply_forcing(Simulation& s, hid_t c) {
  Handle fo = open_group(c, "forcing");
  Forcing& F = s.forcing();
  if (exists(fo, "drag")) {
    Handle d = open_group(fo, "drag");
    DragParams p;
    p.air_density = read_attr<double>(d, "air_density");
    p.water_density = read_attr<double>(d, "water_density");
    p.skin_air = read_attr<double>(d, "skin_air");
    p.skin_water = read_attr<double>(d, "skin_water");
    p.form_air = read_attr<double>(d, "form_air");
    p.form_water = read_attr<double>(d, "form_water");
    F.set_drag(p);
  }
  for (const std::string which : {"wind", "current", "latitude"}) {
    if (!exists(fo, which)) continue;
    Handle g = open_group(fo, which);
    const std::string kind = read_attr_string(g, "kind");
    const int comps = which == "latitude" ? 1 : 2;
    Field field;
    if (kind == "constant") {
      field = Field::constant(which, read_attr_vector<double>(g, "values"));
    } else if (kind == "grid") {
      field = Field::grid(which, comps, axis(g, "x"), axis(g, "y"), axis(g, "t"), read_vector<double>(g, "data"));
    } else {
      throw ParameterError("prepared case: forcing/" + which + " has an unknown kind '" + kind + "'");
    }
    if (which == "wind") F.set_wind(std::move(field));
    else if (which == "current") F.set_current(std::move(field));
    else F.set_latitude(std::move(field));
  }
  if (exists(fo, "waves")) {
    Handle g = open_group(fo, "waves");
    WaveSpec w;
    w.amplitude = read_vector<double>(g, "amplitude");
    w.omega = read_vector<double>(g, "omega");
    w.direction = read_vector<double>(g, "direction");
    w.phase = read_vector<double>(g, "phase");
    w.depth = read_attr<double>(g, "depth");
    w.gravity = read_attr<double>(g, "gravity");
    const std::string average = read_attr_string(g, "average");
    if (average == "diameter") w.average = WaveAverage::Diameter;
    else if (average == "disk") w.average = WaveAverage::Disk;
    else throw ParameterError("prepared case: forcing/waves has an unknown average '" + average + "'");
    w.ramp = read_attr<double>(g, "ramp");
    const auto lat = read_attr_vector<std::int64_t>(g, "lattice");
    const auto lk = read_attr_vector<double>(g, "lattice_k");
    w.lattice_nf = static_cast<int>(lat.at(0));
    w.lattice_nd = static_cast<int>(lat.at(1));
    w.lattice_k0 = lk.at(0);
    w.lattice_dk = lk.at(1);
    F.set_waves(Waves(w));
  }
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    const size_t end = s.find(sep, start);
    const std::string part = s.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!part.empty()) out.push_back(part);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

std::string g6(double v) {
  char b[64];
  std::snprintf(b, sizeof(b), "%g", v);
  return b;
}

/// Why a file is not a prepared case, for a file that is not HDF5 at all.
std::string foreign_file(const std::string& path) {
  std::string head(512, '\0');
  size_t n = 0;
  if (FILE* fh = std::fopen(path.c_str(), "rb")) {
    n = std::fread(head.data(), 1, head.size(), fh);
    std::fclose(fh);
  }
  head.resize(n);
  const bool toml = path.size() > 5 && path.compare(path.size() - 5, 5, ".toml") == 0;
  std::string what;
  if (toml) what = "is a TOML case file (text), not a prepared case: prepare it first: floes prepare " + path + " -o case.h5";
  else if (n == 0) what = "is empty, not a prepared case";
  else if (head.find('\0') == std::string::npos) what = "is a text file, not a prepared case";
  else what = "is not an HDF5 file";
  return path + " " + what + "; floes-sim reads a prepared case (HDF5, made by floes prepare CASE.toml -o case.h5)";
}

PreparedCase load(const std::string& path);

}  // namespace

std::int64_t interval_steps(double interval, double dt, const std::string& key) {
  const double m = interval / dt;
  const double q = std::round(m);
  if (!(interval > 0) || q < 1 || std::abs(m - q) > 1e-9 * std::max(1.0, m)) {
    const double lo = std::max(1.0, std::floor(m)), hi = std::max(1.0, std::ceil(m));
    std::string options = g6(lo * dt);
    if (hi != lo) options += " or " + g6(hi * dt);
    throw ParameterError(cat(key, " = ", g6(interval), " s is not allowed: it is ", g6(m), " time steps of dt = ",
                             g6(dt), " s, and frames must fall on steps at even spacing; give a whole number of "
                             "steps, e.g. interval = ", options, " s, or every = N steps"));
  }
  return static_cast<std::int64_t>(q);
}

PreparedCase load_prepared_case(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported as exceptions
  if (H5Fis_hdf5(path.c_str()) <= 0) throw ParameterError(foreign_file(path));
  try {
    return load(path);
  } catch (const H5Error& e) {
    throw ParameterError(path + ": cannot read it as a prepared case of floes (" + e.what() +
                         "); make one with: floes prepare case.toml -o case.h5");
  }
}

namespace {

PreparedCase load(const std::string& path) {
  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "file " + path);
  const std::string kind = has_attr(f, "floes_kind") ? read_attr_string(f, "floes_kind") : "";
  if (kind == "output")
    throw ParameterError(path + " is a floes output (frames of a run: floes.load, floes info), not a prepared "
                         "case; floes-sim reads a prepared case (floes prepare CASE.toml -o case.h5) or its own "
                         "checkpoint");
  if (kind == "checkpoint")
    throw ParameterError(path + " is a checkpoint of floes run (restart it with: floes run --restart " + path +
                         "), not a prepared case; floes-sim reads a prepared case or its own checkpoint");
  if (kind != "prepared-case")
    throw ParameterError(path + ": not a prepared case of floes (an HDF5 file not written by floes prepare; make "
                         "one with: floes prepare case.toml -o case.h5)");
  const auto format = read_attr<std::int64_t>(f, "floes_format");
  // 1: uniform grid axes only; 2: also non-uniform axes (NAME_nodes datasets)
  if (format != 1 && format != 2)
    throw ParameterError(cat(path, ": prepared-case format ", format,
                             " is not supported (this floes-sim reads 1 and 2)"));
  Handle c = open_group(f, "config");
  SimulationOptions o;
  o.dt = read_attr<double>(c, "dt");
  o.contact = read_attr_string(c, "contact");
  o.linear_stiffness = read_attr<double>(c, "linear_stiffness");
  o.limit_force = read_attr<std::int64_t>(c, "limit_force") != 0;
  o.check_dt = read_attr<std::int64_t>(c, "check_dt") != 0;
  o.dt_safety = read_attr<double>(c, "dt_safety");
  o.skin = read_attr<double>(c, "skin");
  o.sort_every = static_cast<int>(read_attr<std::int64_t>(c, "sort_every"));
  o.quasi3d = read_attr_string(c, "quasi3d");
  o.seed = read_attr<std::uint64_t>(c, "seed");
  Box box;
  {
    Handle b = open_group(c, "box");
    box.bounded = read_attr<std::int64_t>(b, "bounded") != 0;
    const auto lo = read_attr_vector<double>(b, "lo"), hi = read_attr_vector<double>(b, "hi");
    const auto per = read_attr_vector<std::int32_t>(b, "periodic");
    for (int k = 0; k < 2; ++k) {
      box.lo[k] = lo.at(k);
      box.hi[k] = hi.at(k);
      box.periodic[k] = per.at(k) != 0;
    }
  }
  PreparedCase out;
  out.sim = std::make_unique<Simulation>(o, box);
  Simulation& s = *out.sim;
  const auto mats = read_vector<double>(c, "materials");
  for (size_t k = 0; k + 5 <= mats.size(); k += 5)
    s.add_material(Material{mats[k], mats[k + 1], mats[k + 2], mats[k + 3], mats[k + 4]});
  // grains in id order, at their stored state (positions are set again by the state below)
  const auto r = read_vector<double>(c, "grains/radius");
  const auto h = read_vector<double>(c, "grains/thickness");
  const auto m = read_vector<std::int32_t>(c, "grains/material");
  const auto x = read_vector<double>(f, "state/x"), y = read_vector<double>(f, "state/y");
  const size_t n = r.size();
  need_size(h, n, "config/grains/thickness");
  need_size(m, n, "config/grains/material");
  need_size(x, n, "x");
  need_size(y, n, "y");
  for (size_t k = 0; k < n; ++k) s.add_grain(x[k], y[k], r[k], h[k], m[k]);
  {
    const auto ws = read_vector<double>(c, "walls/start"), we = read_vector<double>(c, "walls/end");
    const auto wv = read_vector<double>(c, "walls/velocity");
    const auto wm = read_vector<std::int32_t>(c, "walls/material");
    const auto wi = read_vector<std::int8_t>(c, "walls/infinite");
    for (size_t k = 0; k < wm.size(); ++k) {
      Wall w;
      w.start = Vec2(ws[2 * k], ws[2 * k + 1]);
      w.end = Vec2(we[2 * k], we[2 * k + 1]);
      w.velocity = Vec2(wv[2 * k], wv[2 * k + 1]);
      w.material = wm[k];
      w.infinite = wi[k] != 0;
      s.add_wall(w);
    }
  }
  const auto bts = read_vector<double>(c, "bond_types");
  for (size_t k = 0; k + 11 <= bts.size(); k += 11)
    s.add_bond_type(BondType{bts[k], bts[k + 1], bts[k + 2], bts[k + 3], bts[k + 4], bts[k + 5],
                             bts[k + 6], bts[k + 7], bts[k + 8], bts[k + 9], bts[k + 10]});
  // prescribed motion and bonding schedules, in the order of the Python calls
  {
    Handle mo = open_group(c, "motion");
    hsize_t count = 0;
    H5Gget_num_objs(mo, &count);
    for (hsize_t k = 0; k < count; ++k) {
      Handle g = open_group(mo, std::to_string(k));
      const auto ids = read_vector<std::int64_t>(g, "ids");
      const std::string action = read_attr_string(g, "action");
      if (action == "release") {
        s.release_motion(std::vector<Id>(ids.begin(), ids.end()));
      } else {
        s.prescribe_motion(std::vector<Id>(ids.begin(), ids.end()), time_function(g, "velocity"),
                           time_function(g, "omega"), read_attr<std::int64_t>(g, "omega_full") != 0,
                           read_attr<std::int64_t>(g, "omega_free") != 0);
      }
    }
    Handle sc = open_group(c, "schedules");
    count = 0;
    H5Gget_num_objs(sc, &count);
    for (hsize_t k = 0; k < count; ++k) {
      Handle g = open_group(sc, std::to_string(k));
      s.schedule_bonding(read_attr<double>(g, "max_gap"), static_cast<int>(read_attr<std::int64_t>(g, "type")),
                         read_attr<double>(g, "every"), read_vector<double>(g, "at"));
    }
  }
  if (exists(c, "forcing")) apply_forcing(s, c);
  restore_state(s, f);
  // the run and its output
  Handle run = open_group(f, "run");
  RunSettings& rs = out.run;
  rs.steps = read_attr<std::int64_t>(run, "steps");
  rs.every = read_attr<std::int64_t>(run, "every");
  rs.interval = read_attr<double>(run, "interval");
  rs.fields = split(read_attr_string(run, "fields"), ',');
  rs.stress = read_attr_string(run, "stress");
  if (rs.every > 0) rs.period = rs.every;
  else if (rs.interval > 0) rs.period = interval_steps(rs.interval, o.dt, "output.interval");
  else throw ParameterError(path + ": run/every and run/interval are both unset");
  // [checkpoint] (prepared cases from before these attributes have none)
  if (has_attr(run, "checkpoint_every")) {
    const auto every = read_attr<std::int64_t>(run, "checkpoint_every");
    const double interval = read_attr<double>(run, "checkpoint_interval");
    if (every > 0) rs.checkpoint_period = every;
    else if (interval > 0) rs.checkpoint_period = interval_steps(interval, o.dt, "checkpoint.interval");
    rs.checkpoint_at_end = read_attr<std::int64_t>(run, "checkpoint_at_end") != 0;
    rs.checkpoint_path = read_attr_string(run, "checkpoint_path");
  }
  // the forcing must hold for the whole run: refused now, before any output is made (as floes
  // prepare and floes run do), not at the step where a grid's records end
  // (run/steps is the run length from step 0: a checkpoint at a later step runs to the same end)
  // (through the const accessor: the non-const one invalidates the restored forces, and a
  // recomputation at a later step would not continue the run bitwise)
  std::as_const(s).forcing().validate_for_run(s.grains(), s.time(), static_cast<double>(rs.steps) * o.dt);
  {
    Handle groups = open_group(run, "groups");
    hsize_t count = 0;
    H5Gget_num_objs(groups, &count);
    std::map<std::string, std::pair<std::string, std::vector<Id>>> sorted;
    for (hsize_t k = 0; k < count; ++k) {
      char name[64];
      H5Gget_objname_by_idx(groups, k, name, sizeof(name));
      Handle d(H5Dopen2(groups, name, H5P_DEFAULT), "group ids");
      const auto ids = read_vector<std::int64_t>(groups, name);
      sorted[name] = {read_attr_string(d, "label"), std::vector<Id>(ids.begin(), ids.end())};
    }
    for (auto& kv : sorted) {
      rs.group_labels.push_back(kv.second.first);
      rs.group_ids.push_back(kv.second.second);
    }
  }
  rs.case_toml = exists(f, "parameters/case_toml") ? read_string(f, "parameters/case_toml") : "";
  if (exists(f, "h5md/creator")) {
    Handle cr = open_group(f, "h5md/creator");
    if (has_attr(cr, "git_revision")) rs.creator_git = read_attr_string(cr, "git_revision");
  }
  for (const auto& fld : rs.fields)
    if (fld != "position" && fld != "velocity" && fld != "omega" && fld != "tilt" && fld != "angle" &&
        fld != "force" && fld != "moment")
      throw ParameterError(path + ": run/fields names an unknown field '" + fld + "'");
  if (has_attr(f, "floes_sim_checkpoint") && read_attr<std::int64_t>(f, "floes_sim_checkpoint") != 0) {
    out.checkpoint = true;
    out.checkpoint_output = read_attr_string(f, "checkpoint_output");
    out.checkpoint_path = read_attr_string(f, "checkpoint_path");
  }
  return out;
}

}  // namespace

}  // namespace floes::app
