// The thread count of a run's steps, chosen by timing (docs/design.md, "Threads on a loaded
// machine"). Every parallel loop of a step ends when its slowest thread does; a thread that finds
// no idle core waits for a scheduler time slice (milliseconds) while a step of a small system
// takes microseconds, so on a loaded machine two threads can run ten times slower than one.
// Results do not depend on the thread count (every loop is deterministic for any count), so the
// run may switch freely: it times its steps in windows, knows the time per step on one thread
// and on all the threads it was given, and uses the faster; on one thread it tries all threads
// again now and then, less often each time they lose.
#pragma once

#include <cstdint>

namespace floes {

/// Whether runs choose their thread count by timing (default on; FLOES_ADAPTIVE_THREADS=0 in the
/// environment turns it off for the process, as does set_adaptive_threads(false)).
bool& adaptive_threads();

class ThreadChoice {
 public:
  /// A window: at least kWindowSteps steps and kWindowSeconds (several scheduler time slices:
  /// a shorter one can fall into a pause or miss one). A window on all threads that tries them
  /// from one thread stops as soon as it took longer than a window on one thread. On one
  /// thread, all threads are tried after kFirstInterval steps, and after twice as many each
  /// time they lose (up to kLongestInterval).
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

  /// The threads the loops use now (the run's own count again after run()); the seconds per
  /// step measured on one thread and on all (0: not yet); the switches so far.
  int current() const { return current_; }
  int chosen() const { return chosen_; }
  double per_step_one() const { return est_one_; }
  double per_step_all() const { return est_all_; }
  std::int64_t switches() const { return switches_; }

  /// The clock, in seconds (steady_clock; tests give their own).
  using Clock = double (*)();
  static double steady_seconds();
  void set_clock(Clock c) { clock_ = c; }

 private:
  void set(int n);
  void use(int n);
  double elapsed() const;

  bool on_ = false;
  int threads_ = 0;    // what the run was given
  int current_ = 1;    // what the loops use now
  int chosen_ = 0;     // what the steps use (0: not started)
  bool trying_ = false;  // this window tries the other count
  double est_one_ = 0.0, est_all_ = 0.0;  // seconds per step (0: not measured)
  std::int64_t steps_ = 0;  // steps of this window
  double acc_ = 0.0;        // this window's seconds in earlier run() calls
  std::int64_t left_ = 0;   // on one thread: steps before all threads are tried again
  std::int64_t interval_ = kFirstInterval;
  std::int64_t switches_ = 0;
  double mark_ = 0.0;  // clock at the window's start in this run() call
  Clock clock_ = &steady_seconds;
};

}  // namespace floes
