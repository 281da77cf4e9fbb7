// The thread count of a run's steps, chosen by timing (docs/design.md, "Threads on a loaded
// machine"). Every parallel loop of a step ends when its slowest thread does; a thread that finds
// no idle core waits for a scheduler time slice (milliseconds) while a step of a small system
// takes microseconds, so on a loaded machine two threads can run ten times slower than one.
// Results do not depend on the thread count (every loop is deterministic for any count), so the
// run may switch freely: it times its steps in windows on a ladder of counts (all the threads it
// was given, half as many, ..., one), goes down the ladder while a lower count is faster, and
// tries a higher count again now and then, less often each time it loses.
#pragma once

#include <cstdint>
#include <vector>

namespace floes {

/// Whether runs choose their thread count by timing (default on; FLOES_ADAPTIVE_THREADS=0 in the
/// environment turns it off for the process, as does set_adaptive_threads(false)).
bool& adaptive_threads();

class ThreadChoice {
 public:
  /// A window: at least kWindowSteps steps and kWindowSeconds (several scheduler time slices:
  /// a shorter one can fall into a pause or miss one). The ladder: T, T/2, T/4, ..., 1 (integer
  /// halves). The first windows measure each lower count in turn while it wins; a count slower
  /// than a measured lower one is left at once. Below the top, the next higher count is tried
  /// after kFirstInterval steps, and after twice as many each time it loses (up to
  /// kLongestInterval); such a trial stops as soon as it took longer than a window of the count
  /// it came from.
  static constexpr std::int64_t kWindowSteps = 16;
  static constexpr double kWindowSeconds = 0.02;
  static constexpr std::int64_t kFirstInterval = 1024;
  static constexpr std::int64_t kLongestInterval = 65536;

  /// At the start of a run(): `threads` is what the run may use (omp_get_max_threads()). What
  /// was learnt carries over from the last run() while `threads` stays the same (a script that
  /// runs a few steps at a time is tuned as one long run; the window's clock stands still
  /// between the calls).
  void start(int threads);
  /// After each step: ends a window when it is full, and sets the thread count of the next
  /// steps' loops.
  void after_step();
  /// At the end of run() (also when a step throws): restores `threads`.
  void finish();

  /// The threads the loops use now (the run's own count again after run()); the count the steps
  /// use (0 before any run); the seconds per step measured on one thread and on all (0: not
  /// yet; per_step(k) for the k-th count of the ladder, k = 0 all threads); the switches so far.
  int current() const { return current_; }
  int chosen() const { return chosen_; }
  double per_step_one() const { return est_.empty() ? 0.0 : est_.back(); }
  double per_step_all() const { return est_.empty() ? 0.0 : est_.front(); }
  const std::vector<int>& ladder() const { return ladder_; }
  const std::vector<double>& per_step() const { return est_; }
  std::int64_t switches() const { return switches_; }

  /// The clock, in seconds (steady_clock; tests give their own).
  using Clock = double (*)();
  static double steady_seconds();
  void set_clock(Clock c) { clock_ = c; }

 private:
  void set(int n);
  void use(int level);
  double elapsed() const;

  bool on_ = false;
  int threads_ = 0;    // what the run was given
  int current_ = 1;    // what the loops use now
  int chosen_ = 0;     // what the steps use (0: not started)
  std::vector<int> ladder_;   // T, T/2, ..., 1
  std::vector<double> est_;   // seconds per step of each count (0: not measured)
  int level_ = 0;             // the steps' count: ladder_[level_]
  int from_ = -1;             // a trial under way: the level it came from (else -1)
  std::int64_t steps_ = 0;    // steps of this window
  double acc_ = 0.0;          // this window's seconds in earlier run() calls
  std::int64_t left_ = 0;     // below the top: steps before the next higher count is tried
  std::int64_t interval_ = kFirstInterval;
  std::int64_t switches_ = 0;
  double mark_ = 0.0;  // clock at the window's start in this run() call
  Clock clock_ = &steady_seconds;
};

}  // namespace floes
