// Grain and wall material (docs/model.md §1): density, elastic moduli, friction and restitution.
#pragma once

#include "floes/common.h"

#include <vector>

namespace floes {

struct Material {
  double density = 910.0;    // rho [kg m^-3]
  double young = 6e9;        // E [Pa]
  double poisson = 0.33;     // nu [-], in (-1, 0.5)
  double friction = 0.7;     // mu [-], >= 0 (Coulomb, Eq. 10)
  double restitution = 0.5;  // e [-], in (0, 1]

  /// Throws ParameterError naming the first bad parameter.
  void validate() const;
};

/// Effective properties of a pair of materials (docs/model.md §3, §9.3), precomputed once.
struct PairMaterial {
  double Estar = 0;  // 1/E* = (1-nu_i^2)/E_i + (1-nu_j^2)/E_j
  double Gstar = 0;  // 1/G* = 2(2-nu_i)(1+nu_i)/E_i + ...
  double mu = 0;     // min(mu_i, mu_j)
  double beta = 0;   // ln e / sqrt(ln^2 e + pi^2) with e = min(e_i, e_j); <= 0

  static PairMaterial combine(const Material& a, const Material& b);
};

/// A symmetric table of pair properties for every pair of registered materials.
class MaterialTable {
 public:
  int add(const Material& m);  // returns the material index
  int size() const { return static_cast<int>(materials_.size()); }
  const Material& operator[](int k) const { return materials_[k]; }
  const PairMaterial& pair(int a, int b) const { return pairs_[a * size() + b]; }
  /// The table as one array, row a * size() + b (for the vectorised contact loop).
  const PairMaterial* pairs() const { return pairs_.data(); }

 private:
  std::vector<Material> materials_;
  std::vector<PairMaterial> pairs_;
};

}  // namespace floes
