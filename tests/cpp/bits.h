// Bitwise comparison of two arrays, for the tests that pin kernels to identical results.
#pragma once

#include <cstring>
#include <vector>

namespace floes::test {

/// True when a and b have the same length and the same bytes.
template <class T, class A>
bool same_bits(const std::vector<T, A>& a, const std::vector<T, A>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

/// True when a and b have the same bits (NaN equals NaN of the same bits; +0 differs from -0).
inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace floes::test
