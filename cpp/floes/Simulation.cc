#include "floes/Simulation.h"

#include "floes/forcing/Simd.h"

#include "floes/bond/ParallelBond.h"
#include "floes/neighbor/SpatialSort.h"

#include <algorithm>
#include <limits>
#include <numeric>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace floes {

void SimulationOptions::validate() const {
  require_positive(dt, "dt", "s");
  require(std::isfinite(dt_safety) && dt_safety > 0.0 && dt_safety <= 1.0,
          cat("dt_safety = ", dt_safety, " is not allowed; it must lie in (0, 1]"));
  require(std::isfinite(skin) && (skin < 0.0 || skin > 0.0),
          cat("skin = ", skin, " m is not allowed; give a length > 0 (or < 0 for the default)"));
  require(sort_every >= 1, cat("sort_every = ", sort_every, " is not allowed; it must be >= 1"));
  require(quasi3d == "planar" || quasi3d == "design" || quasi3d == "heave",
          cat("quasi3d = '", quasi3d, "' is not allowed; choose 'planar', 'design' or 'heave'"));
}

Simulation::Simulation(const SimulationOptions& options, const Box& box)
    : opt_(options), box_(box), model_(make_contact_model(options.contact, options.linear_stiffness)) {
  opt_.validate();
  box_.validate();
  q3d_ = opt_.quasi3d == "design" ? Quasi3D::Design
         : opt_.quasi3d == "heave" ? Quasi3D::Heave
                                   : Quasi3D::Planar;
  rng_.state = opt_.seed;
}

Id Simulation::add_grain(double x, double y, double r, double h, int material, double vx, double vy,
                         double wx, double wy, double wz) {
  if (!(material >= 0 && material < materials_.size()))
    throw ParameterError(cat("material = ", material, " is not a registered material index (0 .. ",
                             materials_.size() - 1, ")"));
  if (box_.bounded) {
    for (int k = 0; k < 2; ++k) {
      const double v = k == 0 ? x : y;
      if (box_.periodic[k] && !(v >= box_.lo[k] && v < box_.hi[k]))
        throw ParameterError(cat("position[", k, "] = ", v, " m lies outside the periodic box [",
                                 box_.lo[k], ", ", box_.hi[k], ")"));
    }
  }
  const Id id = grains_.add(x, y, r, h, material, materials_[material].density, vx, vy, wx, wy, wz);
  invalidate();
  lists_valid_ = false;
  bonds_dirty_ = true;  // the bond gather lists are sized by the number of grains
  return id;
}

int Simulation::add_wall(const Wall& w) {
  w.validate();
  require(w.material >= 0 && w.material < materials_.size(),
          cat("wall material = ", w.material, " is not a registered material index"));
  walls_.push_back(w);
  invalidate();
  lists_valid_ = false;
  return static_cast<int>(walls_.size() - 1);
}

void Simulation::set_num_threads(int n) {
  require(n >= 1, cat("threads = ", n, " is not allowed; it must be >= 1"));
#ifdef _OPENMP
  omp_set_num_threads(n);
#endif
}

// ---------------------------------------------------------------- neighbour lists

void Simulation::rebuild_lists(bool force_sort) {
  const size_t n = grains_.size();
  double rmax = 0.0;
  for (size_t i = 0; i < n; ++i) rmax = std::max(rmax, grains_.r[i]);
  if (opt_.skin < 0.0) opt_.skin = 0.1 * (rmax > 0 ? rmax : 1.0);
  verlet_.skin = opt_.skin;
  const double cutoff = 2.0 * rmax + opt_.skin;
  for (int k = 0; k < 2; ++k)
    require(!(box_.bounded && box_.periodic[k]) || box_.length(k) >= 2.0 * cutoff,
            cat("box length along axis ", k, " = ", box_.length(k),
                " m is too short for a periodic axis; it must be >= 2 (2 r_max + skin) = ",
                2.0 * cutoff, " m"));

  // Histories by id before storage changes.
  const HistoryTable hist = verlet_.contact_history(grains_);
  const HistoryTable whist = verlet_.wall_history(grains_);

  if (n > 1 && (force_sort || verlet_.builds % static_cast<size_t>(opt_.sort_every) == 0)) {
    grains_.permute(morton_order(grains_));
    bonds_dirty_ = true;
  }
  cells_.build(grains_, box_, cutoff);
  verlet_.build(grains_, box_, cells_, walls_, time(), hist, whist);
  lists_valid_ = true;
}

// ---------------------------------------------------------------- forces

