// Bond types: the parameters of a family of parallel bonds (docs/model.md §1, Sect. 5 of the paper).
#pragma once

#include "floes/common.h"

namespace floes {

enum class Quasi3D { Planar, Design, Heave };  // docs/model.md §4

struct BondType {
  double width_ratio = 1.0;            // lambda_R in (0, 1]: R_ij = lambda_R min(r_i, r_j)
  double length_ratio = 0.8;           // lambda_b in (0, 1]: b_ij = lambda_b (r_i + r_j)
  double young = 6e9;                  // E_b [Pa]
  double stiffness_ratio = 2.5;        // lambda_ns = k_n / k_t
  double tensile_strength = 1e5;       // sigma_t,max [Pa]
  double compressive_strength = 1e6;   // sigma_c,max [Pa]
  double shear_strength = 1e6;         // tau_max [Pa]
  double thickness = 1.0;              // h_m, mean bond thickness [m]
  double thickness_spread = 0.0;       // delta_h: h_ij uniform in [h_m - delta_h/2, h_m + delta_h/2] [m]
  double retention = 1.0;              // gamma_d per step in (0, 1] (used when relaxation_time <= 0)
  double relaxation_time = 0.0;        // tau_b [s]; > 0: gamma_d = exp(-dt / tau_b)

  void validate() const;
  double gamma(double dt) const {
    return relaxation_time > 0.0 ? std::exp(-dt / relaxation_time) : retention;
  }
};

}  // namespace floes
