#include "floes/neighbor/SpatialSort.h"

#include "floes/common.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

namespace floes {

std::vector<Index> row_order(const Grains& g, double row) {
  const size_t n = g.size();
  std::vector<Index> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (n == 0) return order;
  require(row > 0.0 && std::isfinite(row), cat("row_order: row = ", row, " m; it must be > 0"));
  double lo[2] = {g.x[0], g.y[0]}, hi[2] = {lo[0], lo[1]};
  for (size_t i = 0; i < n; ++i) {
    lo[0] = std::min(lo[0], g.x[i]);
    hi[0] = std::max(hi[0], g.x[i]);
    lo[1] = std::min(lo[1], g.y[i]);
    hi[1] = std::max(hi[1], g.y[i]);
  }
  // rows along the shorter side (across), following each other along the longer one
  const int across = (hi[0] - lo[0]) <= (hi[1] - lo[1]) ? 0 : 1, along = 1 - across;
  const double band = kRowsPerBand * row;
  struct Key {
    std::int64_t band, row;
    double pos;
    Id id;
  };
  std::vector<Key> key(n);
  const double* c[2] = {g.x.data(), g.y.data()};
  for (size_t i = 0; i < n; ++i) {
    const double u = c[across][i] - lo[across], v = c[along][i] - lo[along];
    key[i] = Key{static_cast<std::int64_t>(u / band), static_cast<std::int64_t>(v / row), u,
                 g.id[i]};
  }
  std::sort(order.begin(), order.end(), [&](Index p, Index q) {
    const Key &a = key[p], &b = key[q];
    if (a.band != b.band) return a.band < b.band;
    if (a.row != b.row) return a.row < b.row;
    if (a.pos != b.pos) return a.pos < b.pos;
    return a.id < b.id;
  });
  return order;
}

}  // namespace floes
