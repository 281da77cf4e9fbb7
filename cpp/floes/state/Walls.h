// Rigid walls: straight segments or infinite lines with a material and a prescribed velocity
// (docs/model.md §1). A grain-wall contact is a contact with a grain of infinite radius and mass.
#pragma once

#include "floes/common.h"

#include <vector>

namespace floes {

struct Wall {
  Vec2 start{0, 0}, end{1, 0};  // at t = 0 [m]
  Vec2 velocity{0, 0};          // [m/s], constant
  int material = 0;
  bool infinite = false;        // an infinite line through start and end

  void validate() const;
  /// Closest point of the wall to p at time t.
  Vec2 closest_point(const Vec2& p, double t) const;
};

}  // namespace floes
