#include "floes/forcing/Forcing.h"

#include "floes/Parameters.h"
#include "floes/forcing/FastMath.h"

#include <algorithm>
#include <array>
#include <utility>

namespace floes {

void DragParams::validate() const {  // the ranges: Parameters.cc, group "drag"
  parameter("drag", "air_density").check(air_density);
  parameter("drag", "water_density").check(water_density);
  parameter("drag", "skin_air").check(skin_air);
  parameter("drag", "skin_water").check(skin_water);
  parameter("drag", "form_air").check(form_air);
  parameter("drag", "form_water").check(form_water);
}

void Forcing::set_drag(const DragParams& p) {
  p.validate();
  drag_ = p;
  has_drag_ = true;
}

void Forcing::set_wind(Field f) {
  require(!f.active() || f.components() == 2,
          cat("wind: a field of ", f.components(), " components; it needs 2 (u, v) [m/s]"));
  wind_ = std::move(f);
}

void Forcing::set_current(Field f) {
  require(!f.active() || f.components() == 2,
          cat("current: a field of ", f.components(), " components; it needs 2 (u, v) [m/s]"));
  current_ = std::move(f);
}

void Forcing::set_latitude(Field f) {
  require(!f.active() || f.components() == 1,
          cat("latitude: a field of ", f.components(), " components; it needs 1 [degrees]"));
  if (f.active()) f.restrict_range(-90.0, 90.0, "degrees");
  latitude_ = std::move(f);
}

void Forcing::validate_for_run(const Grains& g, double t0, double t1) const {
  if (!has_drag_) {
    for (const Field* f : {&wind_, &current_})
      require(!f->active(),
              cat(f->name(), " is set but there is no drag to transmit it: call set_drag(...) "
                             "with the drag coefficients (they have no default, docs/model.md §5), or "
                             "remove the ", f->name()));
  }
  for (const Field* f : {&wind_, &current_, &latitude_}) f->check_time_cover(t0, t1);
  if (has_drag_) {
    // Eq. 28's freeboard fraction (rho_w - rho)/rho_w must not be negative: grains must float.
    const double rw = drag_.water_density;
    for (size_t k = 0; k < g.size(); ++k) {
      const Index i = g.index_of[k];
      const double rho = g.m[i] / (kPi * g.h[i] * g.r[i] * g.r[i]);
      if (!(rho <= rw * (1.0 + 1e-12)))
        throw ParameterError(cat("grain id ", k, " has density ", rho, " kg/m^3 > water_density ",
                                 rw, " kg/m^3: it would not float (negative freeboard in Eq. 28); "
                                 "use a lighter material or a denser water"));
    }
  }
}

void Forcing::report_uncovered(const Grains& g, double t) const {
  const bool drag = has_drag_;
  const Field* fields[3] = {drag ? &wind_ : nullptr, drag ? &current_ : nullptr, &latitude_};
  double v0, v1;
  for (size_t k = 0; k < g.size(); ++k) {  // the lowest id first
    const Index i = g.index_of[k];
    for (const Field* f : fields) {
      if (f == nullptr || f->kind() != Field::Kind::Grid) continue;
      if (!f->sample_block(i, 1, &g.x[i], &g.y[i], &v0, &v1))
        throw ParameterError(cat(f->name(), " grid does not cover grain id ", k, " at position (",
                                 g.x[i], ", ", g.y[i], ") m at t = ", t, " s; the grid covers ",
                                 f->extent(), " (no extrapolation, docs/model.md §9.10)"));
    }
  }
  throw ParameterError(cat("a forcing grid does not cover a grain at t = ", t, " s"));
}

void Forcing::prepare(const Grains& g, double t) const {
  const size_t n = g.size();
  // rows of a block for fields without variation: zeros, then wind and current (u row, v row)
  std::fill(rows_[0], rows_[0] + kBlock, 0.0);
  const Field* constant[2] = {&wind_, &current_};
  for (int k = 0; k < 2; ++k)
    if (constant[k]->kind() == Field::Kind::Constant)
      for (int c = 0; c < 2; ++c)
        std::fill(&rows_[k + 1][c * kBlock], &rows_[k + 1][c * kBlock] + kBlock,
                  constant[k]->values()[c]);
  if (has_drag_ && wind_.active()) wind_.prepare(g.x.data(), g.y.data(), n, t);
  if (has_drag_ && current_.active()) current_.prepare(g.x.data(), g.y.data(), n, t);
  if (latitude_.active()) latitude_.prepare(g.x.data(), g.y.data(), n, t);
  if (waves_.active()) waves_.prepare(t);
}

size_t Forcing::scratch_size() const { return waves_.active() ? waves_.scratch_size() : 0; }

namespace {

/// The per-grain forcing of one block, after the fields and waves were sampled into arrays
/// (u_a, u_w [m/s]; latitude [degrees]; surface slope; orbital current [m/s]).
struct BlockInputs {
  const double *r, *h, *m, *vx, *vy, *wz, *tx, *ty;
  const double *uax, *uay, *uwx, *uwy, *lat, *s1, *s2, *ox, *oy;
  double f_const;  // Coriolis parameter of a constant latitude [1/s]
  double grav, rw;
};

/// The wave torque of one grain with the library's sine and cosine (tilts beyond the fast
/// sine's range: a run about to fail; kept exact all the same), added to mx, my.
void big_tilt_torque(const BlockInputs& in, size_t l, double& mx, double& my) {
  const double r = in.r[l];
  const double rho = in.m[l] / (kPi * r * r * in.h[l]);
  const double c = 0.25 * kPi * 0.5 * (rho + in.rw) * in.grav * r * r * r * r;
  const double sn1 = std::sin(in.tx[l]), cs1 = std::cos(in.tx[l]);
  const double sn2 = std::sin(in.ty[l]), cs2 = std::cos(in.ty[l]);
  mx -= c * (sn1 - in.s2[l] * cs1) / (cs1 + sn1 * in.s2[l]);
  my -= c * (sn2 + in.s1[l] * cs2) / (cs2 - sn2 * in.s1[l]);
}

}  // namespace

// The per-grain terms, once per instruction set (Simd.h).
namespace forcing_isa {
#define FLOES_SIMD_KERNELS "floes/forcing/ForcingKernels.inc"
#include "floes/forcing/SimdVariants.inc"
#undef FLOES_SIMD_KERNELS
}  // namespace forcing_isa

bool Forcing::add_block(const Grains& g, size_t i0, size_t n, double* scratch, double* fx,
                        double* fy, double* mx, double* my, double* mz,
                        const WaveFields* pre) const {
  constexpr size_t B = kBlock;
  const bool drag = has_drag_;
  const bool coriolis = latitude_.active();
  const bool lat_field = coriolis && latitude_.kind() != Field::Kind::Constant;
  const bool waves = waves_.active();
  const bool orbital = waves && drag;  // waves without drag act through their torque alone
  alignas(64) double uax[B], uay[B], uwx[B], uwy[B], lat[B], s1[B], s2[B], ox[B], oy[B];
  const double* x = g.x.data() + i0;
  const double* y = g.y.data() + i0;
  bool ok = true;
  // Fields: constant ones (and none) read the rows prepare() filled; grids on the same axes
  // share one location of the block's grains.
  struct Sampled {
    const Field* field;
    double* out[2];
    const double** use[2];  // where the kernel will read the values
  };
  const double *pax = uax, *pay = uay, *pwx = uwx, *pwy = uwy;
  Sampled fields[3];
  int nf = 0;
  if (drag) {
    fields[nf++] = {&wind_, {uax, uay}, {&pax, &pay}};
    fields[nf++] = {&current_, {uwx, uwy}, {&pwx, &pwy}};
  }
  if (lat_field) fields[nf++] = {&latitude_, {lat, nullptr}, {nullptr, nullptr}};
  alignas(64) std::int64_t base[B];
  alignas(64) double wx[B], wy[B];
  const GridView* located = nullptr;
  for (int k = 0; k < nf; ++k) {
    const Field& f = *fields[k].field;
    if (f.kind() == Field::Kind::None || f.kind() == Field::Kind::Constant) {
      for (int c = 0; c < 2; ++c)
        if (fields[k].use[c] != nullptr)
          *fields[k].use[c] = f.kind() == Field::Kind::None ? rows_[0] : &rows_[k + 1][c * B];
      continue;
    }
    if (f.kind() != Field::Kind::Grid) {
      ok &= f.sample_block(i0, n, x, y, fields[k].out[0], fields[k].out[1], isa_);
      continue;
    }
    const GridView& v = f.grid_view();
    if (located == nullptr || !same_axes(*located, v)) {
      ok &= locate_grid_block(v, n, x, y, base, wx, wy, isa_);
      located = &v;
    }
    for (int c = 0; c < f.components(); ++c)
      interp_grid_block(v, c, n, base, wx, wy, fields[k].out[c], isa_);
  }
  const double *ws1 = s1, *ws2 = s2, *wox = orbital ? ox : rows_[0], *woy = orbital ? oy : rows_[0];
  if (waves && pre != nullptr) {  // sampled beforehand, with the heave rate
    ws1 = pre->s1.data() + i0;
    ws2 = pre->s2.data() + i0;
    if (orbital) {
      wox = pre->ux.data() + i0;
      woy = pre->uy.data() + i0;
    }
  } else if (waves) {
    waves_.sample_block(n, x, y, g.r.data() + i0, orbital, scratch, s1, s2, ox, oy);
  }
  BlockInputs in{g.r.data() + i0, g.h.data() + i0, g.m.data() + i0, g.vx.data() + i0,
                 g.vy.data() + i0, g.wz.data() + i0, g.tx.data() + i0, g.ty.data() + i0,
                 pax, pay, pwx, pwy, lat, ws1, ws2, wox, woy, 0.0, 0.0, water_density()};
  if (coriolis && !lat_field)
    in.f_const = 2.0 * kEarthRotation * std::sin(latitude_.values()[0] * (kPi / 180.0));
  if (waves) in.grav = waves_.gravity();
  using namespace forcing_isa;
  const int mask = (drag ? 1 : 0) | (coriolis ? 2 : 0) | (lat_field ? 4 : 0) | (waves ? 8 : 0);
  if (mask == 0) return ok;
  // tilts beyond the fast sine's range (a run about to fail): their torque is redone with the
  // library's sines, from the torque-free moments
  // every tilt below kSinCosSmall; some beyond kSinCosMax
  bool small_tilt = false, big_tilt = false;
  if (waves) {
    small_tilt = FLOES_SIMD_DISPATCH(isa_, tilts_below, in, n, fastmath::kSinCosSmall);
    big_tilt = !small_tilt && !FLOES_SIMD_DISPATCH(isa_, tilts_below, in, n, fastmath::kSinCosMax);
  }
  alignas(64) double mx0[B], my0[B];
  if (big_tilt) {
    std::copy(mx, mx + n, mx0);
    std::copy(my, my + n, my0);
  }
  const int small = small_tilt ? 16 : 0;  // the sines of small tilts: the same bits
  FLOES_SIMD_DISPATCH(isa_, terms, mask | small, drag_, in, n, fx, fy, mx, my, mz);
  if (big_tilt)
    for (size_t l = 0; l < n; ++l) {
      if (std::abs(in.tx[l]) < fastmath::kSinCosMax && std::abs(in.ty[l]) < fastmath::kSinCosMax)
        continue;
      mx[l] = mx0[l];
      my[l] = my0[l];
      big_tilt_torque(in, l, mx[l], my[l]);
    }
  return ok;
}

namespace {
/// Calls fn(i0, m, scratch) for the blocks [i0, i0 + m) of n grains, in parallel above the
/// threshold, with a per-thread scratch of nscratch doubles; returns whether any call did.
template <class Fn>
bool for_blocks(size_t n, size_t nscratch, const Fn& fn) {
  constexpr size_t B = Forcing::kBlock;
  const std::int64_t nb = static_cast<std::int64_t>((n + B - 1) / B);
  int any = 0;
#pragma omp parallel reduction(| : any) if (static_cast<std::int64_t>(n) > parallel_min())
  {
    // per thread, kept between calls: no allocation a step
    thread_local std::vector<double> scratch;
    scratch.resize(nscratch);
#pragma omp for schedule(static)
    for (std::int64_t b = 0; b < nb; ++b) {
      const size_t i0 = static_cast<size_t>(b) * B;
      if (fn(i0, std::min(B, n - i0), scratch.data())) any = 1;
    }
  }
  return any != 0;
}
}  // namespace

void Forcing::apply(Grains& g, double t) const {
  const size_t n = g.size();
  if (!any() || n == 0) return;
  prepare(g, t);
  const bool uncovered = for_blocks(n, scratch_size(), [&](size_t i0, size_t m, double* scr) {
    return !add_block(g, i0, m, scr, g.fx.data() + i0, g.fy.data() + i0, g.mx.data() + i0,
                      g.my.data() + i0, g.mz.data() + i0);
  });
  if (uncovered) report_uncovered(g, t);
}

double Forcing::fastest_rate(const Grains& g) const {
  if (!waves_.active()) return 0.0;
  const double rw = water_density(), grav = waves_.gravity();
  double w = 0.0;
  for (size_t i = 0; i < g.size(); ++i) {
    const double r = g.r[i];
    const double rho = g.m[i] / (kPi * g.h[i] * r * r);
    const double c = 0.25 * kPi * 0.5 * (rho + rw) * grav * r * r * r * r;
    w = std::max(w, std::sqrt(c / g.Ix[i]));
  }
  return w;
}

void Forcing::sample_waves(const Grains& g, double t, WaveFields& out) const {
  require(waves_.active(), "sample_waves: there are no waves");
  const size_t n = g.size();
  const bool orbital = has_drag_;
  for (auto* v : {&out.s1, &out.s2, &out.ux, &out.uy, &out.zdot}) v->assign(n, 0.0);
  waves_.prepare(t);
  for_blocks(n, waves_.scratch_size(), [&](size_t i0, size_t m, double* scr) {
    waves_.sample_all_block(m, g.x.data() + i0, g.y.data() + i0, g.r.data() + i0, orbital, scr,
                            out.s1.data() + i0, out.s2.data() + i0, out.ux.data() + i0,
                            out.uy.data() + i0, out.zdot.data() + i0);
    return false;
  });
}

void Forcing::heave_rate(const Grains& g, double t, std::vector<double>& zdot) const {
  const size_t n = g.size();
  require(zdot.size() == n,
          cat("heave_rate: zdot has ", zdot.size(), " entries for ", n, " grains"));
  if (!waves_.active()) {
    std::fill(zdot.begin(), zdot.end(), 0.0);
    return;
  }
  waves_.prepare(t);
  for_blocks(n, waves_.scratch_size(), [&](size_t i0, size_t m, double* scr) {
    waves_.heave_block(m, g.x.data() + i0, g.y.data() + i0, g.r.data() + i0, scr,
                       zdot.data() + i0);
    return false;
  });
}

}  // namespace floes
