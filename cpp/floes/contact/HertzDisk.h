// `hertz-disk`: disks in edge contact, DESIgn's "hertz/disk" law (docs/model.md §3), the default.
#pragma once

#include "floes/contact/ContactLaw.h"

namespace floes {

struct HertzDisk {
  struct Params {};
  Params params;
  static constexpr const char* name = "hertz-disk";
  static constexpr const char* description =
      "DESIgn's hertz/disk law: disks in edge contact, plane-Hertz stiffness k_n = pi E* h_c f(x) "
      "(the default; docs/model.md §3)";
  static std::vector<LawParameter> parameters() { return {}; }

  FLOES_ALWAYS_INLINE ContactCoefficients coefficients(const ContactGeometry& g,
                                                      const PairMaterial& pm) const {
    // x = delta R* / (2 h_c^2); f(x) a rational fit of the plane Hertz solution
    const double x = g.delta * g.Rstar / (2.0 * g.hc * g.hc);
    const double f = (0.9117 * x * x + 0.2722 * x + 0.003324) / (x * x + 1.524 * x + 0.03159);
    ContactCoefficients c;
    c.kn = kPi * pm.Estar * g.hc * f;
    const double ratio = pm.Gstar / pm.Estar;
    c.kt = 6.0 * ratio * c.kn;
    const double root = std::sqrt(c.kn * g.mstar);
    c.cn = std::sqrt(5.0) * std::fabs(pm.beta) * root;
    c.ct = 2.0 * std::sqrt(5.0) * std::fabs(pm.beta) * root * std::sqrt(ratio);
    return c;
  }
};

}  // namespace floes