template <class Law>
void Simulation::compute_contacts(const Law& law, bool increment) {
  auto& P = verlet_.contacts;
  const auto& g = grains_;
  const std::int64_t np = static_cast<std::int64_t>(P.size());
  const double dt = opt_.dt;
  const bool limit = opt_.limit_force;
#pragma omp parallel for schedule(static) if(np > parallel_min())
  for (std::int64_t p = 0; p < np; ++p) {
    const Index i = P.a[p], j = P.b[p];
    double dx = g.x[j] - g.x[i], dy = g.y[j] - g.y[i];
    box_.minimum_image(dx, dy);
    const double rsum = g.r[i] + g.r[j];
    const double d2 = dx * dx + dy * dy;
    if (d2 >= rsum * rsum) {
      P.on[p] = 0;
      P.xi[p] = 0.0;  // a contact's history ends when the disks separate
      P.fx[p] = P.fy[p] = P.ta[p] = P.tb[p] = 0.0;
      continue;
    }
    const double d = std::sqrt(d2);
    const double nx = dx / d, ny = dy / d;  // unit normal from i to j
    const double tx = -ny, ty = nx;         // t = z x n
    const double li = d * g.r[i] / rsum, lj = d * g.r[j] / rsum;  // lever arms (docs/model.md §2)
    const double rvx = g.vx[j] - g.vx[i], rvy = g.vy[j] - g.vy[i];
    const double vn = rvx * nx + rvy * ny;
    const double vt = rvx * tx + rvy * ty - (li * g.wz[i] + lj * g.wz[j]);
    ContactGeometry geo;
    geo.delta = rsum - d;
    geo.Rstar = g.r[i] * g.r[j] / rsum;
    geo.mstar = g.m[i] * g.m[j] / (g.m[i] + g.m[j]);
    geo.hc = g.h[i] + g.h[j];  // DESIgn passes the sum (docs/model.md §3)
    const PairMaterial& pm = materials_.pair(g.material[i], g.material[j]);
    const ContactCoefficients c = law.coefficients(geo, pm);
    const ContactForce f = resolve(c, geo.delta, vn, vt, pm.mu, dt, increment, limit, P.xi[p]);
    P.on[p] = 1;
    P.fx[p] = -f.fn * nx + f.ft * tx;
    P.fy[p] = -f.fn * ny + f.ft * ty;
    P.ta[p] = li * f.ft;  // M = l n x F_t (z only), the same sign on both grains
    P.tb[p] = lj * f.ft;
  }
}

template <class Law>
void Simulation::compute_wall_contacts(const Law& law, bool increment) {
  auto& W = verlet_.wall_pairs;
  const auto& g = grains_;
  const std::int64_t np = static_cast<std::int64_t>(W.size());
  const double dt = opt_.dt, t = time();
  const bool limit = opt_.limit_force;
#pragma omp parallel for schedule(static) if(np > parallel_min())
  for (std::int64_t p = 0; p < np; ++p) {
    const Index i = W.grain[p];
    const Wall& wall = walls_[W.wall[p]];
    const Vec2 pos(g.x[i], g.y[i]);
    const Vec2 dvec = wall.closest_point(pos, t) - pos;  // docs/model.md §9.4
    const double d = dvec.norm();
    if (d >= g.r[i] || d == 0.0) {
      W.on[p] = 0;
      W.xi[p] = 0.0;
      W.fx[p] = W.fy[p] = W.tz[p] = 0.0;
      continue;
    }
    const double nx = dvec.x() / d, ny = dvec.y() / d;
    const double tx = -ny, ty = nx;
    const double rvx = wall.velocity.x() - g.vx[i], rvy = wall.velocity.y() - g.vy[i];
    const double vn = rvx * nx + rvy * ny;
    const double vt = rvx * tx + rvy * ty - d * g.wz[i];
    ContactGeometry geo;
    geo.delta = g.r[i] - d;
    geo.Rstar = g.r[i];  // the wall: infinite radius and mass
    geo.mstar = g.m[i];
    geo.hc = 2.0 * g.h[i];
    const PairMaterial& pm = materials_.pair(g.material[i], wall.material);
    const ContactCoefficients c = law.coefficients(geo, pm);
    const ContactForce f = resolve(c, geo.delta, vn, vt, pm.mu, dt, increment, limit, W.xi[p]);
    W.on[p] = 1;
    W.fx[p] = -f.fn * nx + f.ft * tx;
    W.fy[p] = -f.fn * ny + f.ft * ty;
    W.tz[p] = d * f.ft;
  }
}

