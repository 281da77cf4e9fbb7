// The H5MD layout of floes outputs (docs/output.md "Layout"): every dataset and attribute an output
// may hold, with its dtype, its shape per frame (or per table row), unit, when it is written and
// its chunking and compression. The one description that both writers follow: floes-sim's
// (cpp/app/h5md_writer.cc) reads it here, the Python writer (python/floes/io/h5md.py) through
// floes._core.h5md_layout(); docs/output.md's table is generated from it. No HDF5 dependency.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace floes::h5md {

/// The H5MD version written in h5md/version, and the output format (the root's floes_format).
constexpr std::int32_t kVersion[2] = {1, 1};
constexpr std::int64_t kFormat = 1;
/// The path of the commit record and its columns (its attribute `columns`).
constexpr const char* kCommitPath = "floes/committed";
constexpr const char* kCommitColumns[3] = {"frames", "bond_rows", "failure_rows"};

/// How a dataset is stored.
enum class Role {
  Fixed,   // written once at creation, contiguous: shape as given
  Clock,   // the step and time of every frame (T,), shared by hard links with every series group
  Series,  // a time series value (T, ...), one frame per chunk (split along the grains above
           // kChunkBytes), gzip level kGzipLevel with shuffle unless compression is off
  Table,   // a table growing by rows (R, ...), chunks of kTableChunk rows, not compressed
  Record,  // the commit record, fixed size, contiguous, rewritten after each complete frame
};

/// When a dataset or attribute is written.
enum class When {
  Always,
  Bounded,       // the simulation has a box
  DefaultField,  // a per-grain field written unless `fields` says otherwise (position, ...)
  Field,         // a per-grain field written only when `fields` names it
  Stress,        // per-grain stress asked for (stress = all | bonds | contacts)
  Observables,   // observables on (the default)
  Group,         // once per prescribed group: "<group>" in the path is its sanitized label
  GroupObservables,  // observables on, once per prescribed group (as Group)
  Case,          // the simulation was built from a case (floes run, floes prepare)
};

constexpr int kN = -1;  // in a shape: the number of grains
constexpr int kK = -2;  // in a shape: the number of grains of a prescribed group
constexpr std::int64_t kChunkBytes = 1 << 20;  // the most bytes of one series chunk
constexpr std::int64_t kScalarSeriesChunk = 64;  // frames per chunk of a series of scalars
constexpr std::int64_t kClockChunk = 1024;       // frames per chunk of step and time
constexpr std::int64_t kTableChunk = 4096;       // rows per chunk of a table
constexpr int kGzipLevel = 1;
// Outputs are made with paged file space of this page size: no metadata block crosses a page
// boundary, so a kill cannot leave one half-written (docs/output.md "Kill safety").
constexpr std::int64_t kPageBytes = 4096;

struct Dataset {
  const char* path;     // from the root; "<group>": a prescribed group's sanitized label
  const char* name;     // its name in its section (field, observable, table column)
  Role role;
  const char* dtype;    // "f8", "i8", "i4", "i1" (little-endian) or "str" (variable-length UTF-8)
  std::array<int, 3> shape;  // per frame (Series, Clock) or per row (Table) or whole (Fixed,
                             // Record); kN grains, kK grains of a group, 0 ends it
  const char* unit;     // the `unit` attribute (UDUNITS spelling), "" for none
  When when;
  bool provenance;      // differs between writers and runs by design (creator, dates, paths)
  const char* description;
};

struct Attribute {
  const char* path;     // the object it is attached to ("" the root)
  const char* name;
  const char* dtype;    // "str", "i4", "i8", "f8", "ref" (an object reference)
  int size;             // 0 a scalar, else the length of a 1-D attribute (kK for a group's ids)
  When when;
  bool provenance;
  const char* description;
};

