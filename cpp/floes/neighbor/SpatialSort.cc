#include "floes/neighbor/SpatialSort.h"

#include <algorithm>
#include <cstdint>
#include <numeric>

namespace floes {

namespace {
std::uint32_t spread_bits(std::uint32_t v) {  // 16 bits -> every other bit of 32
  v &= 0xffff;
  v = (v | (v << 8)) & 0x00ff00ff;
  v = (v | (v << 4)) & 0x0f0f0f0f;
  v = (v | (v << 2)) & 0x33333333;
  v = (v | (v << 1)) & 0x55555555;
  return v;
}
}  // namespace

std::vector<Index> morton_order(const Grains& g) {
  const size_t n = g.size();
  std::vector<Index> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (n == 0) return order;
  double lo[2] = {g.x[0], g.y[0]}, hi[2] = {lo[0], lo[1]};
  for (size_t i = 0; i < n; ++i) {
    lo[0] = std::min(lo[0], g.x[i]);
    hi[0] = std::max(hi[0], g.x[i]);
    lo[1] = std::min(lo[1], g.y[i]);
    hi[1] = std::max(hi[1], g.y[i]);
  }
  std::vector<std::uint64_t> key(n);
  for (size_t i = 0; i < n; ++i) {
    const double sx = hi[0] > lo[0] ? (g.x[i] - lo[0]) / (hi[0] - lo[0]) : 0.0;
    const double sy = hi[1] > lo[1] ? (g.y[i] - lo[1]) / (hi[1] - lo[1]) : 0.0;
    const auto qx = static_cast<std::uint32_t>(std::min(65535.0, sx * 65535.0));
    const auto qy = static_cast<std::uint32_t>(std::min(65535.0, sy * 65535.0));
    key[i] = (static_cast<std::uint64_t>(spread_bits(qx) | (spread_bits(qy) << 1)) << 32) |
             static_cast<std::uint64_t>(g.id[i]);
  }
  std::sort(order.begin(), order.end(), [&](Index a, Index b) { return key[a] < key[b]; });
  return order;
}

}  // namespace floes