void Simulation::gather() {
  // Per block of grains: sum the pair forces (in order of partner id), then add the external
  // forcing to the block's sums and write each force once.
  auto& g = grains_;
  const auto& P = verlet_.contacts;
  const auto& W = verlet_.wall_pairs;
  const auto& B = bonds_;
  const size_t n = g.size();
  const bool forcing = forcing_.any() && n > 0;
  if (forcing) forcing_.prepare(g, time());
  constexpr size_t kB = Forcing::kBlock;
  const std::int64_t nblocks = static_cast<std::int64_t>((n + kB - 1) / kB);
  const size_t nscratch = forcing ? forcing_.scratch_size() : 0;
  const bool bonds = !B.gather.offsets.empty();
  int uncovered = 0;
#pragma omp parallel reduction(| : uncovered) if (static_cast<std::int64_t>(n) > parallel_min())
  {
    std::vector<double> scratch(nscratch);
#pragma omp for schedule(static)
    for (std::int64_t blk = 0; blk < nblocks; ++blk) {
      const size_t i0 = static_cast<size_t>(blk) * kB, m = std::min(kB, n - i0);
      alignas(64) double bfx[kB], bfy[kB], bmx[kB], bmy[kB], bmz[kB];
      for (size_t l = 0; l < m; ++l) {
        const size_t i = i0 + l;
        double fx = 0.0, fy = 0.0, mz = 0.0;
        for (std::int64_t k = P.gather.offsets[i]; k < P.gather.offsets[i + 1]; ++k) {
          const std::int64_t e = P.gather.entries[k], p = e >> 1;
          if (!P.on[p]) continue;
          if (e & 1) {
            fx -= P.fx[p];
            fy -= P.fy[p];
            mz += P.tb[p];
          } else {
            fx += P.fx[p];
            fy += P.fy[p];
            mz += P.ta[p];
          }
        }
        for (std::int64_t k = W.gather.offsets[i]; k < W.gather.offsets[i + 1]; ++k) {
          const std::int64_t p = W.gather.entries[k] >> 1;
          if (!W.on[p]) continue;
          fx += W.fx[p];
          fy += W.fy[p];
          mz += W.tz[p];
        }
        double mx = 0.0, my = 0.0;
        if (bonds) {
          for (std::int64_t k = B.gather.offsets[i]; k < B.gather.offsets[i + 1]; ++k) {
            const std::int64_t e = B.gather.entries[k], p = e >> 1;
            if (!B.intact[p]) continue;
            if (e & 1) {
              fx -= B.fx[p];
              fy -= B.fy[p];
              mx += B.mjx[p];
              my += B.mjy[p];
              mz += B.mjz[p];
            } else {
              fx += B.fx[p];
              fy += B.fy[p];
              mx += B.mix[p];
              my += B.miy[p];
              mz += B.miz[p];
            }
          }
        }
        g.pfx[i] = fx;
        g.pfy[i] = fy;
        bfx[l] = fx;
        bfy[l] = fy;
        bmx[l] = mx;
        bmy[l] = my;
        bmz[l] = mz;
      }
      if (forcing && !forcing_.add_block(g, i0, m, scratch.data(), bfx, bfy, bmx, bmy, bmz))
        uncovered = 1;
      std::copy(bfx, bfx + m, g.fx.data() + i0);
      std::copy(bfy, bfy + m, g.fy.data() + i0);
      std::copy(bmx, bmx + m, g.mx.data() + i0);
      std::copy(bmy, bmy + m, g.my.data() + i0);
      std::copy(bmz, bmz + m, g.mz.data() + i0);
    }
  }
  if (uncovered) forcing_.report_uncovered(g, time());
}

void Simulation::compute_forces(bool increment) {
  // Within run() the drift has already applied the rebuild rule to the grains (moved_).
  const bool rebuild = !lists_valid_ ||
                       (moved_known_ ? (moved_ || verlet_.walls_moved(walls_, time()))
                                     : verlet_.needs_rebuild(grains_, box_, walls_, time()));
  moved_known_ = false;
  if (rebuild) rebuild_lists(false);
  std::visit(
      [&](const auto& law) {
        compute_contacts(law, increment);
        compute_wall_contacts(law, increment);
      },
      model_);
  if (bonds_dirty_) refresh_bonds();
  compute_bonds(increment);
  gather();  // the external forcing included
  forces_valid_ = true;
}

void Simulation::ensure_forces() {
  if (!forces_valid_) compute_forces(false);
}

// ---------------------------------------------------------------- stepping

void Simulation::run(std::int64_t steps) {
  require(steps >= 0, cat("steps = ", steps, " is not allowed; it must be >= 0"));
  forcing_.validate_for_run(grains_, time(), static_cast<double>(step_ + steps) * opt_.dt);
  if (opt_.check_dt) {
    const double sdt = stable_dt();
    if (opt_.dt > sdt)
      throw StabilityError(cat("dt = ", opt_.dt, " s exceeds the stable time step ", sdt,
                               " s (docs/model.md §8, safety ", opt_.dt_safety,
                               "); reduce dt or create the simulation with check_dt=False"));
  }
  ensure_forces();
  const double h = 0.5 * opt_.dt;
  const bool prescribed = !groups_.empty();
  for (std::int64_t s = 0; s < steps; ++s) {
    VelocityVerlet::kick(grains_, h);
    if (prescribed) apply_prescribed(time() + h);  // the half-step velocity drives the drift
    const size_t n = grains_.size();
    const int flags = VelocityVerlet::drift(grains_, box_, opt_.dt, verlet_.x0(n), verlet_.y0(n),
                                            0.25 * opt_.skin * opt_.skin);
    moved_ = (flags & VelocityVerlet::kMoved) != 0 || verlet_.x0(n) == nullptr;
    moved_known_ = true;
    ++step_;
    compute_forces(true);
    const bool finite = VelocityVerlet::kick(grains_, h);
    if (prescribed) apply_prescribed(time());
    if (!finite || (flags & VelocityVerlet::kNonFinite)) check_finite();
    end_of_step();
  }
}

