// The complete dynamic state of a Simulation as named flat arrays (docs/model.md §8): what a checkpoint
// or a prepared case stores, and what restores a run bitwise onto a simulation rebuilt from the
// same configuration with the same grains. Configuration (options, box, materials, bond types,
// walls, forcing, prescribed groups, schedules) is not part of it. One definition serves the
// Python binding (get_state/set_state) and floes-sim's case reader.
#pragma once

#include "floes/Simulation.h"

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace floes {

struct StateArrays {
  std::map<std::string, std::vector<double>> f64;
  std::map<std::string, std::vector<std::int64_t>> i64;
  std::map<std::string, std::vector<std::int32_t>> i32;
  std::map<std::string, std::vector<std::uint8_t>> u8;
  std::map<std::string, std::vector<std::int8_t>> i8;
  std::map<std::string, std::vector<std::uint64_t>> u64;
  std::uint64_t rng_state = 0;
  std::int64_t step = 0;
};

enum class StateKind { F64, I64, I32, U8, I8, U64 };

/// Every array of the state: its name and element type (grains are stored by id).
const std::vector<std::pair<std::string, StateKind>>& state_fields();

/// The simulation's state (forces evaluated first if they are not valid).
StateArrays capture_state(Simulation& s);

/// Puts a state back (sizes and ids checked, ParameterError naming the array otherwise).
void apply_state(Simulation& s, const StateArrays& st);

}  // namespace floes
