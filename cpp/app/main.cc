// floes-sim: runs floes without Python.
//   floes-sim case.h5 -o out.h5 [--threads N] [--quiet]   a prepared case (floes prepare) -> H5MD output
//   floes-sim --benchmark [...]                            a generated system: grain-steps per second
// Prepared cases need the HDF5 C library at build time (FLOES_HAVE_HDF5); without it floes-sim is
// built with the benchmark mode only and says so.
#include "floes/io/BenchmarkCase.h"

#ifdef FLOES_HAVE_HDF5
#include "case_file.h"
#include "h5md_writer.h"
#endif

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
      "usage: floes-sim CASE.h5 -o OUT.h5 [--threads N] [--quiet]\n"
      "       floes-sim --benchmark [--grains N] [--packing lattice|poly] [--steps S] [--threads T]\n"
      "                 [--dt DT] [--contact hertz-disk|hertz]\n"
      "The first form runs a prepared case (made by `floes prepare case.toml -o CASE.h5`) and writes\n"
      "its H5MD output, the same as `floes run`. The second runs a generated periodic benchmark\n"
      "system and prints grain-steps per second.");
}

int set_threads(int threads) {
#ifdef _OPENMP
  if (threads > 0) omp_set_num_threads(threads);
  return omp_get_max_threads();
#else
  (void)threads;
  return 1;
#endif
}

int run_benchmark(const floes::BenchmarkSpec& spec, floes::SimulationOptions opt, std::int64_t steps,
                  int threads) {
  threads = set_threads(threads);
  auto sim = floes::make_benchmark(spec, opt);
  sim->ensure_forces();
  sim->run(5);  // warm-up, list build
  const auto t0 = std::chrono::steady_clock::now();
  sim->run(steps);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double n = static_cast<double>(sim->grains().size());
  std::printf("grains %.0f packing %s threads %d steps %lld contacts %lld\n", n, spec.packing.c_str(), threads,
              static_cast<long long>(steps), static_cast<long long>(sim->contact_count()));
  std::printf("wall %.3f s  grain-steps/s %.4g  bytes/grain %.0f\n", s, n * steps / s,
              sim->memory_bytes() / n);
  return 0;
}

#ifdef FLOES_HAVE_HDF5
int run_case(const std::string& case_path, const std::string& out_path, int threads, bool quiet) {
  threads = set_threads(threads);
  auto pc = floes::app::load_prepared_case(case_path);
  floes::Simulation& sim = *pc.sim;
  const auto& run = pc.run;
  if (run.every <= 0 && !(run.interval > 0))
    throw floes::ParameterError(case_path + ": run/every and run/interval are both unset");
  sim.set_num_threads(threads);
  const std::int64_t start = sim.step(), total = run.steps;
  if (start > total)
    throw floes::ParameterError(floes::cat(case_path, ": the state is at step ", start, ", past the run length ", total));
  const double n = static_cast<double>(sim.grains().size());
  if (!quiet)
    std::printf("floes-sim: %s: %.0f grains, %lld bonds, dt = %g s, steps %lld -> %lld, %d threads\n",
                case_path.c_str(), n, static_cast<long long>(sim.bond_count()), sim.dt(),
                static_cast<long long>(start), static_cast<long long>(total), threads);
  floes::app::H5mdWriter out(out_path, case_path, sim, run);
  const auto t0 = std::chrono::steady_clock::now();
  if (out.due(sim.step())) out.write(sim);
  double next_report = 0.1;
  while (sim.step() < total) {
    const std::int64_t next = std::min(out.next_after(sim.step()), total);
    sim.run(next - sim.step());
    if (out.due(sim.step())) out.write(sim);
    const double frac = static_cast<double>(sim.step() - start) / std::max<std::int64_t>(1, total - start);
    if (!quiet && frac + 1e-12 >= next_report) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("progress: step %lld/%lld (%.0f %%)  t = %.4g / %.4g s  %.3g grain-steps/s\n",
                  static_cast<long long>(sim.step()), static_cast<long long>(total), 100.0 * sim.step() / total,
                  sim.time(), total * sim.dt(), wall > 0 ? (sim.step() - start) * n / wall : 0.0);
      std::fflush(stdout);
      while (next_report <= frac + 1e-12) next_report += 0.1;
    }
  }
  out.close();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!quiet) {
    std::printf("floes-sim: done: %lld steps in %.2f s wall, %.3g grain-steps/s\n",
                static_cast<long long>(total - start), wall, wall > 0 ? (total - start) * n / wall : 0.0);
    std::printf("  grains %.0f, bonds %lld intact of %zu (broken %zu), contacts %lld\n", n,
                static_cast<long long>(sim.bond_count()), sim.bonds().size(), sim.failures().size(),
                static_cast<long long>(sim.contact_count()));
    std::printf("  output %s: %lld frames\n", out_path.c_str(), static_cast<long long>(out.frames()));
  }
  return 0;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  floes::BenchmarkSpec spec;
  floes::SimulationOptions opt;
  std::int64_t steps = 200;
  int threads = 0;
  bool benchmark = false, quiet = false;
  std::string case_path, out_path;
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
    else if (a == "--threads") {
      threads = std::atoi(next("--threads").c_str());
      if (threads < 1) {
        std::fprintf(stderr, "floes-sim: --threads %s is not allowed; it must be an integer >= 1\n", argv[k]);
        return 2;
      }
    } else if (a == "--dt") opt.dt = std::atof(next("--dt").c_str());
    else if (a == "--contact") opt.contact = next("--contact");
    else if (a == "-o" || a == "--output") out_path = next("-o");
    else if (a == "--quiet") quiet = true;
    else if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else if (!a.empty() && a[0] != '-' && case_path.empty()) {
      case_path = a;
    } else {
      std::fprintf(stderr, "floes-sim: unknown argument '%s'\n", a.c_str());
      usage();
      return 2;
    }
  }
  try {
    if (benchmark) return run_benchmark(spec, opt, steps, threads);
    if (case_path.empty()) {
      usage();
      return 2;
    }
    if (FILE* probe = std::fopen(case_path.c_str(), "rb")) {
      std::fclose(probe);
    } else {
      std::fprintf(stderr, "floes-sim: error: no such file: %s\n", case_path.c_str());
      return 2;
    }
#ifdef FLOES_HAVE_HDF5
    if (out_path.empty()) {
      std::fprintf(stderr, "floes-sim: give the output file: floes-sim %s -o out.h5\n", case_path.c_str());
      return 2;
    }
    return run_case(case_path, out_path, threads, quiet);
#else
    (void)quiet;
    std::fprintf(stderr,
                 "floes-sim: this floes-sim was built without the HDF5 C library, so it cannot read prepared "
                 "cases (%s). Install HDF5 (e.g. libhdf5-dev) and rebuild floes, or run the case with "
                 "`floes run case.toml`. The --benchmark mode works.\n",
                 case_path.c_str());
    return 2;
#endif
  } catch (const floes::ParameterError& e) {
    std::fprintf(stderr, "floes-sim: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "floes-sim: error: %s\n", e.what());
    return 1;
  }
}
