// The grain-grain contact loop, once per instruction set (forcing/Simd.h), for every law of
// ContactModel (ContactModel.h).
#include "floes/contact/ContactKernel.h"
#include "floes/forcing/Simd.h"

#include <cmath>
#include <variant>

namespace floes {

namespace contact_isa {
#define FLOES_SIMD_KERNELS "floes/contact/ContactKernels.inc"
#include "floes/forcing/SimdVariants.inc"
#undef FLOES_SIMD_KERNELS
}  // namespace contact_isa

std::int64_t contact_range(int level, const ContactModel& model, const ContactKernel& K,
                           std::int64_t p0, std::int64_t p1) {
  using namespace contact_isa;
  return std::visit(
      [&](const auto& law) { return FLOES_SIMD_DISPATCH(level, contact_range, law, K, p0, p1); },
      model);
}

}  // namespace floes