// clang-format off
inline const Dataset kDatasets[] = {
  // ---- parameters/ (written by floes run and floes prepare; floes-sim copies the prepared case's)
  {"parameters/case_toml", "case_toml", Role::Fixed, "str", {}, "", When::Case, false,
   "the case as TOML text"},
  {"parameters/recipe", "recipe", Role::Fixed, "str", {}, "", When::Always, false,
   "the construction calls, large arrays abbreviated (JSON)"},
  {"parameters/groups/<group>", "groups", Role::Fixed, "i8", {kK}, "", When::Group, false,
   "the ids of each prescribed group"},
  // ---- particles/ice/: fixed grain properties by id
  {"particles/ice/id", "id", Role::Fixed, "i8", {kN}, "", When::Always, false, "grain ids"},
  {"particles/ice/radius", "radius", Role::Fixed, "f8", {kN}, "m", When::Always, false, "grain radius"},
  {"particles/ice/thickness", "thickness", Role::Fixed, "f8", {kN}, "m", When::Always, false,
   "grain thickness"},
  {"particles/ice/material", "material", Role::Fixed, "i4", {kN}, "", When::Always, false,
   "material index"},
  {"particles/ice/mass", "mass", Role::Fixed, "f8", {kN}, "kg", When::Always, false, "grain mass"},
  {"particles/ice/box/edges", "edges", Role::Fixed, "f8", {2}, "m", When::Bounded, false,
   "box side lengths"},
  // ---- the clock shared by every series
  {"particles/ice/position/step", "step", Role::Clock, "i8", {}, "", When::Always, false,
   "the step of each frame"},
  {"particles/ice/position/time", "time", Role::Clock, "f8", {}, "s", When::Always, false,
   "the time of each frame"},
  // ---- per-grain series by id
  {"particles/ice/position/value", "position", Role::Series, "f8", {kN, 2}, "m", When::DefaultField,
   false, "grain centres"},
  {"particles/ice/velocity/value", "velocity", Role::Series, "f8", {kN, 2}, "m s-1",
   When::DefaultField, false, "grain velocities"},
  {"particles/ice/omega/value", "omega", Role::Series, "f8", {kN, 3}, "rad s-1", When::DefaultField,
   false, "angular velocities (omega1, omega2, omegaz)"},
  {"particles/ice/tilt/value", "tilt", Role::Series, "f8", {kN, 2}, "rad", When::DefaultField, false,
   "tilt angles"},
  {"particles/ice/angle/value", "angle", Role::Series, "f8", {kN}, "rad", When::Field, false,
   "rotation angle about z"},
  {"particles/ice/force/value", "force", Role::Series, "f8", {kN, 2}, "N", When::Field, false,
   "total force"},
  {"particles/ice/moment/value", "moment", Role::Series, "f8", {kN, 3}, "N m", When::Field, false,
   "total moment"},
  {"particles/ice/stress/value", "stress", Role::Series, "f8", {kN, 2, 2}, "Pa", When::Stress, false,
   "Love-Weber stress, compression > 0"},
  // ---- connectivity/: the bond table (one row per bond ever made) and the failure records
  {"connectivity/bonds", "bonds", Role::Table, "i8", {2}, "", When::Always, false,
   "grain ids i < j"},
  {"connectivity/bond_type", "type", Role::Table, "i4", {}, "", When::Always, false,
   "bond type index"},
  {"connectivity/bond_thickness", "thickness", Role::Table, "f8", {}, "m", When::Always, false,
   "bond thickness"},
  {"connectivity/bond_created", "created", Role::Table, "f8", {}, "s", When::Always, false,
   "creation time"},
  {"connectivity/bond_failure_time", "failure_time", Role::Table, "f8", {}, "s", When::Always,
   false, "failure time, NaN while intact"},
  {"connectivity/bond_failure_mode", "failure_mode", Role::Table, "i1", {}, "", When::Always, false,
   "0 intact, 1 tension, 2 compression, 3 shear"},
  {"connectivity/failures/time", "time", Role::Table, "f8", {}, "s", When::Always, false,
   "failure time"},
  {"connectivity/failures/i", "i", Role::Table, "i8", {}, "", When::Always, false, "first grain id"},
  {"connectivity/failures/j", "j", Role::Table, "i8", {}, "", When::Always, false, "second grain id"},
  {"connectivity/failures/x", "x", Role::Table, "f8", {}, "m", When::Always, false,
   "where (bond centre), x"},
  {"connectivity/failures/y", "y", Role::Table, "f8", {}, "m", When::Always, false,
   "where (bond centre), y"},
  {"connectivity/failures/mode", "mode", Role::Table, "i1", {}, "", When::Always, false,
   "1 tension, 2 compression, 3 shear"},
  {"connectivity/failures/bond", "bond", Role::Table, "i8", {}, "", When::Always, false,
   "row in the bond table"},
  // ---- observables/: each a series {step, time, value}
  {"observables/kinetic_energy_translational/value", "kinetic_energy_translational", Role::Series,
   "f8", {}, "J", When::Observables, false, "translational kinetic energy"},
  {"observables/kinetic_energy_rotational/value", "kinetic_energy_rotational", Role::Series, "f8",
   {}, "J", When::Observables, false, "rotational kinetic energy"},
  {"observables/contact_count/value", "contact_count", Role::Series, "i8", {}, "1",
   When::Observables, false, "contacts"},
  {"observables/bond_count/value", "bond_count", Role::Series, "i8", {}, "1", When::Observables,
   false, "intact bonds"},
  {"observables/failure_count/value", "failure_count", Role::Series, "i8", {}, "1",
   When::Observables, false, "failures so far"},
  {"observables/broken_fraction/value", "broken_fraction", Role::Series, "f8", {}, "1",
   When::Observables, false, "broken bonds / bonds made"},
  {"observables/breaking_rate/value", "breaking_rate", Role::Series, "f8", {}, "s-1",
   When::Observables, false, "failures since the previous frame / its time span (0 first)"},
  {"observables/stress/value", "stress", Role::Series, "f8", {2, 2}, "Pa", When::Observables, false,
   "volume-averaged Love-Weber stress (bonds + contacts)"},
  {"observables/stress_bonds/value", "stress_bonds", Role::Series, "f8", {2, 2}, "Pa",
   When::Observables, false, "its bond part"},
  {"observables/stress_contacts/value", "stress_contacts", Role::Series, "f8", {2, 2}, "Pa",
   When::Observables, false, "its contact part"},
  {"observables/reaction_force/<group>/value", "reaction_force/<group>", Role::Series, "f8", {2}, "N",
   When::GroupObservables, false, "the force on a prescribed group (sim.group_force)"},
  // ---- the commit record
  {"floes/committed", "committed", Role::Record, "i8", {3}, "", When::Always, false,
   "complete frames, bond rows, failure rows (docs/output.md, Kill safety)"},
};

