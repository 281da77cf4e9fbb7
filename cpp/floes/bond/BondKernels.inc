// The bond loop (see ParallelBond.h: bond_range), compiled once per instruction set by
// ParallelBond.cc through SimdVariants.inc (see forcing/Simd.h), inside a namespace named
// FLOES_ISA. Eqs. 14-21 written without branches (Eqs. 19-21: bond_stress(), shared with the
// failure classification), so that the compiler vectorises the loop across bonds (gathers of
// the grains' states); elementwise IEEE operations only, so every bond gets the same bits on
// every variant. Broken bonds keep their stored values. The failure mode
// of a bond whose stress exceeds a strength is left to the caller (flag kClassify): rare.
// NOLINT(build/header_guard): meant to be included several times.

namespace FLOES_ISA {

/// The grains' states of the block's bonds, gathered into contiguous buffers by plain scalar
/// loads (independent loads keep many cache misses in flight; the compiler's emulated vector
/// gathers would chain them), so that the arithmetic below runs on streams.
enum BondGathered : int { gDX, gDY, gVX, gVY, gWXi, gWXj, gWYi, gWYj, gWZi, gWZj, gZ, kGathered };

/// Rows of the block buffers: kBondBlock doubles and one cache line more, so that the rows
/// (2 KB each unpadded) do not all fall into the same two sets of a 4 KB-periodic L1 cache.
constexpr std::int64_t kRow = kBondBlock + 8;

template <int Q, bool InPlane>
__attribute__((noinline, optimize("no-tree-vectorize"))) void gather_states(
    const ParallelBondKernel& K, std::int64_t p0, std::int64_t p1,
    double (*__restrict g)[kRow]) {
  const Index* __restrict a = K.a_;
  const Index* __restrict b = K.b_;
  for (std::int64_t p = p0; p < p1; ++p) {
    const std::int64_t k = p - p0;
    const Index i = a[p], j = b[p];
    g[gDX][k] = K.x_[j] - K.x_[i];
    g[gDY][k] = K.y_[j] - K.y_[i];
    g[gVX][k] = K.vx_[j] - K.vx_[i];
    g[gVY][k] = K.vy_[j] - K.vy_[i];
    if constexpr (!InPlane) {  // else +0 (not read by the loop)
      g[gWXi][k] = K.wx_[i];
      g[gWXj][k] = K.wx_[j];
      g[gWYi][k] = K.wy_[i];
      g[gWYj][k] = K.wy_[j];
    }
    g[gWZi][k] = K.wz_[i];
    g[gWZj][k] = K.wz_[j];
    if constexpr (Q == 2) g[gZ][k] = K.zdot_[j] - K.zdot_[i];
  }
}

/// Q: 0 planar, 1 vertical shear without heave, 2 with the heave rate. At most kBondBlock
/// bonds: the intact and failure flags go through 64-bit block buffers, so that the loop has no
/// 8-bit element (GCC would then vectorise 32 bonds at a time on AVX2, spilling most of its
/// registers). InPlane (with Increment): the grains' omega_1, omega_2 and the bonds' f_z, m_tw,
/// m_bt are +0; Eqs. 14-17 then give f_z = gamma (+0) + k dt (+-0) = +0 and the same for m_tw
/// and m_bt (their increments are sums of products with +0), so that state is taken as +0,
/// neither read nor written, and Eq. 18 and Eqs. 19-21 see the values they would see.
template <bool Increment, int Q, bool InPlane>
int loop(const ParallelBondKernel& K, const BondLoopArgs& A, std::int64_t p0, std::int64_t p1) {
  static_assert(Increment || !InPlane, "the in-plane loop advances the state");
  std::int64_t intact_buf[kBondBlock], failing_buf[kBondBlock];
  for (std::int64_t p = p0; p < p1; ++p) {
    intact_buf[p - p0] = A.intact[p];
    failing_buf[p - p0] = K.failing_[p];
  }
  alignas(64) double gbuf[kGathered][kRow];
  gather_states<Q, InPlane>(K, p0, p1, gbuf);
  const double* __restrict gdx = gbuf[gDX];
  const double* __restrict gdy = gbuf[gDY];
  const double* __restrict gvx = gbuf[gVX];
  const double* __restrict gvy = gbuf[gVY];
  const double* __restrict wxi = gbuf[gWXi];
  const double* __restrict wxj = gbuf[gWXj];
  const double* __restrict wyi = gbuf[gWYi];
  const double* __restrict wyj = gbuf[gWYj];
  const double* __restrict wzi = gbuf[gWZi];
  const double* __restrict wzj = gbuf[gWZj];
  const double* __restrict gz = gbuf[gZ];
  const double* __restrict lfrac = K.lfrac_;
  const double* __restrict kSn = K.kSn_;
  const double* __restrict kSt = K.kSt_;
  const double* __restrict kJ = K.kJ_;
  const double* __restrict kIx = K.kIx_;
  const double* __restrict kIz = K.kIz_;
  const double* __restrict invS_ = K.invS_;
  const double* __restrict RJ = K.RJ_;
  const double* __restrict hIx = K.hIx_;
  const double* __restrict RIz = K.RIz_;
  double* __restrict sfn = K.fn_;
  double* __restrict sft = K.ft_;
  double* __restrict sfz = K.fz_;
  double* __restrict smtw = K.mtw_;
  double* __restrict smbt = K.mbt_;
  double* __restrict smbz = K.mbz_;
  // the results through block buffers too: the loop writes them as streams, the copy below
  // into each intact bond's records (Bonds::result, Bonds::tilt_result; broken bonds keep their
  // stored values)
  alignas(64) double rbuf[kBondResults][kRow];
  alignas(64) double tbuf[kTiltResults][kRow];
  double* __restrict rfx = rbuf[kFx];
  double* __restrict rfy = rbuf[kFy];
  double* __restrict rmiz = rbuf[kMiz];
  double* __restrict rmjz = rbuf[kMjz];
  double* __restrict rmix = tbuf[kMix];
  double* __restrict rmiy = tbuf[kMiy];
  double* __restrict rmjx = tbuf[kMjx];
  double* __restrict rmjy = tbuf[kMjy];
  std::int64_t* __restrict failing = failing_buf;
  const std::int64_t* __restrict intact = intact_buf;
  const int* __restrict type = A.type;
  const double* __restrict gam = A.gamma;
  const double* __restrict st = A.tensile;
  const double* __restrict sc = A.compressive;
  const double* __restrict ss = A.shear;
  const double dt = K.dt_;
  // periodic lengths (infinity along an open axis: near_image then leaves d as it is)
  const double Lx = K.box_.period(0), Ly = K.box_.period(1);
  std::int64_t any = 0;
  // the arrays are distinct (GCC does not take __restrict from local pointers)
#pragma GCC ivdep
  for (std::int64_t p = p0; p < p1; ++p) {
    const std::int64_t k = p - p0;  // the bond's place in the block's buffers
    const bool on = intact[k] != 0;  // broken bonds keep their stored values
    const int ty = type[p];
    const double dx = Box::near_image(gdx[k], Lx);
    const double dy = Box::near_image(gdy[k], Ly);
    const double d = std::sqrt(dx * dx + dy * dy);
    const double inv_d = 1.0 / d;
    const double nx = dx * inv_d, ny = dy * inv_d, tx = -ny, ty_ = nx;
    const double li = d * lfrac[p], lj = d - li;  // lever arms (docs/model.md §2)
    const double fn0 = sfn[p], ft0 = sft[p], mbz0 = smbz[p];
    double fz0 = 0.0, mtw0 = 0.0, mbt0 = 0.0;
    if constexpr (!InPlane) {
      fz0 = sfz[p];
      mtw0 = smtw[p];
      mbt0 = smbt[p];
    }
    double fn = fn0, ft = ft0, fz = fz0, mtw = mtw0, mbt = mbt0, mbz = mbz0;
    if constexpr (Increment) {
      const double gamma = gam[ty];
      // relative velocity of j's bond point w.r.t. i's (Eqs. 14-15)
      const double rvx = gvx[k], rvy = gvy[k];
      const double du_n = rvx * nx + rvy * ny;
      const double du_t = rvx * tx + rvy * ty_ - (li * wzi[k] + lj * wzj[k]);
      const double dwz = wzj[k] - wzi[k];
      fn = gamma * fn - kSn[p] * dt * du_n;  // Eqs. 14-17
      ft = gamma * ft + kSt[p] * dt * du_t;
      mbz = gamma * mbz + kIz[p] * dt * dwz;
      sfn[p] = on ? fn : fn0;
      sft[p] = on ? ft : ft0;
      smbz[p] = on ? mbz : mbz0;
      if constexpr (!InPlane) {
        const double dwx = wxj[k] - wxi[k], dwy = wyj[k] - wyi[k];
        const double dw_n = dwx * nx + dwy * ny, dw_t = dwx * tx + dwy * ty_;
        if constexpr (Q != 0) {
          double du_z = li * (wxi[k] * tx + wyi[k] * ty_) + lj * (wxj[k] * tx + wyj[k] * ty_);
          if constexpr (Q == 2) du_z += gz[k];
          fz = gamma * fz + kSt[p] * dt * du_z;
        }
        mtw = gamma * mtw + kJ[p] * dt * dw_n;
        mbt = gamma * mbt + kIx[p] * dt * dw_t;
        sfz[p] = on ? fz : fz0;
        smtw[p] = on ? mtw : mtw0;
        smbt[p] = on ? mbt : mbt0;
      }
    }
    const double own_x = mtw * nx + mbt * tx, own_y = mtw * ny + mbt * ty_;
    // force on i: -f_n n + f_t t (in the plane); on j the negative
    const double nfx = -fn * nx + ft * tx, nfy = -fn * ny + ft * ty_;
    // moment on i (Eq. 18): l_i f_t z - l_i f_z t + m_tw n + m_bt t + m_bz z;
    // on j: l_j f_t z - l_j f_z t - (m_tw n + m_bt t + m_bz z)
    const double nmix = -li * fz * tx + own_x, nmiy = -li * fz * ty_ + own_y, nmiz = li * ft + mbz;
    const double nmjx = -lj * fz * tx - own_x, nmjy = -lj * fz * ty_ - own_y, nmjz = lj * ft - mbz;
    rfx[k] = nfx;
    rfy[k] = nfy;
    rmiz[k] = nmiz;
    rmjz[k] = nmjz;
    if constexpr (!InPlane) {  // else +-0 (l fz t with f_z = +0, m_tw = m_bt = +0)
      rmix[k] = nmix;
      rmiy[k] = nmiy;
      rmjx[k] = nmjx;
      rmjy[k] = nmjy;
    }
    // Eqs. 19-21, then the test of Eq. 22 (the mode: the caller, classify_failures()). In the
    // plane m_tw = m_bt = +0, so that |m_tw| R/J and |m_bt| h/I_x are +0 for any finite R/J and
    // h/I_x (both are: R, h > 0) and adding them changes no bit: those constants are not read.
    double rj = 0.0, hix = 0.0;
    if constexpr (!InPlane) {
      rj = RJ[p];
      hix = hIx[p];
    }
    const BondStress sig = bond_stress(invS_[p], rj, hix, RIz[p], fn, ft, fz, mtw, mbt, mbz);
    const int over = exceeds_strength(sig, st[ty], sc[ty], ss[ty]);
    const std::int64_t flag = on ? over : 0;
    const std::int64_t ofail = failing[k];
    failing[k] = on ? (flag ? kClassify : 0) : ofail;
    any |= flag;
  }
  for (std::int64_t p = p0; p < p1; ++p) {
    const std::int64_t k = p - p0;
    K.failing_[p] = static_cast<std::int8_t>(failing_buf[k]);
    if (!intact_buf[k]) continue;
    double* out = K.result_ + kBondResults * p;
    for (int c = 0; c < kBondResults; ++c) out[c] = rbuf[c][k];
    if constexpr (!InPlane) {
      double* tilt = K.tilt_result_ + kTiltResults * p;
      for (int c = 0; c < kTiltResults; ++c) tilt[c] = tbuf[c][k];
    }
  }
  return any != 0;
}

inline int bond_block(const ParallelBondKernel& K, const BondLoopArgs& A, std::int64_t p0,
                      std::int64_t p1) {
  const int q = K.q3d_ == Quasi3D::Planar ? 0 : (K.zdot_ != nullptr ? 2 : 1);
  // f_z stays +0 in every quasi-3-D variant (the heave rate is +0 without waves): one loop
  if (K.increment_ && K.in_plane_) return loop<true, 0, true>(K, A, p0, p1);
  if (K.increment_) {
    if (q == 0) return loop<true, 0, false>(K, A, p0, p1);
    if (q == 1) return loop<true, 1, false>(K, A, p0, p1);
    return loop<true, 2, false>(K, A, p0, p1);
  }
  return loop<false, 0, false>(K, A, p0, p1);  // without increments the state is read, not changed
}

inline int bond_range(const ParallelBondKernel& K, const BondLoopArgs& A, std::int64_t p0,
                      std::int64_t p1) {
  int any = 0;
  for (std::int64_t q = p0; q < p1; q += kBondBlock)
    any |= bond_block(K, A, q, std::min(p1, q + kBondBlock));
  return any;
}

}  // namespace FLOES_ISA
