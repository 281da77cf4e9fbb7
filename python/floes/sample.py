"""Initial samples: dense, non-overlapping packings of disks in a rectangle.

Bonded sea ice that starts with overlapping grains explodes (docs/model.md §9.12), so every
generator here returns disks with **no overlapping pair**: ``d - r_i - r_j > 0`` for
every pair, computed in float64 from the returned arrays.

Functions:

* ``dense_packing``: polydisperse packing of a given radius distribution, area
  fraction about 0.84 for radii uniform in [r, 3 r].
* ``triangular_lattice``: regular hexagonal lattice of equal disks.
* ``area_fraction``: sum of the disk areas over the box area.

``dense_packing`` is a constructive advancing-front method in the spirit of Feng, Han &
Owen (2003, "Filling domains with disks: an advancing front approach", Int. J. Numer.
Meth. Engng 56, 699-713): every new disk is placed in closed form tangent to two
existing disks (or a disk and an edge of the box), next to the lowest disk of the front
that still has room, so the packing grows from the bottom edge upwards. See
``docs/sample.md`` for the algorithm, its guarantees and measured performance.
"""

from __future__ import annotations

import heapq
import math
import warnings

import numpy as np
from scipy.spatial import cKDTree

from .errors import ParameterError

__all__ = ["dense_packing", "triangular_lattice", "area_fraction"]

# Largest number of disks one call may make (memory and time guard).
_MAX_GRAINS = 50_000_000

# Pending radii a placement may choose from (see _pack), and how many of them are
# tried at once, largest first.
_POOL = 32
_CHUNK = 8


# --------------------------------------------------------------------------- checks
def _pair(value, name, what):
    """Return ``value`` as two finite floats or raise ParameterError."""
    try:
        a, b = value
        if isinstance(a, (str, bytes, bool)) or isinstance(b, (str, bytes, bool)):
            raise TypeError  # as in case files: strings are not numbers
        a = float(a)
        b = float(b)
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name}: {value!r} is not allowed; need two numbers ({what})") from None
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ParameterError(
            f"{name}: {value!r} is not allowed; need two finite numbers ({what})")
    return a, b


def _check_radius(radius):
    r_min, r_max = _pair(radius, "radius", "r_min, r_max [m]")
    if not r_min > 0.0:
        raise ParameterError(
            f"radius: r_min = {r_min:g} m is not allowed; need 0 < r_min <= r_max")
    if not r_max >= r_min:
        raise ParameterError(
            f"radius: r_max = {r_max:g} m is not allowed; need 0 < r_min <= r_max "
            f"(r_min = {r_min:g} m)")
    return r_min, r_max


def _check_size(size, r_max, periodic):
    lx, ly = _pair(size, "size", "Lx, Ly [m]")
    for name, length, per in (("Lx", lx, periodic[0]), ("Ly", ly, periodic[1])):
        need, rule = (8.0, "8 r_max (periodic axis)") if per else (2.0, "2 r_max")
        if not length >= need * r_max:
            raise ParameterError(
                f"size: {name} = {length:g} m is not allowed; need {name} >= {rule} = "
                f"{need * r_max:g} m")
    return lx, ly


def _check_periodic(periodic):
    try:
        px, py = periodic
    except (TypeError, ValueError):
        raise ParameterError(
            f"periodic: {periodic!r} is not allowed; need two booleans (x, y)") from None
    out = []
    for v in (px, py):
        if isinstance(v, (bool, np.bool_)) or v in (0, 1):
            out.append(bool(v))
        else:
            raise ParameterError(
                f"periodic: {periodic!r} is not allowed; need two booleans (x, y)")
    return tuple(out)


def _check_seed(seed):
    if isinstance(seed, (bool, np.bool_)):
        raise ParameterError(f"seed: {seed!r} is not allowed; need an integer >= 0")
    if isinstance(seed, (int, np.integer)):
        if seed < 0:
            raise ParameterError(f"seed: {seed} is not allowed; need an integer >= 0")
        return int(seed)
    raise ParameterError(f"seed: {seed!r} is not allowed; need an integer >= 0")


