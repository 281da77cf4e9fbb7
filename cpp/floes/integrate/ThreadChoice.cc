#include "floes/integrate/ThreadChoice.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace floes {

bool& adaptive_threads() {
  static bool value = [] {
    const char* v = std::getenv("FLOES_ADAPTIVE_THREADS");
    return !(v && (std::strcmp(v, "0") == 0 || std::strcmp(v, "false") == 0));
  }();
  return value;
}

void ThreadChoice::set(int n) {
  current_ = n;
#ifdef _OPENMP
  omp_set_num_threads(n);
#endif
}

double ThreadChoice::steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double ThreadChoice::elapsed() const { return acc_ + clock_() - mark_; }

void ThreadChoice::use(int n) {
  if (chosen_ != 0 && n != chosen_) ++switches_;
  chosen_ = n;
  steps_ = 0;
  acc_ = 0.0;
  set(n);
  mark_ = clock_();
}

void ThreadChoice::start(int threads) {
  on_ = threads > 1 && adaptive_threads();
  if (threads != threads_) {  // a new thread count: start over
    threads_ = threads;
    chosen_ = 0;
    est_one_ = est_all_ = 0.0;
    interval_ = kFirstInterval;
    trying_ = false;
  }
  if (!on_) {
    current_ = threads;
    return;
  }
  if (chosen_ == 0) {
    use(threads_);  // first all threads, then one thread for a window
    return;
  }
  set(chosen_);
  mark_ = clock_();  // the window goes on
}

void ThreadChoice::after_step() {
  if (!on_) return;
  ++steps_;
  const double t = elapsed();
  const bool all = chosen_ == threads_;
  const bool full = steps_ >= kWindowSteps && t >= kWindowSeconds;
  // all threads tried from one thread lose as soon as they took longer than a whole window on
  // one thread (on a loaded machine one step can take as long as hundreds on one thread)
  const bool lost = all && trying_ && est_one_ > 0.0 &&
                    t > std::max(kWindowSeconds, est_one_ * static_cast<double>(kWindowSteps)) &&
                    t > est_one_ * static_cast<double>(steps_);
  if (!full && !lost) return;
  const double per_step = t / static_cast<double>(steps_);
  if (all) {
    est_all_ = per_step;
    if (est_one_ == 0.0) {  // one thread not measured yet: try it
      trying_ = true;
      use(1);
    } else if (est_all_ > est_one_) {  // all threads lost: one thread, tried again later
      if (trying_) interval_ = std::min(2 * interval_, kLongestInterval);
      trying_ = false;
      left_ = interval_;
      use(1);
    } else {
      if (trying_) interval_ = kFirstInterval;  // all threads won: stay
      trying_ = false;
      use(threads_);
    }
  } else {
    est_one_ = per_step;
    left_ -= steps_;
    if (trying_) {  // one thread tried from all threads
      trying_ = false;
      if (est_one_ < est_all_) {
        left_ = interval_;
        use(1);
      } else {
        use(threads_);
      }
    } else if (left_ <= 0) {  // time to try all threads again
      trying_ = true;
      use(threads_);
    } else {
      use(1);
    }
  }
}

void ThreadChoice::finish() {
  if (on_) acc_ = elapsed();  // the window's clock stops until the next run()
  if (on_ && current_ != threads_) set(threads_);
}

}  // namespace floes
