#include "floes/state/Walls.h"

namespace floes {

void Wall::validate() const {
  for (int k = 0; k < 2; ++k) {
    require_finite(start[k], "wall start");
    require_finite(end[k], "wall end");
    require_finite(velocity[k], "wall velocity");
  }
  require((end - start).norm() > 0.0, "wall: start and end must differ (a wall of zero length)");
}

Vec2 Wall::closest_point(const Vec2& p, double t) const {
  const Vec2 a = start + velocity * t;
  const Vec2 ab = end - start;
  double s = (p - a).dot(ab) / ab.squaredNorm();
  if (!infinite) s = std::min(1.0, std::max(0.0, s));
  return a + s * ab;
}

}  // namespace floes
