// Verlet lists with a skin (docs/model.md §8): every grain pair (and grain-wall pair) closer than the
// contact distance plus the skin, rebuilt only when some grain or wall has moved more than half
// the skin since the last build. Each pair carries its contact history (the tangential spring
// xi), keyed by grain ids so that it survives rebuilds and re-sorting.
#pragma once

#include "floes/neighbor/CellList.h"
#include "floes/state/Allocators.h"
#include "floes/state/Walls.h"

#include <cstdint>
#include <utility>
#include <vector>

namespace floes {

/// Contact histories by id: (id_a << 32 | id_b) -> xi for grain pairs with id_a < id_b, and
/// (grain id << 32 | wall index) -> xi for wall pairs. Sorted by key.
using HistoryTable = std::vector<std::pair<std::uint64_t, double>>;

/// Per-grain lists of pair entries (pair index << 1 | role) in a fixed order: the gather side of
/// pair-first-then-gather (docs/model.md §8). 32-bit (4 bytes an entry, half the memory and the
/// traffic of 64-bit ones): at most kMaxGatherPairs pairs per list.
struct GatherIndex {
  using Entry = std::int32_t;
  std::vector<Entry, CacheAligned<Entry>> offsets;  // N + 1
  std::vector<Entry, CacheAligned<Entry>> entries;  // pair << 1 | role (0: the grain is a)
};
constexpr std::int64_t kMaxGatherPairs = (std::int64_t{1} << 30) - 1;

/// Grain-grain candidate pairs and their per-pair results.
struct ContactPairs {
  // streamed by the contact loop at the same index: staggered (Allocators.h)
  StaggeredVector<Index> a, b;          // storage positions; id[a] < id[b]
  StaggeredVector<double> xi;           // tangential spring history along t [m]
  StaggeredVector<std::uint8_t> on;     // touching in the latest evaluation
  StaggeredVector<double> fx, fy;       // force on a [N]
  StaggeredVector<double> ta, tb;       // z-torque on a and on b [N m]
  GatherIndex gather;

  size_t size() const { return a.size(); }
  void resize(size_t n);
  size_t bytes() const;
};

/// Grain-wall candidate pairs and their results.
struct WallPairs {
  std::vector<Index> grain;
  std::vector<int> wall;
  std::vector<double> xi;
  std::vector<std::uint8_t> on;
  std::vector<double> fx, fy, tz;  // force and z-torque on the grain
  GatherIndex gather;

  size_t size() const { return grain.size(); }
  void resize(size_t n);
};

class VerletList {
 public:
  double skin = 0.0;  // [m]

  /// Positions at the last build (null before the first) and the walls' part of the rule.
  const double* x0(size_t n) const { return x0_.size() == n ? x0_.data() : nullptr; }
  const double* y0(size_t n) const { return y0_.size() == n ? y0_.data() : nullptr; }
  bool walls_moved(const std::vector<Wall>& walls, double time) const;

  /// True when some grain (or wall) moved more than skin/2 since the last build.
  bool needs_rebuild(const Grains& g, const Box& box, const std::vector<Wall>& walls,
                     double time) const;

  /// Rebuilds both pair lists from the cell list, keeping histories from `history`.
  void build(const Grains& g, const Box& box, const CellList& cells, const std::vector<Wall>& walls,
             double time, const HistoryTable& history, const HistoryTable& wall_history);

  /// Histories of touching pairs, by id (to be carried over a rebuild or re-sort).
  HistoryTable contact_history(const Grains& g) const;
  HistoryTable wall_history(const Grains& g) const;

  ContactPairs contacts;
  WallPairs wall_pairs;
  size_t builds = 0;

 private:
  GrainArray<double> x0_, y0_;
  double t0_ = 0.0;
};

/// Key helpers.
inline std::uint64_t pair_key(Id a, Id b) {
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
}
double lookup(const HistoryTable& table, std::uint64_t key);

/// Builds per-grain gather lists: for each grain its pairs, sorted by the partner's id (walls:
/// by wall index), so sums do not depend on storage order or on the pair list.
void build_gather(size_t n_grains, size_t n_pairs, const Index* a, const Index* b,
                  const std::vector<Id>& partner_key_a, const std::vector<Id>& partner_key_b,
                  GatherIndex& out);

}  // namespace floes
