#include "floes/forcing/Fields.h"

#include "floes/forcing/Simd.h"

#include <algorithm>

namespace floes {

// The grid kernels, once per instruction set (Simd.h).
namespace grid_isa {
#define FLOES_SIMD_KERNELS "floes/forcing/GridKernels.inc"
#include "floes/forcing/SimdVariants.inc"
#undef FLOES_SIMD_KERNELS
}  // namespace grid_isa

namespace {

/// The cell k (lower node, 0 <= k <= n - 2) and the weight w of the upper node of a coordinate
/// along one axis; false (k = 0, w = 0) outside the axis. Uniform axes (nodes == nullptr): the
/// index arithmetic of the grid kernels; non-uniform: a binary search. The same relative slack of
/// 1e-12 of the end cells' spacing absorbs round-off at the edges.
inline bool axis_cell(double x, double x0, double inv, int n, const double* nodes, int& k,
                      double& w) {
  const double top = static_cast<double>(n - 1);
  if (nodes == nullptr) {
    const double u = (x - x0) * inv;
    const bool in = (u >= -1e-12) & (u <= top + 1e-12);
    const double uc = in ? (u < 0.0 ? 0.0 : (u > top ? top : u)) : 0.0;
    k = std::min(static_cast<int>(uc), n - 2);
    w = uc - k;
    return in;
  }
  const double lo = nodes[0], hi = nodes[n - 1];
  const bool in = x >= lo - 1e-12 * (nodes[1] - lo) && x <= hi + 1e-12 * (hi - nodes[n - 2]);
  if (!in) {
    k = 0;
    w = 0.0;
    return false;
  }
  const double xc = x < lo ? lo : (x > hi ? hi : x);
  const int j = static_cast<int>(std::upper_bound(nodes, nodes + n, xc) - nodes) - 1;
  k = std::max(0, std::min(j, n - 2));
  w = (xc - nodes[k]) / (nodes[k + 1] - nodes[k]);
  return true;
}

/// locate() for a grid with a non-uniform axis: one scalar loop for every instruction set.
bool locate_irregular(const GridView& G, size_t n, const double* x, const double* y,
                      std::int64_t* base, double* wx, double* wy) {
  bool ok = true;
  for (size_t l = 0; l < n; ++l) {
    int kx = 0, ky = 0;
    double ux = 0.0, uy = 0.0;
    const bool inx = axis_cell(x[l], G.x0, G.inv_dx, G.nx, G.xs, kx, ux);
    const bool iny = axis_cell(y[l], G.y0, G.inv_dy, G.ny, G.ys, ky, uy);
    if (!(inx && iny)) {  // outside: placed at the first node, as the kernels do
      ok = false;
      kx = ky = 0;
      ux = uy = 0.0;
    }
    wx[l] = ux;
    wy[l] = uy;
    base[l] = static_cast<std::int64_t>(ky) * G.nx + kx;
  }
  return ok;
}

}  // namespace

bool locate_grid_block(const GridView& view, size_t n, const double* x, const double* y,
                       std::int64_t* base, double* wx, double* wy, int level) {
  if (view.xs != nullptr || view.ys != nullptr)
    return locate_irregular(view, n, x, y, base, wx, wy);
  using namespace grid_isa;
  return FLOES_SIMD_DISPATCH(level, locate, view, n, x, y, base, wx, wy);
}

void interp_grid_block(const GridView& view, int c, size_t n, const std::int64_t* base,
                       const double* wx, const double* wy, double* out, int level) {
  using namespace grid_isa;
  FLOES_SIMD_DISPATCH(level, interp, view, c, n, base, wx, wy, out);
}

bool Field::sample_grid(size_t n, const double* x, const double* y, double* const* out,
                        int level) const {
  constexpr size_t kChunk = 64;
  alignas(64) std::int64_t base[kChunk];
  alignas(64) double wx[kChunk], wy[kChunk];
  bool ok = true;
  for (size_t i0 = 0; i0 < n; i0 += kChunk) {
    const size_t m = std::min(kChunk, n - i0);
    ok &= locate_grid_block(view_, m, x + i0, y + i0, base, wx, wy, level);
    for (int c = 0; c < ncomp_; ++c)
      interp_grid_block(view_, c, m, base, wx, wy, out[c] + i0, level);
  }
  return ok;
}

namespace {
// Times within this fraction of the record spacing beyond a grid's first or last record count as
// covered (time = step * dt carries round-off).
constexpr double kTimeSlack = 1e-9;

// The slack beyond the first (last) record of a time axis: kTimeSlack of its first (last) spacing.
double time_slack_lo(const Axis& a) {
  return kTimeSlack * (a.uniform() ? a.step : a.nodes[1] - a.nodes[0]);
}
double time_slack_hi(const Axis& a) {
  return kTimeSlack * (a.uniform() ? a.step : a.nodes[a.n - 1] - a.nodes[a.n - 2]);
}

void check_axis(const std::string& field, const char* axis, const Axis& a, bool allow_single,
                const char* unit) {
  require(a.n >= (allow_single ? 1 : 2),
          cat(field, " grid: the ", axis, " axis has ", a.n, " nodes; it needs at least ",
              allow_single ? 1 : 2));
  if (!a.uniform()) {
    require(a.nodes.size() == static_cast<size_t>(a.n),
            cat(field, " grid: the ", axis, " axis has ", a.nodes.size(), " nodes given for n = ",
                a.n));
    for (size_t k = 0; k < a.nodes.size(); ++k) {
      require(std::isfinite(a.nodes[k]), cat(field, " grid: ", axis, "[", k, "] = ", a.nodes[k],
                                             " ", unit, " is not allowed; it must be finite"));
      if (k > 0)
        require(a.nodes[k] > a.nodes[k - 1],
                cat(field, " grid: ", axis, "[", k, "] = ", a.nodes[k], " ", unit,
                    " is not allowed; the axis must be strictly increasing (", axis, "[", k - 1,
                    "] = ", a.nodes[k - 1], " ", unit, ")"));
    }
    return;
  }
  require(std::isfinite(a.start), cat(field, " grid: ", axis, " start = ", a.start, " ", unit,
                                      " is not allowed; it must be finite"));
  if (a.n >= 2)
    require(std::isfinite(a.step) && a.step > 0.0,
            cat(field, " grid: ", axis, " spacing = ", a.step, " ", unit,
                " is not allowed; the axis must be increasing (spacing > 0)"));
}
}  // namespace

Field Field::constant(const std::string& name, const std::vector<double>& values) {
  require(!values.empty() && values.size() <= 2,
          cat(name, ": a constant field has 1 or 2 components, not ", values.size()));
  for (size_t c = 0; c < values.size(); ++c)
    require_finite(values[c], cat(name, "[", c, "]"));
  Field f;
  f.kind_ = Kind::Constant;
  f.name_ = name;
  f.ncomp_ = static_cast<int>(values.size());
  f.const_ = values;
  return f;
}

Field Field::grid(const std::string& name, int components, const Axis& x, const Axis& y,
                  const Axis& t, std::vector<double> data) {
  require(components == 1 || components == 2,
          cat(name, " grid: components = ", components, " is not allowed; it must be 1 or 2"));
  check_axis(name, "x", x, false, "m");
  check_axis(name, "y", y, false, "m");
  check_axis(name, "time", t, true, "s");
  const size_t want = static_cast<size_t>(components) * t.n * y.n * x.n;
  require(data.size() == want, cat(name, " grid: ", data.size(), " values given; the axes need ",
                                   components, " x ", t.n, " x ", y.n, " x ", x.n, " = ", want));
  for (size_t k = 0; k < data.size(); ++k)
    if (!std::isfinite(data[k])) {
      const size_t plane = static_cast<size_t>(x.n) * y.n;
      const size_t c = k / (plane * t.n), it = (k / plane) % t.n, iy = (k / x.n) % y.n,
                   ix = k % x.n;
      throw ParameterError(cat(name, " grid: value [component ", c, ", t ", it, ", y ", iy,
                               ", x ", ix, "] = ", data[k],
                               " is not allowed; every value must be finite"));
    }
  Field f;
  f.kind_ = Kind::Grid;
  f.name_ = name;
  f.ncomp_ = components;
  f.ax_[0] = x;
  f.ax_[1] = y;
  f.ax_[2] = t;
  for (Axis& a : f.ax_)
    if (!a.uniform() && a.n >= 2) {  // first value and mean spacing, for messages
      a.start = a.nodes.front();
      a.step = (a.nodes.back() - a.nodes.front()) / (a.n - 1);
    }
  if (t.n == 1) {
    f.ax_[2].step = 1.0;
    if (!t.uniform()) f.ax_[2].start = t.nodes[0];
    f.ax_[2].nodes.clear();  // one record: constant in time
  }
  f.inv_[0] = 1.0 / f.ax_[0].step;
  f.inv_[1] = 1.0 / f.ax_[1].step;
  f.data_ = std::move(data);
  return f;
}

Field Field::function(const std::string& name, int components, Callback cb) {
  require(components == 1 || components == 2,
          cat(name, ": components = ", components, " is not allowed; it must be 1 or 2"));
  require(static_cast<bool>(cb), cat(name, ": the function is empty"));
  Field f;
  f.kind_ = Kind::Function;
  f.name_ = name;
  f.ncomp_ = components;
  f.cb_ = std::make_shared<const Callback>(std::move(cb));
  return f;
}

void Field::restrict_range(double lo, double hi, const std::string& unit) {
  lo_ = lo;
  hi_ = hi;
  unit_ = unit;
  const std::vector<double>& v = kind_ == Kind::Grid ? data_ : const_;
  for (size_t k = 0; k < v.size(); ++k)
    if (!(v[k] >= lo && v[k] <= hi))
      throw ParameterError(cat(name_, (kind_ == Kind::Grid ? " grid value [" : " value ["), k,
                               "] = ", v[k], " ", unit, " is not allowed; it must lie in [", lo,
                               ", ", hi, "] ", unit));
}

std::string Field::extent() const {
  if (kind_ != Kind::Grid) return "everywhere";
  std::string s = cat("x in [", ax_[0].start, ", ", ax_[0].end(), "] m, y in [", ax_[1].start,
                      ", ", ax_[1].end(), "] m, ");
  if (ax_[2].n == 1) return s + "any time (one record: constant in time)";
  return s + cat("t in [", ax_[2].start, ", ", ax_[2].end(), "] s");
}

void Field::check_time_cover(double t0, double t1) const {
  if (kind_ != Kind::Grid || ax_[2].n == 1) return;
  const Axis& a = ax_[2];
  const bool ok = t0 >= a.start - time_slack_lo(a) && t1 <= a.end() + time_slack_hi(a);
  require(ok, cat(name_, " grid does not cover the run's times [", t0, ", ", t1,
                  "] s: its records span t in [", a.start, ", ", a.end(),
                  "] s (no extrapolation, docs/model.md §9.10); extend the grid or shorten the run"));
}

void Field::set_view() const {
  const size_t plane = static_cast<size_t>(ax_[0].n) * ax_[1].n;
  view_.x0 = ax_[0].start;
  view_.inv_dx = inv_[0];
  view_.nx = ax_[0].n;
  view_.y0 = ax_[1].start;
  view_.inv_dy = inv_[1];
  view_.ny = ax_[1].n;
  view_.xs = ax_[0].uniform() ? nullptr : ax_[0].nodes.data();
  view_.ys = ax_[1].uniform() ? nullptr : ax_[1].nodes.data();
  if (cur_ != nullptr) {  // one record, or the plane interpolated in time
    view_.p0 = cur_;
    view_.p1 = nullptr;
    view_.cstride = cur_ == data_.data() ? plane * ax_[2].n : plane;
    view_.tw = 0.0;
  } else {
    view_.p0 = data_.data() + static_cast<size_t>(tw_.k) * plane;
    view_.p1 = data_.data() + static_cast<size_t>(tk1_) * plane;
    view_.cstride = plane * ax_[2].n;
    view_.tw = tw_.w;
  }
}

void Field::prepare(const double* x, const double* y, size_t n, double t) const {
  if (kind_ == Kind::Grid) {
    const Axis& a = ax_[2];
    const size_t plane = static_cast<size_t>(ax_[0].n) * ax_[1].n;
    if (a.n == 1) {  // constant in time: the one record is the plane
      tw_ = AxisWeight{0, 0.0};
      tk1_ = 0;
      cur_ = data_.data();
      set_view();
      return;
    }
    const auto uncovered = [&] {
      return ParameterError(cat(name_, " grid does not cover time t = ", t,
                                " s: its records span t in [", a.start, ", ", a.end(),
                                "] s (no extrapolation, docs/model.md §9.10)"));
    };
    if (a.uniform()) {
      const double u = (t - a.start) / a.step;
      const double top = static_cast<double>(a.n - 1);
      if (!(u >= -kTimeSlack && u <= top + kTimeSlack)) throw uncovered();
      const double uc = std::min(std::max(u, 0.0), top);
      int k = std::min(static_cast<int>(uc), a.n - 2);
      tw_ = AxisWeight{k, uc - k};
    } else {  // irregular records: the interval by search
      const double* T = a.nodes.data();
      if (!(t >= T[0] - time_slack_lo(a) && t <= T[a.n - 1] + time_slack_hi(a)))
        throw uncovered();
      const double tc = std::min(std::max(t, T[0]), T[a.n - 1]);
      const int j = static_cast<int>(std::upper_bound(T, T + a.n, tc) - T) - 1;
      const int k = std::max(0, std::min(j, a.n - 2));
      tw_ = AxisWeight{k, (tc - T[k]) / (T[k + 1] - T[k])};
    }
    const int k = tw_.k;
    tk1_ = k + 1;
    cur_ = nullptr;
    if (plane <= n) {  // fewer nodes than samples: interpolate the plane in time once
      plane_.resize(static_cast<size_t>(ncomp_) * plane);
      const double w = tw_.w, u = 1.0 - tw_.w;
      for (int c = 0; c < ncomp_; ++c) {
        const double* p0 = data_.data() + (static_cast<size_t>(c) * a.n + tw_.k) * plane;
        const double* p1 = data_.data() + (static_cast<size_t>(c) * a.n + tk1_) * plane;
        double* q = plane_.data() + static_cast<size_t>(c) * plane;
        for (size_t j = 0; j < plane; ++j) q[j] = u * p0[j] + w * p1[j];
      }
      cur_ = plane_.data();
    }
    set_view();
  } else if (kind_ == Kind::Function) {
    bx_.assign(x, x + n);
    by_.assign(y, y + n);
    buf_.assign(static_cast<size_t>(ncomp_) * n, 0.0);
    nbuf_ = n;
    (*cb_)(bx_, by_, t, buf_);
    require(buf_.size() == static_cast<size_t>(ncomp_) * n,
            cat(name_, " function returned ", buf_.size(), " values; ", ncomp_ * n, " expected"));
    for (size_t k = 0; k < buf_.size(); ++k)
      if (!std::isfinite(buf_[k]))
        throw ParameterError(cat(name_, " function returned a non-finite value (", buf_[k],
                                 ") at position (", bx_[k % n], ", ", by_[k % n], ") m, t = ", t,
                                 " s"));
    for (size_t k = 0; k < buf_.size(); ++k)
      if (!(buf_[k] >= lo_ && buf_[k] <= hi_))
        throw ParameterError(cat(name_, " function returned ", buf_[k], " ", unit_,
                                 " at position (", bx_[k % n], ", ", by_[k % n], ") m, t = ", t,
                                 " s; values must lie in [", lo_, ", ", hi_, "] ", unit_));
  }
}

}  // namespace floes
