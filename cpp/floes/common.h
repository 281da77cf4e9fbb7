// Common types, errors and small helpers of the floes core.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <string>

// Small functions that must be inlined into every instruction-set variant of a kernel
// (forcing/Simd.h), so that the loops around them vectorise.
#ifndef FLOES_ALWAYS_INLINE
#if defined(__GNUC__) || defined(__clang__)
#define FLOES_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define FLOES_ALWAYS_INLINE inline
#endif
#endif

namespace floes {

using Vec2 = Eigen::Vector2d;
using Id = std::int64_t;  // grain ids: stable, assigned in order of creation
using Index = std::int32_t;  // storage positions (change with re-sorting)

/// Bad input from a direct user of the core: names the parameter, its value and the allowed range.
class ParameterError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A time step above the stable estimate (docs/model.md §8).
class StabilityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A non-finite value appeared in the state: names the grain id, the step and the quantity.
class NonFiniteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Formats a message from stream-able parts.
template <class... Parts>
std::string cat(const Parts&... parts) {
  std::ostringstream s;
  s.precision(10);
  (s << ... << parts);
  return s.str();
}

/// Throws ParameterError unless lo < value < hi (open) or lo <= value <= hi (closed ends as given).
inline void require(bool ok, const std::string& message) {
  if (!ok) throw ParameterError(message);
}

// The message is built only on failure: these run once per grain when samples are added.
template <class Name>
void require_finite(double v, const Name& name) {
  if (!std::isfinite(v))
    throw ParameterError(cat(name, " = ", v, " is not allowed; it must be a finite number"));
}

template <class Name, class Unit>
void require_positive(double v, const Name& name, const Unit& unit) {
  if (!(std::isfinite(v) && v > 0.0))
    throw ParameterError(cat(name, " = ", v, " ", unit, " is not allowed; it must be finite and > 0"));
}

constexpr double kPi = 3.14159265358979323846;

/// Loops shorter than this run on one thread: a parallel region costs more than it saves, and
/// on a loaded machine a waiting thread can cost a whole time slice. (Results do not depend on
/// it: every loop is deterministic for any thread count.)
/// Tests lower it to exercise the threads on small systems.
inline std::int64_t& parallel_min() {
  static std::int64_t value = 512;
  return value;
}

/// Whether every v[0 .. n) is +0 bitwise (-0, NaN and every other value have some bit set).
inline bool all_plus_zero(const double* v, std::int64_t n) {
  std::uint64_t bits = 0;
#pragma omp parallel for schedule(static) reduction(| : bits) if(n > parallel_min())
  for (std::int64_t i = 0; i < n; ++i) {
    std::uint64_t b;
    std::memcpy(&b, v + i, sizeof b);
    bits |= b;
  }
  return bits == 0;
}

/// SplitMix64: a small, fast generator whose whole state is one 64-bit word, so that a
/// checkpoint holds it exactly (docs/model.md §8).
struct Random {
  std::uint64_t state = 0;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
};

}  // namespace floes
