#include "floes/bond/BondForces.h"

#include "floes/Parameters.h"

#include "floes/bond/ParallelBond.h"
#include "floes/forcing/Simd.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace floes {

int BondForces::add_bond_type(const BondType& t) {
  t.validate();
  types_.push_back(t);
  return static_cast<int>(types_.size() - 1);
}

double BondForces::draw_thickness(const BondType& t) {
  if (t.thickness_spread == 0.0) return t.thickness;
  return t.thickness + t.thickness_spread * (rng_.uniform() - 0.5);  // docs/model.md §9.7
}

size_t BondForces::add_bonds(const std::vector<Id>& bi, const std::vector<Id>& bj, int type,
                             double time) {
  require(type >= 0 && type < static_cast<int>(types_.size()),
          cat("bond type = ", type, " is not a registered bond type index"));
  require(bi.size() == bj.size(),
          cat("add_bonds: i has ", bi.size(), " ids but j has ", bj.size()));
  std::vector<std::uint64_t> existing;
  for (size_t p = 0; p < bonds_.size(); ++p)
    if (bonds_.intact[p]) existing.push_back(pair_key(bonds_.i[p], bonds_.j[p]));
  std::sort(existing.begin(), existing.end());
  std::vector<std::uint64_t> fresh;
  for (size_t k = 0; k < bi.size(); ++k) {
    g_.at(bi[k]);
    g_.at(bj[k]);
    require(bi[k] != bj[k], cat("add_bonds: bond ", k, " joins grain ", bi[k], " to itself"));
    const std::uint64_t key = pair_key(std::min(bi[k], bj[k]), std::max(bi[k], bj[k]));
    require(!std::binary_search(existing.begin(), existing.end(), key),
            cat("add_bonds: grains ", bi[k], " and ", bj[k], " are already bonded"));
    fresh.push_back(key);
  }
  std::sort(fresh.begin(), fresh.end());
  require(std::adjacent_find(fresh.begin(), fresh.end()) == fresh.end(),
          "add_bonds: the same pair is given twice");
  const BondType& t = types_[type];
  for (size_t k = 0; k < bi.size(); ++k) bonds_.add(bi[k], bj[k], type, draw_thickness(t), time);
  dirty_ = true;
  return bi.size();
}

size_t BondForces::bond_neighbours(double max_gap, int type, double time) {
  require(type >= 0 && type < static_cast<int>(types_.size()),
          cat("bond type = ", type, " is not a registered bond type index"));
  const auto pairs = pairs_within_gap(g_, box_, max_gap);
  std::vector<std::uint64_t> existing;
  for (size_t p = 0; p < bonds_.size(); ++p)
    if (bonds_.intact[p]) existing.push_back(pair_key(bonds_.i[p], bonds_.j[p]));
  std::sort(existing.begin(), existing.end());
  const BondType& t = types_[type];
  size_t made = 0;
  for (const auto& [i, j] : pairs) {  // sorted by (i, j): thicknesses drawn in this order
    if (std::binary_search(existing.begin(), existing.end(), pair_key(i, j))) continue;
    bonds_.add(i, j, type, draw_thickness(t), time);
    ++made;
  }
  if (made) dirty_ = true;
  return made;
}

void BondForces::schedule_bonding(double max_gap, int type, double every, std::vector<double> at,
                                  double time) {
  require(type >= 0 && type < static_cast<int>(types_.size()),
          cat("bond type = ", type, " is not a registered bond type index"));
  parameter("bonding", "max_gap").check(max_gap);  // the parameter table's ranges
  if (at.empty()) parameter("bonding", "every").check(every);
  require((every > 0.0) != !at.empty(), "schedule_bonding: give either every > 0 [s] or times at");
  for (double t : at) require(std::isfinite(t) && t > time,
                              cat("at: time ", t, " s is not allowed; times must be later than now (", time, " s)"));
  std::sort(at.begin(), at.end());
  BondingSchedule b;
  b.max_gap = max_gap;
  b.type = type;
  b.every = every;
  b.at = std::move(at);
  // intervals count from now
  if (every > 0.0) b.done = static_cast<std::int64_t>(std::floor(time / every + 1e-9));
  schedules_.push_back(b);
}

