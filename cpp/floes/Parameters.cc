#include "floes/Parameters.h"

#include <cstdio>
#include <cstdlib>

namespace floes {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();

Parameter number(const char* group, const char* name, const char* unit, const char* symbol,
                 const char* description, double lo, bool lo_open, double hi, bool hi_open) {
  Parameter p;
  p.group = group;
  p.name = name;
  p.unit = unit;
  p.symbol = symbol;
  p.description = description;
  p.lo = lo;
  p.hi = hi;
  p.lo_open = lo_open || !std::isfinite(lo);
  p.hi_open = hi_open || !std::isfinite(hi);
  return p;
}

// shorthands for the common ranges
Parameter positive(const char* g, const char* n, const char* u, const char* s, const char* d) {
  return number(g, n, u, s, d, 0.0, true, kInf, true);
}
Parameter non_negative(const char* g, const char* n, const char* u, const char* s, const char* d) {
  return number(g, n, u, s, d, 0.0, false, kInf, true);
}
Parameter fraction(const char* g, const char* n, const char* s, const char* d) {  // (0, 1]
  return number(g, n, "", s, d, 0.0, true, 1.0, false);
}
Parameter integer_from(const char* g, const char* n, const char* d, double lo) {
  Parameter p = number(g, n, "", "", d, lo, false, kInf, true);
  p.integer = true;
  return p;
}

std::vector<Parameter> make_table() {
  std::vector<Parameter> t;
  // grain and wall materials (docs/model.md §1, §3)
  t.push_back(positive("material", "density", "kg/m^3", "ρ", "density"));
  t.push_back(positive("material", "young", "Pa", "E", "Young modulus"));
  t.push_back(number("material", "poisson", "", "ν", "Poisson ratio", -1.0, true, 0.5, true));
  t.push_back(non_negative("material", "friction", "", "μ", "Coulomb friction coefficient"));
  t.push_back(fraction("material", "restitution", "e", "restitution coefficient"));
  // grains (docs/model.md §1): disks of radius r_i and thickness h_i, m_i = π ρ h_i r_i²
  t.push_back(positive("grain", "radius", "m", "r_i", "grain radius"));
  t.push_back(positive("grain", "thickness", "m", "h_i", "grain thickness"));
  // the simulation (docs/model.md §8, §9)
  t.push_back(positive("simulation", "dt", "s", "Δt", "time step"));
  t.push_back(fraction("simulation", "dt_safety", "s", "safety factor of the stable time step"));
  t.push_back(positive("simulation", "skin", "m", "", "Verlet skin (default 0.1 × the largest radius)"));
  t.push_back(integer_from("simulation", "sort_every", "re-sort the grains every this many list builds", 1.0));
  t.push_back(integer_from("simulation", "seed", "seed of the simulation's generator (bond thicknesses)", 0.0));
  {
    Parameter q;
    q.group = "simulation";
    q.name = "quasi3d";
    q.description = "vertical bond shear variant (docs/model.md §4)";
    q.choices = {"planar", "design", "heave"};
    t.push_back(q);
  }
  // the linear contact law (contact/Linear.h): its parameters form the group named after it
  t.push_back(positive("linear", "stiffness", "N/m", "k_n", "normal stiffness"));
  // the domain (state/Box.h): hi > lo along each axis
  t.push_back(number("box", "lo", "m", "", "lower corner", -kInf, true, kInf, true));
  {
    Parameter hi = number("box", "hi", "m", "", "upper corner", -kInf, true, kInf, true);
    hi.lo_of = {"lo", 1.0};
    t.push_back(hi);
  }
  // bond types (docs/model.md §1, §4; Eqs. 11-22)
  t.push_back(fraction("bond_type", "width_ratio", "λ_R", "bond half-width R = λ_R min(r_i, r_j)"));
  t.push_back(fraction("bond_type", "length_ratio", "λ_b", "bond length b = λ_b (r_i + r_j)"));
  t.push_back(positive("bond_type", "young", "Pa", "E_b", "bond Young modulus (k_n = E_b / b)"));
  t.push_back(positive("bond_type", "stiffness_ratio", "", "λ_ns", "λ_ns = k_n / k_t"));
  t.push_back(positive("bond_type", "tensile_strength", "Pa", "σ_t,max", "tensile strength"));
  t.push_back(positive("bond_type", "compressive_strength", "Pa", "σ_c,max", "compressive strength"));
  t.push_back(positive("bond_type", "shear_strength", "Pa", "τ_max", "shear strength"));
  t.push_back(positive("bond_type", "thickness", "m", "h_m", "mean bond thickness"));
  {
    Parameter s = non_negative("bond_type", "thickness_spread", "m", "δ_h",
                               "spread δ_h of the bond thicknesses: each uniform in [h_m − δ_h/2, h_m + δ_h/2]");
    s.hi_of = {"thickness", 2.0};
    s.hi_open = true;
    t.push_back(s);
  }
  t.push_back(fraction("bond_type", "retention", "γ_d", "retention factor γ_d per step (default 1: elastic)"));
  t.push_back(positive("bond_type", "relaxation_time", "s", "τ_b", "relaxation time τ_b instead of retention: γ_d = exp(−Δt/τ_b)"));
  // bonding grains that touch (bond_neighbours, schedule_bonding; docs/bonds.md)
  t.push_back(non_negative("bonding", "max_gap", "m", "", "largest gap d − r_i − r_j bonded"));
  t.push_back(positive("bonding", "every", "s", "", "interval of scheduled bonding (refreezing)"));
  // air and water drag (docs/model.md §5, Eqs. 28-30)
  t.push_back(positive("drag", "air_density", "kg/m^3", "ρ_a", "air density"));
  t.push_back(positive("drag", "water_density", "kg/m^3", "ρ_w", "water density ρ_w (also used by the wave torque)"));
  t.push_back(non_negative("drag", "skin_air", "", "C_ha", "skin drag coefficient, air"));
  t.push_back(non_negative("drag", "skin_water", "", "C_hw", "skin drag coefficient, water"));
  t.push_back(non_negative("drag", "form_air", "", "C_va", "form drag coefficient, air"));
  t.push_back(non_negative("drag", "form_water", "", "C_vw", "form drag coefficient, water"));
  // surface waves (docs/model.md §5, Eq. 31): floes.Waves; amplitude, period, direction and phase
  // per component
  const double any_lo = -kInf, any_hi = kInf;
  t.push_back(non_negative("waves", "amplitude", "m", "a_n", "amplitude of each component"));
  t.push_back(positive("waves", "period", "s", "T_n", "period of each component; ω_n = 2π / T_n"));
  t.push_back(number("waves", "direction", "rad", "θ_n",
                     "propagation direction of each component, counter-clockwise from +x",
                     any_lo, true, any_hi, true));
  t.push_back(number("waves", "phase", "rad", "φ_n", "phase of each component", any_lo, true,
                     any_hi, true));
  t.push_back(positive("waves", "depth", "m", "H", "water depth (none: deep water)"));
  {
    Parameter a;
    a.group = "waves";
    a.name = "average";
    a.description = "how a grain averages the surface: along its diameter or over the disk";
    a.choices = {"diameter", "disk"};
    t.push_back(a);
  }
  t.push_back(non_negative("waves", "ramp", "s", "t_ramp", "ramp-in time (0: on at t = 0)"));
  t.push_back(positive("waves", "gravity", "m/s^2", "g", "gravitational acceleration"));
  // the core's form of a component's frequency (WaveSpec::omega = 2π / period)
  t.push_back(positive("wave_spec", "omega", "rad/s", "ω_n", "angular frequency of each component"));
  // JONSWAP spectra (floes.Waves.jonswap; docs/forcing.md)
  t.push_back(positive("jonswap", "hs", "m", "H_s", "significant wave height"));
  t.push_back(positive("jonswap", "tp", "s", "T_p", "peak period"));
  t.push_back(number("jonswap", "gamma", "", "γ", "peak enhancement", 1.0, false, kInf, true));
  t.push_back(positive("jonswap", "spreading", "", "s", "directional spreading exponent"));
  t.push_back(integer_from("jonswap", "n_frequencies", "number of frequencies (wavenumbers)", 1.0));
  t.push_back(integer_from("jonswap", "n_directions", "number of directions", 1.0));
  t.push_back(integer_from("jonswap", "seed", "seed of the phases (numpy.random.default_rng)", 0.0));
  return t;
}

std::string relative_text(const RelativeEnd& e, const std::string& label = "") {
  const std::string& who = label.empty() ? e.parameter : label;
  return e.factor == 1.0 ? who : format_g(e.factor) + " × " + who;
}
}  // namespace