# ------------------------------------------------------------------- radius sampling
def _radius_sampler(rng, distribution, exponent, r_min, r_max):
    """Return a function ``draw(n) -> ndarray`` of radii [m] and E[r^2] [m^2].

    Both distributions are sampled by inverting their cumulative distribution
    function, one uniform number per radius.
    """
    if not isinstance(distribution, str):
        raise ParameterError(
            f"distribution: {distribution!r} is not allowed; need 'uniform' or 'powerlaw'")
    dist = distribution.lower()
    if dist == "uniform":
        if exponent is not None:
            raise ParameterError(
                f"exponent: {exponent!r} is not allowed with distribution='uniform'; "
                "need exponent=None (it is used by distribution='powerlaw' only)")
        span = r_max - r_min

        def draw(n):
            return r_min + span * rng.random(n)

        mean_r2 = (r_min * r_min + r_min * r_max + r_max * r_max) / 3.0
        return draw, mean_r2
    if dist in ("powerlaw", "power-law", "power_law"):
        try:
            alpha = float(exponent)
        except (TypeError, ValueError):
            raise ParameterError(
                f"exponent: {exponent!r} is not allowed; need a number > 0 with "
                "distribution='powerlaw' (p(r) ~ r^-exponent)") from None
        if not (math.isfinite(alpha) and alpha > 0.0):
            raise ParameterError(
                f"exponent: {alpha:g} is not allowed; need 0 < exponent < inf "
                "(p(r) ~ r^-exponent)")
        if r_max == r_min:
            def draw(n):
                return np.full(n, r_min)
            return draw, r_min * r_min
        lo, hi = math.log(r_min), math.log(r_max)
        beta = 1.0 - alpha  # F(r) ~ r^beta - r_min^beta
        if abs(beta) * (hi - lo) < 1e-9:
            def draw(n):
                return np.minimum(r_min * np.exp((hi - lo) * rng.random(n)), r_max)
        else:
            a_b = math.exp(beta * lo)
            span = math.exp(beta * hi) - a_b

            def draw(n):
                u = rng.random(n)
                r = np.exp(np.log(a_b + u * span) / beta)
                return np.clip(r, r_min, r_max)
        mean_r2 = _powerlaw_moment(alpha, r_min, r_max, 2.0)
        return draw, mean_r2
    raise ParameterError(
        f"distribution: {distribution!r} is not allowed; need 'uniform' or 'powerlaw'")


def _powerlaw_moment(alpha, a, b, k):
    """E[r^k] of the truncated power law p(r) ~ r^-alpha on [a, b]."""
    def integral(p):  # int_a^b r^(p-1) dr
        if abs(p) * (math.log(b) - math.log(a)) < 1e-12:
            return math.log(b / a)
        return (b ** p - a ** p) / p
    return integral(k + 1.0 - alpha) / integral(1.0 - alpha)


# ------------------------------------------------------------------------ packing
class _Stream:
    """Radii [m] drawn in chunks, handed out one by one in the order drawn."""

    def __init__(self, draw, chunk=4096):
        self._draw = draw
        self._chunk = chunk
        self._buf = []
        self._i = 0

    def next(self):
        if self._i == len(self._buf):
            self._buf = self._draw(self._chunk).tolist()
            self._i = 0
        self._i += 1
        return self._buf[self._i - 1]