inline const Attribute kAttributes[] = {
  {"", "floes_kind", "str", 0, When::Always, false, "\"output\""},
  {"", "floes_format", "i8", 0, When::Always, false, "the format version (1)"},
  {"h5md", "version", "i4", 2, When::Always, false, "[1, 1]"},
  {"h5md/author", "name", "str", 0, When::Always, false,
   "the user (LOGNAME, USER, LNAME, USERNAME, else the password database)"},
  {"h5md/creator", "name", "str", 0, When::Always, true, "\"floes\" or \"floes-sim\""},
  {"h5md/creator", "version", "str", 0, When::Always, true, "the floes version"},
  {"h5md/creator", "git_revision", "str", 0, When::Always, true, "of the source tree"},
  {"h5md/creator", "build_info", "str", 0, When::Always, true,
   "JSON: version, compiler, openmp, max_threads"},
  {"h5md/creator", "python", "str", 0, When::Always, true, "Python version (Python writer)"},
  {"h5md/creator", "numpy", "str", 0, When::Always, true, "NumPy version (Python writer)"},
  {"h5md/creator", "h5py", "str", 0, When::Always, true, "h5py version (Python writer)"},
  {"h5md/creator", "hdf5", "str", 0, When::Always, true, "HDF5 version (Python writer)"},
  {"parameters", "dt", "f8", 0, When::Always, false, "time step [s]"},
  {"parameters", "seed", "i8", 0, When::Always, false, "the simulation's seed"},
  {"parameters", "materials", "str", 0, When::Always, false, "JSON"},
  {"parameters", "bond_types", "str", 0, When::Always, false, "JSON"},
  {"particles/ice/box", "dimension", "i4", 0, When::Always, false, "2"},
  {"particles/ice/box", "boundary", "str", 2, When::Always, false, "\"none\" or \"periodic\" per axis"},
  {"particles/ice/box", "lower", "f8", 2, When::Bounded, false, "lower corner [m]"},
  {"particles/ice/stress", "source", "str", 0, When::Stress, false, "all | bonds | contacts"},
  {"connectivity/bonds", "particles_group", "ref", 0, When::Always, false, "-> /particles/ice"},
  {"observables/reaction_force/<group>", "ids", "i8", kK, When::GroupObservables, false,
   "the ids of the group"},
  {"floes/committed", "columns", "str", 3, When::Always, false,
   "[\"frames\", \"bond_rows\", \"failure_rows\"]"},
};
// clang-format on

