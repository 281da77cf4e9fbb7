#include "floes/bond/ParallelBond.h"

#include "floes/forcing/Simd.h"

#include <cmath>
#include <limits>

namespace floes {

// The bond loop, once per instruction set (forcing/Simd.h).
namespace bond_isa {
#define FLOES_SIMD_KERNELS "floes/bond/BondKernels.inc"
#include "floes/forcing/SimdVariants.inc"
#undef FLOES_SIMD_KERNELS
}  // namespace bond_isa

int bond_range(int level, const ParallelBondKernel& K, const BondLoopArgs& A, std::int64_t p0,
               std::int64_t p1) {
  using namespace bond_isa;
  return FLOES_SIMD_DISPATCH(level, bond_range, K, A, p0, p1);
}

void classify_failures(Bonds& B, const BondType* types, std::int64_t p0, std::int64_t p1) {
  for (std::int64_t p = p0; p < p1; ++p) {
    if (B.failing[p] != kClassify) continue;
    const BondStress s = bond_stress(B.invS[p], B.RJ[p], B.hIx[p], B.RIz[p], B.fn[p], B.ft[p],
                                     B.fz[p], B.mtw[p], B.mbt[p], B.mbz[p]);
    B.failing[p] = static_cast<std::int8_t>(failure_mode(types[B.type[p]], s));
  }
}

}  // namespace floes
