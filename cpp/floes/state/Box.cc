#include "floes/state/Box.h"

#include "floes/Parameters.h"

namespace floes {

void Box::validate() const {  // the ranges: Parameters.cc, group "box" (hi > lo)
  if (!bounded) return;
  for (int k = 0; k < 2; ++k) {
    parameter("box", "lo").check(lo[k], 0.0, cat("box: lo[", k, "]"));
    parameter("box", "hi").check(hi[k], lo[k], cat("box: hi[", k, "]"), cat("lo[", k, "]"));
  }
}

}  // namespace floes
