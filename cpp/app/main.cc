// floes-sim: runs floes without Python (docs/cli.md, "floes-sim").
//   floes-sim case.h5 -o out.h5 [--threads N] [--overwrite] [--quiet]   a prepared case -> H5MD output
//   floes-sim ckpt.h5 [-o out.h5] [--restart] ...                     continues from its checkpoint
//   floes-sim --benchmark [...]                                         grain-steps per second
//   floes-sim --version
// It behaves as `floes run`: paths checked before anything is made, periodic and Ctrl-C
// checkpoints, a log beside the output, one message and exit status 1 for a failed write, 2 for
// bad input, 130 when interrupted. Prepared cases need the HDF5 C library at build time
// (FLOES_HAVE_HDF5); without it floes-sim is built with the benchmark mode only and says so.
#include "build_info.h"
#include "floes/io/BenchmarkCase.h"

#ifdef FLOES_HAVE_HDF5
#include "case_file.h"
#include "checkpoint.h"
#include "h5md_writer.h"
#endif

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

namespace fs = std::filesystem;

constexpr int kExitOk = 0, kExitFailed = 1, kExitInput = 2, kExitInterrupted = 130;

void usage(FILE* to) {
  std::fputs(
      "usage: floes-sim CASE.h5 [-o OUT.h5] [--threads N] [--overwrite] [--restart] [--quiet]\n"
      "       floes-sim --benchmark [--grains N] [--packing lattice|poly] [--steps S] [--threads T]\n"
      "                 [--dt DT] [--contact hertz-disk|hertz]\n"
      "       floes-sim --version\n"
      "The first form runs a prepared case (made by `floes prepare case.toml -o CASE.h5`) and writes\n"
      "its H5MD output, the same as `floes run`; given a checkpoint of floes-sim it continues the run\n"
      "and appends to the output (-o: the checkpoint's output by default). The second runs a\n"
      "generated periodic benchmark system and prints grain-steps per second.\n",
      to);
}

struct Args {
  std::string case_path, out_path;
  int threads = 0;
  bool benchmark = false, quiet = false, overwrite = false, restart = false, version = false;
  floes::BenchmarkSpec spec;
  floes::SimulationOptions opt;
  std::int64_t steps = 200;
};

std::int64_t parse_int(const std::string& name, const std::string& text, std::int64_t lo) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno != 0 || v < lo)
    throw floes::ParameterError(floes::cat("argument ", name, ": '", text, "' is not allowed; it must be an integer >= ", lo));
  return v;
}

double parse_positive(const std::string& name, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(v > 0) || !std::isfinite(v))
    throw floes::ParameterError(floes::cat("argument ", name, ": '", text, "' is not allowed; it must be a number > 0"));
  return v;
}

Args parse(int argc, char** argv) {
  Args a;
  for (int k = 1; k < argc; ++k) {
    const std::string s = argv[k];
    auto value = [&]() -> std::string {
      if (k + 1 >= argc) throw floes::ParameterError("argument " + s + " needs a value");
      return argv[++k];
    };
    if (s == "--benchmark") a.benchmark = true;
    else if (s == "--version") a.version = true;
    else if (s == "--grains") a.spec.grains = parse_int(s, value(), 1);
    else if (s == "--packing") a.spec.packing = value();
    else if (s == "--steps") a.steps = parse_int(s, value(), 1);
    else if (s == "--threads") a.threads = static_cast<int>(parse_int(s, value(), 1));
    else if (s == "--dt") a.opt.dt = parse_positive(s, value());
    else if (s == "--contact") a.opt.contact = value();
    else if (s == "-o" || s == "--output") a.out_path = value();
    else if (s == "--quiet") a.quiet = true;
    else if (s == "--overwrite") a.overwrite = true;
    else if (s == "--restart") a.restart = true;
    else if (s == "-h" || s == "--help") {
      usage(stdout);
      std::exit(kExitOk);
    } else if (!s.empty() && s[0] != '-' && a.case_path.empty()) a.case_path = s;
    else throw floes::ParameterError("unknown argument '" + s + "'");
  }
  return a;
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

int run_benchmark(const Args& a) {
  floes::adaptive_threads() = false;  // the thread count as given (a run would choose by timing)
  const int threads = set_threads(a.threads);
  auto sim = floes::make_benchmark(a.spec, a.opt);
  sim->ensure_forces();
  sim->run(5);  // warm-up, list build
  const auto t0 = std::chrono::steady_clock::now();
  sim->run(a.steps);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double n = static_cast<double>(sim->grains().size());
  std::printf("grains %.0f packing %s threads %d steps %lld contacts %lld\n", n, a.spec.packing.c_str(), threads,
              static_cast<long long>(a.steps), static_cast<long long>(sim->contact_count()));
  std::printf("wall %.3f s  grain-steps/s %.4g  bytes/grain %.0f\n", s, n * a.steps / s, sim->memory_bytes() / n);
  return kExitOk;
}

#ifdef FLOES_HAVE_HDF5
volatile std::sig_atomic_t g_interrupted = 0;
extern "C" void on_sigint(int) { g_interrupted = 1; }  // SA_RESETHAND: a second Ctrl-C aborts

std::string g(double v, const char* fmt = "%g") {
  char b[64];
  std::snprintf(b, sizeof(b), fmt, v);
  return b;
}

/// A word of a command line, quoted for a POSIX shell when needed (as Python's shlex.quote).
std::string quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789@%+=:,./-_") == std::string::npos)
    return s;
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\"'\"'") : std::string(1, c);
  return out + "'";
}

