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

#include <pwd.h>


namespace floes::app {

namespace {

std::string build_info() { return build_info_json(); }

/// The file type of a layout dtype.
hid_t file_type_of(const std::string& dtype) {
  if (dtype == "f8") return H5T_IEEE_F64LE;
  if (dtype == "i8") return H5T_STD_I64LE;
  if (dtype == "i4") return H5T_STD_I32LE;
  if (dtype == "i1") return H5T_STD_I8LE;
  throw H5Error("H5MD layout: no file type for dtype " + dtype);
}

std::vector<hsize_t> dims_of(const std::vector<std::int64_t>& v) { return {v.begin(), v.end()}; }

/// A link creation list that makes the missing groups of a path (as h5py does).
Handle intermediate_groups() {
  Handle l(H5Pcreate(H5P_LINK_CREATE), "link creation list");
  check(H5Pset_create_intermediate_group(l, 1), "setting a link creation list");
  return l;
}

/// Creates the layout's dataset `d` at `path` with n grains (k of its group): its dtype, shape,
/// chunks, compression (gzip with shuffle for series) and unit. A fixed dataset is written from
/// `data` (memory type `mem`, as many values as its shape holds).
Handle create_from_layout(hid_t file, const std::string& path, const h5md::Dataset& d, hsize_t n,
                          hsize_t k = 0, const void* data = nullptr, hid_t mem = -1, size_t count = 0) {
  auto dims = dims_of(h5md::initial_shape(d, static_cast<std::int64_t>(n), static_cast<std::int64_t>(k)));
  auto maxdims = dims;
  if (h5md::extendible(d)) maxdims[0] = H5S_UNLIMITED;
  Handle s(dims.empty() ? H5Screate(H5S_SCALAR)
                        : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()),
           "dataspace of " + path);
  Handle p(H5Pcreate(H5P_DATASET_CREATE), "property list");
  const auto chunk = dims_of(h5md::chunks(d, static_cast<std::int64_t>(n), static_cast<std::int64_t>(k)));
  if (!chunk.empty()) check(H5Pset_chunk(p, static_cast<int>(chunk.size()), chunk.data()), "setting chunks of " + path);
  if (h5md::compressed(d)) {
    check(H5Pset_shuffle(p), "setting the shuffle filter of " + path);
    check(H5Pset_deflate(p, h5md::kGzipLevel), "setting the gzip filter of " + path);
  }
  Handle lcpl = intermediate_groups();
  Handle out(H5Dcreate2(file, path.c_str(), file_type_of(d.dtype), s, lcpl, p, H5P_DEFAULT), "dataset " + path);
  if (data) {
    hsize_t want = 1;
    for (hsize_t x : dims) want *= x;
    if (count != want) throw H5Error(cat("H5MD layout: ", path, " holds ", want, " values, not ", count));
    if (count) check(H5Dwrite(out, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "writing " + path);
  }
  if (*d.unit) write_attr_string(out, "unit", d.unit);
  return out;
}

template <class T>
Handle create_fixed(hid_t file, const std::string& path, const h5md::Dataset& d, hsize_t n, const std::vector<T>& v) {
  static const T none{};
  return create_from_layout(file, path, d, n, 0, v.empty() ? &none : v.data(), native_type<T>(), v.size());
}

/// Attribute `name` of the object at layout path `path` ("" the root) with the layout's dtype and
/// size: a string, strings, or numbers.
void put_attr(hid_t obj, const std::string& path, const std::string& name, const std::string& v) {
  const auto& a = h5md::attribute(path, name);
  if (std::string(a.dtype) != "str" || a.size != 0) throw H5Error("H5MD layout: attribute " + name + " is not a string");
  write_attr_string(obj, name, v);
}

void put_attr(hid_t obj, const std::string& path, const std::string& name, const std::vector<std::string>& v) {
  const auto& a = h5md::attribute(path, name);
  if (std::string(a.dtype) != "str" || a.size != static_cast<int>(v.size()))
    throw H5Error("H5MD layout: attribute " + name + " is not " + std::to_string(v.size()) + " strings");
  write_attr_strings(obj, name, v);
}

template <class T>
void put_attr(hid_t obj, const std::string& path, const std::string& name, const std::vector<T>& v) {
  const auto& a = h5md::attribute(path, name);
  const bool scalar = a.size == 0;
  if ((scalar && v.size() != 1) || (a.size > 0 && static_cast<int>(v.size()) != a.size))
    throw H5Error("H5MD layout: attribute " + name + " has the wrong size");
  const hsize_t n = v.size();
  Handle s(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), "dataspace");
  if (H5Aexists(obj, name.c_str()) > 0) check(H5Adelete(obj, name.c_str()), "replacing attribute " + name);
  Handle at(H5Acreate2(obj, name.c_str(), file_type_of(a.dtype), s, H5P_DEFAULT, H5P_DEFAULT), "attribute " + name);
  check(H5Awrite(at, native_type<T>(), v.data()), "writing attribute " + name);
}

/// The user's name, found as Python's getpass.getuser finds it (the Python writer's author).
std::string user_name() {
  for (const char* var : {"LOGNAME", "USER", "LNAME", "USERNAME"}) {
    const char* v = std::getenv(var);
    if (v && *v) return v;
  }
  if (const passwd* pw = ::getpwuid(::getuid())) return pw->pw_name;
  return "unknown";
}

/// A per-grain field by id (the layout's particles/ice/NAME/value), from the storage-ordered
/// columns.
std::vector<double> field_by_id(const Grains& g, const std::string& name) {
  const size_t n = g.size();
  std::vector<const GrainArray<double>*> cols;
  if (name == "position") cols = {&g.x, &g.y};
  else if (name == "velocity") cols = {&g.vx, &g.vy};
  else if (name == "omega") cols = {&g.wx, &g.wy, &g.wz};
  else if (name == "tilt") cols = {&g.tx, &g.ty};
  else if (name == "angle") cols = {&g.phi};
  else if (name == "force") cols = {&g.fx, &g.fy};
  else if (name == "moment") cols = {&g.mx, &g.my, &g.mz};
  else throw ParameterError("unknown output field '" + name + "'");
  const size_t comps = cols.size();
  std::vector<double> out(n * comps);
  for (size_t k = 0; k < n; ++k)
    for (size_t c = 0; c < comps; ++c) out[k * comps + c] = (*cols[c])[g.index_of[k]];
  return out;
}

/// Per-grain stress (sxx, sxy, syx, syy) by id, from the storage-ordered result.
std::vector<double> stress_by_id(const Grains& g, const std::vector<double>& s) {
  std::vector<double> out(4 * g.size());
  for (size_t k = 0; k < g.size(); ++k)
    for (int c = 0; c < 4; ++c) out[4 * k + c] = s[4 * g.index_of[k] + c];
  return out;
}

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

std::vector<H5mdWriter::Active> H5mdWriter::active(const Simulation& sim) const {
  std::vector<Active> out;
  for (const auto& d : h5md::kDatasets) {
    const std::string path = d.path;
    if (path.rfind("parameters/", 0) == 0) continue;  // copied from the prepared case
    bool on = false;
    switch (d.when) {
      case h5md::When::Always: on = true; break;
      case h5md::When::Bounded: on = sim.box().bounded; break;
      case h5md::When::DefaultField:
      case h5md::When::Field:
        on = std::find(run_.fields.begin(), run_.fields.end(), d.name) != run_.fields.end();
        break;
      case h5md::When::Stress: on = !run_.stress.empty(); break;
      case h5md::When::Observables: on = true; break;  // floes-sim always writes them
      case h5md::When::Case: on = false; break;
      case h5md::When::Group:
      case h5md::When::GroupObservables:
        for (size_t q = 0; q < run_.group_labels.size(); ++q)
          out.push_back({&d, h5md::with_group(path, run_.group_labels[q]),
                         h5md::with_group(d.name, run_.group_labels[q]), static_cast<int>(q)});
        continue;
    }
    if (on) out.push_back({&d, path, d.name, -1});
  }
  return out;
}

Handle& H5mdWriter::ds(const std::string& path) {
  for (auto& o : open_)
    if (o.path == path) return o.h;
  throw H5Error("H5MD writer: no open dataset " + path);
}

void H5mdWriter::create(const std::string& file, const std::string& case_path, Simulation& sim) {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), "file access list");
  check(H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110), "setting the file format");
  // Paged file space: every metadata block lies within one page of kPageBytes, so a write the
  // kernel cuts short at a page boundary (a kill in the middle of it) never tears a block.
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE), "file creation list");
  check(H5Pset_file_space_strategy(fcpl, H5F_FSPACE_STRATEGY_PAGE, 0, 1), "setting paged file space");
  check(H5Pset_file_space_page_size(fcpl, h5md::kPageBytes), "setting the file space page size");
  file_ = Handle(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, fcpl, fapl), "output file " + file);
  {
    Handle h5md = create_group(file_, "h5md");
    put_attr(h5md, "h5md", "version", std::vector<std::int32_t>{h5md::kVersion[0], h5md::kVersion[1]});
    Handle author = create_group(h5md, "author");
    put_attr(author, "h5md/author", "name", user_name());
    Handle creator = create_group(h5md, "creator");
    put_attr(creator, "h5md/creator", "name", std::string("floes-sim"));
    put_attr(creator, "h5md/creator", "version", std::string(FLOES_VERSION));
    put_attr(creator, "h5md/creator", "git_revision", run_.creator_git.empty() ? std::string("unknown") : run_.creator_git);
    put_attr(creator, "h5md/creator", "build_info", build_info());
  }
  put_attr(file_, "", "floes_kind", std::string("output"));
  put_attr(file_, "", "floes_format", std::vector<std::int64_t>{h5md::kFormat});
  {
    // the parameters exactly as the prepared case holds them (written there by the Python writer's
    // write_parameters)
    Handle src(H5Fopen(case_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "prepared case " + case_path);
    check(H5Ocopy(src, "parameters", file_, "parameters", H5P_DEFAULT, H5P_DEFAULT),
          "copying parameters/ from " + case_path);
  }
  const Grains& g = sim.grains();
  const Box& b = sim.box();
  const size_t n = g.size();
  // the fixed grain properties by id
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
  const auto list = active(sim);
  for (const auto& a : list) {
    const auto& d = *a.spec;
    if (d.role == h5md::Role::Fixed) {
      const std::string name = d.name;
      if (name == "id") create_fixed(file_, a.path, d, n, id);
      else if (name == "material") create_fixed(file_, a.path, d, n, mat);
      else if (name == "radius") create_fixed(file_, a.path, d, n, r);
      else if (name == "thickness") create_fixed(file_, a.path, d, n, h);
      else if (name == "mass") create_fixed(file_, a.path, d, n, m);
      else if (name == "edges") create_fixed(file_, a.path, d, n, std::vector<double>{b.length(0), b.length(1)});
      else throw H5Error("H5MD writer: no values for " + a.path);
    } else if (d.role != h5md::Role::Record) {  // the record: make_commit_record
      const hsize_t k = a.group < 0 ? 0 : run_.group_ids[a.group].size();
      open_.push_back({a.path, a.spec, create_from_layout(file_, a.path, d, n, k)});
    }
  }
  for (const auto& a : list) {
    const std::string grp = h5md::parent(a.path);
    if (h5md::links_clock(*a.spec)) {
      for (const auto& c : list) {
        if (c.spec->role != h5md::Role::Clock) continue;
        const std::string link = grp + "/" + c.name;
        check(H5Lcreate_hard(file_, c.path.c_str(), file_, link.c_str(), H5P_DEFAULT, H5P_DEFAULT), "linking " + link);
      }
    }
    if (a.group >= 0 && a.path.rfind("observables/", 0) == 0) {
      Handle gr = open_group(file_, grp);
      const auto& ids = run_.group_ids[a.group];
      put_attr(gr, h5md::parent(a.spec->path), "ids", std::vector<std::int64_t>(ids.begin(), ids.end()));
    }
  }
  {
    Handle box = exists(file_, "particles/ice/box") ? open_group(file_, "particles/ice/box")
                                                    : Handle(H5Gcreate2(file_, "particles/ice/box", intermediate_groups(), H5P_DEFAULT, H5P_DEFAULT), "group box");
    put_attr(box, "particles/ice/box", "dimension", std::vector<std::int32_t>{2});
    const bool px = b.bounded && b.periodic[0], py = b.bounded && b.periodic[1];
    put_attr(box, "particles/ice/box", "boundary", std::vector<std::string>{px ? "periodic" : "none", py ? "periodic" : "none"});
    if (b.bounded) put_attr(box, "particles/ice/box", "lower", std::vector<double>{b.lo[0], b.lo[1]});
  }
  if (!run_.stress.empty()) {
    Handle grp = open_group(file_, "particles/ice/stress");
    put_attr(grp, "particles/ice/stress", "source", run_.stress);
  }
  {
    h5md::attribute("connectivity/bonds", "particles_group");  // in the layout
    hobj_ref_t ref;
    check(H5Rcreate(&ref, file_, "/particles/ice", H5R_OBJECT, -1), "referencing /particles/ice");
    Handle s(H5Screate(H5S_SCALAR), "dataspace");
    Handle a(H5Acreate2(ds("connectivity/bonds"), "particles_group", H5T_STD_REF_OBJ, s, H5P_DEFAULT, H5P_DEFAULT), "attribute");
    check(H5Awrite(a, H5T_STD_REF_OBJ, &ref), "writing attribute particles_group");
  }
  for (const auto& a : list)
    if (a.spec->role == h5md::Role::Series) series_.push_back(a);
  step_ = open_dataset(file_, h5md::clock("step").path);
  time_ = open_dataset(file_, h5md::clock("time").path);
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
  for (const auto& d : h5md::kDatasets)
    if ((d.when == h5md::When::Field || d.when == h5md::When::DefaultField) && exists(file_, d.path)) have.insert(d.name);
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
    for (const auto& l : run_.group_labels) labels.insert(h5md::sanitize(l));
    if (groups != labels) refuse("the file's prescribed groups differ from the simulation's; cannot append");
  }
  step_ = open_dataset(file_, h5md::clock("step").path);
  time_ = open_dataset(file_, h5md::clock("time").path);
  for (const auto& a : active(sim)) {
    const auto role = a.spec->role;
    if (role == h5md::Role::Series) series_.push_back(a);
    if (role == h5md::Role::Series || role == h5md::Role::Table || role == h5md::Role::Clock)
      open_.push_back({a.path, a.spec, open_dataset(file_, a.path)});
  }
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
  if (exists(file_, h5md::kCommitPath)) {
    const auto c = read_vector<std::int64_t>(file_, h5md::kCommitPath);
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
    prev_failures_ = read_vector<std::int64_t>(file_, h5md::dataset("observables/failure_count/value").path).at(keep - 1);
    have_prev_ = true;
  }
  // the bond and failure tables as the simulation has them now
  for (auto& o : open_)
    if (o.spec->role == h5md::Role::Table) set_rows(o.h, 0);
  n_bonds_ = n_failures_ = 0;
  sync_bonds(sim);
  make_commit_record();
  commit(frames_);
}

