#include "floes/io/BenchmarkCase.h"

#include <random>

namespace floes {

std::unique_ptr<Simulation> make_benchmark(const BenchmarkSpec& spec, const SimulationOptions& opt) {
  require(spec.grains >= 4, cat("grains = ", spec.grains, " is not allowed; it must be >= 4"));
  require(spec.packing == "lattice" || spec.packing == "poly",
          cat("packing = '", spec.packing, "' is not known; allowed: 'lattice', 'poly'"));
  // rows x cols with cols even and rows even, so the triangular lattice is periodic
  const double a = 2.0 * spec.radius * (1.0 - spec.squeeze);  // lattice spacing
  const double ratio = std::sqrt(3.0) / 2.0;
  std::int64_t cols = std::max<std::int64_t>(4, static_cast<std::int64_t>(std::sqrt(spec.grains / ratio)));
  cols += cols % 2;
  std::int64_t rows = std::max<std::int64_t>(4, spec.grains / cols);
  rows += rows % 2;
  Box box;
  box.bounded = true;
  box.periodic[0] = box.periodic[1] = true;
  box.lo[0] = box.lo[1] = 0.0;
  box.hi[0] = cols * a;
  box.hi[1] = rows * a * ratio;
  auto sim = std::make_unique<Simulation>(opt, box);
  Material ice;  // Table 1 values
  const int mat = sim->add_material(ice);
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::int64_t r = 0; r < rows; ++r) {
    for (std::int64_t c = 0; c < cols; ++c) {
      double x = (c + 0.5 * (r % 2)) * a, y = r * a * ratio;
      double rad = spec.radius;
      if (spec.packing == "poly") {
        // A dense contact network: radii 1.0 .. 1.1 of half the lattice spacing and centres
        // jittered by up to 1 % of it, so nearly every neighbour pair overlaps (by 0 .. 10 % of
        // the spacing, with jitter), with forces that vary from contact to contact.
        rad = 0.5 * a * (1.05 + 0.05 * u(rng));
        x += 0.01 * a * u(rng);
        y += 0.01 * a * u(rng);
      }
      box.wrap(x, y);
      sim->add_grain(x, y, rad, 1.5, mat, 0.01 * u(rng), 0.01 * u(rng), 0, 0, 0);
    }
  }
  return sim;
}

}  // namespace floes
