// The thread choice of run() (floes/integrate/ThreadChoice.h, docs/design.md "Threads on a loaded
// machine"), driven by a simulated clock: each step advances it by the step time the scenario
// gives for the thread count the loops use, so the choice is checked against known timings.
#include <catch2/catch.hpp>

#include "floes/integrate/ThreadChoice.h"

#include <algorithm>
#include <functional>
#include <vector>

using floes::ThreadChoice;

namespace {

double g_now = 0.0;
double fake_clock() { return g_now; }

/// Runs `steps` steps through `tc` with step time cost(threads, step); returns the steps run on
/// all threads.
std::int64_t drive(ThreadChoice& tc, std::int64_t steps, const std::function<double(int, std::int64_t)>& cost,
                   std::int64_t first = 0) {
  std::int64_t on_all = 0;
  for (std::int64_t s = first; s < first + steps; ++s) {
    const int n = tc.current();
    g_now += cost(n, s);
    on_all += n > 1;
    tc.after_step();
  }
  return on_all;
}

/// A choice on the simulated clock, started with `threads`.
ThreadChoice started(int threads) {
  ThreadChoice tc;
  tc.set_clock(&fake_clock);
  tc.start(threads);
  return tc;
}

struct Adaptive {  // adaptive_threads() on for the test, as it was afterwards
  bool old = floes::adaptive_threads();
  Adaptive() { floes::adaptive_threads() = true; }
  ~Adaptive() { floes::adaptive_threads() = old; }
};

}  // namespace

TEST_CASE("all threads stay when they are faster; one thread is measured once") {
  Adaptive on;
  ThreadChoice tc = started(2);
  // 1 ms per step on one thread, 0.55 ms on two (a quiet machine)
  const auto cost = [](int n, std::int64_t) { return n == 1 ? 1e-3 : 0.55e-3; };
  const std::int64_t steps = 20000;
  const std::int64_t on_all = drive(tc, steps, cost);
  CHECK(tc.chosen() == 2);
  CHECK(tc.per_step_one() == Approx(1e-3));
  CHECK(tc.per_step_all() == Approx(0.55e-3));
  // one window on one thread: at least 16 steps and 20 ms, so 20 steps
  CHECK(steps - on_all == 20);
  CHECK(tc.switches() == 2);
  tc.finish();
  CHECK(tc.current() == 2);  // the caller's count back
}

TEST_CASE("one thread is chosen on a loaded machine, and all threads are retried less and less often") {
  Adaptive on;
  ThreadChoice tc = started(2);
  // 0.1 ms per step on one thread; on two threads every step waits a time slice (4.5 ms)
  const auto cost = [](int n, std::int64_t) { return n == 1 ? 1e-4 : 4.5e-3; };
  const std::int64_t steps = 200000;
  const std::int64_t on_all = drive(tc, steps, cost);
  CHECK(tc.chosen() == 1);
  // the first window (all threads, 16 steps: 72 ms) and then each retry stops after the steps
  // that took longer than a window on one thread (200 steps at 0.1 ms = 20 ms): 5 steps; the
  // retries come after 1 024, 2 048, ..., 65 536 one-thread steps, then every 65 536
  const std::int64_t retries = on_all > 16 ? (on_all - 16) / 5 : 0;
  CHECK(on_all == 16 + 5 * retries);
  CHECK(retries >= 5);
  CHECK(retries <= 9);
  // time on all threads: under 10 % of the run's (it would be 40x that of one thread)
  CHECK(on_all * 4.5e-3 < 0.1 * (steps - on_all) * 1e-4 + 0.3);
}

TEST_CASE("a machine that becomes loaded and then quiet again") {
  Adaptive on;
  ThreadChoice tc = started(2);
  // steps 0..50 000 quiet, then loaded until 150 000, then quiet
  const auto cost = [](int n, std::int64_t s) {
    const bool loaded = s >= 50000 && s < 150000;
    if (n == 1) return loaded ? 2e-4 : 1e-4;
    return loaded ? 4e-3 : 0.6e-4;
  };
  drive(tc, 50000, cost, 0);
  CHECK(tc.chosen() == 2);
  drive(tc, 100000, cost, 50000);
  CHECK(tc.chosen() == 1);  // noticed within a window of all threads
  drive(tc, 100000, cost, 150000);
  CHECK(tc.chosen() == 2);  // retried at the interval, and kept
}

TEST_CASE("the choice carries over run() calls, and is off on one thread or when disabled") {
  Adaptive on;
  const auto cost = [](int n, std::int64_t) { return n == 1 ? 1e-4 : 4e-3; };
  ThreadChoice tc;
  tc.set_clock(&fake_clock);
  for (int call = 0; call < 50; ++call) {  // 50 calls of 100 steps
    tc.start(2);
    drive(tc, 100, cost);
    tc.finish();
    CHECK(tc.current() == 2);
    g_now += 1.0;  // a second between the calls (output, analysis) counts in no window
  }
  CHECK(tc.chosen() == 1);
  CHECK(tc.per_step_one() == Approx(1e-4));

  ThreadChoice single = started(1);
  drive(single, 1000, cost);
  CHECK(single.current() == 1);
  CHECK(single.switches() == 0);

  floes::adaptive_threads() = false;
  ThreadChoice off = started(2);
  drive(off, 1000, cost);
  CHECK(off.current() == 2);  // kept, however slow
  CHECK(off.chosen() == 0);
}

TEST_CASE("with more threads the choice climbs down a ladder of halves to the count the machine has room for") {
  Adaptive on;
  // a step of 1 ms of work, split over min(n, free) cores with 5 % per thread of overhead; a
  // thread beyond the free cores makes every step wait a time slice (5 ms)
  const auto machine = [](int free) {
    return [free](int n, std::int64_t) {
      return 1e-3 / std::min(n, free) * (1.0 + 0.05 * n) + (n > free ? 5e-3 : 0.0);
    };
  };
  for (int free : {8, 4, 2, 1}) {
    INFO("free cores " << free);
    ThreadChoice tc = started(8);
    CHECK(tc.ladder() == std::vector<int>{8, 4, 2, 1});
    drive(tc, 100000, machine(free));
    CHECK(tc.chosen() == free);
    // the count above the choice was measured and is slower; the one below, where measured, too
    const auto& t = tc.per_step();
    const size_t k = static_cast<size_t>(std::find(tc.ladder().begin(), tc.ladder().end(), free) -
                                         tc.ladder().begin());
    if (k > 0) CHECK(t[k - 1] > t[k]);
    if (k + 1 < t.size() && t[k + 1] > 0.0) CHECK(t[k + 1] > t[k]);
  }
  ThreadChoice odd = started(6);
  CHECK(odd.ladder() == std::vector<int>{6, 3, 1});
}
