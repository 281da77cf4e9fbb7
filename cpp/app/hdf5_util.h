// Small RAII wrappers and helpers over the HDF5 C API for floes-sim (prepared cases in, H5MD out).
// Compiled only with FLOES_HAVE_HDF5.
#pragma once

#include <hdf5.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace floes::app {

/// An HDF5 call failed: the message says which file and object; `reason()` is the system's
/// reason when HDF5 reported one ("File too large [Errno 27]"), else HDF5's own words.
class H5Error : public std::runtime_error {
 public:
  explicit H5Error(const std::string& what, std::string reason = "")
      : std::runtime_error(what), reason_(std::move(reason)) {}
  const std::string& reason() const { return reason_; }

 private:
  std::string reason_;
};

/// The reason of the HDF5 error on the default stack, short: the errno the file driver recorded
/// ("No space left on device [Errno 28]"), else the description of the lowest-level error. Call it
/// right after the failed HDF5 call (the next API call clears the stack).
inline std::string h5_reason() {
  struct Found {
    int code = 0;
    std::string lowest;
  } found;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* e, void* data) -> herr_t {
        auto* f = static_cast<Found*>(data);
        if (e->desc) {
          const std::string d = e->desc;
          const auto at = d.find("errno = ");
          if (at != std::string::npos && f->code == 0) f->code = std::atoi(d.c_str() + at + 8);
          f->lowest = d;
        }
        return 0;
      },
      &found);
  if (found.code > 0) return std::string(std::strerror(found.code)) + " [Errno " + std::to_string(found.code) + "]";
  if (!found.lowest.empty()) return found.lowest;
  return "an HDF5 error";
}

/// Test hook over the write path (tests/python/test_floes_sim.py): with FLOES_SIM_STOP_BEFORE_OP=N
/// the process dies (_exit(77), no clean-up, as SIGKILL would) before its N-th write operation
/// (dataset extend, write or file flush); FLOES_SIM_TRACE_OPS=1 prints each operation to stderr.
inline void write_op(const char* kind, hid_t obj) {
  static const long stop = [] {
    const char* v = std::getenv("FLOES_SIM_STOP_BEFORE_OP");
    return v ? std::atol(v) : 0L;
  }();
  static const bool trace = std::getenv("FLOES_SIM_TRACE_OPS") != nullptr;
  static long count = 0;
  ++count;
  if (stop > 0 && count == stop) _exit(77);
  if (trace) {
    char name[256] = "";
    if (obj >= 0 && H5Iget_type(obj) == H5I_DATASET) H5Iget_name(obj, name, sizeof(name));
    std::fprintf(stderr, "op %ld %s %s\n", count, kind, name);
  }
}

/// Points the descriptor of an open HDF5 file at /dev/null: HDF5 goes on as if it wrote, the real
/// file keeps what it holds. For a file whose writes failed, before it is closed (HDF5 would
/// otherwise retry the failed writes at every later call and at exit).
inline void point_at_dev_null(hid_t file) {
  if (file < 0 || H5Iis_valid(file) <= 0) return;
  int* fd = nullptr;
  if (H5Fget_vfd_handle(file, H5P_DEFAULT, reinterpret_cast<void**>(&fd)) < 0 || !fd) return;
  const int null = ::open("/dev/null", O_RDWR);
  if (null >= 0) {
    ::dup2(null, *fd);
    ::close(null);
  }
}

/// Throws H5Error(what, reason) when an HDF5 call on the write path failed.
inline void check(herr_t status, const std::string& what) {
  if (status < 0) {
    std::string reason = h5_reason();
    throw H5Error("HDF5: " + what + " failed: " + reason, reason);
  }
}

/// Flushes a file (a counted write operation), throwing on failure.
inline void flush_file(hid_t file) {
  write_op("flush", -1);
  check(H5Fflush(file, H5F_SCOPE_GLOBAL), "flushing the file");
}

/// Owns one HDF5 identifier and closes it with the right H5*close.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id, const std::string& what = "") : id_(id) {
    if (id < 0) {
      std::string reason = h5_reason();
      throw H5Error("HDF5: cannot open or create " + what + ": " + reason, reason);
    }
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      o.id_ = -1;
    }
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0) {
      switch (H5Iget_type(id_)) {
        case H5I_FILE: H5Fclose(id_); break;
        case H5I_GROUP: H5Gclose(id_); break;
        case H5I_DATASET: H5Dclose(id_); break;
        case H5I_DATASPACE: H5Sclose(id_); break;
        case H5I_DATATYPE: H5Tclose(id_); break;
        case H5I_ATTR: H5Aclose(id_); break;
        case H5I_GENPROP_LST: H5Pclose(id_); break;
        default: break;
      }
    }
    id_ = -1;
  }
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }
  /// Gives up ownership (the caller closes the id).
  hid_t detach() {
    const hid_t id = id_;
    id_ = -1;
    return id;
  }

 private:
  hid_t id_ = -1;
};

