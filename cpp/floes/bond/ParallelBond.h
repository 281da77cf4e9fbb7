// The parallel bond (docs/model.md §4; Eqs. 11-22): geometry, the six-scalar incremental state in the
// co-rotating bond frame, forces and moments with the lever arms of docs/model.md §2, stresses and
// the failure rule.
#pragma once

#include "floes/bond/BondType.h"
#include "floes/forcing/Simd.h"  // FLOES_ALWAYS_INLINE
#include "floes/state/Bonds.h"
#include "floes/state/Box.h"
#include "floes/state/Grains.h"

namespace floes {

/// Eqs. 11-13: the bond's section properties.
struct BondGeometry {
  double R, b, S;   // half-width, length [m]; cross-section [m^2]
  double kn, kt;    // normal and shear stiffness per unit area [Pa/m]
  double Ix, Iz, J; // second moments [m^4]

  static BondGeometry make(const BondType& t, double ri, double rj, double h) {
    BondGeometry q;
    q.R = t.width_ratio * std::min(ri, rj);
    q.b = t.length_ratio * (ri + rj);
    q.S = 2.0 * q.R * h;
    q.kn = t.young / q.b;
    q.kt = q.kn / t.stiffness_ratio;
    q.Ix = h * h * h * q.R / 6.0;
    q.Iz = 2.0 * h * q.R * q.R * q.R / 3.0;
    q.J = q.Ix + q.Iz;
    return q;
  }
};

/// Stresses of Eqs. 19-21 [Pa].
struct BondStress {
  double tau, sigma_t, sigma_c;
};

/// Eqs. 19-21 from a bond's section constants 1/S, R/J, h/I_x, R/I_z (out-of-plane bending
/// lever h as printed). The one definition for the vectorised bond loop (BondKernels.inc, inlined
/// into every instruction-set variant) and the failure classification: branch-free, elementwise
/// IEEE operations, so both get the same bits.
FLOES_ALWAYS_INLINE BondStress bond_stress(double invS, double RJ, double hIx, double RIz,
                                           double fn, double ft, double fz, double mtw, double mbt,
                                           double mbz) {
  BondStress s;
  s.tau = std::sqrt(ft * ft + fz * fz) * invS + std::fabs(mtw) * RJ;  // Eq. 19
  const double bend = std::fabs(mbt) * hIx + std::fabs(mbz) * RIz;
  s.sigma_t = -fn * invS + bend;  // Eq. 20
  s.sigma_c = fn * invS + bend;   // Eq. 21
  return s;
}

/// Eq. 22's test: nonzero if a stress exceeds its strength [Pa] (branch-free, for the loop).
FLOES_ALWAYS_INLINE int exceeds_strength(const BondStress& s, double tensile, double compressive,
                                         double shear) {
  return (s.sigma_t > tensile) | (s.sigma_c > compressive) | (s.tau > shear);
}

/// Eq. 22: the failure mode by the largest stress/strength ratio (None if intact).
inline FailureMode failure_mode(const BondType& t, const BondStress& s) {
  if (!exceeds_strength(s, t.tensile_strength, t.compressive_strength, t.shear_strength))
    return FailureMode::None;  // the common case: no division
  const double rt = s.sigma_t / t.tensile_strength, rc = s.sigma_c / t.compressive_strength,
               rs = s.tau / t.shear_strength;
  if (rt >= rc && rt >= rs) return FailureMode::Tension;
  if (rc >= rs) return FailureMode::Compression;
  return FailureMode::Shear;
}

struct ParallelBond {
  /// Fills bond p's precomputed constants (Bonds::kSn ..) from its geometry.
  static void prepare(Bonds& B, size_t p, const Grains& g, const BondType& type) {
    const Index i = B.a[p], j = B.b[p];
    const double h = B.h[p];
    const BondGeometry q = BondGeometry::make(type, g.r[i], g.r[j], h);
    B.kSn[p] = q.kn * q.S;
    B.kSt[p] = q.kt * q.S;
    B.kJ[p] = q.kt * q.J;
    B.kIx[p] = q.kn * q.Ix;
    B.kIz[p] = q.kn * q.Iz;
    B.invS[p] = 1.0 / q.S;
    B.RJ[p] = q.R / q.J;
    B.hIx[p] = h / q.Ix;
    B.RIz[p] = q.R / q.Iz;
    B.lfrac[p] = g.r[i] / (g.r[i] + g.r[j]);
  }
};

/// The arrays of a step's bond evaluation: raw pointers taken once, so that the per-bond work
/// (bond_range(), BondKernels.inc: the arithmetic of Eqs. 14-22) is nothing else. Needs
/// ParallelBond::prepare() after creation and after every re-sort.
class ParallelBondKernel {
 public:
  ParallelBondKernel(Bonds& B, const Grains& g, const Box& box, double dt, Quasi3D q3d,
                     const double* zdot, bool increment, bool in_plane = false)
      : box_(box), dt_(dt), q3d_(q3d), zdot_(zdot), increment_(increment), in_plane_(in_plane),
        a_(B.a.data()), b_(B.b.data()),
        x_(g.x.data()), y_(g.y.data()), vx_(g.vx.data()), vy_(g.vy.data()),
        wx_(g.wx.data()), wy_(g.wy.data()), wz_(g.wz.data()),
        kSn_(B.kSn.data()), kSt_(B.kSt.data()), kJ_(B.kJ.data()), kIx_(B.kIx.data()),
        kIz_(B.kIz.data()), invS_(B.invS.data()), RJ_(B.RJ.data()), hIx_(B.hIx.data()),
        RIz_(B.RIz.data()), lfrac_(B.lfrac.data()),
        fn_(B.fn.data()), ft_(B.ft.data()), fz_(B.fz.data()), mtw_(B.mtw.data()),
        mbt_(B.mbt.data()), mbz_(B.mbz.data()),
        result_(B.result.data()), tilt_result_(B.tilt_result.data()),
        failing_(B.failing.data()) {}

