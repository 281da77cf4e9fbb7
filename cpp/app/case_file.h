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
};

/// Reads a prepared case and builds its simulation (configuration through the C++ API, then the
/// stored state). Throws ParameterError for a file that is not a prepared case or holds forcing
/// this build cannot apply, H5Error for unreadable files.
PreparedCase load_prepared_case(const std::string& path);

}  // namespace floes::app
