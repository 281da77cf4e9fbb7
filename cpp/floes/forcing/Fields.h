// Fields of the forcing (docs/model.md §5, §9.10): wind, current (two components) and latitude (one),
// each constant, a regular grid in x, y and time (bilinear in space, linear in time), or a
// callback evaluated on arrays of positions (the slow path: the Python binding holds the GIL).
//
// A grid never extrapolates: a position or time outside its cover is reported (the caller names
// the grain). Uniform axes make sampling index arithmetic, with no search; a non-uniform axis
// (monotonic nodes) is located by binary search.
#pragma once

#include "floes/common.h"
#include "floes/forcing/Simd.h"

#include <algorithm>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace floes {

/// One axis: n nodes at start + k step, k = 0 .. n-1 (n = 1: a single record), or, when `nodes`
/// is given, the n strictly increasing values in it (a non-uniform axis, located by search; start
/// and step are then its first value and mean spacing, for messages).
struct Axis {
  Axis() = default;
  Axis(double start_, double step_, int n_, std::vector<double> nodes_ = {})
      : start(start_), step(step_), n(n_), nodes(std::move(nodes_)) {}
  double start = 0.0;
  double step = 1.0;
  int n = 1;
  std::vector<double> nodes;  // empty: uniform
  bool uniform() const { return nodes.empty(); }
  double end() const { return nodes.empty() ? start + (n - 1) * step : nodes.back(); }
};

/// Where a sample falls: the lower node and the weight of the upper one.
struct AxisWeight {
  int k = 0;
  double w = 0.0;
};

/// What the grid kernels read of a prepared grid (Field::prepare): component c's value at node
/// (ix, iy) is p0[c cstride + iy nx + ix], or, when p1 is set, (1 - tw) times that plus tw times
/// the same of p1 (the next record in time).
struct GridView {
  double x0 = 0.0, inv_dx = 1.0, y0 = 0.0, inv_dy = 1.0;  // first node [m] and 1/spacing [1/m]
  int nx = 2, ny = 2;
  // the nodes of a non-uniform x or y axis (nx or ny values), or nullptr: uniform (the fast path,
  // index arithmetic); points are then located by a binary search along that axis
  const double* xs = nullptr;
  const double* ys = nullptr;
  const double* p0 = nullptr;
  const double* p1 = nullptr;
  size_t cstride = 0;
  double tw = 0.0;
};

/// Where n points fall in a grid (its spatial axes): the lower-left node of each as an offset
/// into a component's plane, and the weights of the next nodes in x and y. False if one of them
/// is outside the grid (it is then placed at the first node). Vectorised per instruction set
/// (Simd.h, `level`); the same bits on every one. Grids with a non-uniform axis are located by
/// one scalar routine, the same for every level.
bool locate_grid_block(const GridView& view, size_t n, const double* x, const double* y,
                       std::int64_t* base, double* wx, double* wy, int level);
/// Component c of the grid at n located points, into out[0..n).
void interp_grid_block(const GridView& view, int c, size_t n, const std::int64_t* base,
                       const double* wx, const double* wy, double* out, int level);
/// Whether two grids have the same spatial axes (then one location serves both): the same
/// uniform axes, or the same nodes of a non-uniform one (e.g. wind and current from one file).
inline bool same_axes(const GridView& a, const GridView& b) {
  const auto same_nodes = [](const double* p, const double* q, int n) {
    return p == q || (p != nullptr && q != nullptr && std::equal(p, p + n, q));
  };
  return a.x0 == b.x0 && a.inv_dx == b.inv_dx && a.nx == b.nx && a.y0 == b.y0 &&
         a.inv_dy == b.inv_dy && a.ny == b.ny && same_nodes(a.xs, b.xs, a.nx) &&
         same_nodes(a.ys, b.ys, a.ny);
}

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

  /// The values at the n grains in storage positions [i0, i0 + n) at (x, y)[0..n) into c0[n]
  /// (and c1[n] for two components); false if a grid does not cover one of them (its values
  /// are then those at a corner of the grid). Call prepare() first. Thread-safe (reads only).
  /// level: the instruction-set variant of the grid kernel (Simd.h; all give the same bits).
  bool sample_block(size_t i0, size_t n, const double* x, const double* y, double* c0,
                    double* c1, int level = simd::best_level()) const {
    double* out[2] = {c0, c1};
    switch (kind_) {
      case Kind::None:  // no field: zeros in whichever arrays are given
        for (double* o : out)
          if (o != nullptr) std::fill(o, o + n, 0.0);
        return true;
      case Kind::Constant:
        for (int c = 0; c < ncomp_; ++c) std::fill(out[c], out[c] + n, const_[c]);
        return true;
      case Kind::Function:
        for (int c = 0; c < ncomp_; ++c)
          std::copy(buf_.begin() + c * nbuf_ + i0, buf_.begin() + c * nbuf_ + i0 + n, out[c]);
        return true;
      case Kind::Grid:
        return sample_grid(n, x, y, out, level);
    }
    return true;
  }

  /// The prepared grid (a grid, after prepare()).
  const GridView& grid_view() const { return view_; }

 private:
  void set_view() const;
  bool sample_grid(size_t n, const double* x, const double* y, double* const* out,
                   int level) const;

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
  // nullptr: the grid kernel interpolates its four nodes in time
  mutable std::vector<double> plane_;
  mutable const double* cur_ = nullptr;
  mutable GridView view_;  // set by prepare()
  mutable std::vector<double> buf_;
  mutable size_t nbuf_ = 0;
  mutable std::vector<double> bx_, by_;
};

}  // namespace floes
