// Profiling hooks for benchmarks/bench_phases.py (docs/benchmarks.md, "Where a step goes"): the
// wall time of run()'s steps by phase (StepProfile), and a STREAM-like triad that measures the
// machine's memory bandwidth with the core's compiler flags and OpenMP threads.
#include "bindings/exports.h"

#include <pybind11/stl.h>

#include "floes/Simulation.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>

namespace py = pybind11;

namespace floes::bindings {

namespace {

/// a = b + s c over n doubles, `repeats` times; returns the best rate in bytes/s counted as
/// STREAM does (24 bytes per element: two reads and one write, no write-allocate traffic).
double stream_triad(std::int64_t n, int repeats) {
  require(n >= 1, cat("n = ", n, " is not allowed; it must be >= 1"));
  require(repeats >= 1, cat("repeats = ", repeats, " is not allowed; it must be >= 1"));
  std::unique_ptr<double[]> a(new double[n]), b(new double[n]), c(new double[n]);
#pragma omp parallel for schedule(static)  // first touch by the thread that uses the page
  for (std::int64_t i = 0; i < n; ++i) {
    a[i] = 0.0;
    b[i] = 1.0;
    c[i] = 2.0;
  }
  double* __restrict pa = a.get();
  const double* __restrict pb = b.get();
  const double* __restrict pc = c.get();
  double best = 0.0;
  volatile double sink = 0.0;
  for (int r = 0; r < repeats; ++r) {
    const double s = 0.5 + 1e-3 * r;
    const auto t0 = std::chrono::steady_clock::now();
#pragma omp parallel for schedule(static)
    for (std::int64_t i = 0; i < n; ++i) pa[i] = pb[i] + s * pc[i];
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sink = sink + pa[n / 2];
    best = std::max(best, 24.0 * static_cast<double>(n) / t);
  }
  return best;
}

}  // namespace

void export_profile(py::module_& m) {
  auto cls = py::class_<Simulation>(m.attr("Simulation"));
  cls.def("set_profiling", &Simulation::set_profiling, py::arg("on"), py::arg("cpu") = false,
          "Times run()'s steps by phase (off by default; see profile()); cpu: also the "
          "process's CPU time (a system call per phase, about 1 us).");
  cls.def("reset_profile", &Simulation::reset_profile);
  cls.def(
      "thread_choice",
      [](const Simulation& s) {
        const ThreadChoice& t = s.thread_choice();
        py::dict d;
        d["current"] = t.current();
        d["chosen"] = t.chosen();
        d["switches"] = t.switches();
        d["seconds_per_step_one"] = t.per_step_one();
        d["seconds_per_step_all"] = t.per_step_all();
        d["ladder"] = t.ladder();
        d["seconds_per_step"] = t.per_step();
        return d;
      },
      "How run() chose its thread count (docs/design.md, \"Threads on a loaded machine\"): the "
      "threads its loops use now, the count its steps use (0 before any run), the switches so "
      "far, the seconds per step measured on one thread and on all (0: not yet), and the ladder "
      "of counts (all threads, half as many, ..., one) with the seconds per step of each.");
  cls.def("set_in_plane_allowed", &Simulation::set_in_plane_allowed, py::arg("on"),
          "Whether run() may integrate the in-plane motion alone where nothing tilts "
          "(docs/design.md, \"In-plane runs\"; on by default; the same bits either way).");
  cls.def("in_plane_allowed", &Simulation::in_plane_allowed);
  cls.def("in_plane", &Simulation::in_plane,
          "Whether a run starting now would integrate the in-plane motion alone: no force term "
          "tilts, no prescribed group sets omega_1 or omega_2, and every grain's omega_1, omega_2, "
          "theta_1, theta_2, M_1 and M_2 is +0.");
  cls.def("last_run_in_plane", &Simulation::last_run_in_plane,
          "Whether the latest run() integrated the in-plane motion alone.");
  cls.def(
      "profile",
      [](const Simulation& s) {
        const StepProfile& p = s.profile();
        py::dict seconds;
        for (int k = 0; k < StepProfile::kPhases; ++k) seconds[StepProfile::kNames[k]] = p.seconds[k];
        py::dict cpu;
        for (int k = 0; k < StepProfile::kPhases; ++k) cpu[StepProfile::kNames[k]] = p.cpu_seconds[k];
        py::dict d;
        d["seconds"] = seconds;
        d["cpu_seconds"] = cpu;
        d["steps"] = p.steps;
        d["rebuilds"] = p.rebuilds;
        d["enabled"] = p.enabled;
        return d;
      },
      "Time [s] by phase summed over the profiled steps: {'seconds': {phase: wall s}, "
      "'cpu_seconds': {phase: CPU s of all threads (set_profiling(cpu=True))}, 'steps', "
      "'rebuilds' (neighbour-list builds in them), 'enabled'}.");
  cls.def(
      "candidate_pair_count",
      [](const Simulation& s) { return static_cast<std::int64_t>(s.neighbours().contacts.size()); },
      "Grain pairs in the neighbour list (within the contact distance plus the skin).");
  m.def("stream_triad", &stream_triad, py::arg("n"), py::arg("repeats") = 10,
        "Memory bandwidth [bytes/s] of a = b + s c over n doubles with the current OpenMP "
        "threads, best of `repeats` (24 bytes per element, as STREAM counts).");
}

}  // namespace floes::bindings