std::string format_g(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string format_value(double v) {
  if (!std::isfinite(v)) return std::isnan(v) ? "nan" : v > 0 ? "inf" : "-inf";
  char buf[40];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

bool Parameter::contains(double v, double ref) const {
  if (!std::isfinite(v)) return false;
  const double a = lower(ref), b = upper(ref);
  const bool above = lo_open ? v > a : v >= a;
  const bool below = hi_open ? v < b : v <= b;
  return above && below && (!integer || v == std::floor(v));
}

std::string Parameter::range_text(double ref) const {
  const double a = lower(ref), b = upper(ref);
  return std::string(lo_open || !std::isfinite(a) ? "(" : "[") + format_g(a) + ", " + format_g(b) +
         (hi_open || !std::isfinite(b) ? ")" : "]");
}

std::string Parameter::range_symbolic() const {
  const std::string a = lo_of.parameter.empty() ? format_g(lo) : relative_text(lo_of);
  const std::string b = hi_of.parameter.empty() ? format_g(hi) : relative_text(hi_of);
  return std::string(lo_open ? "(" : "[") + a + ", " + b + (hi_open ? ")" : "]");
}

std::string Parameter::relation_text(const std::string& ref_label) const {
  if (!hi_of.parameter.empty()) return " (below " + relative_text(hi_of, ref_label) + ")";
  if (!lo_of.parameter.empty()) return " (above " + relative_text(lo_of, ref_label) + ")";
  return "";
}

void Parameter::check(double v, double ref, const std::string& label,
                      const std::string& ref_label) const {
  if (contains(v, ref)) return;
  const std::string who = label.empty() ? group + ": " + name : label;
  const std::string u = unit.empty() ? "" : " " + unit;
  const std::string rng = range_text(ref) + u + relation_text(ref_label);
  const std::string shown = format_value(v);
  if (integer)
    throw ParameterError(cat(who, " = ", shown, " is not allowed; it must be an integer in ", rng));
  if (!std::isfinite(v))
    throw ParameterError(cat(who, " = ", shown, u, " is not allowed; it must be a finite number in ", rng));
  throw ParameterError(cat(who, " = ", shown, u, " is not allowed; it must lie in ", rng));
}

void Parameter::check_choice(const std::string& v, const std::string& label) const {
  for (const auto& c : choices)
    if (v == c) return;
  std::string allowed;
  for (size_t k = 0; k < choices.size(); ++k)
    allowed += (k == 0 ? "'" : k + 1 == choices.size() ? " or '" : ", '") + choices[k] + "'";
  const std::string who = label.empty() ? group + ": " + name : label;
  throw ParameterError(cat(who, " = '", v, "' is not allowed; choose one of ", allowed));
}

const std::vector<Parameter>& parameter_table() {
  static const std::vector<Parameter> table = make_table();
  return table;
}

const Parameter& parameter(const std::string& group, const std::string& name) {
  for (const auto& p : parameter_table())
    if (p.group == group && p.name == name) return p;
  throw std::logic_error("floes: no parameter " + group + "." + name + " in the table");
}

std::vector<Parameter> parameter_group(const std::string& group) {
  std::vector<Parameter> out;
  for (const auto& p : parameter_table())
    if (p.group == group) out.push_back(p);
  return out;
}

}  // namespace floes