void BondForces::refresh() {
  auto& B = bonds_;
  const size_t nb = B.size();
  // the intact bonds first, each part in the order of its grains' storage positions (Bonds.h):
  // the bond loop then reads its grains and the gather its bonds' results nearly in memory
  // order, and neither touches the broken ones (Bonds::live). Positions are below 2^31: bit 63
  // is free for the broken flag; the table row breaks ties (a broken bond and a later one
  // between the same grains), so that the order depends on the bonds alone.
  std::vector<std::uint64_t> key(nb);
  for (size_t p = 0; p < nb; ++p) {
    const auto a = static_cast<std::uint64_t>(g_.index_of[B.i[p]]);
    const auto b = static_cast<std::uint64_t>(g_.index_of[B.j[p]]);
    key[p] = std::uint64_t{B.intact[p] ? 0u : 1u} << 63 | std::min(a, b) << 32 | std::max(a, b);
  }
  const auto before = [&](size_t p, size_t q) {
    return key[p] != key[q] ? key[p] < key[q] : B.row[p] < B.row[q];
  };
  std::vector<size_t> order(nb);
  std::iota(order.begin(), order.end(), size_t{0});
  if (!std::is_sorted(order.begin(), order.end(), before)) {
    std::sort(order.begin(), order.end(), before);
    B.reorder(order);
  }
  B.live = B.intact_count();
  broken_live_ = 0;
  std::vector<Id> ka(nb), kb(nb);
  for (size_t p = 0; p < nb; ++p) {
    B.a[p] = g_.index_of[B.i[p]];
    B.b[p] = g_.index_of[B.j[p]];
    ka[p] = B.j[p];
    kb[p] = B.i[p];
  }
  build_gather(g_.size(), B.live, B.a.data(), B.b.data(), ka, kb, B.gather);
  for (size_t p = 0; p < nb; ++p) ParallelBond::prepare(B, p, g_, types_[B.type[p]]);
  dirty_ = false;
}

void BondForces::compute(const ForceContext& ctx) {
  if (dirty_) refresh();
  auto& B = bonds_;
  const std::int64_t nb = static_cast<std::int64_t>(B.live);  // the rest are broken (Bonds.h)
  any_failing_ = false;
  if (nb == 0) return;
  const double dt = ctx.dt;
  const double* zdot = nullptr;
  if (q3d_ == Quasi3D::Heave && ctx.increment && !ctx.in_plane) {  // in-plane: no waves
    // The increment combines the half-step velocities and tilt rates (time t + dt/2, the force
    // time being t + dt): the heave rate is taken at that time too, so that a floe following
    // the surface rigidly builds no vertical shear (docs/bonds.md). Zero without waves.
    zdot_.resize(g_.size());
    forcing_.heave_rate(g_, ctx.time - 0.5 * dt, zdot_);
    zdot = zdot_.data();
  }
  const size_t nt = types_.size();
  gamma_.resize(nt);
  strengths_.resize(3 * nt);
  for (size_t k = 0; k < nt; ++k) {
    gamma_[k] = types_[k].gamma(dt);
    strengths_[k] = types_[k].tensile_strength;
    strengths_[nt + k] = types_[k].compressive_strength;
    strengths_[2 * nt + k] = types_[k].shear_strength;
  }
  const BondLoopArgs args{B.intact.data(), B.type.data(), gamma_.data(), strengths_.data(),
                          strengths_.data() + nt, strengths_.data() + 2 * nt};
  // in the plane the loop writes no moments about the horizontal axes (Bonds::tilt_result)
  tilt_written_ = !(ctx.increment && ctx.in_plane);
  const ParallelBondKernel kernel(B, g_, ctx.box, dt, q3d_, zdot, ctx.increment, !tilt_written_);
  const int level = simd::best_level();
  // blocks of bonds: vectorised across the bonds of a block (BondKernels.inc)
  constexpr std::int64_t kB = kBondBlock;
  const std::int64_t nblocks = (nb + kB - 1) / kB;
  int any = 0;
#pragma omp parallel for schedule(static) reduction(| : any) if(nb > parallel_min())
  for (std::int64_t blk = 0; blk < nblocks; ++blk) {
    const std::int64_t p0 = blk * kB, p1 = std::min(nb, p0 + kB);
    if (bond_range(level, kernel, args, p0, p1)) {
      classify_failures(B, types_.data(), p0, p1);
      any = 1;
    }
  }
  any_failing_ = any != 0;
}