def _pack(lx, ly, px, py, cell, draw, clearance, pool_size=_POOL, chunk=_CHUNK):
    """Pack disks in the box [0, lx] x [0, ly] (box frame).

    The advancing front, without an explicit front chain: every disk is *active*
    until it has been found to have no room next to it. Each step takes the lowest
    active disk a and computes, in closed form, every position where a pending disk
    touches both a and one other disk (or an edge) near a: for each pending radius r,
    each active neighbour c (and each neighbour across a periodic y edge) and both
    sides of the line a-c, the centre at distance r_a + r from a and r_c + r from c
    (plus the clearance). Positions that overlap any disk or cross an edge are
    dropped; of the rest, the largest radius wins, then the lowest centre (on a
    periodic y axis a position touching a disk across the periodic edge wins first,
    so that the front closes onto its own first row with contacts). Where not even
    the smallest pending radius fits, a is retired. The pending radii are a pool of
    ``pool_size`` draws from the stream, refilled in order, so every drawn radius is
    placed except those left in the pool at the end.

    Args:
        lx, ly (float): box lengths [m].
        px, py (bool): periodic axes.
        cell (float): smallest side of the cells of the search grid [m].
        draw (callable): ``draw(n)`` returns n radii [m].
        clearance (float): gap [m] left between a new disk and the two it is placed
            against; any other pair closer than clearance/2 counts as overlapping.
        pool_size (int): number of pending radii.
        chunk (int): pending radii tried at once, largest first.

    Returns:
        tuple: lists x, y, r [m] of the disks in the order placed (x wrapped into
        [0, lx) on a periodic x axis; y may exceed ly on a periodic y axis).
    """
    floor = math.floor
    delta = clearance
    hd = 0.5 * clearance
    X, Y, R = [], [], []
    cap = 1024
    xs, ys, rs = np.empty(cap), np.empty(cap), np.empty(cap)
    live = np.zeros(cap, dtype=bool)  # active (not retired) disks

    # Uniform grid; each disk is filed in every cell its bounding box touches, so that
    # the cells within `reach` of a point hold every disk whose body comes that close.
    ncx = max(1, int(lx / cell))
    ncy = max(1, int(ly / cell))
    cx, cy = lx / ncx, ly / ncy
    grid = [[] for _ in range(ncx * ncy)]
    margin = 2.0 * delta

    def cell_range(lo, hi, c, n, per):
        i0, i1 = floor(lo / c), floor(hi / c)
        if per:
            if i1 - i0 + 1 >= n:
                return range(n)
            return [i % n for i in range(i0, i1 + 1)]
        return range(max(0, i0), min(n - 1, i1) + 1)

    def gather(x, y, reach):
        """Ids (sorted, unique) of the disks whose bodies may come within reach of (x, y)."""
        yw = y - ly if (py and y >= ly) else y
        rows = cell_range(yw - reach, yw + reach, cy, ncy, py)
        out = []
        for ix in cell_range(x - reach, x + reach, cx, ncx, px):
            base = ix * ncy
            for iy in rows:
                out += grid[base + iy]
        return np.unique(np.array(out, dtype=np.intp))

    heap = []  # active disks by height: (y, id)

    def commit(x, y, r):
        nonlocal xs, ys, rs, live, cap
        k = len(X)
        if k == cap:
            cap *= 2
            xs, ys, rs, live = (np.resize(arr, cap) for arr in (xs, ys, rs, live))
        live[k] = True
        if px:
            x %= lx
            if x >= lx:
                x -= lx
        X.append(x)
        Y.append(y)
        R.append(r)
        xs[k], ys[k], rs[k] = x, y, r
        yw = y - ly if (py and y >= ly) else y
        ext = r + margin
        rows = cell_range(yw - ext, yw + ext, cy, ncy, py)
        for ix in cell_range(x - ext, x + ext, cx, ncx, px):
            base = ix * ncy
            for iy in rows:
                grid[base + iy].append(k)
        heapq.heappush(heap, (y, k))

    # Edges a disk may be placed against: (axis 0 = x or 1 = y, high side?).
    edges = []
    if not px:
        edges += [(0, False), (0, True)]  # left, right
    edges.append((1, False))  # bottom (on a periodic y axis: the first row's line)
    if not py:
        edges.append((1, True))  # top

    def best_position(xa, ya, ra, dx, dy, d, rn, wrapped, alive, r):
        """Best placement next to disk a for the radii r (K,): (x, y, index) or None.

        dx, dy, d, rn, wrapped, alive describe the neighbours of a relative to a;
        tangency partners are the active neighbours and those across the periodic y
        edge (the first row, where the front closes); all neighbours are obstacles.
        """
        K = len(r)
        re = r + delta
        da = ra + re
        reach = ra + rn + 2.0 * float(re.max())
        near = (d < reach) & (alive | wrapped)
        pdx, pdy, pd = dx[near], dy[near], d[near]
        parts_x, parts_y, parts_k, parts_w = [], [], [], []
        kk = np.arange(K)
        with np.errstate(invalid="ignore", divide="ignore"):
            if len(pd):
                db = rn[near][None, :] + re[:, None]
                q = (da[:, None] ** 2 - db * db + pd * pd) / (2.0 * pd)
                h = np.sqrt(da[:, None] ** 2 - q * q)
                ex, ey = pdx / pd, pdy / pd
                qx, qy = q * ex, q * ey
                hx, hy = h * ey, h * ex
                kr = np.repeat(kk, len(pd))
                wr = np.tile(wrapped[near], K)
                parts_x += [(qx - hx).ravel(), (qx + hx).ravel()]
                parts_y += [(qy + hy).ravel(), (qy - hy).ravel()]
                parts_k += [kr, kr]
                parts_w += [wr, wr]
            no = np.zeros(K, dtype=bool)
            span = ra + 2.0 * float(re.max())  # farthest an edge partner can be
            for axis, high in edges:
                if axis == 0:
                    if (lx - xa if high else xa) > span:
                        continue
                    w = (lx - re - xa) if high else (re - xa)
                    s = np.sqrt(da * da - w * w)
                    parts_x += [w, w]
                    parts_y += [s, -s]
                else:
                    if (ly - ya if high else ya) > span:
                        continue
                    w = (ly - re - ya) if high else (re - ya)
                    s = np.sqrt(da * da - w * w)
                    parts_x += [s, -s]
                    parts_y += [w, w]
                parts_k += [kk, kk]
                parts_w += [no, no]
        if not parts_x:
            return None
        qx = np.concatenate(parts_x)
        qy = np.concatenate(parts_y)
        qk = np.concatenate(parts_k)
        qw = np.concatenate(parts_w)
        qr = r[qk]
        # inside the box (clearance/2 from a bounding edge); NaN (no tangent) fails
        ok = qy - qr >= hd - ya
        if py:
            ok &= qy - qr <= ly - ya
        else:
            ok &= qy + qr <= ly - hd - ya
        if px:
            ok &= ~np.isnan(qx)
        else:
            ok &= (qx - qr >= hd - xa) & (qx + qr <= lx - hd - xa)
        if not ok.any():
            return None
        qx, qy, qk, qr, qw = qx[ok], qy[ok], qk[ok], qr[ok], qw[ok]
        # clear of every disk (clearance/2)
        obs = d < reach + hd
        ox, oy, orad = dx[obs], dy[obs], rn[obs]
        ddx = ox[None, :] - qx[:, None]
        ddy = oy[None, :] - qy[:, None]
        ss = orad[None, :] + (qr + hd)[:, None]
        ok = ~np.any(ddx * ddx + ddy * ddy < ss * ss, axis=1)
        if not ok.any():
            return None
        qx, qy, qk, qr, qw = qx[ok], qy[ok], qk[ok], qr[ok], qw[ok]
        best = np.lexsort((qy, -qr, ~qw))[0]
        return xa + float(qx[best]), ya + float(qy[best]), int(qk[best])

    stream = _Stream(draw)
    pool = [stream.next() for _ in range(pool_size + 1)]
    r0 = pool.pop(0)
    commit(r0 + delta, r0 + delta, r0)  # first disk in the lower-left corner
    pool_r = np.array(pool)
    heappop = heapq.heappop
    while heap:
        a = heap[0][1]
        xa, ya, ra = X[a], Y[a], R[a]
        # every candidate lies within ra + 2 (r + clearance) of a
        nb = gather(xa, ya, ra + 2.0 * float(pool_r.max()) + 3.0 * delta)
        nb = nb[nb != a]
        dx = xs[nb] - xa
        dy = ys[nb] - ya
        if px:
            dx -= lx * np.round(dx * (1.0 / lx))
        if py:
            shift = np.round(dy * (1.0 / ly))
            dy -= ly * shift
            wrapped = shift != 0.0
        else:
            wrapped = np.zeros(len(nb), dtype=bool)
        d = np.hypot(dx, dy)
        rn = rs[nb]
        alive = live[nb]
        # Largest radii first, in chunks; the first chunk also holds the smallest
        # pending radius: where not even that one fits, a is retired.
        order = np.argsort(-pool_r, kind="stable")
        small = int(order[-1])
        sel = order[:chunk] if len(order) <= chunk else np.append(order[:chunk], small)
        got = best_position(xa, ya, ra, dx, dy, d, rn, wrapped, alive, pool_r[sel])
        res = None if got is None else (got[0], got[1], int(sel[got[2]]))
        if res is not None and res[2] == small and len(order) > chunk + 1:
            # only the smallest fits among the largest radii: try the ones between
            for j0 in range(chunk, len(order) - 1, chunk):
                sel = order[j0:min(j0 + chunk, len(order) - 1)]
                got = best_position(xa, ya, ra, dx, dy, d, rn, wrapped, alive, pool_r[sel])
                if got is not None:
                    res = (got[0], got[1], int(sel[got[2]]))
                    break
        if res is None:
            heappop(heap)
            live[a] = False
            continue
        x, y, k = res
        commit(x, y, pool[k])
        del pool[k]
        pool.append(stream.next())
        pool_r[k:-1] = pool_r[k + 1:]
        pool_r[-1] = pool[-1]
        if len(X) > _MAX_GRAINS:
            raise ParameterError(
                f"size: the box holds more than {_MAX_GRAINS} disks; need a smaller box "
                "or larger radii")
    return X, Y, R


