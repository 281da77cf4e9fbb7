#include "floes/Simulation.h"

#include "floes/Parameters.h"
#include "floes/neighbor/SpatialSort.h"

#include <algorithm>
#include <cstdint>
#include <ctime>
#include <limits>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace floes {

namespace {
Quasi3D quasi3d_of(const std::string& name) {  // the table's choices, in Quasi3D's order
  const auto& c = parameter("simulation", "quasi3d").choices;
  for (size_t k = 0; k < c.size(); ++k)
    if (name == c[k]) return static_cast<Quasi3D>(k);
  return Quasi3D::Planar;
}
}  // namespace

void SimulationOptions::validate() const {  // the ranges: Parameters.cc, group "simulation"
  parameter("simulation", "dt").check(dt);
  parameter("simulation", "dt_safety").check(dt_safety);
  if (!(skin < 0.0 && std::isfinite(skin))) parameter("simulation", "skin").check(skin);  // < 0: default
  parameter("simulation", "sort_every").check(sort_every);
  parameter("simulation", "quasi3d").check_choice(quasi3d);
}

Simulation::Simulation(const SimulationOptions& options, const Box& box)
    : opt_(options),
      box_(box),
      model_(make_contact_model(options.contact, options.linear_stiffness)),
      bonds_(grains_, box_, forcing_.forcing(), rng_, quasi3d_of(options.quasi3d)) {
  opt_.validate();
  box_.validate();
  rng_.state = opt_.seed;
  ContactComponents cc = make_contact_components(model_, verlet_, walls_, materials_, opt_.limit_force);
  contacts_ = std::move(cc.grains);
  wall_contacts_ = std::move(cc.walls);
  components_ = {contacts_.get(), wall_contacts_.get(), &bonds_, &forcing_};
}

ForceComponent& Simulation::add_force(std::unique_ptr<ForceComponent> c) {
  require(c != nullptr, "add_force: no component given");
  require(components_.size() < 64, "add_force: at most 64 force components");  // gather's mask
  ForceComponent* p = c.get();
  added_.push_back(std::move(c));
  auto first_external = std::find_if(components_.begin(), components_.end(), [](ForceComponent* q) {
    return q->kind() == ForceKind::External;
  });
  if (p->kind() == ForceKind::External)
    components_.push_back(p);
  else
    components_.insert(first_external, p);
  p->storage_changed();
  invalidate();
  return *p;
}

void Simulation::storage_changed() {
  for (ForceComponent* c : components_) c->storage_changed();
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
  storage_changed();  // e.g. the bond gather lists are sized by the number of grains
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
    grains_.permute(row_order(grains_, cutoff));
    storage_changed();
  }
  cells_.build(grains_, box_, cutoff);
  verlet_.build(grains_, box_, cells_, walls_, time(), hist, whist);
  lists_valid_ = true;
}

// ---------------------------------------------------------------- forces

void Simulation::gather(const ForceContext& ctx) {
  // Per block of grains: each pair component adds its pairs' sums (each grain's in order of
  // partner id), then the pair part is stored and the external components add theirs; each
  // force is written once.
  auto& g = grains_;
  const size_t n = g.size();
  size_t nscratch = 0;
  for (ForceComponent* c : components_) {
    c->prepare_gather(ctx);
    nscratch = std::max(nscratch, c->scratch_size());
  }
  const size_t nc = components_.size();
  size_t npair = 0;
  while (npair < nc && components_[npair]->kind() != ForceKind::External) ++npair;
  ForceComponent* const* comps = components_.data();
  constexpr size_t kB = Forcing::kBlock;
  const std::int64_t nblocks = static_cast<std::int64_t>((n + kB - 1) / kB);
  std::uint64_t failed = 0;  // bit c: component c could not evaluate some grain
#pragma omp parallel reduction(| : failed) if (static_cast<std::int64_t>(n) > parallel_min())
  {
    // per thread, kept between calls: no allocation a step
    thread_local std::vector<double> scratch;
    scratch.resize(nscratch);
#pragma omp for schedule(static)
    for (std::int64_t blk = 0; blk < nblocks; ++blk) {
      const size_t i0 = static_cast<size_t>(blk) * kB, m = std::min(kB, n - i0);
      alignas(64) double bfx[kB], bfy[kB], bmx[kB], bmy[kB], bmz[kB];
      std::fill_n(bfx, m, 0.0);
      std::fill_n(bfy, m, 0.0);
      std::fill_n(bmx, m, 0.0);
      std::fill_n(bmy, m, 0.0);
      std::fill_n(bmz, m, 0.0);
      const GatherBlock out{bfx, bfy, bmx, bmy, bmz};
      for (size_t c = 0; c < npair; ++c)
        if (!comps[c]->gather_block(g, i0, m, scratch.data(), out)) failed |= std::uint64_t{1} << c;
      std::copy(bfx, bfx + m, g.pfx.data() + i0);
      std::copy(bfy, bfy + m, g.pfy.data() + i0);
      for (size_t c = npair; c < nc; ++c)
        if (!comps[c]->gather_block(g, i0, m, scratch.data(), out)) failed |= std::uint64_t{1} << c;
      std::copy(bfx, bfx + m, g.fx.data() + i0);
      std::copy(bfy, bfy + m, g.fy.data() + i0);
      if (!in_plane_run_) {  // else they are +0 and stay so (in_plane())
        std::copy(bmx, bmx + m, g.mx.data() + i0);
        std::copy(bmy, bmy + m, g.my.data() + i0);
      }
      std::copy(bmz, bmz + m, g.mz.data() + i0);
    }
  }
  for (size_t c = 0; c < nc; ++c) comps[c]->finish_gather(ctx, (failed >> c) & 1);
}

