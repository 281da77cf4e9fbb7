// Fields of the forcing (SPEC.md §5, §9.10): wind, current (two components) and latitude (one),
// each constant, a regular grid in x, y and time (bilinear in space, linear in time), or a
// callback evaluated on arrays of positions (the slow path: the Python binding holds the GIL).
//
// A grid never extrapolates: a position or time outside its cover is reported (the caller names
// the grain). Uniform axes make sampling index arithmetic, with no search.
#pragma once

#include "floes/common.h"

#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace floes {

/// One uniform axis: n nodes at start + k step, k = 0 .. n-1 (n = 1: a single record).
struct Axis {
  double start = 0.0;
  double step = 1.0;
  int n = 1;
  double end() const { return start + (n - 1) * step; }
};

/// Where a sample falls: the lower node and the weight of the upper one.
struct AxisWeight {
  int k = 0;
  double w = 0.0;
};

class Field {
 public:
  enum class Kind { None, Constant, Grid, Function };
  /// Callback: fills out (components x n, component-major) at the n positions (x, y) and time t.
  using Callback = std::function<void(const std::vector<double>& x, const std::vector<double>& y,
                                      double t, std::vector<double>& out)>;

  Field() = default;
  /// A constant field; `name` and `unit` are used in messages.
  static Field constant(const std::string& name, const std::vector<double>& values);
  /// A gridded field: data[c][it][iy][ix] (C order), c < components.
  static Field grid(const std::string& name, int components, const Axis& x, const Axis& y,
                    const Axis& t, std::vector<double> data);
  static Field function(const std::string& name, int components, Callback cb);

  Kind kind() const { return kind_; }
  bool active() const { return kind_ != Kind::None; }
  int components() const { return ncomp_; }
  const std::string& name() const { return name_; }
  const Axis& x_axis() const { return ax_[0]; }
  const Axis& y_axis() const { return ax_[1]; }
  const Axis& t_axis() const { return ax_[2]; }
  const std::vector<double>& values() const { return const_; }

  /// Restricts the values to [lo, hi] (unit for messages): checks a constant or a grid now and a
  /// callback's values at every evaluation.
  void restrict_range(double lo, double hi, const std::string& unit);

  /// Throws ParameterError unless a grid covers every time in [t0, t1] [s].
  void check_time_cover(double t0, double t1) const;
  /// The grid's extent, for messages: "x in [a, b] m, y in [c, d] m, t in [e, f] s".
  std::string extent() const;

  /// Serial per-evaluation preparation at time t: grid time weights (throws ParameterError if t
  /// is outside the grid's time cover) or the callback's values at the n positions.
  void prepare(const double* x, const double* y, size_t n, double t) const;

  /// The value at storage position i, position (x, y); false if a grid does not cover (x, y).
  /// Call prepare() first. Thread-safe (reads only).
  bool sample(size_t i, double x, double y, double* out) const {
    switch (kind_) {
      case Kind::None:
        for (int c = 0; c < ncomp_; ++c) out[c] = 0.0;
        return true;
      case Kind::Constant:
        for (int c = 0; c < ncomp_; ++c) out[c] = const_[c];
        return true;
      case Kind::Function:
        for (int c = 0; c < ncomp_; ++c) out[c] = buf_[c * nbuf_ + i];
        return true;
      case Kind::Grid:
        return sample_grid(x, y, out);
    }
    return true;
  }

  /// Grid value at (x, y) and the prepared time; false if outside the cover. Linear in time at
  /// the four nodes around (x, y), then bilinear in space (the same bits whether prepare()
  /// interpolated the whole plane in time or not).
  bool sample_grid(double x, double y, double* out) const {
    AxisWeight wx, wy;
    if (!locate(ax_[0], inv_[0], x, wx) || !locate(ax_[1], inv_[1], y, wy)) return false;
    const size_t nx = static_cast<size_t>(ax_[0].n), ny = static_cast<size_t>(ax_[1].n);
    const size_t plane = nx * ny;
    const size_t base = static_cast<size_t>(wy.k) * nx + static_cast<size_t>(wx.k);
    for (int c = 0; c < ncomp_; ++c) {
      double q0, q1, q2, q3;  // the nodes (ix, iy), (ix+1, iy), (ix, iy+1), (ix+1, iy+1)
      if (cur_ != nullptr) {
        const double* p = cur_ + static_cast<size_t>(c) * plane + base;
        q0 = p[0], q1 = p[1], q2 = p[nx], q3 = p[nx + 1];
      } else {
        const size_t rec = static_cast<size_t>(c) * ax_[2].n;
        const double* p0 = data_.data() + (rec + tw_.k) * plane + base;
        const double* p1 = data_.data() + (rec + tk1_) * plane + base;
        const double w = tw_.w, u = 1.0 - tw_.w;
        q0 = u * p0[0] + w * p1[0];
        q1 = u * p0[1] + w * p1[1];
        q2 = u * p0[nx] + w * p1[nx];
        q3 = u * p0[nx + 1] + w * p1[nx + 1];
      }
      const double lo = (1.0 - wx.w) * q0 + wx.w * q1;
      const double hi = (1.0 - wx.w) * q2 + wx.w * q3;
      out[c] = (1.0 - wy.w) * lo + wy.w * hi;
    }
    return true;
  }

 private:
  /// Node and weight of v on a spatial axis (n >= 2); false outside [start, end] (a relative
  /// tolerance of 1e-12 of the spacing absorbs round-off at the edges).
  static bool locate(const Axis& a, double inv_step, double v, AxisWeight& out) {
    const double u = (v - a.start) * inv_step;
    const double top = static_cast<double>(a.n - 1);
    if (!(u >= -1e-12 && u <= top + 1e-12)) return false;
    const double uc = u < 0.0 ? 0.0 : (u > top ? top : u);
    int k = static_cast<int>(uc);
    if (k > a.n - 2) k = a.n - 2;
    out.k = k;
    out.w = uc - k;
    return true;
  }

  Kind kind_ = Kind::None;
  std::string name_;
  int ncomp_ = 0;
  std::vector<double> const_;
  Axis ax_[3];
  double inv_[2] = {1.0, 1.0};  // 1 / spacing of x and y: sampling multiplies
  std::vector<double> data_;
  std::shared_ptr<const Callback> cb_;
  double lo_ = -std::numeric_limits<double>::infinity();
  double hi_ = std::numeric_limits<double>::infinity();
  std::string unit_;
  // per-evaluation scratch (prepare)
  mutable AxisWeight tw_;  // time record and weight of the next one
  mutable int tk1_ = 0;     // the next record (tw_.k when there is one record)
  // the field interpolated in time on the whole grid (when that is cheaper than per sample), or
  // nullptr: sample_grid interpolates its four nodes
  mutable std::vector<double> plane_;
  mutable const double* cur_ = nullptr;
  mutable std::vector<double> buf_;
  mutable size_t nbuf_ = 0;
  mutable std::vector<double> bx_, by_;
};

}  // namespace floes
