// floes-sim's H5MD writer: the layout of python/floes/io/h5md.py (docs/output.md), written with the
// HDF5 C library. The parameters/ group is copied from the prepared case.
#include "h5md_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace floes::app {

namespace {

constexpr hsize_t kChunkBytes = 1 << 20;

hsize_t rows_per_chunk(size_t n, size_t per) {
  return std::max<hsize_t>(1, std::min<hsize_t>(n, kChunkBytes / (8 * std::max<size_t>(1, per))));
}

std::string json_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

std::string build_info() {
#ifdef _OPENMP
  const bool omp = true;
  const int threads = omp_get_max_threads();
#else
  const bool omp = false;
  const int threads = 1;
#endif
  return cat("{\"compiler\": \"", json_escape(FLOES_COMPILER), "\", \"max_threads\": ", threads,
             ", \"openmp\": ", omp ? "true" : "false", ", \"version\": \"", FLOES_VERSION, "\"}");
}

struct FieldSpec {
  const char* name;
  int comps;
  const char* unit;
};
const FieldSpec kFields[] = {{"position", 2, "m"}, {"velocity", 2, "m s-1"}, {"omega", 3, "rad s-1"},
                             {"tilt", 2, "rad"},   {"angle", 1, "rad"},      {"force", 2, "N"},
                             {"moment", 3, "N m"}};

const FieldSpec& field_spec(const std::string& name) {
  for (const auto& f : kFields)
    if (name == f.name) return f;
  throw ParameterError("unknown output field '" + name + "'");
}

std::vector<double> field_by_id(const Grains& g, const std::string& name) {
  const size_t n = g.size();
  const FieldSpec& spec = field_spec(name);
  std::vector<const std::vector<double>*> cols;
  if (name == "position") cols = {&g.x, &g.y};
  else if (name == "velocity") cols = {&g.vx, &g.vy};
  else if (name == "omega") cols = {&g.wx, &g.wy, &g.wz};
  else if (name == "tilt") cols = {&g.tx, &g.ty};
  else if (name == "angle") cols = {&g.phi};
  else if (name == "force") cols = {&g.fx, &g.fy};
  else cols = {&g.mx, &g.my, &g.mz};
  std::vector<double> out(n * spec.comps);
  for (size_t k = 0; k < n; ++k)
    for (int c = 0; c < spec.comps; ++c) out[k * spec.comps + c] = (*cols[c])[g.index_of[k]];
  return out;
}

/// Per-grain stress (sxx, sxy, syx, syy) by id, from the storage-ordered result.
std::vector<double> stress_by_id(const Grains& g, const std::vector<double>& s) {
  std::vector<double> out(4 * g.size());
  for (size_t k = 0; k < g.size(); ++k)
    for (int c = 0; c < 4; ++c) out[4 * k + c] = s[4 * g.index_of[k] + c];
  return out;
}

/// Volume-weighted mean of per-grain tensors (by id), V_i = pi r_i^2 h_i.
std::vector<double> volume_average(const Grains& g, const std::vector<double>& s_by_id) {
  double w = 0, a[4] = {0, 0, 0, 0};
  for (size_t k = 0; k < g.size(); ++k) {
    const Index i = g.index_of[k];
    const double v = kPi * g.r[i] * g.r[i] * g.h[i];
    w += v;
    for (int c = 0; c < 4; ++c) a[c] += v * s_by_id[4 * k + c];
  }
  return {a[0] / w, a[1] / w, a[2] / w, a[3] / w};
}

std::string sanitize(const std::string& label) {
  std::string out;
  for (char c : label) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  return out.empty() ? "group" : out;
}

}  // namespace

