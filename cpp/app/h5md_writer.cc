// floes-sim's H5MD writer: the layout and the kill safety of python/floes/io/h5md.py
// (docs/output.md), written with the HDF5 C library. The parameters/ group is copied from the
// prepared case.
#include "h5md_writer.h"

#include "build_info.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>


namespace floes::app {

namespace {

constexpr hsize_t kChunkBytes = 1 << 20;

hsize_t rows_per_chunk(size_t n, size_t per) {
  return std::max<hsize_t>(1, std::min<hsize_t>(n, kChunkBytes / (8 * std::max<size_t>(1, per))));
}

std::string build_info() { return build_info_json(); }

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

const std::pair<const char*, const char*> kScalars[] = {
    {"kinetic_energy_translational", "J"}, {"kinetic_energy_rotational", "J"},
    {"contact_count", "1"}, {"bond_count", "1"}, {"failure_count", "1"},
    {"broken_fraction", "1"}, {"breaking_rate", "s-1"}};
const char* const kTensors[] = {"stress", "stress_bonds", "stress_contacts"};
const std::pair<const char*, hid_t> kFailureColumns[] = {
    {"time", H5T_IEEE_F64LE}, {"i", H5T_STD_I64LE}, {"j", H5T_STD_I64LE}, {"x", H5T_IEEE_F64LE},
    {"y", H5T_IEEE_F64LE},    {"mode", H5T_STD_I8LE}, {"bond", H5T_STD_I64LE}};
const char* const kBondTables[] = {"bonds", "bond_type", "bond_thickness", "bond_created",
                                   "bond_failure_time", "bond_failure_mode"};

/// The paths (from `loc`) of every dataset below it whose name is `leaf` or in `leaves`.
std::vector<std::string> datasets_named(hid_t loc, const std::set<std::string>& leaves) {
  struct Data {
    const std::set<std::string>* leaves;
    std::vector<std::string> out;
  } data{&leaves, {}};
  H5Lvisit(
      loc, H5_INDEX_NAME, H5_ITER_INC,
      [](hid_t, const char* name, const H5L_info_t*, void* op) -> herr_t {
        auto* d = static_cast<Data*>(op);
        std::string n = name;
        const auto slash = n.rfind('/');
        if (d->leaves->count(slash == std::string::npos ? n : n.substr(slash + 1))) d->out.push_back(n);
        return 0;
      },
      &data);
  return data.out;
}

/// All error descriptions of the HDF5 error stack, joined (to tell why an open failed).
std::string stack_text() {
  std::string out;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        if (e->desc) *static_cast<std::string*>(data) += std::string(e->desc) + "\n";
        return 0;
      },
      &out);
  return out;
}

std::string sanitize(const std::string& label) {
  std::string out;
  for (char c : label) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  return out.empty() ? "group" : out;
}

}  // namespace

hid_t open_for_append(const std::string& path) {
  for (int attempt = 0; attempt < 4; ++attempt) {
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), "file access list");
    check(H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110), "setting the file format");
    hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl);
    if (id >= 0) return id;
    const std::string why = stack_text();
    if (why.find("consistency flags") != std::string::npos || why.find("already open") != std::string::npos) {
      // a writer killed before closing left its flags: clear them as h5clear -s does (HDF5's
      // file-access property "clear_status_flags", the one h5clear sets)
      hbool_t clear = true;
      if (H5Pset(fapl, "clear_status_flags", &clear) >= 0) {
        id = H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl);
        if (id >= 0) return id;
        const std::string again = stack_text();
        if (again.find("truncated file") == std::string::npos) throw H5Error(path + ": cannot clear the open-for-write flags: " + again);
      } else {
        throw H5Error(path + ": the file is flagged open for writing and this HDF5 cannot clear the flags (run h5clear -s " + path + ")");
      }
      continue;
    }
    const auto at = why.find("stored_eof = ");
    if (why.find("truncated file") != std::string::npos && at != std::string::npos) {
      // a full disk stopped the writer before the file reached the length its metadata records
      const long long eof = std::atoll(why.c_str() + at + 13);
      if (eof <= 0 || ::truncate(path.c_str(), eof) != 0)
        throw H5Error(path + ": cannot restore the length of a truncated file: " + std::strerror(errno));
      continue;
    }
    throw H5Error(path + ": cannot open the output to append to it: " + h5_reason());
  }
  throw H5Error(path + ": cannot open the output to append to it");
}