void Simulation::check_finite() const {
  const auto& g = grains_;
  const std::int64_t n = static_cast<std::int64_t>(g.size());
  int bad = 0;
#pragma omp parallel for schedule(static) reduction(| : bad) if(n > parallel_min())
  for (std::int64_t i = 0; i < n; ++i) {
    const double s = g.x[i] + g.y[i] + g.vx[i] + g.vy[i] + g.wx[i] + g.wy[i] + g.wz[i] + g.tx[i] +
                     g.ty[i];
    bad |= std::isfinite(s) ? 0 : 1;
  }
  if (!bad) return;
  // Name the lowest id with a non-finite quantity, the first quantity in this order.
  Id worst = std::numeric_limits<Id>::max();
  const char* what = "";
  double value = 0;
  struct Q {
    const char* name;
    const std::vector<double>* v;
  };
  const Q qs[] = {{"position x", &g.x},      {"position y", &g.y},     {"velocity x", &g.vx},
                  {"velocity y", &g.vy},     {"omega_1", &g.wx},       {"omega_2", &g.wy},
                  {"omega_z", &g.wz},        {"tilt theta_1", &g.tx},  {"tilt theta_2", &g.ty},
                  {"force x", &g.fx},        {"force y", &g.fy},       {"moment z", &g.mz}};
  for (std::int64_t i = 0; i < n; ++i) {
    if (g.id[i] >= worst) continue;
    for (const auto& q : qs) {
      if (!std::isfinite((*q.v)[i])) {
        worst = g.id[i];
        what = q.name;
        value = (*q.v)[i];
        break;
      }
    }
  }
  throw NonFiniteError(cat("non-finite ", what, " (", value, ") of grain id ", worst, " at step ",
                           step_, " (time ", time(), " s)"));
}

double Simulation::stable_dt() const {
  const auto& g = grains_;
  double wmax = 0.0;
  std::visit(
      [&](const auto& law) {
        for (size_t i = 0; i < g.size(); ++i) {
          // contact with an equal grain at an overlap of 1 % of the radius (docs/model.md §8)
          const PairMaterial& pm = materials_.pair(g.material[i], g.material[i]);
          ContactGeometry geo{0.01 * g.r[i], 0.5 * g.r[i], 0.5 * g.m[i], 2.0 * g.h[i]};
          const ContactCoefficients c = law.coefficients(geo, pm);
          const double lever = 0.5 * (2.0 * g.r[i] - geo.delta);
          const double wt = std::sqrt(c.kn / geo.mstar);
          const double wr = std::sqrt(c.kt * lever * lever / (0.5 * g.Iz[i]));
          wmax = std::max(wmax, std::max(wt, wr));
        }
      },
      model_);
  // bonds: axial, shear, in-plane and out-of-plane bending and twist (docs/model.md §8)
  for (size_t p = 0; p < bonds_.size(); ++p) {
    if (!bonds_.intact[p]) continue;
    const Index i = g.index_of[bonds_.i[p]], j = g.index_of[bonds_.j[p]];
    const BondGeometry q = BondGeometry::make(bond_types_[bonds_.type[p]], g.r[i], g.r[j], bonds_.h[p]);
    const double ms = g.m[i] * g.m[j] / (g.m[i] + g.m[j]);
    const double Izs = g.Iz[i] * g.Iz[j] / (g.Iz[i] + g.Iz[j]);
    const double Ixs = g.Ix[i] * g.Ix[j] / (g.Ix[i] + g.Ix[j]);
    const double k[5] = {q.kn * q.S / ms, q.kt * q.S / ms, q.kn * q.Iz / Izs, q.kn * q.Ix / Ixs,
                         q.kt * q.J / Ixs};
    for (double v : k) wmax = std::max(wmax, std::sqrt(v));
  }
  wmax = std::max(wmax, forcing_.fastest_rate(g));
  if (wmax == 0.0) return std::numeric_limits<double>::infinity();
  return opt_.dt_safety * 2.0 / wmax;
}

// ---------------------------------------------------------------- diagnostics

