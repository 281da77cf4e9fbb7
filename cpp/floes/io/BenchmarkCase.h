// Generated benchmark systems for floes-sim (until a case file is given): a squeezed periodic
// triangular lattice (six contacts per grain) or a polydisperse, jittered, overlapping pack on
// the same lattice (nearly six contacts per grain, contact forces varying from pair to pair).
#pragma once

#include "floes/Simulation.h"

#include <memory>
#include <string>

namespace floes {

struct BenchmarkSpec {
  std::int64_t grains = 10000;
  std::string packing = "lattice";  // "lattice" | "poly"
  double radius = 50.0;             // [m]
  double squeeze = 0.01;            // overlap as a fraction of the radius (lattice)
  std::uint64_t seed = 1;
};

/// A ready simulation of about spec.grains grains in a periodic box, with Table 1 ice.
std::unique_ptr<Simulation> make_benchmark(const BenchmarkSpec& spec, const SimulationOptions& opt);

}  // namespace floes