inline const char* role_name(Role r) {
  switch (r) {
    case Role::Fixed: return "fixed";
    case Role::Clock: return "clock";
    case Role::Series: return "series";
    case Role::Table: return "table";
    case Role::Record: return "record";
  }
  return "";
}

inline const char* when_name(When w) {
  switch (w) {
    case When::Always: return "always";
    case When::Bounded: return "bounded";
    case When::DefaultField: return "default_field";
    case When::Field: return "field";
    case When::Stress: return "stress";
    case When::Observables: return "observables";
    case When::Group: return "group";
    case When::GroupObservables: return "group_observables";
    case When::Case: return "case";
  }
  return "";
}

/// The entry of `path` (with "<group>" for a group's datasets). Throws std::out_of_range.
inline const Dataset& dataset(const std::string& path) {
  for (const auto& d : kDatasets)
    if (path == d.path) return d;
  throw std::out_of_range("H5MD layout: no dataset " + path);
}

inline const Attribute& attribute(const std::string& path, const std::string& name) {
  for (const auto& a : kAttributes)
    if (path == a.path && name == a.name) return a;
  throw std::out_of_range("H5MD layout: no attribute " + name + " of " + (path.empty() ? "/" : path));
}

/// The clock's dataset `name` ("step" or "time").
inline const Dataset& clock(const std::string& name) {
  for (const auto& d : kDatasets)
    if (d.role == Role::Clock && name == d.name) return d;
  throw std::out_of_range("H5MD layout: no clock dataset " + name);
}

/// A prescribed group's label as an HDF5 name: letters, digits, '-', '_', '.' kept, the rest '_'.
inline std::string sanitize(const std::string& label) {
  std::string out;
  for (char c : label) {
    const unsigned char u = static_cast<unsigned char>(c);
    const bool keep = (u >= '0' && u <= '9') || (u >= 'a' && u <= 'z') || (u >= 'A' && u <= 'Z') ||
                      c == '-' || c == '_' || c == '.';
    out += keep ? c : '_';
  }
  return out.empty() ? "group" : out;
}

/// `path` with "<group>" replaced by the sanitized label.
inline std::string with_group(const std::string& path, const std::string& label) {
  const auto at = path.find("<group>");
  if (at == std::string::npos) return path;
  return path.substr(0, at) + sanitize(label) + path.substr(at + 7);
}

