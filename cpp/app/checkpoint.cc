#include "checkpoint.h"

#include "hdf5_util.h"

#include "floes/io/State.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

namespace floes::app {

namespace {

std::vector<std::string> root_links(hid_t f) {
  std::vector<std::string> names;
  H5Literate(
      f, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info_t*, void* op) -> herr_t {
        static_cast<std::vector<std::string>*>(op)->push_back(name);
        return 0;
      },
      &names);
  return names;
}

void write_state(hid_t f, Simulation& sim) {
  const StateArrays st = capture_state(sim);
  Handle g = create_group(f, "state");
  for (const auto& [name, kind] : state_fields()) {
    switch (kind) {
      case StateKind::F64: write_dataset(g, name, st.f64.at(name)); break;
      case StateKind::I64: write_dataset(g, name, st.i64.at(name)); break;
      case StateKind::I32: write_dataset(g, name, st.i32.at(name)); break;
      case StateKind::U8: write_dataset(g, name, st.u8.at(name)); break;
      case StateKind::I8: write_dataset(g, name, st.i8.at(name)); break;
      case StateKind::U64: write_dataset(g, name, st.u64.at(name)); break;
    }
  }
  write_attr<std::uint64_t>(g, "rng_state", st.rng_state);
  write_attr<std::int64_t>(g, "step", st.step);
}

}  // namespace

void write_checkpoint(const std::string& source, const std::string& path, Simulation& sim,
                      const std::string& output_abs, const std::string& path_abs) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const auto slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const std::string tmp = cat(dir, ".", name, ".", static_cast<long long>(getpid()), ".tmp");
  bool before = false;
  if (FILE* probe = std::fopen(path.c_str(), "rb")) {
    before = true;
    std::fclose(probe);
  }
  try {
    {
      Handle src(H5Fopen(source.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "prepared case " + source);
      const std::int64_t format = read_attr<std::int64_t>(src, "floes_format");
      Handle fapl(H5Pcreate(H5P_FILE_ACCESS), "file access list");
      check(H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110), "setting the file format");
      Handle f(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), "checkpoint " + tmp);
      struct LetGoOnError {  // a failed file is closed without writing more (hdf5_util.h)
        hid_t id;
        bool done = false;
        ~LetGoOnError() {
          if (!done) point_at_dev_null(id);
        }
      } guard{f.get()};
      write_attr_string(f, "floes_kind", "prepared-case");
      write_attr<std::int64_t>(f, "floes_format", format);
      for (const auto& link : root_links(src))
        if (link != "state")
          check(H5Ocopy(src, link.c_str(), f, link.c_str(), H5P_DEFAULT, H5P_DEFAULT), "copying " + link + "/");
      write_state(f, sim);
      write_attr<std::int64_t>(f, "floes_sim_checkpoint", 1);
      write_attr<std::int64_t>(f, "checkpoint_step", sim.step());
      write_attr<double>(f, "checkpoint_time", sim.time());
      write_attr_string(f, "checkpoint_output", output_abs);
      write_attr_string(f, "checkpoint_path", path_abs);
      write_op("flush", -1);
      check(H5Fflush(f, H5F_SCOPE_GLOBAL), "flushing the checkpoint");
      guard.done = true;
      const hid_t id = f.detach();
      check(H5Fclose(id), "closing the checkpoint");
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
      const int code = errno;
      throw H5Error("rename", cat(std::strerror(code), " [Errno ", code, "]"));
    }
  } catch (const H5Error& e) {
    std::remove(tmp.c_str());
    char t[64];
    std::snprintf(t, sizeof(t), "%g", sim.time());
    throw CheckpointFailed(cat("checkpoint ", path, ": writing the state at step ", sim.step(), " (t = ", t,
                               " s) failed: ", e.reason().empty() ? e.what() : e.reason(), "; ",
                               before ? "the previous checkpoint there is intact" : "none was there"));
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
}

}  // namespace floes::app
