// Grains: disks on the sea surface, stored as a structure of arrays (docs/model.md §1).
// Ids are stable and distinct from storage positions; re-sorting permutes storage only.
#pragma once

#include "floes/common.h"

#include <vector>

namespace floes {

struct Grains {
  // identity and fixed properties
  std::vector<Id> id;
  std::vector<int> material;
  std::vector<double> r, h;        // radius, thickness [m]
  std::vector<double> m, Ix, Iz;   // mass [kg]; inertia about x1/x2 and z [kg m^2] (Eq. 9)
  // state
  std::vector<double> x, y;        // position [m]
  std::vector<double> vx, vy;      // velocity [m/s]
  std::vector<double> wx, wy, wz;  // angular velocity omega_1, omega_2, omega_z [rad/s]
  std::vector<double> tx, ty;      // tilt theta_1, theta_2 (rotation angles about x1, x2) [rad]
  std::vector<double> phi;         // in-plane orientation [rad] (output only)
  // total force and moment of the latest evaluation [N], [N m]
  std::vector<double> fx, fy, mx, my, mz;
  // the pair part of the force (contacts, walls, bonds; no external forcing) [N]
  std::vector<double> pfx, pfy;
  // prescribed motion: -1 = integrated; otherwise the index of the group that sets u and omega
  std::vector<int> prescribed;
  std::vector<std::uint8_t> prescribed_omega;  // 1: omega is prescribed too (else integrated)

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