namespace {
/// The bond part of the gather for grains [i0, i0 + m): each sum in the order of the entries (by
/// partner id). Tilt: the moments about the horizontal axes as well, in the same pass.
template <bool Tilt>
void gather_bonds(const Bonds& B, size_t i0, size_t m, const GatherBlock& out) {
  const std::uint8_t* intact = B.intact.data();
  const double* res = B.result.data();
  const double* tilt = B.tilt_result.data();
  const GatherIndex::Entry* entries = B.gather.entries.data();
  for (size_t l = 0; l < m; ++l) {
    const size_t i = i0 + l;
    double fx = out.fx[l], fy = out.fy[l], mz = out.mz[l], mx = 0.0, my = 0.0;
    if constexpr (Tilt) {
      mx = out.mx[l];
      my = out.my[l];
    }
    for (std::int64_t k = B.gather.offsets[i]; k < B.gather.offsets[i + 1]; ++k) {
      const std::int64_t e = entries[k], p = e >> 1;
      if (!intact[p]) continue;
      const double* r = res + kBondResults * p;
      const double* t = tilt + kTiltResults * p;
      if (e & 1) {
        fx -= r[kFx];
        fy -= r[kFy];
        mz += r[kMjz];
        if constexpr (Tilt) {
          mx += t[kMjx];
          my += t[kMjy];
        }
      } else {
        fx += r[kFx];
        fy += r[kFy];
        mz += r[kMiz];
        if constexpr (Tilt) {
          mx += t[kMix];
          my += t[kMiy];
        }
      }
    }
    out.fx[l] = fx;
    out.fy[l] = fy;
    out.mz[l] = mz;
    if constexpr (Tilt) {
      out.mx[l] = mx;
      out.my[l] = my;
    }
  }
}
}  // namespace

bool BondForces::gather_block(const Grains&, size_t i0, size_t m, double*,
                              const GatherBlock& out) const {
  if (bonds_.size() == 0 || bonds_.gather.offsets.empty()) return true;  // no bond: nothing to add
  // In the plane the moments about the horizontal axes are +-0: nothing to add (the sums start
  // at +0 and stay so; the run does not store them, Simulation::gather).
  if (tilt_written_) gather_bonds<true>(bonds_, i0, m, out);
  else gather_bonds<false>(bonds_, i0, m, out);
  return true;
}

