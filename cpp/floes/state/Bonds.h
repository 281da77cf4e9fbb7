// Bonds: parallel bonds between grain pairs, by grain ids (docs/model.md §4). Structure of arrays.
// Broken bonds stay (intact = 0) with their last state and failure record (docs/model.md §9.6).
//
// Two orders. The bond table (sim.bonds, the outputs, checkpoints, the failures' `bond`) lists
// the bonds by row, in the order they were made; the arrays here hold them in the order of the
// grains' storage (by the storage positions of their two grains, refreshed after each re-sort),
// so that the bond loop and the gather walk memory nearly in order. `row[p]` is the table row of
// the bond stored at p, `stored[r]` where row r is stored; `table(column)` gives a column in
// the table's order.
#pragma once

#include "floes/neighbor/VerletList.h"
#include "floes/state/Allocators.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

namespace floes {

enum class FailureMode : std::int8_t { None = 0, Tension = 1, Compression = 2, Shear = 3 };

/// A bond's results in the plane (Bonds::result): the force on i [N], the z-moments on i and
/// on j [N m].
enum BondResult : int { kFx, kFy, kMiz, kMjz, kBondResults };
/// A bond's moments about the horizontal axes (Bonds::tilt_result): on i and on j [N m].
enum BondTiltResult : int { kMix, kMiy, kMjx, kMjy, kTiltResults };

/// A column of the bond table whose rows come in runs of one value, by row: the creation time
/// (bonds are made in batches: the sample's bonding, each scheduled bonding). One (first row,
/// value) per run instead of a double per bond; values are compared bitwise.
class RowRuns {
 public:
  /// Appends the next row.
  void push_back(double v) {
    if (value_.empty() || !same_bits(value_.back(), v)) {
      first_.push_back(static_cast<std::int64_t>(n_));
      value_.push_back(v);
    }
    ++n_;
  }
  /// The value of row r (0 <= r < size()).
  double operator[](size_t r) const { return value_[run_of(r)]; }
  /// Rows r0 <= r < r1.
  std::vector<double> rows(size_t r0, size_t r1) const {
    std::vector<double> out;
    out.reserve(r1 > r0 ? r1 - r0 : 0);
    if (r0 >= r1) return out;
    size_t k = run_of(r0);
    for (size_t r = r0; r < r1; ++r) {
      while (k + 1 < first_.size() && static_cast<std::int64_t>(r) >= first_[k + 1]) ++k;
      out.push_back(value_[k]);
    }
    return out;
  }
  size_t size() const { return n_; }
  size_t runs() const { return value_.size(); }
  size_t bytes() const {
    return first_.capacity() * sizeof(std::int64_t) + value_.capacity() * sizeof(double);
  }

 private:
  /// The run that holds row r (first_[0] is 0).
  size_t run_of(size_t r) const {
    const auto it = std::upper_bound(first_.begin(), first_.end(), static_cast<std::int64_t>(r));
    return static_cast<size_t>(it - first_.begin()) - 1;
  }
  static bool same_bits(double a, double b) {
    std::uint64_t x, y;
    std::memcpy(&x, &a, sizeof x);
    std::memcpy(&y, &b, sizeof y);
    return x == y;
  }
  std::vector<std::int64_t> first_;  // the first row of each run, increasing
  std::vector<double> value_;
  size_t n_ = 0;
};

/// A per-bond array the bond loop streams (see Staggered).
template <class T>
using BondArray = StaggeredVector<T>;

/// A grain id as a bond stores it: 32-bit, as the storage positions (Index) are, so that the
/// ids of a simulation's grains (0 .. N-1) always fit; Id elsewhere.
using BondEnd = std::int32_t;

struct Bonds {
  // identity (id_i < id_j) and fixed properties
  std::vector<BondEnd> i, j;
  std::vector<int> type;
  std::vector<double> h;        // bond thickness h_ij [m]
  RowRuns created;              // creation time [s], by table row (not storage position)
  // state in the co-rotating bond frame (docs/model.md §4)
  BondArray<double> fn, ft, fz;       // normal (+ compression), shear along t, vertical shear [N]
  BondArray<double> mtw, mbt, mbz;    // twist about n, bending about t, bending about z [N m]
  std::vector<std::uint8_t> intact;
  std::vector<double> failed;           // failure time [s] (NaN while intact)
  std::vector<std::int8_t> mode;        // FailureMode
  // per-bond results of the latest evaluation, a record of 32 bytes per bond (two to a cache
  // line: the gather reads a grain's bonds at nearby storage positions):
  // result[kBondResults * p + BondResult] and tilt_result[kTiltResults * p + BondTiltResult].
  // An in-plane evaluation (docs/design.md, "In-plane runs") writes and reads `result` only:
  // the moments about the horizontal axes are then +-0 and add nothing.
  std::vector<double, CacheAligned<double>> result, tilt_result;
  std::vector<std::int8_t> failing;            // mode of failure found in this step (0: none)
  // storage positions of i and j (refreshed after re-sorting) and the gather lists
  std::vector<Index> a, b;
  GatherIndex gather;
  // per-bond constants of Eqs. 11-21, precomputed with the storage positions (radii and h are
  // fixed): k_n S, k_t S, k_t J, k_n I_x, k_n I_z, 1/S, R/J, h/I_x, R/I_z, r_i/(r_i + r_j)
  BondArray<double> kSn, kSt, kJ, kIx, kIz, invS, RJ, hIx, RIz, lfrac;

  // the two orders (see the top of this file; 32-bit: fewer than 2^30 bonds, GatherIndex)
  std::vector<std::int32_t> row, stored;
  // Storage positions [live, size()) hold broken bonds only: BondForces::refresh() stores the
  // broken bonds after the intact ones, and the bond loop and the gather lists cover [0, live)
  // (bonds that broke since are skipped there by their intact flag), so that the bonds a
  // fracture broke cost nothing a step.
  size_t live = 0;

  size_t size() const { return i.size(); }
  /// Appends a bond (stored last, the table's next row).
  void add(Id gi, Id gj, int type, double h, double time);
  size_t intact_count() const;

  /// Rows r0 <= r < r1 of a per-bond column, in the table's order.
  template <class V>
  std::vector<typename V::value_type> table(const V& column, size_t r0, size_t r1) const {
    std::vector<typename V::value_type> out;
    out.reserve(r1 - r0);
    for (size_t r = r0; r < r1; ++r) out.push_back(column[stored[r]]);
    return out;
  }
  template <class V>
  std::vector<typename V::value_type> table(const V& column) const {
    return table(column, 0, size());
  }
  /// The grain ids i or j (a BondEnd column) in the table's order, as Id.
  std::vector<Id> id_table(const std::vector<BondEnd>& column) const {
    const std::vector<BondEnd> t = table(column);
    return std::vector<Id>(t.begin(), t.end());
  }

  /// Stores the bonds in a new order: the bond stored at order[q] moves to q (every per-bond
  /// array, its result record, row and stored follow; a, b, gather and the constants are the
  /// caller's to refresh).
  void reorder(const std::vector<size_t>& order);
};

}  // namespace floes
