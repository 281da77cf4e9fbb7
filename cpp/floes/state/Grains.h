// Grains: disks on the sea surface, stored as a structure of arrays (docs/model.md §1).
// Ids are stable and distinct from storage positions; re-sorting permutes storage only.
#pragma once

#include "floes/common.h"
#include "floes/state/Allocators.h"

#include <vector>

namespace floes {

/// A per-grain array: cache-line aligned, on huge pages where large (state/Allocators.h).
template <class T>
using GrainArray = std::vector<T, CacheAligned<T>>;

struct Grains {
  // identity and fixed properties
  GrainArray<Id> id;
  GrainArray<int> material;
  GrainArray<double> r, h;        // radius, thickness [m]
  GrainArray<double> m, Ix, Iz;   // mass [kg]; inertia about x1/x2 and z [kg m^2] (Eq. 9)
  // state
  GrainArray<double> x, y;        // position [m]
  GrainArray<double> vx, vy;      // velocity [m/s]
  GrainArray<double> wx, wy, wz;  // angular velocity omega_1, omega_2, omega_z [rad/s]
  GrainArray<double> tx, ty;      // tilt theta_1, theta_2 (rotation angles about x1, x2) [rad]
  GrainArray<double> phi;         // in-plane orientation [rad] (output only)
  // total force and moment of the latest evaluation [N], [N m]
  GrainArray<double> fx, fy, mx, my, mz;
  // the pair part of the force (contacts, walls, bonds; no external forcing) [N]
  GrainArray<double> pfx, pfy;
  // prescribed motion: -1 = integrated; otherwise the index of the group that sets u and omega
  GrainArray<int> prescribed;
  GrainArray<std::uint8_t> prescribed_omega;  // 1: omega is prescribed too (else integrated)

  std::vector<Index> index_of;  // id -> storage position (ids are 0 .. n_ids-1)

  size_t size() const { return id.size(); }

  /// Appends one grain (validated); returns its id.
  Id add(double x, double y, double r, double h, int material, double density, double vx,
         double vy, double wx, double wy, double wz);

  /// Reorders storage: new position k holds old position order[k].
  void permute(const std::vector<Index>& order);

  Index at(Id gid) const;  // storage position of an id, ParameterError if unknown
};

}  // namespace floes
