// Prepared case files (written by `floes prepare`, layout in python/floes/io/prepared.py and
// docs/output.md): read them and build a floes::Simulation in exactly the state `floes run`
// starts from. Compiled only with FLOES_HAVE_HDF5.
#pragma once

#include "floes/Simulation.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace floes::app {

/// What floes-sim needs besides the simulation itself: the run and its output.
struct RunSettings {
  std::int64_t steps = 0;      // run length (total, from step 0)
  std::int64_t every = 0;      // a frame every this many steps (0: use interval)
  double interval = 0.0;       // a frame every this many seconds (0: use every)
  std::int64_t period = 0;     // steps between frames (from every or interval; frames at k period)
  // [checkpoint] of the case (run/checkpoint_*; prepared cases without them: none)
  std::int64_t checkpoint_period = 0;  // steps between periodic checkpoints (0: none)
  bool checkpoint_at_end = false;      // one at the end of the run
  std::string checkpoint_path;         // the case's checkpoint.path ("" : OUTPUT.ckpt.h5)
  std::vector<std::string> fields;  // per-grain series
  std::string stress;          // "" (none), "all", "bonds", "contacts"
  std::vector<std::string> group_labels;
  std::vector<std::vector<Id>> group_ids;
  std::string case_toml;       // provenance
  std::string creator_git;     // git revision of the floes that prepared the case
};

struct PreparedCase {
  std::unique_ptr<Simulation> sim;
  RunSettings run;
  // a checkpoint written by floes-sim (checkpoint.h): the output it wrote and its own path
  bool checkpoint = false;
  std::string checkpoint_output, checkpoint_path;
};

/// The steps of an interval [s] that must be a whole number m of steps of dt (to 1e-9 relative);
/// otherwise a ParameterError naming `key` and the nearest allowed intervals (as the Python
/// writer refuses them: frames at uneven steps).
std::int64_t interval_steps(double interval, double dt, const std::string& key);

/// Reads a prepared case and builds its simulation (configuration through the C++ API, then the
/// stored state). Throws ParameterError for a file that is not a prepared case (named: a case
/// file, a floes output, a file that is not HDF5 ...), that cannot be read, or holds forcing this
/// build cannot apply.
PreparedCase load_prepared_case(const std::string& path);

}  // namespace floes::app