KineticEnergy Simulation::kinetic_energy() const {
  const auto& g = grains_;
  KineticEnergy e;
  for (Id k = 0; k < static_cast<Id>(g.size()); ++k) {  // by id: a fixed summation order
    const Index i = g.index_of[k];
    e.translational += 0.5 * g.m[i] * (g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i]);
    e.rotational += 0.5 * (g.Ix[i] * (g.wx[i] * g.wx[i] + g.wy[i] * g.wy[i]) + g.Iz[i] * g.wz[i] * g.wz[i]);
  }
  return e;
}

Vec2 Simulation::momentum() const {
  const auto& g = grains_;
  Vec2 p(0, 0);
  for (Id k = 0; k < static_cast<Id>(g.size()); ++k) {
    const Index i = g.index_of[k];
    p += g.m[i] * Vec2(g.vx[i], g.vy[i]);
  }
  return p;
}

double Simulation::angular_momentum(const Vec2& o) const {
  const auto& g = grains_;
  double L = 0.0;
  for (Id k = 0; k < static_cast<Id>(g.size()); ++k) {
    const Index i = g.index_of[k];
    L += g.m[i] * ((g.x[i] - o.x()) * g.vy[i] - (g.y[i] - o.y()) * g.vx[i]) + g.Iz[i] * g.wz[i];
  }
  return L;
}

std::int64_t Simulation::contact_count() const {
  std::int64_t c = 0;
  for (auto on : verlet_.contacts.on) c += on;
  return c;
}

std::int64_t Simulation::wall_contact_count() const {
  std::int64_t c = 0;
  for (auto on : verlet_.wall_pairs.on) c += on;
  return c;
}

size_t Simulation::memory_bytes() const {
  const auto& g = grains_;
  size_t b = g.id.capacity() * sizeof(Id) + g.material.capacity() * sizeof(int) * 2 +
             g.index_of.capacity() * sizeof(Index) + g.x.capacity() * sizeof(double) * 22;
  b += verlet_.contacts.bytes();
  // bonds: 2 ids, type, 23 doubles, 4 bytes of flags, 2 storage positions, gather entries
  b += bonds_.size() * (2 * sizeof(Id) + sizeof(int) + 23 * sizeof(double) + 4 + 2 * sizeof(Index)) +
       bonds_.gather.entries.capacity() * 8 + bonds_.gather.offsets.capacity() * 8;
  return b;
}

// ---------------------------------------------------------------- bonds

int Simulation::add_bond_type(const BondType& t) {
  t.validate();
  bond_types_.push_back(t);
  return static_cast<int>(bond_types_.size() - 1);
}

double Simulation::draw_bond_thickness(const BondType& t) {
  if (t.thickness_spread == 0.0) return t.thickness;
  return t.thickness + t.thickness_spread * (rng_.uniform() - 0.5);  // docs/model.md §9.7
}

size_t Simulation::add_bonds(const std::vector<Id>& bi, const std::vector<Id>& bj, int type) {
  require(type >= 0 && type < static_cast<int>(bond_types_.size()),
          cat("bond type = ", type, " is not a registered bond type index"));
  require(bi.size() == bj.size(),
          cat("add_bonds: i has ", bi.size(), " ids but j has ", bj.size()));
  std::vector<std::uint64_t> existing;
  for (size_t p = 0; p < bonds_.size(); ++p)
    if (bonds_.intact[p]) existing.push_back(pair_key(bonds_.i[p], bonds_.j[p]));
  std::sort(existing.begin(), existing.end());
  std::vector<std::uint64_t> fresh;
  for (size_t k = 0; k < bi.size(); ++k) {
    grains_.at(bi[k]);
    grains_.at(bj[k]);
    require(bi[k] != bj[k], cat("add_bonds: bond ", k, " joins grain ", bi[k], " to itself"));
    const std::uint64_t key = pair_key(std::min(bi[k], bj[k]), std::max(bi[k], bj[k]));
    require(!std::binary_search(existing.begin(), existing.end(), key),
            cat("add_bonds: grains ", bi[k], " and ", bj[k], " are already bonded"));
    fresh.push_back(key);
  }
  std::sort(fresh.begin(), fresh.end());
  require(std::adjacent_find(fresh.begin(), fresh.end()) == fresh.end(),
          "add_bonds: the same pair is given twice");
  const BondType& t = bond_types_[type];
  for (size_t k = 0; k < bi.size(); ++k) bonds_.add(bi[k], bj[k], type, draw_bond_thickness(t), time());
  bonds_dirty_ = true;
  invalidate();
  return bi.size();
}

