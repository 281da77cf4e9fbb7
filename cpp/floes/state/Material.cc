#include "floes/state/Material.h"

#include "floes/Parameters.h"

namespace floes {

void Material::validate() const {  // the ranges: Parameters.cc, group "material"
  parameter("material", "density").check(density);
  parameter("material", "young").check(young);
  parameter("material", "poisson").check(poisson);
  parameter("material", "friction").check(friction);
  parameter("material", "restitution").check(restitution);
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