def _overlapping_pairs(pos, rad, size, periodic, origin=(0.0, 0.0)):
    """Pairs (i, j), i < j, with d - r_i - r_j <= 0 [m], periodic images included.

    Gaps are computed from ``pos`` as given (the returned arrays); the tree only finds
    the candidate pairs.
    """
    if len(rad) < 2:
        return np.empty((0, 2), dtype=np.intp)
    lengths = (float(size[0]), float(size[1]))
    r_max = float(rad.max())
    box = []
    pts = np.array(pos, dtype=np.float64) - np.asarray(origin, dtype=np.float64)
    for ax in (0, 1):
        if periodic[ax]:
            c = np.mod(pts[:, ax], lengths[ax])
            pts[:, ax] = np.where(c >= lengths[ax], 0.0, c)
            box.append(lengths[ax])
        else:  # a period so long that nothing wraps
            pts[:, ax] -= pts[:, ax].min()
            box.append(3.0 * float(pts[:, ax].max()) + 8.0 * r_max + 1.0)
    tree = cKDTree(pts, boxsize=box)
    pairs = tree.query_pairs(2.0 * r_max * (1.0 + 1e-6), output_type="ndarray")
    if len(pairs) == 0:
        return pairs
    d = pos[pairs[:, 1]] - pos[pairs[:, 0]]
    for ax in (0, 1):
        if periodic[ax]:
            d[:, ax] -= lengths[ax] * np.round(d[:, ax] / lengths[ax])
    gap = np.hypot(d[:, 0], d[:, 1]) - rad[pairs[:, 0]] - rad[pairs[:, 1]]
    return pairs[gap <= 0.0]