template <class T>
hid_t native_type() {
  if constexpr (std::is_same_v<T, double>) return H5T_NATIVE_DOUBLE;
  else if constexpr (std::is_same_v<T, float>) return H5T_NATIVE_FLOAT;
  else if constexpr (std::is_same_v<T, std::int64_t>) return H5T_NATIVE_INT64;
  else if constexpr (std::is_same_v<T, std::uint64_t>) return H5T_NATIVE_UINT64;
  else if constexpr (std::is_same_v<T, std::int32_t>) return H5T_NATIVE_INT32;
  else if constexpr (std::is_same_v<T, std::int8_t>) return H5T_NATIVE_INT8;
  else if constexpr (std::is_same_v<T, std::uint8_t>) return H5T_NATIVE_UINT8;
  else static_assert(sizeof(T) == 0, "unsupported HDF5 element type");
}

/// The file type written for an element type (little-endian, fixed size).
template <class T>
hid_t file_type() {
  if constexpr (std::is_same_v<T, double>) return H5T_IEEE_F64LE;
  else if constexpr (std::is_same_v<T, std::int64_t>) return H5T_STD_I64LE;
  else if constexpr (std::is_same_v<T, std::uint64_t>) return H5T_STD_U64LE;
  else if constexpr (std::is_same_v<T, std::int32_t>) return H5T_STD_I32LE;
  else if constexpr (std::is_same_v<T, std::int8_t>) return H5T_STD_I8LE;
  else if constexpr (std::is_same_v<T, std::uint8_t>) return H5T_STD_U8LE;
  else static_assert(sizeof(T) == 0, "unsupported HDF5 element type");
}