std::string repr(const std::string& s) { return "'" + s + "'"; }

/// The log beside the output: lines "YYYY-MM-DD HH:MM:SS,mmm LEVEL message", appended to, as
/// `floes run` writes them. A log that cannot be written is not an error of the run.
class Log {
 public:
  explicit Log(const std::string& path) : f_(std::fopen(path.c_str(), "a")) {}
  ~Log() {
    if (f_) std::fclose(f_);
  }
  void info(const std::string& m) { line("INFO", m); }
  void error(const std::string& m) { line("ERROR", m); }

 private:
  void line(const char* level, const std::string& m) {
    if (!f_) return;
    const auto now = std::chrono::system_clock::now();
    const std::time_t t = std::chrono::system_clock::to_time_t(now);
    const int ms = static_cast<int>(
        std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000);
    std::tm tm{};
    localtime_r(&t, &tm);
    char stamp[32];
    std::strftime(stamp, sizeof(stamp), "%Y-%m-%d %H:%M:%S", &tm);
    std::fprintf(f_, "%s,%03d %s %s\n", stamp, ms, level, m.c_str());
    std::fflush(f_);
  }
  FILE* f_;
};

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec)) return true;
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

/// Refuses a path that cannot be a file to write: a folder, or one under a file.
void check_file_path(const fs::path& p, const std::string& label) {
  std::error_code ec;
  if (fs::is_directory(p, ec))
    throw floes::ParameterError(label + " = " + repr(p.string()) + " is a folder; give a file name (.h5)");
  for (fs::path parent = p.parent_path(); !parent.empty(); parent = parent.parent_path()) {
    if (fs::exists(parent, ec)) {
      if (!fs::is_directory(parent, ec))
        throw floes::ParameterError(label + " = " + repr(p.string()) + " is not allowed: " + repr(parent.string()) +
                                    " is a file, not a folder");
      break;
    }
    if (parent == parent.parent_path()) break;
  }
}

/// Where the last good checkpoint is, in words (for the message of a failed write).
std::string checkpoint_note(const std::string& ckpt, std::int64_t written_step, bool periodic) {
  std::error_code ec;
  if (written_step >= 0) return floes::cat("the last checkpoint is ", ckpt, " (step ", written_step, ")");
  if (fs::exists(ckpt, ec)) return "the checkpoint " + ckpt + " is from before this run";
  if (periodic) return "no checkpoint was written to " + ckpt;
  return "no periodic checkpoint is attached";
}

/// Ends the process after a failed write, without HDF5's clean-up at exit: the failed file was let
/// go of (its descriptor points at /dev/null), but HDF5 could not close it (it cannot truncate
/// /dev/null to the length it expects) and would stumble over it at exit. The message and the log
/// are out; nothing more may reach the file.
[[noreturn]] void exit_after_failed_write() {
  std::fflush(nullptr);
  _exit(kExitFailed);
}