H5mdWriter::H5mdWriter(const std::string& path, const std::string& case_path, Simulation& sim,
                       const RunSettings& run)
    : run_(run), dt_(sim.dt()) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), "file access list");
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110);
  file_ = Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), "output file " + path);
  write_attr_string(file_, "floes_kind", "output");
  write_attr<std::int64_t>(file_, "floes_format", 1);
  {
    Handle h5md = create_group(file_, "h5md");
    write_attr<std::int32_t>(h5md, "version", std::vector<std::int32_t>{1, 1});
    Handle author = create_group(h5md, "author");
    const char* user = std::getenv("USER");
    write_attr_string(author, "name", user ? user : "unknown");
    Handle creator = create_group(h5md, "creator");
    write_attr_string(creator, "name", "floes-sim");
    write_attr_string(creator, "version", FLOES_VERSION);
    write_attr_string(creator, "git_revision", run.creator_git.empty() ? "unknown" : run.creator_git);
    write_attr_string(creator, "build_info", build_info());
  }
  {
    // the parameters exactly as the prepared case holds them
    Handle src(H5Fopen(case_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "prepared case " + case_path);
    if (H5Ocopy(src, "parameters", file_, "parameters", H5P_DEFAULT, H5P_DEFAULT) < 0)
      throw H5Error("HDF5: cannot copy parameters/ from " + case_path);
  }
  sim.ensure_forces();
  const Grains& g = sim.grains();
  const size_t n = g.size();
  Handle ice = create_group(file_, "particles");
  ice = create_group(ice, "ice");
  {
    std::vector<std::int64_t> id(n);
    std::vector<std::int32_t> mat(n);
    std::vector<double> r(n), h(n), m(n);
    for (size_t k = 0; k < n; ++k) {
      const Index i = g.index_of[k];
      id[k] = static_cast<std::int64_t>(k);
      mat[k] = g.material[i];
      r[k] = g.r[i];
      h[k] = g.h[i];
      m[k] = g.m[i];
    }
    write_dataset(ice, "id", id);
    write_dataset(ice, "radius", r, 0, "m");
    write_dataset(ice, "thickness", h, 0, "m");
    write_dataset(ice, "material", mat);
    write_dataset(ice, "mass", m, 0, "kg");
  }
  {
    Handle box = create_group(ice, "box");
    write_attr<std::int32_t>(box, "dimension", 2);
    const Box& b = sim.box();
    if (!b.bounded) {
      write_attr_strings(box, "boundary", {"none", "none"});
    } else {
      write_attr_strings(box, "boundary", {b.periodic[0] ? "periodic" : "none", b.periodic[1] ? "periodic" : "none"});
      write_dataset(box, "edges", std::vector<double>{b.length(0), b.length(1)}, 0, "m");
      write_attr(box, "lower", std::vector<double>{b.lo[0], b.lo[1]});
    }
  }
  Handle pos = create_group(ice, "position");
  step_ = create_extendible(pos, "step", H5T_STD_I64LE, {}, 1024, false);
  time_ = create_extendible(pos, "time", H5T_IEEE_F64LE, {}, 1024, false, "s");
  auto link_step_time = [&](hid_t grp) {
    H5Lcreate_hard(pos, "step", grp, "step", H5P_DEFAULT, H5P_DEFAULT);
    H5Lcreate_hard(pos, "time", grp, "time", H5P_DEFAULT, H5P_DEFAULT);
  };
  for (const auto& name : run.fields) {
    const FieldSpec& spec = field_spec(name);
    std::vector<hsize_t> inner{n};
    if (spec.comps > 1) inner.push_back(spec.comps);
    // chunks of one frame, split along the grains when large, as the Python writer does
    const hsize_t rows = rows_per_chunk(n, spec.comps);
    if (name == "position") {
      series_.emplace_back(name, create_extendible(pos, "value", H5T_IEEE_F64LE, inner, 1, true, spec.unit, rows));
    } else {
      Handle grp = create_group(ice, name);
      series_.emplace_back(name, create_extendible(grp, "value", H5T_IEEE_F64LE, inner, 1, true, spec.unit, rows));
      link_step_time(grp);
    }
  }
  if (!run.stress.empty()) {
    Handle grp = create_group(ice, "stress");
    stress_ = create_extendible(grp, "value", H5T_IEEE_F64LE, {n, 2, 2}, 1, true, "Pa", rows_per_chunk(n, 4));
    write_attr_string(grp, "source", run.stress);
    link_step_time(grp);
  }
  Handle con = create_group(file_, "connectivity");
  bonds_ = create_extendible(con, "bonds", H5T_STD_I64LE, {2}, 4096, false);
  {
    hobj_ref_t ref;
    H5Rcreate(&ref, file_, "/particles/ice", H5R_OBJECT, -1);
    Handle s(H5Screate(H5S_SCALAR), "dataspace");
    Handle a(H5Acreate2(bonds_, "particles_group", H5T_STD_REF_OBJ, s, H5P_DEFAULT, H5P_DEFAULT), "attribute");
    H5Awrite(a, H5T_STD_REF_OBJ, &ref);
  }
  bond_type_ = create_extendible(con, "bond_type", H5T_STD_I32LE, {}, 4096, false);
  bond_h_ = create_extendible(con, "bond_thickness", H5T_IEEE_F64LE, {}, 4096, false, "m");
  bond_created_ = create_extendible(con, "bond_created", H5T_IEEE_F64LE, {}, 4096, false, "s");
  bond_failed_ = create_extendible(con, "bond_failure_time", H5T_IEEE_F64LE, {}, 4096, false, "s");
  bond_mode_ = create_extendible(con, "bond_failure_mode", H5T_STD_I8LE, {}, 4096, false);
  {
    Handle fl = create_group(con, "failures");
    const std::pair<const char*, hid_t> cols[] = {{"time", H5T_IEEE_F64LE}, {"i", H5T_STD_I64LE},
                                                  {"j", H5T_STD_I64LE},     {"x", H5T_IEEE_F64LE},
                                                  {"y", H5T_IEEE_F64LE},    {"mode", H5T_STD_I8LE},
                                                  {"bond", H5T_STD_I64LE}};
    for (const auto& c : cols) {
      const std::string name = c.first;
      const std::string unit = name == "time" ? "s" : (name == "x" || name == "y") ? "m" : "";
      failures_.emplace_back(name, create_extendible(fl, name, c.second, {}, 4096, false, unit));
    }
  }
  {
    Handle obs = create_group(file_, "observables");
    const std::pair<const char*, const char*> scalars[] = {
        {"kinetic_energy_translational", "J"}, {"kinetic_energy_rotational", "J"},
        {"contact_count", "1"}, {"bond_count", "1"}, {"failure_count", "1"},
        {"broken_fraction", "1"}, {"breaking_rate", "s-1"}};
    for (const auto& sc : scalars) {
      const std::string name = sc.first;
      const bool count = name == "contact_count" || name == "bond_count" || name == "failure_count";
      Handle grp = create_group(obs, name);
      obs_.emplace_back(name, create_extendible(grp, "value", count ? H5T_STD_I64LE : H5T_IEEE_F64LE, {}, 64,
                                                true, sc.second));
      link_step_time(grp);
    }
    for (const char* name : {"stress", "stress_bonds", "stress_contacts"}) {
      Handle grp = create_group(obs, name);
      obs_.emplace_back(name, create_extendible(grp, "value", H5T_IEEE_F64LE, {2, 2}, 1, true, "Pa"));
      link_step_time(grp);
    }
    if (!run.group_labels.empty()) {
      Handle rf = create_group(obs, "reaction_force");
      for (size_t q = 0; q < run.group_labels.size(); ++q) {
        Handle grp = create_group(rf, sanitize(run.group_labels[q]));
        reaction_.push_back(create_extendible(grp, "value", H5T_IEEE_F64LE, {2}, 1, true, "N"));
        link_step_time(grp);
        write_attr(grp, "ids", std::vector<std::int64_t>(run.group_ids[q].begin(), run.group_ids[q].end()));
      }
    }
  }
  sync_bonds(sim);
  if (H5Fstart_swmr_write(file_) < 0) throw H5Error("HDF5: cannot start SWMR writing on " + path);
  H5Fflush(file_, H5F_SCOPE_GLOBAL);
}

