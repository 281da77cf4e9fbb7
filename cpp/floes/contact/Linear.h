// `linear`: constant-stiffness spring-dashpot, the verification law (docs/model.md §3, §9.3).
// A binary collision has restitution e exactly (to integration error).
#pragma once

#include "floes/contact/ContactLaw.h"

namespace floes {

struct Linear {
  struct Params {
    double stiffness = 1e8;  // k_n [N/m]
  };
  Params params;
  static constexpr const char* name = "linear";
  static constexpr const char* description =
      "constant-stiffness spring-dashpot, the verification law: a binary collision has "
      "restitution e exactly (docs/model.md §3, §9.3)";
  static std::vector<LawParameter> parameters() {
    return parameter_group(name);  // Parameters.cc: stiffness k_n [N/m], > 0
  }

  FLOES_ALWAYS_INLINE ContactCoefficients coefficients(const ContactGeometry& g,
                                                      const PairMaterial& pm) const {
    ContactCoefficients c;
    c.kn = params.stiffness;
    c.kt = 4.0 * (pm.Gstar / pm.Estar) * c.kn;  // = k_n 2(1-nu)/(2-nu) for equal materials
    c.cn = 2.0 * std::fabs(pm.beta) * std::sqrt(c.kn * g.mstar);
    c.ct = 2.0 * std::fabs(pm.beta) * std::sqrt(c.kt * g.mstar);
    return c;
  }
};

}  // namespace floes
