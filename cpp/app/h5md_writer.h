// The H5MD output of floes-sim: the same layout as the Python writer (python/floes/io/h5md.py,
// docs/output.md), SWMR with a flush per frame. Compiled only with FLOES_HAVE_HDF5.
#pragma once

#include "case_file.h"
#include "hdf5_util.h"

#include <string>
#include <vector>

namespace floes::app {

class H5mdWriter {
 public:
  /// Creates `path` (replacing it) with the fixed grain properties, the parameters copied from
  /// the prepared case `case_path`, and empty series.
  H5mdWriter(const std::string& path, const std::string& case_path, Simulation& sim,
             const RunSettings& run);
  ~H5mdWriter();
  H5mdWriter(const H5mdWriter&) = delete;
  H5mdWriter& operator=(const H5mdWriter&) = delete;

  /// Is a frame due at this step (every: the multiples; interval: round(k interval / dt))?
  bool due(std::int64_t step) const;
  /// The first step after `step` at which a frame is due.
  std::int64_t next_after(std::int64_t step) const;
  /// Appends the current state as a frame and flushes.
  void write(Simulation& sim);
  void close();
  std::int64_t frames() const { return frames_; }

 private:
  void sync_bonds(Simulation& sim);
  Handle file_;
  Handle step_, time_;
  std::vector<std::pair<std::string, Handle>> series_;  // field name -> value dataset
  Handle stress_;
  std::vector<std::pair<std::string, Handle>> obs_;     // observable name -> value dataset
  std::vector<Handle> reaction_;
  Handle bonds_, bond_type_, bond_h_, bond_created_, bond_failed_, bond_mode_;
  std::vector<std::pair<std::string, Handle>> failures_;
  RunSettings run_;
  double dt_;
  std::int64_t frames_ = 0;
  std::int64_t last_step_ = -1;
  size_t n_bonds_ = 0, n_failures_ = 0;
  double prev_time_ = 0;
  std::int64_t prev_failures_ = 0;
  bool have_prev_ = false;
};

}  // namespace floes::app