void Simulation::compute_forces(bool increment) {
  // Within run() the drift has already applied the rebuild rule to the grains (moved_).
  const bool rebuild = !lists_valid_ ||
                       (moved_known_ ? (moved_ || verlet_.walls_moved(walls_, time()))
                                     : verlet_.needs_rebuild(grains_, box_, walls_, time()));
  moved_known_ = false;
  if (rebuild) rebuild_lists(false);
  mark(StepProfile::Neighbours);
  const ForceContext ctx = context(increment);
  for (ForceComponent* c : components_) {
    c->compute(ctx);
    mark(phase_of(c));
  }
  gather(ctx);
  mark(StepProfile::Gather);
  forces_valid_ = true;
}

double Simulation::process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

int Simulation::phase_of(const ForceComponent* c) const {
  if (c == contacts_.get()) return StepProfile::Contacts;
  if (c == wall_contacts_.get()) return StepProfile::Walls;
  if (c == &bonds_) return StepProfile::Bonds;
  return StepProfile::Other;
}


void Simulation::ensure_forces() {
  if (!forces_valid_) compute_forces(false);
}

// ---------------------------------------------------------------- stepping

void Simulation::run(std::int64_t steps) {
  require(steps >= 0, cat("steps = ", steps, " is not allowed; it must be >= 0"));
  forcing_.forcing().validate_for_run(grains_, time(), static_cast<double>(step_ + steps) * opt_.dt);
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
  const bool plane_only = in_plane_allowed_ && in_plane();
  last_in_plane_ = plane_only;
  timing_ = profile_.enabled;
  in_plane_run_ = plane_only;
  struct TimingOff {  // also when a step throws
    bool& on;
    bool& in_plane;
    ~TimingOff() { on = in_plane = false; }
  } timing_off{timing_, in_plane_run_};
#ifdef _OPENMP
  threads_.start(omp_get_max_threads());
#else
  threads_.start(1);
#endif
  struct ThreadsBack {  // the caller's thread count, also when a step throws
    ThreadChoice& t;
    ~ThreadsBack() { t.finish(); }
  } threads_back{threads_};
  const size_t builds0 = verlet_.builds;
  if (timing_) {
    mark_ = std::chrono::steady_clock::now();
    if (profile_.cpu) cpu_mark_ = process_cpu_seconds();
  }
  // Integration in one pass over the grains per step: the first half kick, the prescribed
  // velocities at the half step (they drive the drift) and the drift (kick_drift); after the
  // forces, the second half kick and the prescribed velocities at the full step fused with the
  // next step's kick_drift (kick_kick_drift), the end of the step (bond failures, scheduled
  // bondings: they read no velocity) first. Same operations per grain as the passes in turn.
  const double limit2 = 0.25 * opt_.skin * opt_.skin;
  int flags = 0;
  bool kicked = false;  // this step's kick_drift ran in the previous step's pass
  for (std::int64_t s = 0; s < steps; ++s) {
    const size_t n = grains_.size();
    if (!kicked) {
      if (prescribed) prescribed_values(time() + h, set_);
      mark(StepProfile::Kick1);
      flags = VelocityVerlet::kick_drift(grains_, box_, h, opt_.dt,
                                         prescribed ? set_.data() : nullptr, set_omega_.data(),
                                         verlet_.x0(n), verlet_.y0(n), limit2, plane_only);
    }
    moved_ = (flags & VelocityVerlet::kMoved) != 0 || verlet_.x0(n) == nullptr;
    moved_known_ = true;
    ++step_;
    mark(StepProfile::Drift);
    compute_forces(true);
    if (s + 1 < steps) {
      end_of_step();
      mark(StepProfile::EndOfStep);
      if (prescribed) {
        prescribed_values(time(), set_);
        prescribed_values(time() + h, set_next_);
      }
      int next = 0;
      const bool finite = VelocityVerlet::kick_kick_drift(
          grains_, box_, h, opt_.dt, prescribed ? set_.data() : nullptr,
          prescribed ? set_next_.data() : nullptr, set_omega_.data(), verlet_.x0(n),
          verlet_.y0(n), limit2, next, plane_only);
      if (!finite || (flags & VelocityVerlet::kNonFinite)) check_finite();
      flags = next;
      kicked = true;
      mark(StepProfile::Kick2);
    } else {
      const bool finite = VelocityVerlet::kick(grains_, h, plane_only);
      if (prescribed) apply_prescribed(time());
      if (!finite || (flags & VelocityVerlet::kNonFinite)) check_finite();
      mark(StepProfile::Kick2);
      end_of_step();
      mark(StepProfile::EndOfStep);
    }
    threads_.after_step();
    if (timing_) ++profile_.steps;
  }
  if (timing_) profile_.rebuilds += static_cast<std::int64_t>(verlet_.builds - builds0);
}