std::string fmt_time(double seconds) {
  if (!std::isfinite(seconds)) return "--:--";
  const long s = std::lround(seconds);
  char b[32];
  if (s >= 3600) std::snprintf(b, sizeof(b), "%ld:%02ld:%02ld", s / 3600, (s % 3600) / 60, s % 60);
  else std::snprintf(b, sizeof(b), "%02ld:%02ld", s / 60, s % 60);
  return b;
}

int run_case(const Args& a) {
  using floes::cat;
  using floes::ParameterError;
  const std::string& input = a.case_path;
  {
    std::error_code ec;
    if (!fs::exists(input, ec)) throw ParameterError(input + ": no such file (expected a prepared case: floes prepare CASE.toml -o " + input + ")");
    if (fs::is_directory(input, ec)) throw ParameterError(input + " is a folder, not a prepared case");
  }
  // the output must never be the input: refused before the input is even read
  if (!a.out_path.empty() && same_file(a.out_path, input))
    throw ParameterError("output (-o) = " + repr(a.out_path) + " is the prepared case; writing it would destroy it: choose another path");
  const int threads = set_threads(a.threads);
  auto pc = floes::app::load_prepared_case(input);
  floes::Simulation& sim = *pc.sim;
  const auto& run = pc.run;
  const bool restart = pc.checkpoint;
  const std::string input_is = restart ? "the checkpoint to restart from" : "the prepared case";
  if (a.restart && !restart)
    throw ParameterError("--restart: " + input + " is a prepared case, not a checkpoint of floes-sim; run it without --restart");
  std::string out = a.out_path;
  if (out.empty()) {
    if (!restart) throw ParameterError("give the output file: floes-sim " + input + " -o out.h5");
    out = pc.checkpoint_output;  // the checkpoint remembers its output: the run continues it
  }
  std::string ckpt;
  if (restart && a.out_path.empty()) ckpt = pc.checkpoint_path;
  else if (!run.checkpoint_path.empty()) ckpt = run.checkpoint_path;
  else ckpt = (fs::path(out).parent_path() / (fs::path(out).stem().string() + ".ckpt.h5")).string();
  const std::string log_path = fs::path(out).replace_extension(".log").string();
  // every path is checked before anything is made
  const std::vector<std::pair<std::string, std::string>> writes = {
      {"output (-o)", out}, {"checkpoint path", ckpt}, {"log", log_path}};
  for (const auto& [label, p] : writes) {
    check_file_path(p, label);
    if (same_file(p, input) && !(label == "checkpoint path" && restart))
      throw ParameterError(label + " = " + repr(p) + " is " + input_is + "; writing it would destroy it: choose another path");
  }
  for (size_t i = 0; i < writes.size(); ++i)
    for (size_t j = i + 1; j < writes.size(); ++j)
      if (same_file(writes[i].second, writes[j].second))
        throw ParameterError(writes[i].first + " and " + writes[j].first + " are the same file " + repr(writes[i].second));
  {
    std::error_code ec;
    if (!restart && fs::exists(out, ec) && !a.overwrite)
      throw ParameterError("the output " + out + " exists; give --overwrite to replace it, or continue it from a "
                           "checkpoint of floes-sim (floes-sim CKPT.h5 -o " + out + " --restart)");
  }
  sim.set_num_threads(threads);
  const std::int64_t start = sim.step(), total = run.steps;
  if (start > total)
    throw ParameterError(cat(input, ": the state is at step ", start, ", past the run length of ", total, " steps"));
  sim.run(0);  // the checks of a run's start (the stable time step ...), before any file is made
  const double n = static_cast<double>(sim.grains().size());
  const std::string resume = cat("floes-sim ", quote(ckpt), " -o ", quote(out), " --restart",
                                 a.threads ? cat(" --threads ", a.threads) : std::string());
  {
    std::error_code ec;
    for (const auto& p : {out, ckpt})
      if (!fs::path(p).parent_path().empty()) fs::create_directories(fs::path(p).parent_path(), ec);
  }
  Log log(log_path);
  log.info(cat("floes-sim ", FLOES_VERSION, " run: case ", input, "; output ", out, "; threads ", threads, "; build ",
               floes::app::build_info_json()));
  if (restart) log.info(cat("restarted from ", input, " at step ", start, " (t = ", g(sim.time()), " s)"));
  log.info(cat(n, " grains, ", sim.bond_count(), " bonds, dt = ", g(sim.dt()), " s (stable estimate ",
               g(sim.stable_dt(), "%.3g"), " s); steps ", start, " -> ", total));
  if (!a.quiet)
    std::printf("floes-sim: %s: %.0f grains, %lld bonds, dt = %g s, steps %lld -> %lld, %d threads\n", input.c_str(), n,
                static_cast<long long>(sim.bond_count()), sim.dt(), static_cast<long long>(start),
                static_cast<long long>(total), threads);
  std::error_code ec;
  const std::string out_abs = fs::absolute(out, ec).lexically_normal().string();
  const std::string ckpt_abs = fs::absolute(ckpt, ec).lexically_normal().string();
  std::int64_t ckpt_step = -1;  // the step of the last checkpoint written by this run
  auto checkpoint = [&]() {
    floes::app::write_checkpoint(input, ckpt, sim, out_abs, ckpt_abs);
    ckpt_step = sim.step();
    log.info(cat("checkpoint written to ", ckpt, " (step ", ckpt_step, ")"));
  };
  std::unique_ptr<floes::app::H5mdWriter> writer;
  try {
    writer = std::make_unique<floes::app::H5mdWriter>(out, input, sim, run, restart);
    floes::app::H5mdWriter& w = *writer;
    const auto t_start = std::chrono::steady_clock::now();
    if (w.due(sim.step()) && w.last_step() != sim.step()) w.write(sim);
    const std::int64_t cap = std::max<std::int64_t>(1, (total - start) / 100);
    std::int64_t chunk = std::max<std::int64_t>(1, std::min<std::int64_t>(cap, 50000 / std::max(1.0, n) + 1));
    double next_report = 0.1;
    struct sigaction sa {}, previous{};
    sa.sa_handler = on_sigint;
    sa.sa_flags = SA_RESETHAND;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &previous);
    // chunks of ~0.2 s wall (a prompt Ctrl-C) and at most 1 % of the run; the frames and
    // checkpoints fall on their steps inside them (the core is bitwise chunk-invariant)
    while (sim.step() < total && !g_interrupted) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::int64_t k = std::min(chunk, total - sim.step()), target = sim.step() + k;
      while (sim.step() < target) {
        std::int64_t next = std::min(w.next_after(sim.step()), target);
        if (run.checkpoint_period > 0)
          next = std::min(next, (sim.step() / run.checkpoint_period + 1) * run.checkpoint_period);
        sim.run(next - sim.step());
        if (w.due(sim.step())) w.write(sim);
        if (run.checkpoint_period > 0 && sim.step() % run.checkpoint_period == 0 && sim.step() != start) checkpoint();
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (wall > 0)
        chunk = std::max<std::int64_t>(1, std::min<std::int64_t>({static_cast<std::int64_t>(k * 0.2 / wall) + 1, 4 * k, cap}));
      const std::int64_t step = sim.step();
      const double frac = static_cast<double>(step - start) / std::max<std::int64_t>(1, total - start);
      if (frac + 1e-12 >= next_report || step >= total) {
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
        const double rate = el > 0 ? (step - start) * n / el : 0.0;
        const double eta = step > start ? el * (total - step) / (step - start) : NAN;
        const std::string line = cat("progress: step ", step, "/", total, " (", g(100.0 * step / std::max<std::int64_t>(1, total), "%.0f"),
                                     " %)  t = ", g(step * sim.dt(), "%.4g"), " / ", g(total * sim.dt(), "%.4g"),
                                     " s  ETA ", fmt_time(eta), "  ", g(rate, "%.3g"), " grain-steps/s");
        log.info(line);
        if (!a.quiet) {
          std::printf("%s\n", line.c_str());
          std::fflush(stdout);
        }
        while (next_report <= frac + 1e-12) next_report += 0.1;
      }
    }
    sigaction(SIGINT, &previous, nullptr);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    if (g_interrupted) {
      checkpoint();
      w.close();
      const std::string msg = cat("floes-sim: interrupted at step ", sim.step(), " (t = ", g(sim.time()),
                                  " s); checkpoint written to ", ckpt, "; output ", out, " closed. Resume with: ", resume);
      log.info(msg);
      std::fprintf(stderr, "%s\n", msg.c_str());
      return kExitInterrupted;
    }
    if (run.checkpoint_at_end) checkpoint();
    w.close();
    std::int64_t modes[4] = {0, 0, 0, 0};
    for (const auto& f : sim.failures())
      if (f.mode >= 1 && f.mode <= 3) ++modes[f.mode];
    const std::int64_t steps = sim.step() - start;
    const std::vector<std::string> lines = {
        cat("floes-sim: done: ", steps, " steps (", g(steps * sim.dt()), " s simulated, t = ", g(sim.time()), " s) in ",
            g(wall, "%.2f"), " s wall, ", g(wall > 0 ? steps * n / wall : NAN, "%.3g"), " grain-steps/s, ", threads,
            " threads"),
        cat("  grains ", n, ", bonds ", sim.bond_count(), " intact of ", sim.bonds().size(), " (broken ",
            sim.failures().size(), ": ", modes[1], " tension, ", modes[2], " compression, ", modes[3], " shear), contacts ",
            sim.contact_count()),
        cat("  output ", out, ": ", w.frames(), " frames; log ", log_path)};
    for (const auto& line : lines) {
      log.info(line.substr(line.find_first_not_of(' ')));
      if (!a.quiet) std::printf("%s\n", line.c_str());
    }
    return kExitOk;
  } catch (const floes::app::OutputFailed& e) {
    std::string msg = cat(e.what(), "; ", checkpoint_note(ckpt, ckpt_step, run.checkpoint_period > 0));
    if (fs::exists(ckpt, ec)) msg += ". Resume, once there is room, with: " + resume;
    log.error("OutputError: " + msg);
    std::fprintf(stderr, "floes-sim: writing failed: %s\n", msg.c_str());
    exit_after_failed_write();
  } catch (const floes::app::CheckpointFailed& e) {
    log.error(cat("OutputError: ", e.what()));
    std::fprintf(stderr, "floes-sim: writing failed: %s\n", e.what());
    try {  // keep what was written: the frames before the failure stay readable
      if (writer) writer->close();
    } catch (const std::exception& e2) {
      log.error(cat("closing the output failed: ", e2.what()));
    }
    exit_after_failed_write();
  } catch (const std::exception& e) {
    log.error(e.what());
    try {
      if (writer) writer->close();
    } catch (const std::exception& e2) {
      log.error(cat("closing the output failed: ", e2.what()));
    }
    throw;
  }
}
#endif

}  // namespace

