#include "floes/state/Material.h"

namespace floes {

void Material::validate() const {
  require_positive(density, "density", "kg/m^3");
  require_positive(young, "young", "Pa");
  require(std::isfinite(poisson) && poisson > -1.0 && poisson < 0.5,
          cat("poisson = ", poisson, " is not allowed; the Poisson ratio must lie in (-1, 0.5)"));
  require(std::isfinite(friction) && friction >= 0.0,
          cat("friction = ", friction, " is not allowed; the friction coefficient must be >= 0"));
  require(std::isfinite(restitution) && restitution > 0.0 && restitution <= 1.0,
          cat("restitution = ", restitution,
              " is not allowed; the restitution coefficient must lie in (0, 1]"));
}

PairMaterial PairMaterial::combine(const Material& a, const Material& b) {
  PairMaterial p;
  p.Estar = 1.0 / ((1 - a.poisson * a.poisson) / a.young + (1 - b.poisson * b.poisson) / b.young);
  p.Gstar = 1.0 / (2 * (2 - a.poisson) * (1 + a.poisson) / a.young +
                   2 * (2 - b.poisson) * (1 + b.poisson) / b.young);
  p.mu = std::min(a.friction, b.friction);
  const double e = std::min(a.restitution, b.restitution);
  const double le = std::log(e);
  p.beta = le / std::sqrt(le * le + kPi * kPi);
  return p;
}

int MaterialTable::add(const Material& m) {
  m.validate();
  materials_.push_back(m);
  const int n = size();
  pairs_.assign(static_cast<size_t>(n) * n, PairMaterial{});
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) pairs_[a * n + b] = PairMaterial::combine(materials_[a], materials_[b]);
  return n - 1;
}

}  // namespace floes