# ------------------------------------------------------------------------ public API
def dense_packing(size, radius, seed=1, distribution="uniform", exponent=None,
                  periodic=(False, False), origin=(0.0, 0.0)):
    """Dense polydisperse packing of non-overlapping disks in a rectangle.

    A constructive advancing front (after Feng, Han & Owen 2003): disks are added one
    at a time, each placed in closed form tangent to two existing disks (or a disk and
    an edge), next to the lowest disk that still has room, choosing among the next
    32 radii of the draw the largest that fits. The packing grows from the bottom edge
    (from the left edge where only y is periodic). Area fraction 0.84 for radii uniform
    in [r, 3 r] (0.84 with 1 500 disks, 0.845 with 30 000); about 0.25 ms of CPU per
    disk, O(N). See docs/sample.md.

    Guarantees:
        * no two disks overlap: ``d - r_i - r_j > 0`` for every pair, computed in
          float64 from the returned arrays, periodic images included; disks that touch
          in the construction keep a clearance of ``max(1e-9 r_min, 1e-12 (|x0| + |y0|
          + Lx + Ly))`` (tens of nanometres for the reference samples);
        * every disk lies inside ``[origin, origin + size]``; on a periodic axis the
          centres lie in ``[origin, origin + L)`` and disks may cross that edge;
        * the radii are the first N + 32 draws of ``numpy.random.default_rng(seed)``
          from the distribution, in a different order, less the 32 still pending when
          the box is full; the same arguments give bitwise identical arrays.

    Args:
        size (tuple[float, float]): box lengths Lx, Ly [m]; each >= 2 r_max, or
            >= 8 r_max on a periodic axis.
        radius (tuple[float, float]): r_min, r_max [m], 0 < r_min <= r_max.
        seed (int): seed of ``numpy.random.default_rng``, >= 0.
        distribution (str): ``"uniform"`` (radii uniform on [r_min, r_max]) or
            ``"powerlaw"`` (truncated power law, density p(r) ~ r**-exponent on
            [r_min, r_max]).
        exponent (float | None): power-law exponent [-], 0 < exponent < inf (1 is
            allowed); only with ``distribution="powerlaw"``, None otherwise.
        periodic (tuple[bool, bool]): periodic x and y axes; the no-overlap rule then
            holds across the periodic edge.
        origin (tuple[float, float]): lower-left corner of the box [m].

    Returns:
        tuple[numpy.ndarray, numpy.ndarray]: ``pos`` (N, 2) float64 disk centres [m]
        and ``rad`` (N,) float64 radii [m], in the order placed.

    Raises:
        floes.errors.ParameterError: a parameter is out of range; the message names
            it, its value and the allowed range.

    Note:
        The front closes against the top edge (the right edge where only y is
        periodic). With both axes periodic it closes onto its own first row, along
        y = origin_y: fewer pairs touch across that line than across any other
        (about 40 % as many, see docs/sample.md).
    """
    r_min, r_max = _check_radius(radius)
    per = _check_periodic(periodic)
    lx, ly = _check_size(size, r_max, per)
    ox, oy = _pair(origin, "origin", "x, y of the lower-left corner [m]")
    seed = _check_seed(seed)
    rng = np.random.default_rng(seed)
    draw, mean_r2 = _radius_sampler(rng, distribution, exponent, r_min, r_max)
    estimate = lx * ly / (math.pi * mean_r2)
    if estimate > _MAX_GRAINS:
        raise ParameterError(
            f"size: {lx:g} m x {ly:g} m would hold about {estimate:.3g} disks of this "
            f"radius distribution; need at most {_MAX_GRAINS}")

    # Clearance of touching disks: far above the float64 round-off of the coordinates
    # (including the shift by origin), far below any physical length.
    scale = abs(ox) + abs(oy) + lx + ly
    clearance = max(1e-9 * r_min, 1e-12 * scale)

    # Grow along a bounded axis where there is one, so that the front closes on a wall.
    # Search grid: cells of about two typical radii (not larger than 2 r_max).
    cell = min(2.0 * r_max, 2.0 * math.sqrt(mean_r2))
    swap = per[1] and not per[0]
    if swap:
        X, Y, R = _pack(ly, lx, True, False, cell, draw, clearance)
        X, Y = Y, X
    else:
        X, Y, R = _pack(lx, ly, per[0], per[1], cell, draw, clearance)

    pos = np.empty((len(X), 2))
    pos[:, 0] = X
    pos[:, 1] = Y
    rad = np.asarray(R, dtype=np.float64)
    for ax, length in ((0, lx), (1, ly)):
        if per[ax]:
            c = np.mod(pos[:, ax], length)
            pos[:, ax] = np.where(c >= length, c - length, c)
    pos[:, 0] += ox
    pos[:, 1] += oy

    # Safety net: the construction never makes an overlap; should round-off ever make
    # one, drop the later disk of the pair rather than return it.
    bad = _overlapping_pairs(pos, rad, (lx, ly), per, (ox, oy))
    if len(bad):
        drop = np.unique(bad.max(axis=1))
        warnings.warn(f"dense_packing: removed {len(drop)} disks that overlapped by "
                      "round-off", RuntimeWarning, stacklevel=2)
        keep = np.ones(len(rad), dtype=bool)
        keep[drop] = False
        pos, rad = pos[keep], rad[keep]
    return pos, rad


