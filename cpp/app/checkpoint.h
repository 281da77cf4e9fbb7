// floes-sim's checkpoints: a prepared case at a later step (docs/output.md, "Prepared cases"). A
// copy of the prepared case it runs with its state/ replaced by the current state (the layout
// case_file.cc reads, floes/io/State.h), marked as a checkpoint of floes-sim by root attributes
// (the step, the time, the output it writes, its own path). Compiled only with FLOES_HAVE_HDF5.
#pragma once

#include "floes/Simulation.h"

#include <stdexcept>
#include <string>

namespace floes::app {

/// Writing a checkpoint failed; the message names the file, the step and the reason, and says
/// that the previous checkpoint (if any) is intact.
class CheckpointFailed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes the checkpoint `path` of `sim`: everything of the prepared case `source` but state/
/// (copied), state/ from the simulation, and the attributes floes_sim_checkpoint = 1,
/// checkpoint_step, checkpoint_time [s], checkpoint_output and checkpoint_path (absolute paths).
/// Written to `.NAME.PID.tmp` in the same folder and renamed: a kill or a failed write leaves the
/// previous checkpoint intact. `source` may be `path` itself (a restart that checkpoints to the
/// file it started from).
void write_checkpoint(const std::string& source, const std::string& path, Simulation& sim,
                      const std::string& output_abs, const std::string& path_abs);

}  // namespace floes::app