H5mdWriter::~H5mdWriter() {
  try {
    close();
  } catch (...) {
  }
}

bool H5mdWriter::due(std::int64_t step) const {
  if (run_.every > 0) return step % run_.every == 0;
  const auto at = [&](std::int64_t k) { return static_cast<std::int64_t>(std::llround(k * run_.interval / dt_)); };
  const std::int64_t k = std::llround(step * dt_ / run_.interval);
  for (std::int64_t q = k - 1; q <= k + 1; ++q)
    if (q >= 0 && at(q) == step) return true;
  return false;
}

std::int64_t H5mdWriter::next_after(std::int64_t step) const {
  if (run_.every > 0) return (step / run_.every + 1) * run_.every;
  const auto at = [&](std::int64_t k) { return static_cast<std::int64_t>(std::llround(k * run_.interval / dt_)); };
  std::int64_t k = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor(step * dt_ / run_.interval)) - 1);
  while (at(k) <= step) ++k;
  return at(k);
}

void H5mdWriter::sync_bonds(Simulation& sim) {
  const Bonds& B = sim.bonds();
  const size_t nb = B.size();
  if (nb > n_bonds_) {
    const hsize_t row = n_bonds_, rows = nb - n_bonds_;
    std::vector<std::int64_t> ij;
    std::vector<std::int32_t> type;
    std::vector<std::int8_t> mode;
    for (size_t p = n_bonds_; p < nb; ++p) {
      ij.push_back(B.i[p]);
      ij.push_back(B.j[p]);
      type.push_back(B.type[p]);
      mode.push_back(B.mode[p]);
    }
    write_rows(bonds_, row, rows, ij.data());
    write_rows(bond_type_, row, rows, type.data());
    write_rows(bond_h_, row, rows, B.h.data() + n_bonds_);
    write_rows(bond_created_, row, rows, B.created.data() + n_bonds_);
    write_rows(bond_failed_, row, rows, B.failed.data() + n_bonds_);
    write_rows(bond_mode_, row, rows, mode.data());
    n_bonds_ = nb;
  }
  const auto& F = sim.failures();
  if (F.size() > n_failures_) {
    const hsize_t row = n_failures_, rows = F.size() - n_failures_;
    std::vector<double> t, x, y;
    std::vector<std::int64_t> i, j, b;
    std::vector<std::int8_t> m;
    std::map<hsize_t, std::pair<double, std::int8_t>> fixes;  // bond row -> failure record
    for (size_t k = n_failures_; k < F.size(); ++k) {
      t.push_back(F[k].time);
      i.push_back(F[k].i);
      j.push_back(F[k].j);
      x.push_back(F[k].x);
      y.push_back(F[k].y);
      m.push_back(static_cast<std::int8_t>(F[k].mode));
      b.push_back(F[k].bond);
      if (F[k].bond >= 0 && static_cast<size_t>(F[k].bond) < n_bonds_ && !fixes.count(F[k].bond))
        fixes[F[k].bond] = {F[k].time, static_cast<std::int8_t>(F[k].mode)};
    }
    for (auto& [name, d] : failures_) {
      if (name == "time") write_rows(d, row, rows, t.data());
      else if (name == "i") write_rows(d, row, rows, i.data());
      else if (name == "j") write_rows(d, row, rows, j.data());
      else if (name == "x") write_rows(d, row, rows, x.data());
      else if (name == "y") write_rows(d, row, rows, y.data());
      else if (name == "mode") write_rows(d, row, rows, m.data());
      else write_rows(d, row, rows, b.data());
    }
    std::vector<hsize_t> at;
    std::vector<double> ft;
    std::vector<std::int8_t> fm;
    for (const auto& [k, v] : fixes) {
      at.push_back(k);
      ft.push_back(v.first);
      fm.push_back(v.second);
    }
    write_points(bond_failed_, at, ft);
    write_points(bond_mode_, at, fm);
    n_failures_ = F.size();
  }
}

