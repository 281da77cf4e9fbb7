// Bonds: parallel bonds between grain pairs, by grain ids (docs/model.md §4). Structure of arrays.
// Broken bonds stay (intact = 0) with their last state and failure record (docs/model.md §9.6).
#pragma once

#include "floes/neighbor/VerletList.h"

#include <cstdint>
#include <vector>

namespace floes {

enum class FailureMode : std::int8_t { None = 0, Tension = 1, Compression = 2, Shear = 3 };

struct Bonds {
  // identity (id_i < id_j) and fixed properties
  std::vector<Id> i, j;
  std::vector<int> type;
  std::vector<double> h;        // bond thickness h_ij [m]
  std::vector<double> created;  // creation time [s]
  // state in the co-rotating bond frame (docs/model.md §4)
  std::vector<double> fn, ft, fz;       // normal (+ compression), shear along t, vertical shear [N]
  std::vector<double> mtw, mbt, mbz;    // twist about n, bending about t, bending about z [N m]
  std::vector<std::uint8_t> intact;
  std::vector<double> failed;           // failure time [s] (NaN while intact)
  std::vector<std::int8_t> mode;        // FailureMode
  // per-bond results of the latest evaluation
  std::vector<double> fx, fy;                  // force on i [N]
  std::vector<double> mix, miy, miz;           // moment on i [N m]
  std::vector<double> mjx, mjy, mjz;           // moment on j [N m]
  std::vector<std::int8_t> failing;            // mode of failure found in this step (0: none)
  // storage positions of i and j (refreshed after re-sorting) and the gather lists
  std::vector<Index> a, b;
  GatherIndex gather;
  // per-bond constants of Eqs. 11-21, precomputed with the storage positions (radii and h are
  // fixed): k_n S, k_t S, k_t J, k_n I_x, k_n I_z, 1/S, R/J, h/I_x, R/I_z, r_i/(r_i + r_j)
  std::vector<double> kSn, kSt, kJ, kIx, kIz, invS, RJ, hIx, RIz, lfrac;

  size_t size() const { return i.size(); }
  void add(Id gi, Id gj, int type, double h, double time);
  size_t intact_count() const;
};

}  // namespace floes
