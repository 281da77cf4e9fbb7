// Prescribed motion (docs/model.md §5, §9.8): a group of grains whose velocity and angular velocity
// are set from a function of time instead of integrated (the driven bands of a strain test).
#pragma once

#include "floes/common.h"

#include <Eigen/Core>
#include <functional>
#include <vector>

namespace floes {

/// A value (up to 3 components) as a function of time: constant, a linear ramp from `start` at
/// t0 to `end` at t1 (constant outside), or a callback.
struct TimeFunction {
  enum class Kind { Constant, Ramp, Callback };
  Kind kind = Kind::Constant;
  Eigen::Vector3d start = Eigen::Vector3d::Zero(), end = Eigen::Vector3d::Zero();
  double t0 = 0.0, t1 = 1.0;
  std::function<Eigen::Vector3d(double)> callback;

  Eigen::Vector3d at(double t) const {
    switch (kind) {
      case Kind::Constant:
        return start;
      case Kind::Ramp: {
        const double s = std::min(1.0, std::max(0.0, (t - t0) / (t1 - t0)));
        return start + s * (end - start);
      }
      case Kind::Callback:
        return callback(t);
    }
    return start;
  }
};

struct PrescribedGroup {
  std::vector<Id> ids;
  TimeFunction velocity;   // components 0, 1 used [m/s]
  TimeFunction omega;      // [rad/s]
  bool omega_full = false; // false: a scalar sets omega_z, omega_1 = omega_2 = 0 (tilt held)
  bool omega_free = false; // true: only the velocity is prescribed; omega is integrated
};

}  // namespace floes
