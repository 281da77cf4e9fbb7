// Cell lists over the grains (docs/model.md §8): a uniform grid with cells at least one cutoff wide,
// periodic along periodic axes, clamped at the bounding box along open ones.
#pragma once

#include "floes/state/Box.h"
#include "floes/state/Grains.h"

#include <vector>

namespace floes {

class CellList {
 public:
  /// Bins the grains into cells of side >= cell_size [m].
  void build(const Grains& g, const Box& box, double cell_size);

  int nx() const { return n_[0]; }
  int ny() const { return n_[1]; }
  int cell_x(double x) const { return coord(0, x); }
  int cell_y(double y) const { return coord(1, y); }
  /// The distinct cells of the 3x3 stencil around (cx, cy); returns their count (<= 9).
  int stencil(int cx, int cy, int out[9]) const;
  /// Grains of cell c: items()[begin(c) .. begin(c + 1)).
  Index begin(int c) const { return start_[c]; }
  const std::vector<Index>& items() const { return items_; }

 private:
  int coord(int k, double v) const {
    int c = static_cast<int>(std::floor((v - origin_[k]) / size_[k]));
    return c < 0 ? 0 : (c >= n_[k] ? n_[k] - 1 : c);
  }
  int n_[2] = {1, 1};
  double origin_[2] = {0, 0};
  double size_[2] = {1, 1};
  bool periodic_[2] = {false, false};
  std::vector<Index> start_, items_, cell_of_;
};

}  // namespace floes
