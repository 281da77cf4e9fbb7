// Maps a contact law's config name to its type. Adding a law: one header + one line here.
#pragma once

#include "floes/contact/HertzDisk.h"
#include "floes/contact/HertzSphere.h"
#include "floes/contact/Linear.h"

#include <string>
#include <variant>

namespace floes {

using ContactModel = std::variant<HertzDisk, HertzSphere, Linear>;

inline ContactModel make_contact_model(const std::string& name, double stiffness = 0.0) {
  if (name == HertzDisk::name) return HertzDisk{};
  if (name == HertzSphere::name) return HertzSphere{};
  if (name == Linear::name) {
    require_positive(stiffness, "linear stiffness", "N/m");
    Linear l;
    l.params.stiffness = stiffness;
    return l;
  }
  throw ParameterError(cat("contact = '", name,
                           "' is not a known contact law; allowed: 'hertz-disk', 'hertz', 'linear'"));
}

inline std::string contact_model_name(const ContactModel& m) {
  return std::visit([](const auto& law) { return std::string(law.name); }, m);
}

}  // namespace floes
