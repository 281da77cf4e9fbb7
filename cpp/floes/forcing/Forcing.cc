#include "floes/forcing/Forcing.h"

#include "floes/forcing/FastMath.h"

#include <algorithm>
#include <chrono>

namespace floes {

namespace {
/// tan by the vectorisable sine and cosine (|v| small here: tilts); the library beyond its range.
inline double fast_tan(double v) {
  if (!(std::abs(v) < fastmath::kSinCosMax)) return std::tan(v);
  double s, c;
  fastmath::sincos(v, s, c);
  return s / c;
}

void require_coefficient(double v, const char* name) {
  require(std::isfinite(v) && v >= 0.0,
          cat("drag: ", name, " = ", v, " is not allowed; it must be finite and >= 0"));
}
}  // namespace

void DragParams::validate() const {
  require_positive(air_density, "drag: air_density", "kg/m^3");
  require_positive(water_density, "drag: water_density", "kg/m^3");
  require_coefficient(skin_air, "skin_air");
  require_coefficient(skin_water, "skin_water");
  require_coefficient(form_air, "form_air");
  require_coefficient(form_water, "form_water");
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
                             "with the drag coefficients (they have no default, SPEC.md §5), or "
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
  double v[2];
  for (size_t k = 0; k < g.size(); ++k) {  // the lowest id first
    const Index i = g.index_of[k];
    for (const Field* f : fields) {
      if (f == nullptr || f->kind() != Field::Kind::Grid) continue;
      if (!f->sample_grid(g.x[i], g.y[i], v))
        throw ParameterError(cat(f->name(), " grid does not cover grain id ", k, " at position (",
                                 g.x[i], ", ", g.y[i], ") m at t = ", t, " s; the grid covers ",
                                 f->extent(), " (no extrapolation, SPEC.md §9.10)"));
    }
  }
}

namespace {
/// Adds the lifetime of a scope to a counter.
struct ScopeTimer {
  double& total;
  std::int64_t& calls;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  ~ScopeTimer() {
    total += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++calls;
  }
};
}  // namespace

void Forcing::apply(Grains& g, double t) const {
  const size_t n = g.size();
  if (!any() || n == 0) return;
  ScopeTimer timer{seconds_, calls_};
  const bool drag = has_drag_;
  const bool wind = drag && wind_.active();
  const bool current = drag && current_.active();
  const bool coriolis = latitude_.active();
  const bool waves = waves_.active();
  const bool orbital = waves && drag;  // waves without drag act through their torque alone

  // Serial preparation: grid time weights, callbacks (which take the GIL), wave phases.
  if (wind) wind_.prepare(g.x.data(), g.y.data(), n, t);
  if (current) current_.prepare(g.x.data(), g.y.data(), n, t);
  if (coriolis) latitude_.prepare(g.x.data(), g.y.data(), n, t);
  if (waves) waves_.prepare(t, n);

  const DragParams D = drag_;
  const double rw = water_density();
  const double grav = waves ? waves_.gravity() : 0.0;
  const double deg = kPi / 180.0;
  const bool lat_const = latitude_.kind() == Field::Kind::Constant;
  const double f_const =
      lat_const ? 2.0 * kEarthRotation * std::sin(latitude_.values()[0] * deg) : 0.0;
  const std::int64_t N = static_cast<std::int64_t>(n);
  const size_t nscratch = waves ? waves_.scratch_size() : 0;
  int uncovered = 0;
#pragma omp parallel reduction(| : uncovered) if (N > parallel_min())
  {
    std::vector<double> scratch(nscratch);
#pragma omp for schedule(static)
    for (std::int64_t ii = 0; ii < N; ++ii) {
      const size_t i = static_cast<size_t>(ii);
      const double x = g.x[i], y = g.y[i], r = g.r[i], h = g.h[i], m = g.m[i];
      const double area = kPi * r * r;
      const double rho = m / (area * h);  // the grain's material density
      double fx = 0.0, fy = 0.0, mx = 0.0, my = 0.0, mz = 0.0;
      WaveSample ws;
      if (waves) waves_.sample(static_cast<Id>(i), x, y, r, orbital, scratch.data(), ws);
      if (drag) {
        double ua[2] = {0.0, 0.0}, uw[2] = {0.0, 0.0};
        if (wind && !wind_.sample(i, x, y, ua)) {
          uncovered = 1;
          continue;
        }
        if (current && !current_.sample(i, x, y, uw)) {
          uncovered = 1;
          continue;
        }
        // Eq. 28: skin drag on the top, form drag on the freeboard edge
        const double ca =
            D.skin_air + (h / r) * ((D.water_density - rho) / D.water_density) * D.form_air;
        const double sa = area * D.air_density * ca * std::sqrt(ua[0] * ua[0] + ua[1] * ua[1]);
        // Eq. 29: relative to the water, the orbital current included (Sect. 6.3.2)
        const double cw = D.skin_water + (h / r) * (rho / D.water_density) * D.form_water;
        const double dux = uw[0] + ws.ux - g.vx[i], duy = uw[1] + ws.uy - g.vy[i];
        const double sw = area * D.water_density * cw * std::sqrt(dux * dux + duy * duy);
        fx += sa * ua[0] + sw * dux;
        fy += sa * ua[1] + sw * duy;
        // Eq. 30: water drag on the spin
        mz -= 0.5 * kPi * r * r * r * r * D.water_density * cw * g.wz[i];
      }
      if (coriolis) {
        double f = f_const;
        if (!lat_const) {
          double lat;
          if (!latitude_.sample(i, x, y, &lat)) {
            uncovered = 1;
            continue;
          }
          double sl, cl;
          fastmath::sincos(lat * deg, sl, cl);  // |lat| <= 90 degrees: well inside its range
          f = 2.0 * kEarthRotation * sl;
        }
        // Eq. 23: F = -m f n x u, n x u = (-u_y, u_x)
        fx += m * f * g.vy[i];
        fy -= m * f * g.vx[i];
      }
      if (waves) {
        // Eq. 34 in rotation angles (SPEC.md §5): M = -c tan(theta - theta_s) with
        // theta_s = (atan s2, -atan s1), by tan(a - b) = (tan a - tan b)/(1 + tan a tan b)
        const double c = 0.25 * kPi * 0.5 * (rho + rw) * grav * r * r * r * r;
        const double t1 = fast_tan(g.tx[i]), t2 = fast_tan(g.ty[i]);
        mx -= c * (t1 - ws.s2) / (1.0 + t1 * ws.s2);
        my -= c * (t2 + ws.s1) / (1.0 - t2 * ws.s1);
      }
      if (drag || coriolis) {  // touch only the arrays a term writes (this loop is memory-bound)
        g.fx[i] += fx;
        g.fy[i] += fy;
      }
      if (waves) {
        g.mx[i] += mx;
        g.my[i] += my;
      }
      if (drag) g.mz[i] += mz;
    }
  }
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

void Forcing::heave_rate(const Grains& g, double t, std::vector<double>& zdot) const {
  const size_t n = g.size();
  require(zdot.size() == n,
          cat("heave_rate: zdot has ", zdot.size(), " entries for ", n, " grains"));
  if (!waves_.active()) {
    std::fill(zdot.begin(), zdot.end(), 0.0);
    return;
  }
  ScopeTimer timer{seconds_, calls_};
  waves_.prepare(t, n);
  const std::int64_t N = static_cast<std::int64_t>(n);
  const size_t nscratch = waves_.scratch_size();
#pragma omp parallel if (N > parallel_min())
  {
    std::vector<double> scratch(nscratch);
#pragma omp for schedule(static)
    for (std::int64_t i = 0; i < N; ++i)
      zdot[i] = waves_.heave(i, g.x[i], g.y[i], g.r[i], scratch.data());
  }
}

}  // namespace floes
