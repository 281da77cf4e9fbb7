#include "floes/state/Box.h"

namespace floes {

void Box::validate() const {
  if (!bounded) return;
  for (int k = 0; k < 2; ++k) {
    require(std::isfinite(lo[k]) && std::isfinite(hi[k]) && hi[k] > lo[k],
            cat("box: hi[", k, "] = ", hi[k], " m must be finite and > lo[", k, "] = ", lo[k], " m"));
  }
}

}  // namespace floes
