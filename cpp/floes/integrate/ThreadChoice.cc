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

void ThreadChoice::use(int level) {
  const int n = ladder_[static_cast<size_t>(level)];
  if (chosen_ != 0 && n != chosen_) ++switches_;
  level_ = level;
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
    ladder_.assign(1, threads);
    while (ladder_.back() > 1) ladder_.push_back(ladder_.back() / 2);
    est_.assign(ladder_.size(), 0.0);
    chosen_ = 0;
    from_ = -1;
    interval_ = kFirstInterval;
  }
  if (!on_) {
    current_ = threads;
    return;
  }
  if (chosen_ == 0) {
    use(0);  // all threads first
    return;
  }
  set(chosen_);
  mark_ = clock_();  // the window goes on
}

void ThreadChoice::after_step() {
  if (!on_) return;
  ++steps_;
  const double t = elapsed();
  const bool full = steps_ >= kWindowSteps && t >= kWindowSeconds;
  // a trial of more threads loses as soon as it took longer than a whole window of the count it
  // came from (on a loaded machine one step can take as long as hundreds on fewer threads)
  const bool up = from_ > level_;
  const double before = up ? est_[static_cast<size_t>(from_)] : 0.0;
  const bool lost = up && t > std::max(kWindowSeconds, before * static_cast<double>(kWindowSteps)) &&
                    t > before * static_cast<double>(steps_);
  if (!full && !lost) return;
  const double per_step = t / static_cast<double>(steps_);
  est_[static_cast<size_t>(level_)] = per_step;
  const int last = static_cast<int>(ladder_.size()) - 1;
  int next = level_;
  if (from_ >= 0) {  // a trial ends
    const bool won = per_step < est_[static_cast<size_t>(from_)];
    if (up) {
      interval_ = won ? kFirstInterval : std::min(2 * interval_, kLongestInterval);
      left_ = interval_;
    } else if (won) {
      left_ = interval_;  // a lower count won: higher ones are tried again after the interval
    }
    if (!won) next = from_;
    from_ = -1;
  } else if (level_ < last && (est_[static_cast<size_t>(level_ + 1)] == 0.0 ||
                               per_step > est_[static_cast<size_t>(level_ + 1)])) {
    if (est_[static_cast<size_t>(level_ + 1)] == 0.0) {
      from_ = level_;  // the lower count not measured yet: try it
    } else {
      left_ = interval_;  // slower than the lower count was: go down at once
    }
    next = level_ + 1;
  } else if (level_ > 0) {
    left_ -= steps_;
    if (left_ <= 0) {  // time to try the higher count again
      from_ = level_;
      next = level_ - 1;
    }
  }
  use(next);
}

void ThreadChoice::finish() {
  if (on_) acc_ = elapsed();  // the window's clock stops until the next run()
  if (on_ && current_ != threads_) set(threads_);
}

}  // namespace floes
