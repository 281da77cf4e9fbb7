// `hertz`: LIGGGHTS' sphere-like Hertz law (docs/model.md §3).
#pragma once

#include "floes/contact/ContactLaw.h"

namespace floes {

struct HertzSphere {
  struct Params {};
  Params params;
  static constexpr const char* name = "hertz";
  static constexpr const char* description =
      "LIGGGHTS' sphere-like Hertz law, F_n ~ delta^(3/2) (docs/model.md §3)";
  static std::vector<LawParameter> parameters() { return {}; }

  FLOES_ALWAYS_INLINE ContactCoefficients coefficients(const ContactGeometry& g,
                                                      const PairMaterial& pm) const {
    const double root = std::sqrt(g.Rstar * g.delta);
    const double Sn = 2.0 * pm.Estar * root;
    const double St = 8.0 * pm.Gstar * root;
    ContactCoefficients c;
    c.kn = (4.0 / 3.0) * pm.Estar * root;  // secant stiffness: F = k_n delta
    c.kt = St;
    const double k = 2.0 * std::sqrt(5.0 / 6.0) * std::fabs(pm.beta);
    c.cn = k * std::sqrt(Sn * g.mstar);
    c.ct = k * std::sqrt(St * g.mstar);
    return c;
  }
};

}  // namespace floes