H5mdWriter::H5mdWriter(const std::string& path, const std::string& case_path, Simulation& sim,
                       const RunSettings& run, bool append)
    : path_(path), run_(run), period_(std::max<std::int64_t>(1, run.period)) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are reported once, by floes-sim
  sim.ensure_forces();
  FILE* probe = append ? std::fopen(path.c_str(), "rb") : nullptr;
  const bool created = probe == nullptr;
  if (probe) std::fclose(probe);
  // A new output is made under a temporary name in the same folder and renamed once its header,
  // fixed properties, tables and commit record are on disk: a kill at any instant leaves either
  // no output or one that floes.load reads.
  std::string tmp;
  if (created) {
    const auto slash = path.rfind('/');
    const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
    const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
    tmp = cat(dir, ".", name, ".", static_cast<long long>(getpid()), ".tmp");
  }
  try {
    if (created) create(tmp, case_path, sim);
    else open_append(sim);
    flush_file(file_);  // the header and tables on disk before SWMR starts
    check(H5Fstart_swmr_write(file_), "starting SWMR writing");
    flush_file(file_);
    if (created && std::rename(tmp.c_str(), path.c_str()) != 0) {
      const int code = errno;
      throw H5Error("rename", cat(std::strerror(code), " [Errno ", code, "]"));
    }
  } catch (const H5Error& e) {
    try {
      fail(e.reason().empty() ? e.what() : e.reason(), "the file");
    } catch (...) {
      if (created) std::remove(tmp.c_str());  // it held nothing yet: leave no half-made file
      throw;
    }
  } catch (...) {
    release();
    if (created) std::remove(tmp.c_str());
    throw;
  }
}