bool Simulation::in_plane() const {
  for (const ForceComponent* c : components_)
    if (c->tilts()) return false;
  for (const PrescribedGroup& grp : groups_)
    if (grp.omega_full && !grp.omega_free) return false;
  const auto& g = grains_;
  const std::int64_t n = static_cast<std::int64_t>(g.size());
  for (const auto* v : {&g.wx, &g.wy, &g.tx, &g.ty, &g.mx, &g.my})
    if (!all_plus_zero(v->data(), n)) return false;
  return true;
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
    const GrainArray<double>* v;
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
  double wmax = 0.0;
  for (const ForceComponent* c : components_) wmax = std::max(wmax, c->fastest_rate(grains_));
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
  for (const ForceComponent* c : components_) b += c->bytes();
  return b;
}

// ---------------------------------------------------------------- bonds

size_t Simulation::add_bonds(const std::vector<Id>& bi, const std::vector<Id>& bj, int type) {
  const size_t made = bonds_.add_bonds(bi, bj, type, time());
  invalidate();
  return made;
}

size_t Simulation::bond_neighbours(double max_gap, int type) {
  const size_t made = bonds_.bond_neighbours(max_gap, type, time());
  if (made) invalidate();
  return made;
}

void Simulation::end_of_step() {
  const ForceContext ctx = context(true);
  for (ForceComponent* c : components_) c->end_of_step(ctx);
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

void Simulation::prescribed_values(double t, std::vector<double>& set) {
  set.resize(5 * groups_.size());
  set_omega_.resize(groups_.size());
  for (size_t k = 0; k < groups_.size(); ++k) {  // as apply_prescribed sets them
    const PrescribedGroup& grp = groups_[k];
    const Eigen::Vector3d v = grp.velocity.at(t);
    const Eigen::Vector3d w = grp.omega.at(t);
    double* out = set.data() + 5 * k;
    out[0] = v[0];
    out[1] = v[1];
    out[2] = grp.omega_full ? w[0] : 0.0;
    out[3] = grp.omega_full ? w[1] : 0.0;
    out[4] = grp.omega_full ? w[2] : w[0];
    set_omega_[k] = grp.omega_free ? 0 : 1;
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
  std::vector<double> s(4 * grains_.size(), 0.0);
  // sigma_i = -(1/(pi r_i^2 h_i)) sum_j sym(l_i n (x) F_ij), F_ij the force on i (docs/model.md §6)
  for (const ForceComponent* c : components_) {
    const ForceKind k = c->kind();
    if ((k == ForceKind::Contact && source != StressSource::Bonds) ||
        (k == ForceKind::Bond && source != StressSource::Contacts))
      c->add_stress(grains_, box_, time(), s);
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
  std::vector<GrainArray<double>*> arrays = {&grains_.fx, &grains_.fy, &grains_.mx, &grains_.my,
                                              &grains_.mz, &grains_.pfx, &grains_.pfy};
  const size_t n = grains_.size();
  std::vector<std::vector<double>> by_id(arrays.size(), std::vector<double>(n));
  for (size_t q = 0; q < arrays.size(); ++q)
    for (size_t k = 0; k < n; ++k) by_id[q][k] = (*arrays[q])[grains_.index_of[k]];
  // Per-pair results (for stresses and counts) come from an evaluation without increments.
  lists_valid_ = false;
  storage_changed();
  rebuild_lists(true);
  contacts_->restore_history(grains_, contacts);
  wall_contacts_->restore_history(grains_, walls);
  compute_forces(false);
  for (size_t q = 0; q < arrays.size(); ++q)
    for (size_t k = 0; k < n; ++k) (*arrays[q])[grains_.index_of[k]] = by_id[q][k];
  forces_valid_ = true;
}

}  // namespace floes