size_t Simulation::bond_neighbours(double max_gap, int type) {
  require(type >= 0 && type < static_cast<int>(bond_types_.size()),
          cat("bond type = ", type, " is not a registered bond type index"));
  const auto pairs = pairs_within_gap(grains_, box_, max_gap);
  std::vector<std::uint64_t> existing;
  for (size_t p = 0; p < bonds_.size(); ++p)
    if (bonds_.intact[p]) existing.push_back(pair_key(bonds_.i[p], bonds_.j[p]));
  std::sort(existing.begin(), existing.end());
  const BondType& t = bond_types_[type];
  size_t made = 0;
  for (const auto& [i, j] : pairs) {  // sorted by (i, j): thicknesses drawn in this order
    if (std::binary_search(existing.begin(), existing.end(), pair_key(i, j))) continue;
    bonds_.add(i, j, type, draw_bond_thickness(t), time());
    ++made;
  }
  if (made) {
    bonds_dirty_ = true;
    invalidate();
  }
  return made;
}

void Simulation::schedule_bonding(double max_gap, int type, double every, std::vector<double> at) {
  require(type >= 0 && type < static_cast<int>(bond_types_.size()),
          cat("bond type = ", type, " is not a registered bond type index"));
  require(std::isfinite(max_gap) && max_gap >= 0.0,
          cat("max_gap = ", max_gap, " m is not allowed; it must be >= 0"));
  require((every > 0.0) != !at.empty(), "schedule_bonding: give either every > 0 [s] or times at");
  require(std::isfinite(every) && every >= 0.0, cat("every = ", every, " s is not allowed; it must be > 0"));
  for (double t : at) require(std::isfinite(t) && t > time(),
                              cat("at: time ", t, " s is not allowed; times must be later than now (", time(), " s)"));
  std::sort(at.begin(), at.end());
  BondingSchedule b;
  b.max_gap = max_gap;
  b.type = type;
  b.every = every;
  b.at = std::move(at);
  // intervals count from now
  if (every > 0.0) b.done = static_cast<std::int64_t>(std::floor(time() / every + 1e-9));
  schedules_.push_back(b);
}

void Simulation::refresh_bonds() {
  auto& B = bonds_;
  const size_t nb = B.size();
  std::vector<Id> ka(nb), kb(nb);
  for (size_t p = 0; p < nb; ++p) {
    B.a[p] = grains_.index_of[B.i[p]];
    B.b[p] = grains_.index_of[B.j[p]];
    ka[p] = B.j[p];
    kb[p] = B.i[p];
  }
  build_gather(grains_.size(), B.a, B.b, ka, kb, B.gather);
  for (size_t p = 0; p < nb; ++p) ParallelBond::prepare(B, p, grains_, bond_types_[B.type[p]]);
  bonds_dirty_ = false;
}

void Simulation::compute_bonds(bool increment) {
  auto& B = bonds_;
  const std::int64_t nb = static_cast<std::int64_t>(B.size());
  any_failing_ = false;
  if (nb == 0) return;
  const double dt = opt_.dt;
  const double* zdot = nullptr;
  if (q3d_ == Quasi3D::Heave && increment) {
    // The increment combines the half-step velocities and tilt rates (time t + dt/2, the force
    // time being t + dt): the heave rate is taken at that time too, so that a floe following
    // the surface rigidly builds no vertical shear (docs/bonds.md). Zero without waves.
    zdot_.resize(grains_.size());
    forcing_.heave_rate(grains_, time() - 0.5 * dt, zdot_);
    zdot = zdot_.data();
  }
  std::vector<double> gamma(bond_types_.size());
  for (size_t k = 0; k < bond_types_.size(); ++k) gamma[k] = bond_types_[k].gamma(dt);
  const size_t nt = bond_types_.size();
  std::vector<double> strengths(3 * nt);
  for (size_t k = 0; k < nt; ++k) {
    strengths[k] = bond_types_[k].tensile_strength;
    strengths[nt + k] = bond_types_[k].compressive_strength;
    strengths[2 * nt + k] = bond_types_[k].shear_strength;
  }
  const BondLoopArgs args{B.intact.data(), B.type.data(), gamma.data(), strengths.data(),
                          strengths.data() + nt, strengths.data() + 2 * nt};
  const ParallelBondKernel kernel(B, grains_, box_, dt, q3d_, zdot, increment);
  const int level = simd::best_level();
  // blocks of bonds: vectorised across the bonds of a block (BondKernels.inc)
  constexpr std::int64_t kB = 256;
  const std::int64_t nblocks = (nb + kB - 1) / kB;
  int any = 0;
#pragma omp parallel for schedule(static) reduction(| : any) if(nb > parallel_min())
  for (std::int64_t blk = 0; blk < nblocks; ++blk) {
    const std::int64_t p0 = blk * kB, p1 = std::min(nb, p0 + kB);
    if (bond_range(level, kernel, args, p0, p1)) {
      classify_failures(B, bond_types_.data(), p0, p1);
      any = 1;
    }
  }
  any_failing_ = any != 0;
}