def triangular_lattice(size, radius, gap=0.0, origin=(0.0, 0.0)):
    """Regular hexagonal (triangular) lattice of equal disks in a rectangle.

    Rows run along x, ``sqrt(3)/2 * (2 radius + gap)`` apart; odd rows are shifted by
    half a spacing. The first disk touches the lower-left corner; every disk lies
    inside ``[origin, origin + size]``. Neighbours are ``2 radius + gap`` apart, so with
    ``gap = 0`` they touch up to float64 round-off (``|gap|`` ~ 1e-12 m): pass a small
    positive gap where no overlap at all is needed.

    Args:
        size (tuple[float, float]): box lengths Lx, Ly [m], each >= 2 radius.
        radius (float): disk radius [m], > 0.
        gap (float): gap between neighbouring disks [m], >= 0.
        origin (tuple[float, float]): lower-left corner of the box [m].

    Returns:
        tuple[numpy.ndarray, numpy.ndarray]: ``pos`` (N, 2) centres [m] (row by row,
        from the bottom, left to right) and ``rad`` (N,) radii [m].

    Raises:
        floes.errors.ParameterError: a parameter is out of range.
    """
    try:
        r = float(radius)
    except (TypeError, ValueError):
        raise ParameterError(
            f"radius: {radius!r} is not allowed; need a number > 0 [m]") from None
    if not (math.isfinite(r) and r > 0.0):
        raise ParameterError(f"radius: {r:g} m is not allowed; need 0 < radius < inf")
    try:
        g = float(gap)
    except (TypeError, ValueError):
        raise ParameterError(f"gap: {gap!r} is not allowed; need a number >= 0 [m]") from None
    if not (math.isfinite(g) and g >= 0.0):
        raise ParameterError(f"gap: {g:g} m is not allowed; need 0 <= gap < inf")
    lx, ly = _pair(size, "size", "Lx, Ly [m]")
    for name, length in (("Lx", lx), ("Ly", ly)):
        if not length >= 2.0 * r:
            raise ParameterError(
                f"size: {name} = {length:g} m is not allowed; need {name} >= 2 radius = "
                f"{2.0 * r:g} m")
    ox, oy = _pair(origin, "origin", "x, y of the lower-left corner [m]")
    a = 2.0 * r + g
    dy = a * math.sqrt(3.0) / 2.0
    ny = math.floor((ly - 2.0 * r) / dy + 1e-12) + 1
    n_even = math.floor((lx - 2.0 * r) / a + 1e-12) + 1
    if lx - 2.0 * r >= 0.5 * a:
        n_odd = math.floor((lx - 2.0 * r - 0.5 * a) / a + 1e-12) + 1
    else:
        n_odd = 0
    if n_even * ny > _MAX_GRAINS:
        raise ParameterError(
            f"size: {lx:g} m x {ly:g} m would hold about {n_even * ny} disks; need at most "
            f"{_MAX_GRAINS}")
    rows = []
    for j in range(ny):
        n = n_even if j % 2 == 0 else n_odd
        if n == 0:
            continue
        x = r + (0.5 * a if j % 2 else 0.0) + a * np.arange(n)
        rows.append(np.column_stack((x, np.full(n, r + j * dy))))
    pos = np.vstack(rows) if rows else np.empty((0, 2))
    pos[:, 0] = np.minimum(pos[:, 0], lx - r) + ox
    pos[:, 1] = np.minimum(pos[:, 1], ly - r) + oy
    return pos, np.full(len(pos), r)


def area_fraction(pos, rad, size):
    """Area fraction of disks in a box: sum(pi r^2) / (Lx Ly) [-].

    Disks are counted whole (no clipping at the box edges).

    Args:
        pos (array_like): (N, 2) disk centres [m] (only its length is used).
        rad (array_like): (N,) radii [m].
        size (tuple[float, float]): box lengths Lx, Ly [m], > 0.

    Returns:
        float: the area fraction.

    Raises:
        floes.errors.ParameterError: size not positive or pos/rad of unequal length.
    """
    lx, ly = _pair(size, "size", "Lx, Ly [m]")
    if not (lx > 0.0 and ly > 0.0):
        raise ParameterError(f"size: ({lx:g}, {ly:g}) m is not allowed; need Lx > 0 and Ly > 0")
    rad = np.asarray(rad, dtype=np.float64).reshape(-1)
    pos = np.asarray(pos, dtype=np.float64)
    if pos.ndim != 2 or pos.shape[1] != 2 or pos.shape[0] != rad.shape[0]:
        raise ParameterError(
            f"pos: shape {pos.shape} is not allowed; need (N, 2) with N = len(rad) = "
            f"{rad.shape[0]}")
    return float(np.pi * np.sum(rad * rad) / (lx * ly))