  const Box& box_;
  const double dt_;
  const Quasi3D q3d_;
  const double* zdot_;
  const bool increment_;
  // every grain's omega_1, omega_2 and every bond's f_z, m_tw, m_bt are +0 (an in-plane run,
  // docs/design.md): Eqs. 14-17 keep that state at +0, so it is neither read nor written
  const bool in_plane_;
  const Index *a_, *b_;
  const double *x_, *y_, *vx_, *vy_, *wx_, *wy_, *wz_;
  const double *kSn_, *kSt_, *kJ_, *kIx_, *kIz_, *invS_, *RJ_, *hIx_, *RIz_, *lfrac_;
  double *fn_, *ft_, *fz_, *mtw_, *mbt_, *mbz_;
  double* result_;       // kBondResults per bond (Bonds::result)
  double* tilt_result_;  // kTiltResults per bond (Bonds::tilt_result; not written in the plane)
  std::int8_t* failing_;
};

/// Failure flag of a bond whose stress exceeds a strength, before its mode is known.
constexpr std::int8_t kClassify = 4;

/// Bonds per block of the vectorised loop (and of the threads' work in BondForces).
constexpr std::int64_t kBondBlock = 256;

/// Per-type data and flags of the vectorised bond loop.
struct BondLoopArgs {
  const std::uint8_t* intact;
  const int* type;
  const double *gamma, *tensile, *compressive, *shear;  // per bond type
};

/// Evaluates the intact bonds in [p0, p1) with the instruction-set variant `level`
/// (forcing/Simd.h): if `increment`, updates the six-scalar state (Eqs. 14-17); sets the forces
/// and moments on both grains (Eq. 18) and the failure flag (0, or kClassify when a stress of
/// Eqs. 19-21 exceeds its strength; classify_failures() then sets the mode). Broken bonds are
/// left untouched. Each bond's bits depend neither on the variant nor on the blocking. Returns
/// nonzero if any bond may fail.
int bond_range(int level, const ParallelBondKernel& K, const BondLoopArgs& A, std::int64_t p0,
               std::int64_t p1);
/// Sets the failure mode (Eq. 22) of the bonds in [p0, p1) flagged kClassify from their stored
/// state.
void classify_failures(Bonds& B, const BondType* types, std::int64_t p0, std::int64_t p1);

}  // namespace floes