void H5mdWriter::create(const std::string& file, const std::string& case_path, Simulation& sim) {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), "file access list");
  check(H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110), "setting the file format");
  file_ = Handle(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), "output file " + file);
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
    write_attr_string(creator, "git_revision", run_.creator_git.empty() ? "unknown" : run_.creator_git);
    write_attr_string(creator, "build_info", build_info());
  }
  {
    // the parameters exactly as the prepared case holds them
    Handle src(H5Fopen(case_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "prepared case " + case_path);
    check(H5Ocopy(src, "parameters", file_, "parameters", H5P_DEFAULT, H5P_DEFAULT),
          "copying parameters/ from " + case_path);
  }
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
    check(H5Lcreate_hard(pos, "step", grp, "step", H5P_DEFAULT, H5P_DEFAULT), "linking step");
    check(H5Lcreate_hard(pos, "time", grp, "time", H5P_DEFAULT, H5P_DEFAULT), "linking time");
  };
  for (const auto& name : run_.fields) {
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
  if (!run_.stress.empty()) {
    Handle grp = create_group(ice, "stress");
    stress_ = create_extendible(grp, "value", H5T_IEEE_F64LE, {n, 2, 2}, 1, true, "Pa", rows_per_chunk(n, 4));
    write_attr_string(grp, "source", run_.stress);
    link_step_time(grp);
  }
  Handle con = create_group(file_, "connectivity");
  bonds_ = create_extendible(con, "bonds", H5T_STD_I64LE, {2}, 4096, false);
  {
    hobj_ref_t ref;
    check(H5Rcreate(&ref, file_, "/particles/ice", H5R_OBJECT, -1), "referencing /particles/ice");
    Handle s(H5Screate(H5S_SCALAR), "dataspace");
    Handle a(H5Acreate2(bonds_, "particles_group", H5T_STD_REF_OBJ, s, H5P_DEFAULT, H5P_DEFAULT), "attribute");
    check(H5Awrite(a, H5T_STD_REF_OBJ, &ref), "writing attribute particles_group");
  }
  bond_type_ = create_extendible(con, "bond_type", H5T_STD_I32LE, {}, 4096, false);
  bond_h_ = create_extendible(con, "bond_thickness", H5T_IEEE_F64LE, {}, 4096, false, "m");
  bond_created_ = create_extendible(con, "bond_created", H5T_IEEE_F64LE, {}, 4096, false, "s");
  bond_failed_ = create_extendible(con, "bond_failure_time", H5T_IEEE_F64LE, {}, 4096, false, "s");
  bond_mode_ = create_extendible(con, "bond_failure_mode", H5T_STD_I8LE, {}, 4096, false);
  {
    Handle fl = create_group(con, "failures");
    for (const auto& c : kFailureColumns) {
      const std::string name = c.first;
      const std::string unit = name == "time" ? "s" : (name == "x" || name == "y") ? "m" : "";
      failures_.emplace_back(name, create_extendible(fl, name, c.second, {}, 4096, false, unit));
    }
  }
  {
    Handle obs = create_group(file_, "observables");
    for (const auto& sc : kScalars) {
      const std::string name = sc.first;
      const bool count = name == "contact_count" || name == "bond_count" || name == "failure_count";
      Handle grp = create_group(obs, name);
      obs_.emplace_back(name, create_extendible(grp, "value", count ? H5T_STD_I64LE : H5T_IEEE_F64LE, {}, 64,
                                                true, sc.second));
      link_step_time(grp);
    }
    for (const char* name : kTensors) {
      Handle grp = create_group(obs, name);
      obs_.emplace_back(name, create_extendible(grp, "value", H5T_IEEE_F64LE, {2, 2}, 1, true, "Pa"));
      link_step_time(grp);
    }
    if (!run_.group_labels.empty()) {
      Handle rf = create_group(obs, "reaction_force");
      for (size_t q = 0; q < run_.group_labels.size(); ++q) {
        Handle grp = create_group(rf, sanitize(run_.group_labels[q]));
        reaction_.push_back(create_extendible(grp, "value", H5T_IEEE_F64LE, {2}, 1, true, "N"));
        link_step_time(grp);
        write_attr(grp, "ids", std::vector<std::int64_t>(run_.group_ids[q].begin(), run_.group_ids[q].end()));
      }
    }
  }
  sync_bonds(sim);
  make_commit_record();
  commit(0);
}

