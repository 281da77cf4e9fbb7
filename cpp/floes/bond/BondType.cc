#include "floes/bond/BondType.h"

namespace floes {

void BondType::validate() const {
  require(std::isfinite(width_ratio) && width_ratio > 0.0 && width_ratio <= 1.0,
          cat("width_ratio = ", width_ratio, " is not allowed; lambda_R must lie in (0, 1]"));
  require(std::isfinite(length_ratio) && length_ratio > 0.0 && length_ratio <= 1.0,
          cat("length_ratio = ", length_ratio, " is not allowed; lambda_b must lie in (0, 1]"));
  require_positive(young, "bond young", "Pa");
  require_positive(stiffness_ratio, "stiffness_ratio", "");
  require_positive(tensile_strength, "tensile_strength", "Pa");
  require_positive(compressive_strength, "compressive_strength", "Pa");
  require_positive(shear_strength, "shear_strength", "Pa");
  require_positive(thickness, "bond thickness", "m");
  require(std::isfinite(thickness_spread) && thickness_spread >= 0.0 &&
              thickness_spread < 2.0 * thickness,
          cat("thickness_spread = ", thickness_spread,
              " m is not allowed; it must lie in [0, 2 x thickness) = [0, ", 2.0 * thickness, ") m"));
  require(std::isfinite(retention) && retention > 0.0 && retention <= 1.0,
          cat("retention = ", retention, " is not allowed; gamma_d must lie in (0, 1]"));
  require(std::isfinite(relaxation_time) && relaxation_time >= 0.0,
          cat("relaxation_time = ", relaxation_time, " s is not allowed; it must be > 0 (or 0: none)"));
}

}  // namespace floes