void BondForces::end_of_step(const ForceContext& ctx) {
  auto& B = bonds_;
  const std::int64_t nb = static_cast<std::int64_t>(B.live);  // every intact bond is below
  const double t = ctx.time;
  if (any_failing_) {
    // the step's failures in the order of the bond table's rows
    std::vector<std::pair<std::int64_t, std::int64_t>> found;  // (row, storage position)
    for (std::int64_t p = 0; p < nb; ++p)
      if (B.intact[p] && B.failing[p]) found.emplace_back(std::int64_t{B.row[p]}, p);
    std::sort(found.begin(), found.end());
    for (const auto& [row, p] : found) {
      const Index i = g_.index_of[B.i[p]], j = g_.index_of[B.j[p]];
      double dx = g_.x[j] - g_.x[i], dy = g_.y[j] - g_.y[i];
      box_.minimum_image(dx, dy);
      const double s = g_.r[i] / (g_.r[i] + g_.r[j]);  // l_i / d
      double px = g_.x[i] + s * dx, py = g_.y[i] + s * dy;
      box_.wrap(px, py);
      B.intact[p] = 0;
      B.failed[p] = t;
      B.mode[p] = B.failing[p];
      failures_.push_back(Failure{t, B.i[p], B.j[p], px, py, B.failing[p], row});
    }
    // The gather lists and the loop skip broken bonds by their intact flag; once an eighth of
    // the live range has broken, the next evaluation stores them after the intact ones
    // (refresh: a sort of the bonds, amortised over the steps in which that eighth broke).
    broken_live_ += found.size();
    if (broken_live_ * kCompactFraction > B.live) dirty_ = true;
  }
  for (auto& sch : schedules_) {
    // a bonding due at time T happens at the end of the first step with time >= T
    while (t >= sch.next_time() - 1e-9 * ctx.dt) {
      bond_neighbours(sch.max_gap, sch.type, t);
      ++sch.done;
    }
  }
}

double BondForces::fastest_rate(const Grains& g) const {
  // axial, shear, in-plane and out-of-plane bending and twist (docs/model.md §8)
  double wmax = 0.0;
  for (size_t p = 0; p < bonds_.size(); ++p) {
    if (!bonds_.intact[p]) continue;
    const Index i = g.index_of[bonds_.i[p]], j = g.index_of[bonds_.j[p]];
    const BondGeometry q = BondGeometry::make(types_[bonds_.type[p]], g.r[i], g.r[j], bonds_.h[p]);
    const double ms = g.m[i] * g.m[j] / (g.m[i] + g.m[j]);
    const double Izs = g.Iz[i] * g.Iz[j] / (g.Iz[i] + g.Iz[j]);
    const double Ixs = g.Ix[i] * g.Ix[j] / (g.Ix[i] + g.Ix[j]);
    const double k[5] = {q.kn * q.S / ms, q.kt * q.S / ms, q.kn * q.Iz / Izs, q.kn * q.Ix / Ixs,
                         q.kt * q.J / Ixs};
    for (double v : k) wmax = std::max(wmax, std::sqrt(v));
  }
  return wmax;
}

void BondForces::add_stress(const Grains& g, const Box& box, double, std::vector<double>& s) const {
  const auto& B = bonds_;
  for (size_t r = 0; r < B.size(); ++r) {  // in the table's order: the sums' order
    const auto p = static_cast<size_t>(B.stored[r]);
    if (!B.intact[p]) continue;
    const Index i = g.index_of[B.i[p]], j = g.index_of[B.j[p]];
    double nx, ny, li, lj;
    pair_geometry(g, box, i, j, nx, ny, li, lj);
    const double fx = B.result[kBondResults * p + kFx], fy = B.result[kBondResults * p + kFy];
    add_pair_stress(g, i, li, nx, ny, fx, fy, s);
    add_pair_stress(g, j, lj, -nx, -ny, -fx, -fy, s);
  }
}

bool BondForces::tilts() const {
  const std::int64_t nb = static_cast<std::int64_t>(bonds_.size());
  for (const auto* v : {&bonds_.fz, &bonds_.mtw, &bonds_.mbt})
    if (!all_plus_zero(v->data(), nb)) return true;
  return false;
}

size_t BondForces::bytes() const {
  // 2 ids, type, 26 doubles (h, the state, failed, the 8 results in two records, the 10
  // constants), 4 bytes of flags, 2 storage positions, row and stored, gather entries; the
  // creation times by runs of rows
  return bonds_.size() * (2 * sizeof(BondEnd) + sizeof(int) + 26 * sizeof(double) + 4 +
                          2 * sizeof(Index) + 2 * sizeof(std::int32_t)) +
         bonds_.created.bytes() +
         (bonds_.gather.entries.capacity() + bonds_.gather.offsets.capacity()) *
             sizeof(GatherIndex::Entry);
}

}  // namespace floes