void H5mdWriter::open_append(Simulation& sim) {
  file_ = Handle(open_for_append(path_), "output " + path_);
  auto refuse = [&](const std::string& why) {
    release();
    throw ParameterError(path_ + ": " + why);
  };
  if (!has_attr(file_, "floes_kind") || read_attr_string(file_, "floes_kind") != "output")
    refuse("not a floes output; cannot append to it");
  const auto ids = read_vector<std::int64_t>(file_, "particles/ice/id");
  if (ids.size() != sim.grains().size())
    refuse(cat("the file holds ", ids.size(), " grains, the simulation ", sim.grains().size(), "; cannot append"));
  std::set<std::string> have, want(run_.fields.begin(), run_.fields.end());
  for (const auto& f : kFields)
    if (exists(file_, std::string("particles/ice/") + f.name + "/value")) have.insert(f.name);
  if (have != want || exists(file_, "particles/ice/stress") != !run_.stress.empty() || !exists(file_, "observables")) {
    std::string list;
    for (const auto& h : have) list += (list.empty() ? "" : ", ") + h;
    refuse("the file holds the series " + list + (exists(file_, "particles/ice/stress") ? " and stress" : "") +
           "; append with the same fields, stress and observables settings it was written with");
  }
  {
    std::set<std::string> groups, labels;
    if (exists(file_, "observables/reaction_force")) {
      Handle rf = open_group(file_, "observables/reaction_force");
      hsize_t count = 0;
      H5Gget_num_objs(rf, &count);
      for (hsize_t k = 0; k < count; ++k) {
        char name[256];
        H5Gget_objname_by_idx(rf, k, name, sizeof(name));
        groups.insert(name);
      }
    }
    for (const auto& l : run_.group_labels) labels.insert(sanitize(l));
    if (groups != labels) refuse("the file's prescribed groups differ from the simulation's; cannot append");
  }
  step_ = open_dataset(file_, "particles/ice/position/step");
  time_ = open_dataset(file_, "particles/ice/position/time");
  for (const auto& name : run_.fields) series_.emplace_back(name, open_dataset(file_, "particles/ice/" + name + "/value"));
  if (!run_.stress.empty()) stress_ = open_dataset(file_, "particles/ice/stress/value");
  for (const auto& sc : kScalars) obs_.emplace_back(sc.first, open_dataset(file_, std::string("observables/") + sc.first + "/value"));
  for (const char* name : kTensors) obs_.emplace_back(name, open_dataset(file_, std::string("observables/") + name + "/value"));
  for (const auto& l : run_.group_labels)
    reaction_.push_back(open_dataset(file_, "observables/reaction_force/" + sanitize(l) + "/value"));
  bonds_ = open_dataset(file_, "connectivity/bonds");
  bond_type_ = open_dataset(file_, "connectivity/bond_type");
  bond_h_ = open_dataset(file_, "connectivity/bond_thickness");
  bond_created_ = open_dataset(file_, "connectivity/bond_created");
  bond_failed_ = open_dataset(file_, "connectivity/bond_failure_time");
  bond_mode_ = open_dataset(file_, "connectivity/bond_failure_mode");
  for (const auto& c : kFailureColumns)
    failures_.emplace_back(c.first, open_dataset(file_, std::string("connectivity/failures/") + c.first));
  // the complete frames: the commit record (capped by the shortest series), or for files without
  // one (older floes) the shortest series; a frame a kill cut short goes with the later ones
  std::vector<std::string> values, series;
  for (const char* top : {"particles", "observables"}) {
    Handle g = open_group(file_, top);
    for (const auto& p : datasets_named(g, {"value"})) values.push_back(std::string(top) + "/" + p);
    for (const auto& p : datasets_named(g, {"value", "step", "time"})) series.push_back(std::string(top) + "/" + p);
  }
  hsize_t complete = rows_of(step_);
  for (const auto& p : series) complete = std::min(complete, rows_of(open_dataset(file_, p)));
  if (exists(file_, "floes/committed")) {
    const auto c = read_vector<std::int64_t>(file_, "floes/committed");
    if (!c.empty()) complete = std::min<hsize_t>(complete, static_cast<hsize_t>(std::max<std::int64_t>(0, c[0])));
  }
  auto steps = read_vector<std::int64_t>(file_, "particles/ice/position/step");
  auto times = read_vector<double>(file_, "particles/ice/position/time");
  steps.resize(complete);
  const hsize_t keep = static_cast<hsize_t>(std::upper_bound(steps.begin(), steps.end(), sim.step()) - steps.begin());
  for (const auto& p : values) set_rows(open_dataset(file_, p), keep);
  set_rows(step_, keep);
  set_rows(time_, keep);
  frames_ = static_cast<std::int64_t>(keep);
  if (keep) {
    last_step_ = steps[keep - 1];
    last_time_ = times[keep - 1];
    prev_time_ = last_time_;
    prev_failures_ = read_vector<std::int64_t>(file_, "observables/failure_count/value").at(keep - 1);
    have_prev_ = true;
  }
  // the bond and failure tables as the simulation has them now
  for (Handle* d : {&bonds_, &bond_type_, &bond_h_, &bond_created_, &bond_failed_, &bond_mode_}) set_rows(*d, 0);
  for (auto& [name, d] : failures_) set_rows(d, 0);
  n_bonds_ = n_failures_ = 0;
  sync_bonds(sim);
  make_commit_record();
  commit(frames_);
}