void Simulation::end_of_step() {
  auto& B = bonds_;
  const std::int64_t nb = static_cast<std::int64_t>(B.size());
  if (any_failing_) {
    const double t = time();
    for (std::int64_t p = 0; p < nb; ++p) {
      if (!B.intact[p] || !B.failing[p]) continue;
      const Index i = grains_.index_of[B.i[p]], j = grains_.index_of[B.j[p]];
      double dx = grains_.x[j] - grains_.x[i], dy = grains_.y[j] - grains_.y[i];
      box_.minimum_image(dx, dy);
      const double s = grains_.r[i] / (grains_.r[i] + grains_.r[j]);  // l_i / d
      double px = grains_.x[i] + s * dx, py = grains_.y[i] + s * dy;
      box_.wrap(px, py);
      B.intact[p] = 0;
      B.failed[p] = t;
      B.mode[p] = B.failing[p];
      failures_.push_back(Failure{t, B.i[p], B.j[p], px, py, B.failing[p], p});
    }
    // No refresh of the gather lists: they skip broken bonds by their intact flag.
  }
  for (auto& sch : schedules_) {
    // a bonding due at time T happens at the end of the first step with time >= T
    while (time() >= sch.next_time() - 1e-9 * opt_.dt) {
      bond_neighbours(sch.max_gap, sch.type);
      ++sch.done;
    }
  }
  forces_valid_ = true;  // new bonds start with zero force: the stored forces stay valid
}

// ---------------------------------------------------------------- prescribed motion

int Simulation::prescribe_motion(const std::vector<Id>& ids, const TimeFunction& velocity,
                                 const TimeFunction& omega, bool omega_full, bool omega_free) {
  require(!ids.empty(), "prescribe_motion: the group names no grain");
  for (Id gid : ids) grains_.at(gid);
  release_motion(ids);
  PrescribedGroup grp{ids, velocity, omega, omega_full, omega_free};
  std::sort(grp.ids.begin(), grp.ids.end());
  grp.ids.erase(std::unique(grp.ids.begin(), grp.ids.end()), grp.ids.end());
  groups_.push_back(std::move(grp));
  const int k = static_cast<int>(groups_.size() - 1);
  for (Id gid : groups_[k].ids) {
    grains_.prescribed[grains_.index_of[gid]] = k;
    grains_.prescribed_omega[grains_.index_of[gid]] = omega_free ? 0 : 1;
  }
  apply_prescribed(time());
  invalidate();
  return k;
}

void Simulation::release_motion(const std::vector<Id>& ids) {
  for (Id gid : ids) grains_.at(gid);
  std::vector<Id> sorted(ids);
  std::sort(sorted.begin(), sorted.end());
  for (Id gid : sorted) grains_.prescribed[grains_.index_of[gid]] = -1;
  for (auto& grp : groups_) {
    std::vector<Id> keep;
    std::set_difference(grp.ids.begin(), grp.ids.end(), sorted.begin(), sorted.end(),
                        std::back_inserter(keep));
    grp.ids.swap(keep);
  }
  // drop empty groups at the end, renumbering the rest
  std::vector<PrescribedGroup> kept;
  for (auto& grp : groups_)
    if (!grp.ids.empty()) kept.push_back(std::move(grp));
  groups_.swap(kept);
  for (auto& p : grains_.prescribed) p = -1;
  for (auto& p : grains_.prescribed_omega) p = 0;
  for (size_t k = 0; k < groups_.size(); ++k)
    for (Id gid : groups_[k].ids) {
      grains_.prescribed[grains_.index_of[gid]] = static_cast<int>(k);
      grains_.prescribed_omega[grains_.index_of[gid]] = groups_[k].omega_free ? 0 : 1;
    }
}

void Simulation::apply_prescribed(double t) {
  for (const auto& grp : groups_) {
    const Eigen::Vector3d v = grp.velocity.at(t);
    const Eigen::Vector3d w = grp.omega.at(t);
    for (Id gid : grp.ids) {
      const Index i = grains_.index_of[gid];
      grains_.vx[i] = v[0];
      grains_.vy[i] = v[1];
      if (grp.omega_free) continue;
      if (grp.omega_full) {
        grains_.wx[i] = w[0];
        grains_.wy[i] = w[1];
        grains_.wz[i] = w[2];
      } else {
        grains_.wx[i] = 0.0;
        grains_.wy[i] = 0.0;
        grains_.wz[i] = w[0];
      }
    }
  }
}

Vec2 Simulation::group_force(const std::vector<Id>& ids) {
  ensure_forces();
  std::vector<Id> sorted(ids);
  std::sort(sorted.begin(), sorted.end());
  Vec2 f(0, 0);
  for (Id gid : sorted) {
    const Index i = grains_.at(gid);
    f += Vec2(grains_.pfx[i], grains_.pfy[i]);
  }
  return f;
}

