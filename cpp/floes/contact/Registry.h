// Maps a contact law's config name to its type, and makes its force components (grain and wall
// contacts templated on the law). Adding a law: one header + its type in ContactModel
// (ContactModel.h).
// The names and descriptions are defined here once, each law's parameters (with units and ranges)
// once in the parameter table (Parameters.cc, the group named after the law); Python reads both
// through floes._core.contact_laws().
#pragma once

#include "floes/contact/ContactModel.h"
#include "floes/contact/GrainContacts.h"
#include "floes/contact/WallContacts.h"

#include <memory>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace floes {

/// What a law is, for the bindings and the docs.
struct ContactLawInfo {
  std::string name, description;
  std::vector<LawParameter> parameters;
};

namespace detail {
template <size_t... K>
std::vector<ContactLawInfo> contact_law_table(std::index_sequence<K...>) {
  return {ContactLawInfo{std::variant_alternative_t<K, ContactModel>::name,
                         std::variant_alternative_t<K, ContactModel>::description,
                         std::variant_alternative_t<K, ContactModel>::parameters()}...};
}
}  // namespace detail

/// Every contact law, in the order of ContactModel; the first is the default (as ContactModel{}).
inline std::vector<ContactLawInfo> contact_laws() {
  return detail::contact_law_table(std::make_index_sequence<std::variant_size_v<ContactModel>>{});
}

/// The names as an error message lists them: 'hertz-disk', 'hertz', 'linear'.
inline std::string contact_law_names() {
  std::string s;
  for (const auto& law : contact_laws()) s += (s.empty() ? "'" : ", '") + law.name + "'";
  return s;
}

inline ContactModel make_contact_model(const std::string& name, double stiffness = 0.0) {
  if (name == HertzDisk::name) return HertzDisk{};
  if (name == HertzSphere::name) return HertzSphere{};
  if (name == Linear::name) {
    parameter(Linear::name, "stiffness").check(stiffness);
    Linear l;
    l.params.stiffness = stiffness;
    return l;
  }
  throw ParameterError(cat("contact = '", name, "' is not a known contact law; allowed: ",
                           contact_law_names()));
}

inline std::string contact_model_name(const ContactModel& m) {
  return std::visit([](const auto& law) { return std::string(law.name); }, m);
}

/// The grain-grain and grain-wall components of a law.
struct ContactComponents {
  std::unique_ptr<ForceComponent> grains, walls;
};

inline ContactComponents make_contact_components(const ContactModel& model, VerletList& verlet,
                                                 const std::vector<Wall>& walls,
                                                 const MaterialTable& materials, bool limit_force) {
  return std::visit(
      [&](const auto& law) {
        using Law = std::decay_t<decltype(law)>;
        ContactComponents c;
        c.grains = std::make_unique<GrainContacts<Law>>(law, verlet, materials, limit_force);
        c.walls = std::make_unique<WallContacts<Law>>(law, verlet, walls, materials, limit_force);
        return c;
      },
      model);
}

}  // namespace floes