void H5mdWriter::make_commit_record() {
  if (exists(file_, "floes/committed")) {
    commit_ = open_dataset(file_, "floes/committed");
    return;
  }
  Handle g = exists(file_, "floes") ? open_group(file_, "floes") : create_group(file_, "floes");
  const hsize_t n = 3;
  Handle s(H5Screate_simple(1, &n, nullptr), "dataspace");
  commit_ = Handle(H5Dcreate2(g, "committed", H5T_STD_I64LE, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   "dataset floes/committed");
  write_attr_strings(commit_, "columns", {"frames", "bond_rows", "failure_rows"});
}

void H5mdWriter::commit(std::int64_t frames) {
  overwrite<std::int64_t>(commit_, {frames, static_cast<std::int64_t>(n_bonds_), static_cast<std::int64_t>(n_failures_)});
}

H5mdWriter::~H5mdWriter() {
  try {
    close();
  } catch (...) {
  }
}

std::string H5mdWriter::holds() const {
  if (frames_ == 0) return path_ + " holds no complete frame";
  char t[64];
  std::snprintf(t, sizeof(t), "%g", last_time_);
  return cat(path_, " holds frames 0..", frames_ - 1, " (the last at step ", last_step_, ", t = ", t,
             " s), readable with floes.load");
}

void H5mdWriter::fail(const std::string& reason, const std::string& what) {
  abandon();
  throw OutputFailed(path_ + ": writing " + what + " failed: " + reason + ". The output stopped there: " + holds());
}

void H5mdWriter::abandon() {
  // HDF5 cannot close a file whose writes fail: it would retry them at every later call and at
  // exit. Its descriptor is pointed at /dev/null first: what HDF5 still writes goes nowhere, the
  // close succeeds, and the file keeps what was on disk, whose commit record names only complete
  // frames.
  point_at_dev_null(file_);
  release();
}

void H5mdWriter::close_datasets() {
  series_.clear();
  obs_.clear();
  reaction_.clear();
  failures_.clear();
  for (Handle* h : {&stress_, &bonds_, &bond_type_, &bond_h_, &bond_created_, &bond_failed_, &bond_mode_,
                    &step_, &time_, &commit_})
    h->reset();
}

void H5mdWriter::release() {
  close_datasets();
  if (file_.get() >= 0) {
    const hid_t id = file_.detach();
    H5Fclose(id);  // may fail for a file abandoned after a failed write (see main.cc)
  }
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
  if (file_.get() < 0) throw OutputFailed(path_ + ": the output is closed");
  sim.ensure_forces();
  const hsize_t k = static_cast<hsize_t>(frames_);
  const std::int64_t step = sim.step();
  const double t = sim.time();
  try {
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
    write_rows(step_, k, 1, &step);
    write_rows(time_, k, 1, &t);
    // The frame is complete only once all of it is on disk: flush, then count it, flush again.
    // HDF5 may write any dirty metadata at any moment, so no order of the writes above would do;
    // the commit record changes only after the flush.
    flush_file(file_);
    commit(static_cast<std::int64_t>(k) + 1);
    flush_file(file_);
  } catch (const H5Error& e) {
    char tt[64];
    std::snprintf(tt, sizeof(tt), "%g", t);
    fail(e.reason().empty() ? e.what() : e.reason(), cat("frame ", k, " (step ", step, ", t = ", tt, " s)"));
  }
  ++frames_;
  last_step_ = step;
  last_time_ = t;
}

void H5mdWriter::close() {
  if (file_.get() < 0) return;
  try {
    flush_file(file_);
    close_datasets();
    const hid_t id = file_.detach();
    write_op("flush", -1);
    if (H5Fclose(id) < 0) {
      const std::string reason = h5_reason();
      if (H5Iis_valid(id) > 0) file_ = Handle(id);  // still open: let go of it without writing more
      fail(reason, "the file");
    }
  } catch (const H5Error& e) {
    fail(e.reason().empty() ? e.what() : e.reason(), "the file");
  }
}

}  // namespace floes::app