/// The shape of one frame (Series, Clock), one row (Table) or the whole dataset (Fixed, Record),
/// with n grains and k grains of a group.
inline std::vector<std::int64_t> frame_shape(const Dataset& d, std::int64_t n, std::int64_t k = 0) {
  std::vector<std::int64_t> out;
  for (int s : d.shape) {
    if (s == 0) break;
    out.push_back(s == kN ? n : s == kK ? k : s);
  }
  return out;
}

/// The shape of the dataset when created: (0, frame shape...) for the growing roles.
inline std::vector<std::int64_t> initial_shape(const Dataset& d, std::int64_t n, std::int64_t k = 0) {
  auto s = frame_shape(d, n, k);
  if (d.role == Role::Clock || d.role == Role::Series || d.role == Role::Table) s.insert(s.begin(), 0);
  return s;
}

/// Whether the dataset grows along its first axis (unlimited maximum).
inline bool extendible(const Dataset& d) {
  return d.role == Role::Clock || d.role == Role::Series || d.role == Role::Table;
}

/// The chunk shape (empty: contiguous). A series: one frame per chunk, the grains axis split so
/// that a chunk holds at most kChunkBytes of 8-byte values; a series of scalars kScalarSeriesChunk
/// frames; the clock kClockChunk; a table kTableChunk rows.
inline std::vector<std::int64_t> chunks(const Dataset& d, std::int64_t n, std::int64_t k = 0) {
  const auto inner = frame_shape(d, n, k);
  std::vector<std::int64_t> out;
  switch (d.role) {
    case Role::Fixed:
    case Role::Record: return out;
    case Role::Clock: return {kClockChunk};
    case Role::Table:
      out = inner;
      for (auto& x : out) x = std::max<std::int64_t>(1, x);
      out.insert(out.begin(), kTableChunk);
      return out;
    case Role::Series: {
      if (inner.empty()) return {kScalarSeriesChunk};
      std::int64_t per = 1;
      for (size_t q = 1; q < inner.size(); ++q) per *= inner[q];
      const std::int64_t rows =
          std::max<std::int64_t>(1, std::min<std::int64_t>(inner[0], kChunkBytes / (8 * std::max<std::int64_t>(1, per))));
      out.push_back(1);
      out.push_back(rows);
      for (size_t q = 1; q < inner.size(); ++q) out.push_back(std::max<std::int64_t>(1, inner[q]));
      return out;
    }
  }
  return out;
}

/// Whether the dataset is compressed (gzip kGzipLevel with shuffle) when compression is on.
inline bool compressed(const Dataset& d) { return d.role == Role::Series; }

/// Whether a series group holds hard links to the clock (every series group but the clock's own).
inline bool links_clock(const Dataset& d) {
  return d.role == Role::Series && std::string(d.path).rfind("particles/ice/position/", 0) != 0;
}

/// The group of a dataset's path ("particles/ice/position" of ".../position/value").
inline std::string parent(const std::string& path) {
  const auto at = path.rfind('/');
  return at == std::string::npos ? "" : path.substr(0, at);
}

// ---- values that both writers compute, computed once here (so that their files agree bitwise)

/// The volume-weighted mean of per-grain 2x2 tensors (the observables stress, stress_bonds,
/// stress_contacts): sum_i V_i s_i / sum_i V_i with V_i = pi r_i^2 h_i, summed in id order.
/// `s` holds 4 values (xx, xy, yx, yy) per grain by id; r, h by id.
inline std::array<double, 4> volume_average(const double* r, const double* h, const double* s,
                                            std::size_t n) {
  constexpr double pi = 3.14159265358979323846;
  double w = 0, a[4] = {0, 0, 0, 0};
  for (std::size_t k = 0; k < n; ++k) {
    const double v = pi * r[k] * r[k] * h[k];
    w += v;
    for (int c = 0; c < 4; ++c) a[c] += v * s[4 * k + c];
  }
  return {a[0] / w, a[1] / w, a[2] / w, a[3] / w};
}

}  // namespace floes::h5md
