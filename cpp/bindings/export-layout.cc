// floes._core.h5md_layout: the H5MD layout of outputs (floes/io/H5mdLayout.h) for the Python writer
// (python/floes/io/h5md.py) and the docs, so that both writers follow one description.
#include "bindings/exports.h"

#include "floes/io/H5mdLayout.h"

#include <algorithm>

namespace py = pybind11;

namespace floes::bindings {

namespace {
py::tuple as_tuple(const std::vector<std::int64_t>& v) {
  py::tuple t(v.size());
  for (size_t q = 0; q < v.size(); ++q) t[q] = v[q];
  return t;
}

py::tuple symbolic_shape(const std::array<int, 3>& shape) {
  py::list out;
  for (int s : shape) {
    if (s == 0) break;
    if (s == h5md::kN) out.append("N");
    else if (s == h5md::kK) out.append("K");
    else out.append(s);
  }
  return py::tuple(out);
}
}  // namespace

void export_layout(py::module_& m) {
  m.def(
      "h5md_layout",
      []() {
        py::list datasets, attributes;
        for (const auto& d : h5md::kDatasets) {
          py::dict e;
          e["path"] = d.path;
          e["name"] = d.name;
          e["role"] = h5md::role_name(d.role);
          e["dtype"] = d.dtype;
          e["shape"] = symbolic_shape(d.shape);
          e["unit"] = d.unit;
          e["when"] = h5md::when_name(d.when);
          e["provenance"] = d.provenance;
          e["compressed"] = h5md::compressed(d);
          e["extendible"] = h5md::extendible(d);
          e["links_clock"] = h5md::links_clock(d);
          e["description"] = d.description;
          datasets.append(e);
        }
        for (const auto& a : h5md::kAttributes) {
          py::dict e;
          e["path"] = a.path;
          e["name"] = a.name;
          e["dtype"] = a.dtype;
          e["size"] = a.size == h5md::kK ? py::object(py::str("K")) : py::object(py::int_(a.size));
          e["when"] = h5md::when_name(a.when);
          e["provenance"] = a.provenance;
          e["description"] = a.description;
          attributes.append(e);
        }
        py::dict out;
        out["datasets"] = datasets;
        out["attributes"] = attributes;
        out["version"] = py::make_tuple(h5md::kVersion[0], h5md::kVersion[1]);
        out["format"] = h5md::kFormat;
        out["gzip_level"] = h5md::kGzipLevel;
        out["page_bytes"] = h5md::kPageBytes;
        out["commit_path"] = h5md::kCommitPath;
        out["commit_columns"] = py::make_tuple(h5md::kCommitColumns[0], h5md::kCommitColumns[1],
                                               h5md::kCommitColumns[2]);
        return out;
      },
      "The H5MD layout of outputs (floes/io/H5mdLayout.h): a dict of datasets (each a dict of path, "
      "name, role, dtype, shape per frame or row with 'N' grains and 'K' grains of a group, unit, "
      "when, provenance, compressed, extendible, links_clock, description), attributes (path, "
      "name, dtype, size, when, provenance, description), version, format, gzip_level, page_bytes, commit_path and commit_columns.");
  m.def(
      "h5md_shape",
      [](const std::string& path, std::int64_t n, std::int64_t k) {
        const auto& d = h5md::dataset(path);
        return py::make_tuple(as_tuple(h5md::initial_shape(d, n, k)), as_tuple(h5md::frame_shape(d, n, k)),
                              h5md::chunks(d, n, k).empty() ? py::object(py::none())
                                                            : py::object(as_tuple(h5md::chunks(d, n, k))));
      },
      py::arg("path"), py::arg("n"), py::arg("k") = 0,
      "(shape at creation, shape of a frame or row, chunks or None) of the layout's dataset `path` "
      "with n grains and k grains of the group.");
  m.def(
      "h5md_volume_average",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> sigma,
         py::array_t<double, py::array::c_style | py::array::forcecast> radius,
         py::array_t<double, py::array::c_style | py::array::forcecast> thickness) {
        const auto n = static_cast<std::size_t>(radius.size());
        if (sigma.size() != static_cast<py::ssize_t>(4 * n) || thickness.size() != radius.size() || n == 0)
          throw py::value_error("h5md_volume_average: sigma (N, 2, 2), radius (N,), thickness (N,), N > 0");
        const auto a = h5md::volume_average(radius.data(), thickness.data(), sigma.data(), n);
        py::array_t<double> out({2, 2});
        std::copy(a.begin(), a.end(), out.mutable_data());
        return out;
      },
      py::arg("sigma"), py::arg("radius"), py::arg("thickness"),
      "The volume-weighted mean stress (2, 2) [Pa] of per-grain tensors sigma (N, 2, 2) by id, "
      "V_i = pi r_i^2 h_i, summed in id order: the observables stress* of both writers.");
  m.def("h5md_sanitize", &h5md::sanitize, py::arg("label"),
        "A prescribed group's label as an HDF5 name (letters, digits, '-', '_', '.'; the rest '_').");
}

}  // namespace floes::bindings
