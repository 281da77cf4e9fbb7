#include "floes/neighbor/CellList.h"

#include <algorithm>
#include <limits>

namespace floes {

void CellList::build(const Grains& g, const Box& box, double cell_size) {
  const size_t n = g.size();
  double lo[2], hi[2];
  for (int k = 0; k < 2; ++k) {
    periodic_[k] = box.bounded && box.periodic[k];
    if (periodic_[k]) {
      lo[k] = box.lo[k];
      hi[k] = box.hi[k];
    } else {
      lo[k] = std::numeric_limits<double>::max();
      hi[k] = std::numeric_limits<double>::lowest();
      const auto& c = k == 0 ? g.x : g.y;
      for (size_t i = 0; i < n; ++i) {
        lo[k] = std::min(lo[k], c[i]);
        hi[k] = std::max(hi[k], c[i]);
      }
      if (n == 0) lo[k] = hi[k] = 0.0;
    }
  }
  // Cap the number of cells at a few per grain, so sparse unbounded systems stay cheap.
  double cs = cell_size;
  const double max_cells = 4.0 * static_cast<double>(n) + 16.0;
  for (;;) {
    double cells = 1.0;
    for (int k = 0; k < 2; ++k) cells *= std::max(1.0, std::floor((hi[k] - lo[k]) / cs));
    if (cells <= max_cells) break;
    cs *= 1.5;
  }
  for (int k = 0; k < 2; ++k) {
    const double w = hi[k] - lo[k];
    n_[k] = std::max(1, static_cast<int>(std::floor(w / cs)));
    origin_[k] = lo[k];
    size_[k] = periodic_[k] ? w / n_[k] : std::max(cs, w / n_[k]);
  }
  const int ncell = n_[0] * n_[1];
  start_.assign(ncell + 1, 0);
  cell_of_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const int c = coord(0, g.x[i]) + n_[0] * coord(1, g.y[i]);
    cell_of_[i] = c;
    ++start_[c + 1];
  }
  for (int c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
  items_.resize(n);
  std::vector<Index> fill(start_.begin(), start_.end() - 1);
  for (size_t i = 0; i < n; ++i) items_[fill[cell_of_[i]]++] = static_cast<Index>(i);
}

int CellList::stencil(int cx, int cy, int out[9]) const {
  int count = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    int y = cy + dy;
    if (y < 0 || y >= n_[1]) {
      if (!periodic_[1]) continue;
      y = (y + n_[1]) % n_[1];
    }
    for (int dx = -1; dx <= 1; ++dx) {
      int x = cx + dx;
      if (x < 0 || x >= n_[0]) {
        if (!periodic_[0]) continue;
        x = (x + n_[0]) % n_[0];
      }
      const int c = x + n_[0] * y;
      if (std::find(out, out + count, c) == out + count) out[count++] = c;
    }
  }
  return count;
}

}  // namespace floes