inline bool exists(hid_t loc, const std::string& path) {
  // checks each component so that a missing parent is not an error
  size_t pos = 0;
  while (true) {
    pos = path.find('/', pos + 1);
    const std::string part = path.substr(0, pos);
    if (!part.empty() && H5Lexists(loc, part.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

inline bool has_attr(hid_t obj, const std::string& name) {
  return H5Aexists(obj, name.c_str()) > 0;
}

// ---------------------------------------------------------------------------- reading
template <class T>
std::vector<T> read_vector(hid_t loc, const std::string& path) {
  Handle d(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), "dataset " + path);
  Handle s(H5Dget_space(d), "dataspace of " + path);
  const hssize_t n = H5Sget_simple_extent_npoints(s);
  std::vector<T> out(static_cast<size_t>(n));
  if (n > 0 && H5Dread(d, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw H5Error("HDF5: cannot read " + path);
  return out;
}

template <class T>
std::vector<T> read_attr_vector(hid_t obj, const std::string& name) {
  Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "attribute " + name);
  Handle s(H5Aget_space(a), "dataspace of attribute " + name);
  const hssize_t n = H5Sget_simple_extent_npoints(s);
  std::vector<T> out(static_cast<size_t>(n));
  if (n > 0 && H5Aread(a, native_type<T>(), out.data()) < 0)
    throw H5Error("HDF5: cannot read attribute " + name);
  return out;
}

template <class T>
T read_attr(hid_t obj, const std::string& name) {
  const auto v = read_attr_vector<T>(obj, name);
  if (v.size() != 1) throw H5Error("HDF5: attribute " + name + " is not a scalar");
  return v[0];
}

/// A string attribute (variable or fixed length).
inline std::string read_attr_string(hid_t obj, const std::string& name) {
  Handle a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "attribute " + name);
  Handle ft(H5Aget_type(a), "type of attribute " + name);
  if (H5Tget_class(ft) != H5T_STRING) throw H5Error("HDF5: attribute " + name + " is not a string");
  if (H5Tis_variable_str(ft) > 0) {
    Handle mt(H5Tcopy(H5T_C_S1));
    H5Tset_size(mt, H5T_VARIABLE);
    H5Tset_cset(mt, H5Tget_cset(ft));
    char* p = nullptr;
    if (H5Aread(a, mt, &p) < 0) throw H5Error("HDF5: cannot read attribute " + name);
    std::string out = p ? p : "";
    H5free_memory(p);
    return out;
  }
  const size_t n = H5Tget_size(ft);
  std::string out(n, '\0');
  Handle mt(H5Tcopy(H5T_C_S1));
  H5Tset_size(mt, n);
  if (H5Aread(a, mt, out.data()) < 0) throw H5Error("HDF5: cannot read attribute " + name);
  out.resize(out.find('\0') == std::string::npos ? n : out.find('\0'));
  return out;
}

/// A scalar string dataset.
inline std::string read_string(hid_t loc, const std::string& path) {
  Handle d(H5Dopen2(loc, path.c_str(), H5P_DEFAULT), "dataset " + path);
  Handle ft(H5Dget_type(d), "type of " + path);
  Handle mt(H5Tcopy(H5T_C_S1));
  H5Tset_size(mt, H5T_VARIABLE);
  H5Tset_cset(mt, H5Tget_cset(ft));
  if (H5Tis_variable_str(ft) <= 0) throw H5Error("HDF5: " + path + " is not a variable-length string");
  char* p = nullptr;
  if (H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, &p) < 0) throw H5Error("HDF5: cannot read " + path);
  std::string out = p ? p : "";
  H5free_memory(p);
  return out;
}

// ---------------------------------------------------------------------------- writing
// Every HDF5 call on the write path is checked: a failure throws H5Error with the system's reason.
inline Handle vlen_string_type() {
  Handle t(H5Tcopy(H5T_C_S1), "string type");
  check(H5Tset_size(t, H5T_VARIABLE), "making a string type");
  check(H5Tset_cset(t, H5T_CSET_UTF8), "making a string type");
  return t;
}

inline void write_attr_string(hid_t obj, const std::string& name, const std::string& value) {
  Handle t = vlen_string_type();
  Handle s(H5Screate(H5S_SCALAR), "dataspace");
  if (H5Aexists(obj, name.c_str()) > 0) check(H5Adelete(obj, name.c_str()), "replacing attribute " + name);
  Handle a(H5Acreate2(obj, name.c_str(), t, s, H5P_DEFAULT, H5P_DEFAULT), "attribute " + name);
  const char* p = value.c_str();
  check(H5Awrite(a, t, &p), "writing attribute " + name);
}

inline void write_attr_strings(hid_t obj, const std::string& name, const std::vector<std::string>& v) {
  Handle t = vlen_string_type();
  const hsize_t n = v.size();
  Handle s(H5Screate_simple(1, &n, nullptr), "dataspace");
  if (H5Aexists(obj, name.c_str()) > 0) check(H5Adelete(obj, name.c_str()), "replacing attribute " + name);
  Handle a(H5Acreate2(obj, name.c_str(), t, s, H5P_DEFAULT, H5P_DEFAULT), "attribute " + name);
  std::vector<const char*> p;
  for (const auto& x : v) p.push_back(x.c_str());
  check(H5Awrite(a, t, p.data()), "writing attribute " + name);
}

template <class T>
void write_attr(hid_t obj, const std::string& name, const std::vector<T>& v, bool scalar = false) {
  const hsize_t n = v.size();
  Handle s(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), "dataspace");
  if (H5Aexists(obj, name.c_str()) > 0) check(H5Adelete(obj, name.c_str()), "replacing attribute " + name);
  Handle a(H5Acreate2(obj, name.c_str(), file_type<T>(), s, H5P_DEFAULT, H5P_DEFAULT),
           "attribute " + name);
  check(H5Awrite(a, native_type<T>(), v.data()), "writing attribute " + name);
}

template <class T>
void write_attr(hid_t obj, const std::string& name, T value) {
  write_attr<T>(obj, name, std::vector<T>{value}, true);
}

inline void write_string_dataset(hid_t loc, const std::string& name, const std::string& value) {
  Handle t = vlen_string_type();
  Handle s(H5Screate(H5S_SCALAR), "dataspace");
  Handle d(H5Dcreate2(loc, name.c_str(), t, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "dataset " + name);
  const char* p = value.c_str();
  check(H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, &p), "writing " + name);
}

/// A fixed dataset of shape (n) or (n, cols).
template <class T>
Handle write_dataset(hid_t loc, const std::string& name, const std::vector<T>& v, hsize_t cols = 0,
                     const std::string& unit = "") {
  hsize_t dims[2] = {cols ? v.size() / cols : v.size(), cols};
  Handle s(H5Screate_simple(cols ? 2 : 1, dims, nullptr), "dataspace");
  Handle d(H5Dcreate2(loc, name.c_str(), file_type<T>(), s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
           "dataset " + name);
  if (!v.empty()) check(H5Dwrite(d, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "writing " + name);
  if (!unit.empty()) write_attr_string(d, "unit", unit);
  return d;
}

inline Handle create_group(hid_t loc, const std::string& name) {
  return Handle(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "group " + name);
}

inline Handle open_group(hid_t loc, const std::string& name) {
  return Handle(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), "group " + name);
}

inline Handle open_dataset(hid_t loc, const std::string& name) {
  return Handle(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "dataset " + name);
}

/// An extendible dataset of shape (0, inner...) growing along its first axis.
/// `inner_chunk` > 0 caps the chunk along the first inner axis (grains), as the Python writer does.
inline Handle create_extendible(hid_t loc, const std::string& name, hid_t type,
                                const std::vector<hsize_t>& inner, hsize_t chunk_rows, bool compress,
                                const std::string& unit = "", hsize_t inner_chunk = 0) {
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{chunk_rows};
  for (size_t q = 0; q < inner.size(); ++q) {
    dims.push_back(inner[q]);
    maxdims.push_back(inner[q]);
    chunk.push_back(q == 0 && inner_chunk > 0 ? std::min(inner_chunk, std::max<hsize_t>(1, inner[q])) : std::max<hsize_t>(1, inner[q]));
  }
  Handle s(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxdims.data()), "dataspace");
  Handle p(H5Pcreate(H5P_DATASET_CREATE), "property list");
  check(H5Pset_chunk(p, static_cast<int>(chunk.size()), chunk.data()), "setting chunks of " + name);
  if (compress) {
    check(H5Pset_shuffle(p), "setting the shuffle filter of " + name);
    check(H5Pset_deflate(p, 1), "setting the gzip filter of " + name);
  }
  Handle d(H5Dcreate2(loc, name.c_str(), type, s, H5P_DEFAULT, p, H5P_DEFAULT), "dataset " + name);
  if (!unit.empty()) write_attr_string(d, "unit", unit);
  return d;
}

/// The length of a dataset along its first axis.
inline hsize_t rows_of(hid_t d) {
  Handle s(H5Dget_space(d), "dataspace");
  const int rank = H5Sget_simple_extent_ndims(s);
  if (rank < 1) return 0;
  std::vector<hsize_t> dims(rank);
  H5Sget_simple_extent_dims(s, dims.data(), nullptr);
  return dims[0];
}

/// Sets the length of an extendible dataset along its first axis (a counted write operation).
inline void set_rows(hid_t d, hsize_t rows) {
  Handle s(H5Dget_space(d), "dataspace");
  const int rank = H5Sget_simple_extent_ndims(s);
  std::vector<hsize_t> dims(rank);
  H5Sget_simple_extent_dims(s, dims.data(), nullptr);
  dims[0] = rows;
  write_op("extend", d);
  check(H5Dset_extent(d, dims.data()), "resizing a dataset");
}

/// Writes rows [row, row + rows) of an extendible dataset (growing it as needed); `data` holds
/// rows × (elements per row) values.
template <class T>
void write_rows(hid_t d, hsize_t row, hsize_t rows, const T* data) {
  Handle s(H5Dget_space(d), "dataspace");
  const int rank = H5Sget_simple_extent_ndims(s);
  std::vector<hsize_t> dims(rank);
  H5Sget_simple_extent_dims(s, dims.data(), nullptr);
  if (dims[0] < row + rows) {
    dims[0] = row + rows;
    write_op("extend", d);
    check(H5Dset_extent(d, dims.data()), "extending a dataset");
  }
  if (rows == 0) return;
  Handle fs(H5Dget_space(d), "dataspace");
  std::vector<hsize_t> start(rank, 0), count(dims);
  start[0] = row;
  count[0] = rows;
  check(H5Sselect_hyperslab(fs, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr), "selecting rows");
  Handle ms(H5Screate_simple(rank, count.data(), nullptr), "dataspace");
  write_op("write", d);
  check(H5Dwrite(d, native_type<T>(), ms, fs, H5P_DEFAULT, data), "writing rows");
}

/// Writes single elements at the given (increasing) rows of a 1-D dataset.
template <class T>
void write_points(hid_t d, const std::vector<hsize_t>& rows, const std::vector<T>& values) {
  if (rows.empty()) return;
  Handle fs(H5Dget_space(d), "dataspace");
  check(H5Sselect_elements(fs, H5S_SELECT_SET, rows.size(), rows.data()), "selecting elements");
  const hsize_t n = rows.size();
  Handle ms(H5Screate_simple(1, &n, nullptr), "dataspace");
  write_op("write", d);
  check(H5Dwrite(d, native_type<T>(), ms, fs, H5P_DEFAULT, values.data()), "writing elements");
}

/// Writes a whole (small, fixed) dataset in one call (a counted write operation).
template <class T>
void overwrite(hid_t d, const std::vector<T>& values) {
  write_op("write", d);
  check(H5Dwrite(d, native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "writing a dataset");
}

}  // namespace floes::app
