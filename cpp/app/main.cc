// floes-sim: runs floes without Python. Without a case file it generates a benchmark system,
// runs it and prints grain-steps per second.
#include "floes/io/BenchmarkCase.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {
void usage() {
  std::puts(
      "usage: floes-sim --benchmark [--grains N] [--packing lattice|poly] [--steps S] [--threads T]\n"
      "                 [--dt DT] [--contact hertz-disk|hertz]\n"
      "Runs a generated periodic benchmark system and prints grain-steps per second.");
}
}  // namespace

int main(int argc, char** argv) {
  floes::BenchmarkSpec spec;
  floes::SimulationOptions opt;
  std::int64_t steps = 200;
  int threads = 0;
  bool benchmark = false;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&](const char* what) -> std::string {
      if (k + 1 >= argc) {
        std::fprintf(stderr, "floes-sim: %s needs a value\n", what);
        std::exit(2);
      }
      return argv[++k];
    };
    if (a == "--benchmark") benchmark = true;
    else if (a == "--grains") spec.grains = std::atoll(next("--grains").c_str());
    else if (a == "--packing") spec.packing = next("--packing");
    else if (a == "--steps") steps = std::atoll(next("--steps").c_str());
    else if (a == "--threads") threads = std::atoi(next("--threads").c_str());
    else if (a == "--dt") opt.dt = std::atof(next("--dt").c_str());
    else if (a == "--contact") opt.contact = next("--contact");
    else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else {
      std::fprintf(stderr, "floes-sim: unknown argument '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }
  if (!benchmark) {
    usage();
    return 2;
  }
  try {
#ifdef _OPENMP
    if (threads > 0) omp_set_num_threads(threads);
    threads = omp_get_max_threads();
#else
    threads = 1;
#endif
    auto sim = floes::make_benchmark(spec, opt);
    sim->ensure_forces();
    sim->run(5);  // warm-up, list build
    const auto t0 = std::chrono::steady_clock::now();
    sim->run(steps);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double n = static_cast<double>(sim->grains().size());
    std::printf("grains %.0f packing %s threads %d steps %lld contacts %lld\n", n,
                spec.packing.c_str(), threads, static_cast<long long>(steps),
                static_cast<long long>(sim->contact_count()));
    std::printf("wall %.3f s  grain-steps/s %.4g  bytes/grain %.0f\n", s, n * steps / s,
                sim->memory_bytes() / n);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "floes-sim: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