void H5mdWriter::write(Simulation& sim) {
  sim.ensure_forces();
  const hsize_t k = static_cast<hsize_t>(frames_);
  const Grains& g = sim.grains();
  for (auto& [name, d] : series_) {
    const auto v = field_by_id(g, name);
    write_rows(d, k, 1, v.data());
  }
  const auto sb = stress_by_id(g, sim.grain_stress(StressSource::Bonds));
  const auto sc = stress_by_id(g, sim.grain_stress(StressSource::Contacts));
  if (!run_.stress.empty()) {
    std::vector<double> s;
    if (run_.stress == "bonds") s = sb;
    else if (run_.stress == "contacts") s = sc;
    else s = stress_by_id(g, sim.grain_stress(StressSource::All));
    write_rows(stress_, k, 1, s.data());
  }
  sync_bonds(sim);
  const double t = sim.time();
  const auto ke = sim.kinetic_energy();
  const std::int64_t nf = static_cast<std::int64_t>(n_failures_);
  const std::int64_t intact = sim.bond_count();
  const double rate = (!have_prev_ || t <= prev_time_) ? 0.0 : (nf - prev_failures_) / (t - prev_time_);
  const auto avg_b = volume_average(g, sb), avg_c = volume_average(g, sc);
  std::vector<double> avg(4);
  for (int c = 0; c < 4; ++c) avg[c] = avg_b[c] + avg_c[c];
  for (auto& [name, d] : obs_) {
    if (name == "kinetic_energy_translational") write_rows(d, k, 1, &ke.translational);
    else if (name == "kinetic_energy_rotational") write_rows(d, k, 1, &ke.rotational);
    else if (name == "contact_count") {
      const std::int64_t v = sim.contact_count();
      write_rows(d, k, 1, &v);
    } else if (name == "bond_count") write_rows(d, k, 1, &intact);
    else if (name == "failure_count") write_rows(d, k, 1, &nf);
    else if (name == "broken_fraction") {
      const double v = n_bonds_ ? static_cast<double>(n_bonds_ - intact) / n_bonds_ : 0.0;
      write_rows(d, k, 1, &v);
    } else if (name == "breaking_rate") write_rows(d, k, 1, &rate);
    else if (name == "stress") write_rows(d, k, 1, avg.data());
    else if (name == "stress_bonds") write_rows(d, k, 1, avg_b.data());
    else if (name == "stress_contacts") write_rows(d, k, 1, avg_c.data());
  }
  for (size_t q = 0; q < reaction_.size(); ++q) {
    const Vec2 f = sim.group_force(run_.group_ids[q]);
    const double v[2] = {f.x(), f.y()};
    write_rows(reaction_[q], k, 1, v);
  }
  prev_time_ = t;
  prev_failures_ = nf;
  have_prev_ = true;
  const std::int64_t step = sim.step();
  write_rows(step_, k, 1, &step);
  write_rows(time_, k, 1, &t);
  H5Fflush(file_, H5F_SCOPE_GLOBAL);
  ++frames_;
  last_step_ = step;
}

void H5mdWriter::close() {
  if (file_.get() < 0) return;
  H5Fflush(file_, H5F_SCOPE_GLOBAL);
  series_.clear();
  obs_.clear();
  reaction_.clear();
  failures_.clear();
  for (Handle* h : {&stress_, &bonds_, &bond_type_, &bond_h_, &bond_created_, &bond_failed_, &bond_mode_,
                    &step_, &time_})
    h->reset();
  file_.reset();
}

}  // namespace floes::app
