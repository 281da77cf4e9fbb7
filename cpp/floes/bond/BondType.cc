#include "floes/bond/BondType.h"

#include "floes/Parameters.h"

namespace floes {

void BondType::validate() const {  // the ranges: Parameters.cc, group "bond_type"
  const auto check = [](const char* name, double v, double ref = 0.0) {
    parameter("bond_type", name).check(v, ref);
  };
  check("width_ratio", width_ratio);
  check("length_ratio", length_ratio);
  check("young", young);
  check("stiffness_ratio", stiffness_ratio);
  check("tensile_strength", tensile_strength);
  check("compressive_strength", compressive_strength);
  check("shear_strength", shear_strength);
  check("thickness", thickness);
  check("thickness_spread", thickness_spread, thickness);  // < 2 x thickness
  check("retention", retention);
  if (relaxation_time != 0.0) check("relaxation_time", relaxation_time);  // 0: none (retention)
}

}  // namespace floes
