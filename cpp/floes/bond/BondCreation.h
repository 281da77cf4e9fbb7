// Bond creation by neighbourhood (docs/model.md §4, Sect. 3.1): every pair whose gap d - r_i - r_j is
// below a threshold. Also the schedule of repeated bonding (refreezing).
#pragma once

#include "floes/state/Box.h"
#include "floes/state/Grains.h"

#include <utility>
#include <vector>

namespace floes {

/// All grain pairs (id_i < id_j) with gap below max_gap [m], sorted by (id_i, id_j).
std::vector<std::pair<Id, Id>> pairs_within_gap(const Grains& g, const Box& box, double max_gap);

struct BondingSchedule {
  double max_gap = 0.0;       // [m]
  int type = 0;               // bond type index
  double every = 0.0;         // interval [s] (> 0), or 0 with explicit times
  std::vector<double> at;     // explicit times [s], sorted
  std::int64_t done = 0;      // bondings performed so far

  /// The time of the next bonding [s] (infinite when none is left).
  double next_time() const;
};

}  // namespace floes
