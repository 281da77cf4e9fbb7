#include "floes/neighbor/VerletList.h"

#include <algorithm>
#include <numeric>

namespace floes {

void ContactPairs::resize(size_t n) {
  a.resize(n);
  b.resize(n);
  xi.assign(n, 0.0);
  on.assign(n, 0);
  fx.assign(n, 0.0);
  fy.assign(n, 0.0);
  ta.assign(n, 0.0);
  tb.assign(n, 0.0);
}

size_t ContactPairs::bytes() const {
  return a.capacity() * sizeof(Index) * 2 + xi.capacity() * sizeof(double) * 5 + on.capacity() +
         (gather.offsets.capacity() + gather.entries.capacity()) * sizeof(GatherIndex::Entry);
}

void WallPairs::resize(size_t n) {
  grain.resize(n);
  wall.resize(n);
  xi.assign(n, 0.0);
  on.assign(n, 0);
  fx.assign(n, 0.0);
  fy.assign(n, 0.0);
  tz.assign(n, 0.0);
}

double lookup(const HistoryTable& table, std::uint64_t key) {
  auto it = std::lower_bound(table.begin(), table.end(), key,
                             [](const auto& e, std::uint64_t k) { return e.first < k; });
  return (it != table.end() && it->first == key) ? it->second : 0.0;
}

bool VerletList::walls_moved(const std::vector<Wall>& walls, double time) const {
  const double limit2 = 0.25 * skin * skin;
  for (const auto& w : walls)
    if ((w.velocity * (time - t0_)).squaredNorm() > limit2) return true;
  return false;
}

bool VerletList::needs_rebuild(const Grains& g, const Box& box, const std::vector<Wall>& walls,
                               double time) const {
  if (x0_.size() != g.size()) return true;
  const double limit2 = 0.25 * skin * skin;
  for (const auto& w : walls)
    if ((w.velocity * (time - t0_)).squaredNorm() > limit2) return true;
  const size_t n = g.size();
  int moved = 0;
#pragma omp parallel for schedule(static) reduction(| : moved) if(static_cast<std::int64_t>(n) > parallel_min())
  for (size_t i = 0; i < n; ++i) {
    double dx = g.x[i] - x0_[i], dy = g.y[i] - y0_[i];
    box.minimum_image(dx, dy);
    moved |= (dx * dx + dy * dy > limit2) ? 1 : 0;
  }
  return moved != 0;
}

void build_gather(size_t n_grains, size_t n_pairs, const Index* a, const Index* b,
                  const std::vector<Id>& key_a, const std::vector<Id>& key_b, GatherIndex& out) {
  // key_a[p]: the sort key of pair p as seen from a (the partner's id); key_b likewise from b
  // (b null: one-sided pairs, the grain-wall ones).
  const size_t np = n_pairs;
  require(static_cast<std::int64_t>(np) <= kMaxGatherPairs,
          cat("pair count = ", np, " is too large for the 32-bit gather lists; at most ",
              kMaxGatherPairs, " candidate pairs (or bonds) per simulation"));
  out.offsets.assign(n_grains + 1, 0);
  for (size_t p = 0; p < np; ++p) {
    ++out.offsets[a[p] + 1];
    if (b) ++out.offsets[b[p] + 1];
  }
  for (size_t i = 0; i < n_grains; ++i) out.offsets[i + 1] += out.offsets[i];
  out.entries.resize(out.offsets[n_grains]);
  std::vector<std::int64_t> fill(out.offsets.begin(), out.offsets.end() - 1);
  using Entry = GatherIndex::Entry;
  for (size_t p = 0; p < np; ++p) {
    out.entries[fill[a[p]]++] = static_cast<Entry>(p << 1);
    if (b) out.entries[fill[b[p]]++] = static_cast<Entry>((p << 1) | 1);
  }
#pragma omp parallel for schedule(dynamic, 1024) if(static_cast<std::int64_t>(n_grains) > parallel_min())
  for (size_t i = 0; i < n_grains; ++i) {
    auto first = out.entries.begin() + out.offsets[i], last = out.entries.begin() + out.offsets[i + 1];
    if (last - first < 2) continue;
    std::sort(first, last, [&](GatherIndex::Entry e, GatherIndex::Entry f) {
      const Id ke = (e & 1) ? key_b[e >> 1] : key_a[e >> 1];
      const Id kf = (f & 1) ? key_b[f >> 1] : key_a[f >> 1];
      return ke < kf;
    });
  }
}

void VerletList::build(const Grains& g, const Box& box, const CellList& cells,
                       const std::vector<Wall>& walls, double time, const HistoryTable& history,
                       const HistoryTable& wall_hist) {
  const size_t n = g.size();
  const auto& items = cells.items();
  // Two passes over the grains (count, then fill) keep the pair order independent of threads.
  std::vector<std::int64_t> count(n + 1, 0);
  auto visit = [&](size_t i, auto&& emit) {
    const int cx = cells.cell_x(g.x[i]), cy = cells.cell_y(g.y[i]);
    int st[9];
    const int ns = cells.stencil(cx, cy, st);
    for (int s = 0; s < ns; ++s) {
      const int c = st[s];
      for (Index k = cells.begin(c); k < cells.begin(c + 1); ++k) {
        const Index j = items[k];
        if (g.id[j] <= g.id[i]) continue;
        double dx = g.x[j] - g.x[i], dy = g.y[j] - g.y[i];
        box.minimum_image(dx, dy);
        const double cut = g.r[i] + g.r[j] + skin;
        if (dx * dx + dy * dy < cut * cut) emit(j);
      }
    }
  };
#pragma omp parallel for schedule(dynamic, 256) if(static_cast<std::int64_t>(n) > parallel_min())
  for (size_t i = 0; i < n; ++i) {
    std::int64_t c = 0;
    visit(i, [&](Index) { ++c; });
    count[i + 1] = c;
  }
  for (size_t i = 0; i < n; ++i) count[i + 1] += count[i];
  auto& P = contacts;
  P.resize(count[n]);
#pragma omp parallel for schedule(dynamic, 256) if(static_cast<std::int64_t>(n) > parallel_min())
  for (size_t i = 0; i < n; ++i) {
    std::int64_t p = count[i];
    visit(i, [&](Index j) {
      P.a[p] = static_cast<Index>(i);
      P.b[p] = j;
      P.xi[p] = lookup(history, pair_key(g.id[i], g.id[j]));
      ++p;
    });
  }
  {
    std::vector<Id> ka(P.size()), kb(P.size());
    for (size_t p = 0; p < P.size(); ++p) {
      ka[p] = g.id[P.b[p]];
      kb[p] = g.id[P.a[p]];
    }
    build_gather(n, P.size(), P.a.data(), P.b.data(), ka, kb, P.gather);
  }

  // grain-wall pairs: few walls, so every grain checks every wall
  auto& W = wall_pairs;
  W.resize(0);
  if (!walls.empty()) {
    for (size_t i = 0; i < n; ++i) {
      const Vec2 p(g.x[i], g.y[i]);
      for (size_t w = 0; w < walls.size(); ++w) {
        const double d = (walls[w].closest_point(p, time) - p).norm();
        if (d < g.r[i] + skin) {
          W.grain.push_back(static_cast<Index>(i));
          W.wall.push_back(static_cast<int>(w));
          W.xi.push_back(lookup(wall_hist, pair_key(g.id[i], static_cast<Id>(w))));
        }
      }
    }
    const size_t nw = W.grain.size();
    W.on.assign(nw, 0);
    W.fx.assign(nw, 0.0);
    W.fy.assign(nw, 0.0);
    W.tz.assign(nw, 0.0);
    std::vector<Id> kw(W.wall.begin(), W.wall.end());
    build_gather(n, W.size(), W.grain.data(), nullptr, kw, kw, W.gather);
  } else {
    W.gather.offsets.assign(n + 1, 0);
    W.gather.entries.clear();
  }

  x0_ = g.x;
  y0_ = g.y;
  t0_ = time;
  ++builds;
}

HistoryTable VerletList::contact_history(const Grains& g) const {
  HistoryTable t;
  const auto& P = contacts;
  for (size_t p = 0; p < P.size(); ++p)
    if (P.xi[p] != 0.0 && P.a[p] < static_cast<Index>(g.size()) &&
        P.b[p] < static_cast<Index>(g.size()))
      t.emplace_back(pair_key(g.id[P.a[p]], g.id[P.b[p]]), P.xi[p]);
  std::sort(t.begin(), t.end());
  return t;
}

HistoryTable VerletList::wall_history(const Grains& g) const {
  HistoryTable t;
  const auto& W = wall_pairs;
  for (size_t p = 0; p < W.size(); ++p)
    if (W.xi[p] != 0.0 && W.grain[p] < static_cast<Index>(g.size()))
      t.emplace_back(pair_key(g.id[W.grain[p]], static_cast<Id>(W.wall[p])), W.xi[p]);
  std::sort(t.begin(), t.end());
  return t;
}

}  // namespace floes