int main(int argc, char** argv) {
  // a file-size limit makes write() fail with EFBIG (reported once) instead of killing the process
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    const Args a = parse(argc, argv);
    if (a.version) {
      std::printf("floes-sim %s %s\n", FLOES_VERSION, floes::app::build_info_json().c_str());
      return kExitOk;
    }
    if (a.benchmark) return run_benchmark(a);
    if (a.case_path.empty()) {
      usage(stderr);
      return kExitInput;
    }
#ifdef FLOES_HAVE_HDF5
    return run_case(a);
#else
    std::fprintf(stderr,
                 "floes-sim: this floes-sim was built without the HDF5 C library, so it cannot read prepared "
                 "cases (%s). Install HDF5 (e.g. libhdf5-dev) and rebuild floes, or run the case with "
                 "`floes run case.toml`. The --benchmark mode works.\n",
                 a.case_path.c_str());
    return kExitInput;
#endif
  } catch (const floes::ParameterError& e) {
    std::fprintf(stderr, "floes-sim: error: %s\n", e.what());
    return kExitInput;
  } catch (const floes::StabilityError& e) {
    std::fprintf(stderr, "floes-sim: the run failed: %s\n", e.what());
    return kExitFailed;
  } catch (const floes::NonFiniteError& e) {
    std::fprintf(stderr, "floes-sim: the run failed: %s\n", e.what());
    return kExitFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "floes-sim: error: %s\n", e.what());
    return kExitFailed;
  }
}
