#include "floes/bond/BondCreation.h"

#include "floes/Parameters.h"

#include "floes/neighbor/CellList.h"

#include <algorithm>
#include <limits>

namespace floes {

std::vector<std::pair<Id, Id>> pairs_within_gap(const Grains& g, const Box& box, double max_gap) {
  parameter("bonding", "max_gap").check(max_gap);  // the parameter table's range
  const size_t n = g.size();
  std::vector<std::pair<Id, Id>> out;
  if (n < 2) return out;
  double rmax = 0.0;
  for (double r : g.r) rmax = std::max(rmax, r);
  const double cutoff = 2.0 * rmax + max_gap;
  for (int k = 0; k < 2; ++k)
    require(!(box.bounded && box.periodic[k]) || box.length(k) >= 2.0 * cutoff,
            cat("max_gap = ", max_gap, " m is too large for the periodic box: its length along axis ",
                k, " (", box.length(k), " m) must be >= 2 (2 r_max + max_gap)"));
  CellList cells;
  cells.build(g, box, cutoff);
  const auto& items = cells.items();
  for (size_t i = 0; i < n; ++i) {
    int st[9];
    const int ns = cells.stencil(cells.cell_x(g.x[i]), cells.cell_y(g.y[i]), st);
    for (int s = 0; s < ns; ++s)
      for (Index k = cells.begin(st[s]); k < cells.begin(st[s] + 1); ++k) {
        const Index j = items[k];
        if (g.id[j] <= g.id[i]) continue;
        double dx = g.x[j] - g.x[i], dy = g.y[j] - g.y[i];
        box.minimum_image(dx, dy);
        if (std::sqrt(dx * dx + dy * dy) - g.r[i] - g.r[j] < max_gap) out.emplace_back(g.id[i], g.id[j]);
      }
  }
  std::sort(out.begin(), out.end());
  return out;
}

double BondingSchedule::next_time() const {
  if (every > 0.0) return every * static_cast<double>(done + 1);
  if (done < static_cast<std::int64_t>(at.size())) return at[done];
  return std::numeric_limits<double>::infinity();
}

}  // namespace floes