std::vector<double> Simulation::grain_stress(StressSource source) {
  ensure_forces();
  const auto& g = grains_;
  const size_t n = g.size();
  std::vector<double> s(4 * n, 0.0);
  // sigma_i = -(1/(pi r_i^2 h_i)) sum_j sym(l_i n (x) F_ij), F_ij the force on i (docs/model.md §6)
  auto add = [&](Index i, double l, double nx, double ny, double fx, double fy) {
    const double c = -l / (kPi * g.r[i] * g.r[i] * g.h[i]);
    const double off = 0.5 * (nx * fy + ny * fx);
    s[4 * i + 0] += c * nx * fx;
    s[4 * i + 1] += c * off;
    s[4 * i + 2] += c * off;
    s[4 * i + 3] += c * ny * fy;
  };
  auto pair_geometry = [&](Index i, Index j, double& nx, double& ny, double& li, double& lj) {
    double dx = g.x[j] - g.x[i], dy = g.y[j] - g.y[i];
    box_.minimum_image(dx, dy);
    const double d = std::sqrt(dx * dx + dy * dy);
    nx = dx / d;
    ny = dy / d;
    li = d * g.r[i] / (g.r[i] + g.r[j]);
    lj = d * g.r[j] / (g.r[i] + g.r[j]);
  };
  if (source != StressSource::Bonds) {
    const auto& P = verlet_.contacts;
    for (size_t p = 0; p < P.size(); ++p) {
      if (!P.on[p]) continue;
      double nx, ny, li, lj;
      pair_geometry(P.a[p], P.b[p], nx, ny, li, lj);
      add(P.a[p], li, nx, ny, P.fx[p], P.fy[p]);
      add(P.b[p], lj, -nx, -ny, -P.fx[p], -P.fy[p]);
    }
    const auto& W = verlet_.wall_pairs;
    for (size_t p = 0; p < W.size(); ++p) {
      if (!W.on[p]) continue;
      const Index i = W.grain[p];
      const Vec2 pos(g.x[i], g.y[i]);
      const Vec2 dv = walls_[W.wall[p]].closest_point(pos, time()) - pos;
      const double d = dv.norm();
      add(i, d, dv.x() / d, dv.y() / d, W.fx[p], W.fy[p]);
    }
  }
  if (source != StressSource::Contacts) {
    const auto& B = bonds_;
    for (size_t p = 0; p < B.size(); ++p) {
      if (!B.intact[p]) continue;
      const Index i = g.index_of[B.i[p]], j = g.index_of[B.j[p]];
      double nx, ny, li, lj;
      pair_geometry(i, j, nx, ny, li, lj);
      add(i, li, nx, ny, B.fx[p], B.fy[p]);
      add(j, lj, -nx, -ny, -B.fx[p], -B.fy[p]);
    }
  }
  return s;
}

// ---------------------------------------------------------------- restart

void Simulation::restore(std::int64_t step, const HistoryTable& contacts, const HistoryTable& walls) {
  require(step >= 0, cat("step = ", step, " is not allowed; it must be >= 0"));
  step_ = step;
  for (Id k = 0; k < static_cast<Id>(grains_.size()); ++k)
    require(grains_.index_of[k] >= 0 && grains_.index_of[k] < static_cast<Index>(grains_.size()),
            "restore: grain storage does not match the ids");
  // Keep the stored forces of the last evaluation: re-evaluating them here would use the
  // full-step velocities instead of the half-step ones and break bitwise continuation.
  std::vector<std::vector<double>*> arrays = {&grains_.fx, &grains_.fy, &grains_.mx, &grains_.my,
                                              &grains_.mz, &grains_.pfx, &grains_.pfy};
  const size_t n = grains_.size();
  std::vector<std::vector<double>> by_id(arrays.size(), std::vector<double>(n));
  for (size_t q = 0; q < arrays.size(); ++q)
    for (size_t k = 0; k < n; ++k) by_id[q][k] = (*arrays[q])[grains_.index_of[k]];
  // Per-pair results (for stresses and counts) come from an evaluation without increments.
  lists_valid_ = false;
  bonds_dirty_ = true;
  rebuild_lists(true);
  for (size_t p = 0; p < verlet_.contacts.size(); ++p)
    verlet_.contacts.xi[p] = lookup(contacts, pair_key(grains_.id[verlet_.contacts.a[p]],
                                                       grains_.id[verlet_.contacts.b[p]]));
  for (size_t p = 0; p < verlet_.wall_pairs.size(); ++p)
    verlet_.wall_pairs.xi[p] = lookup(walls, pair_key(grains_.id[verlet_.wall_pairs.grain[p]],
                                                      static_cast<Id>(verlet_.wall_pairs.wall[p])));
  compute_forces(false);
  for (size_t q = 0; q < arrays.size(); ++q)
    for (size_t k = 0; k < n; ++k) (*arrays[q])[grains_.index_of[k]] = by_id[q][k];
  forces_valid_ = true;
}

}  // namespace floes