void H5mdWriter::make_commit_record() {
  const std::string path = h5md::kCommitPath;
  if (exists(file_, path)) {
    commit_ = open_dataset(file_, path);
    return;
  }
  commit_ = create_from_layout(file_, path, h5md::dataset(path), 0);
  put_attr(commit_, path, "columns", std::vector<std::string>(std::begin(h5md::kCommitColumns), std::end(h5md::kCommitColumns)));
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
  open_.clear();
  for (Handle* h : {&step_, &time_, &commit_}) h->reset();
}

void H5mdWriter::release() {
  close_datasets();
  if (file_.get() >= 0) {
    const hid_t id = file_.detach();
    H5Fclose(id);  // may fail for a file abandoned after a failed write (see main.cc)
  }
}

void H5mdWriter::sync_bonds(Simulation& sim) {
  // the layout's bond table (connectivity/ tables) and failure records (connectivity/failures/),
  // each column from the simulation's by the layout's name
  const Bonds& B = sim.bonds();
  const size_t nb = B.size();
  const auto& F = sim.failures();
  std::string time_path, mode_path;  // the bond table's failure_time and failure_mode columns
  for (auto& o : open_) {
    const std::string& path = o.path;
    const auto& spec = *o.spec;
    Handle& d = o.h;
    if (spec.role != h5md::Role::Table) continue;
    const std::string name = spec.name;
    const bool failures = path.rfind("connectivity/failures/", 0) == 0;
    if (!failures) {
      if (name == "failure_time") time_path = path;
      if (name == "failure_mode") mode_path = path;
    }
    if (!failures && nb > n_bonds_) {
      const hsize_t row = n_bonds_, rows = nb - n_bonds_;
      if (name == "bonds") {
        std::vector<std::int64_t> ij;
        for (size_t r = n_bonds_; r < nb; ++r) {  // the table's rows (Bonds.h)
          ij.push_back(B.i[B.stored[r]]);
          ij.push_back(B.j[B.stored[r]]);
        }
        write_rows(d, row, rows, ij.data());
      } else if (name == "type") {
        write_rows(d, row, rows, B.table(B.type, n_bonds_, nb).data());
      } else if (name == "thickness") {
        write_rows(d, row, rows, B.table(B.h, n_bonds_, nb).data());
      } else if (name == "created") {
        write_rows(d, row, rows, B.created.rows(n_bonds_, nb).data());
      } else if (name == "failure_time") {
        write_rows(d, row, rows, B.table(B.failed, n_bonds_, nb).data());
      } else if (name == "failure_mode") {
        write_rows(d, row, rows, B.table(B.mode, n_bonds_, nb).data());
      } else {
        throw H5Error("H5MD writer: no bond column for " + path);
      }
    } else if (failures && F.size() > n_failures_) {
      const hsize_t row = n_failures_, rows = F.size() - n_failures_;
      if (name == "time" || name == "x" || name == "y") {
        std::vector<double> v;
        for (size_t k = n_failures_; k < F.size(); ++k)
          v.push_back(name == "time" ? F[k].time : name == "x" ? F[k].x : F[k].y);
        write_rows(d, row, rows, v.data());
      } else if (name == "i" || name == "j" || name == "bond") {
        std::vector<std::int64_t> v;
        for (size_t k = n_failures_; k < F.size(); ++k)
          v.push_back(name == "i" ? F[k].i : name == "j" ? F[k].j : F[k].bond);
        write_rows(d, row, rows, v.data());
      } else if (name == "mode") {
        std::vector<std::int8_t> v;
        for (size_t k = n_failures_; k < F.size(); ++k) v.push_back(static_cast<std::int8_t>(F[k].mode));
        write_rows(d, row, rows, v.data());
      } else {
        throw H5Error("H5MD writer: no failure column for " + path);
      }
    }
  }
  n_bonds_ = std::max(n_bonds_, nb);
  if (F.size() > n_failures_) {
    // a bond's failure_time and failure_mode are its first failure record's
    std::map<hsize_t, std::pair<double, std::int8_t>> fixes;  // bond row -> failure record
    for (size_t k = n_failures_; k < F.size(); ++k)
      if (F[k].bond >= 0 && static_cast<size_t>(F[k].bond) < n_bonds_ && !fixes.count(F[k].bond))
        fixes[F[k].bond] = {F[k].time, static_cast<std::int8_t>(F[k].mode)};
    std::vector<hsize_t> at;
    std::vector<double> ft;
    std::vector<std::int8_t> fm;
    for (const auto& [k, v] : fixes) {
      at.push_back(k);
      ft.push_back(v.first);
      fm.push_back(v.second);
    }
    write_points(ds(time_path), at, ft);
    write_points(ds(mode_path), at, fm);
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
    const size_t n = g.size();
    const auto sb = stress_by_id(g, sim.grain_stress(StressSource::Bonds));
    const auto sc = stress_by_id(g, sim.grain_stress(StressSource::Contacts));
    // the frame's per-grain series, then the tables, then the observables (the Python writer's order)
    for (const auto& a : series_) {
      if (a.path.rfind("particles/", 0) != 0) continue;
      std::vector<double> v;
      if (a.name == "stress")
        v = run_.stress == "bonds" ? sb : run_.stress == "contacts" ? sc : stress_by_id(g, sim.grain_stress(StressSource::All));
      else
        v = field_by_id(g, a.name);
      write_rows(ds(a.path), k, 1, v.data());
    }
    sync_bonds(sim);
    const auto ke = sim.kinetic_energy();
    const std::int64_t nf = static_cast<std::int64_t>(n_failures_);
    const std::int64_t intact = sim.bond_count();
    const double rate = (!have_prev_ || t <= prev_time_) ? 0.0 : (nf - prev_failures_) / (t - prev_time_);
    std::vector<double> r(n), h(n);
    for (size_t q = 0; q < n; ++q) {
      r[q] = g.r[g.index_of[q]];
      h[q] = g.h[g.index_of[q]];
    }
    const auto avg_b = h5md::volume_average(r.data(), h.data(), sb.data(), n);
    const auto avg_c = h5md::volume_average(r.data(), h.data(), sc.data(), n);
    std::array<double, 4> avg;
    for (int c = 0; c < 4; ++c) avg[c] = avg_b[c] + avg_c[c];
    const std::map<std::string, std::vector<double>> f64 = {
        {"kinetic_energy_translational", {ke.translational}},
        {"kinetic_energy_rotational", {ke.rotational}},
        {"broken_fraction", {n_bonds_ ? static_cast<double>(n_bonds_ - intact) / n_bonds_ : 0.0}},
        {"breaking_rate", {rate}},
        {"stress", {avg.begin(), avg.end()}},
        {"stress_bonds", {avg_b.begin(), avg_b.end()}},
        {"stress_contacts", {avg_c.begin(), avg_c.end()}}};
    const std::map<std::string, std::int64_t> i64 = {
        {"contact_count", sim.contact_count()}, {"bond_count", intact}, {"failure_count", nf}};
    for (const auto& a : series_) {
      if (a.path.rfind("particles/", 0) == 0) continue;
      if (a.group >= 0) {
        const Vec2 f = sim.group_force(run_.group_ids[a.group]);
        const double v[2] = {f.x(), f.y()};
        write_rows(ds(a.path), k, 1, v);
      } else if (f64.count(a.name)) {
        write_rows(ds(a.path), k, 1, f64.at(a.name).data());
      } else if (i64.count(a.name)) {
        write_rows(ds(a.path), k, 1, &i64.at(a.name));
      } else {
        throw H5Error("H5MD writer: no value for " + a.path);
      }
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
