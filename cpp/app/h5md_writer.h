// The H5MD output of floes-sim: the same layout and the same kill safety as the Python writer
// (python/floes/io/h5md.py, docs/output.md "Kill safety and appending"): SWMR, a commit record
// /floes/committed rewritten only after each frame is flushed whole, new files made under a
// temporary name and renamed once their header, tables and record are on disk, appending that
// drops the frames after the simulation's step. A failed write stops the output with one
// OutputFailed and lets go of the file without writing more to it. Compiled only with
// FLOES_HAVE_HDF5.
#pragma once

#include "case_file.h"
#include "hdf5_util.h"

#include "floes/io/H5mdLayout.h"

#include <stdexcept>
#include <string>
#include <vector>

namespace floes::app {

/// A write of the output failed; the message names the file, what failed (the frame), the
/// system's reason and what the file holds ("out.h5 holds frames 0..13 (...)").
class OutputFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Opens an existing floes file read-write, also one whose writer was killed (clears the
/// superblock's open-for-write flags, as `h5clear -s`) or stopped by a full disk (restores the
/// length its metadata records, as `h5clear --increment`; the missing end reads as zeros).
hid_t open_for_append(const std::string& path);

class H5mdWriter {
 public:
  /// Creates `path` (replacing it: the caller checked that it may) with the fixed grain
  /// properties, the parameters copied from the prepared case `case_path`, empty series, the
  /// tables and the commit record; or, with `append` and an existing `path`, continues it (frames
  /// after the simulation's step dropped, the tables made to match the simulation).
  /// Throws OutputFailed (a write failed), ParameterError (a file that cannot be appended to).
  H5mdWriter(const std::string& path, const std::string& case_path, Simulation& sim,
             const RunSettings& run, bool append);
  ~H5mdWriter();
  H5mdWriter(const H5mdWriter&) = delete;
  H5mdWriter& operator=(const H5mdWriter&) = delete;

  /// Is a frame due at this step (the multiples of run.period)?
  bool due(std::int64_t step) const { return step % period_ == 0; }
  /// The first step after `step` at which a frame is due.
  std::int64_t next_after(std::int64_t step) const { return (step / period_ + 1) * period_; }
  /// Appends the current state as frame k: writes it, flushes, counts it in the commit record,
  /// flushes again. Throws OutputFailed.
  void write(Simulation& sim);
  /// Flushes and closes the file (a plain reader then opens it). Throws OutputFailed.
  void close();
  /// Frames in the file (complete ones, after a failure).
  std::int64_t frames() const { return frames_; }
  std::int64_t last_step() const { return last_step_; }
  /// What the file holds complete, in words (for messages).
  std::string holds() const;
  const std::string& path() const { return path_; }

 private:
  /// One dataset of the layout (floes/io/H5mdLayout.h) that this output holds: its entry, its
  /// path and name with "<group>" resolved, the index of its prescribed group (-1 none).
  struct Active {
    const h5md::Dataset* spec;
    std::string path, name;
    int group = -1;
  };
  std::vector<Active> active(const Simulation& sim) const;
  void create(const std::string& file, const std::string& case_path, Simulation& sim);
  void open_append(Simulation& sim);
  void make_commit_record();
  void commit(std::int64_t frames);
  void sync_bonds(Simulation& sim);
  Handle& ds(const std::string& path);  // an open dataset of the layout, by path
  [[noreturn]] void fail(const std::string& reason, const std::string& what);
  void abandon();
  void close_datasets();  // the dataset handles, before the file
  void release();

  std::string path_;
  Handle file_;
  Handle step_, time_, commit_;
  std::vector<Active> series_;                            // the series this output writes, in order
  struct Open {
    std::string path;  // "<group>" resolved
    const h5md::Dataset* spec;
    Handle h;
  };
  std::vector<Open> open_;  // the open datasets of the layout
  RunSettings run_;
  std::int64_t period_ = 1;
  std::int64_t frames_ = 0;
  std::int64_t last_step_ = -1;
  double last_time_ = 0;
  size_t n_bonds_ = 0, n_failures_ = 0;
  double prev_time_ = 0;
  std::int64_t prev_failures_ = 0;
  bool have_prev_ = false;
};

}  // namespace floes::app
