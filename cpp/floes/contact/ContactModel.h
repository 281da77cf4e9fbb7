// The contact laws as one type: a law's header and its type in ContactModel is all that adding a
// law takes (contact/Registry.h makes its force components and lists it for the bindings).
#pragma once

#include "floes/contact/HertzDisk.h"
#include "floes/contact/HertzSphere.h"
#include "floes/contact/Linear.h"

#include <variant>

namespace floes {

/// Every contact law; the first is the default (as ContactModel{}).
using ContactModel = std::variant<HertzDisk, HertzSphere, Linear>;

}  // namespace floes
