"""Floe detection: connected components of the intact-bond graph (docs/model.md §6, §9.13).

A *floe* is a set of grains connected by intact bonds; a grain without intact bonds is a floe of its
own. Per floe this module gives the number of grains, the area Σ π r² [m²], the area-weighted
centroid [m] and the solidity (floe area over the area of the convex hull of its disks,
dimensionless).

In periodic boxes a floe may cross the boundary: member positions are unwrapped along the bond graph
(each bond contributes its minimum-image displacement) before the centroid and the hull are
computed, and the centroid is wrapped back into the box.

Examples:
    >>> import numpy as np
    >>> from floes.analysis import find_floes_from_arrays
    >>> fl = find_floes_from_arrays(
    ...     ids=[0, 1, 2], position=[[0.0, 0.0], [2.0, 0.0], [10.0, 0.0]], radius=[1.0, 1.0, 1.0],
    ...     bond_i=[0], bond_j=[1])
    >>> fl.n_floes, fl.sizes.tolist(), fl.labels.tolist()
    (2, [2, 1], [0, 0, 1])
    >>> fl.members(0).tolist()
    [0, 1]
    >>> round(float(fl.solidity[0]), 6) == round(2 * np.pi / (4 + np.pi), 6)
    True
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import cached_property
from typing import Any

import numpy as np
import scipy.sparse
from scipy.sparse.csgraph import breadth_first_order, connected_components
from scipy.spatial import ConvexHull

from ..errors import ParameterError

__all__ = ["Floes", "disk_hull_area", "find_floes", "find_floes_from_arrays"]

_TWO_PI = 2.0 * np.pi


def _fail(name: str, value: Any, allowed: str) -> None:
    """Raise a ParameterError naming the parameter, its value and the allowed range."""
    text = repr(value)
    if len(text) > 120:
        text = text[:117] + "..."
    raise ParameterError(f"{name} = {text} is invalid: {allowed}")


def _field(obj: Any, name: str, owner: str) -> Any:
    """Read ``obj.name`` or ``obj[name]`` (attribute objects, mappings, structured arrays)."""
    if obj is None:
        _fail(owner, None, f"needs a field '{name}'")
    if not isinstance(obj, Mapping) and hasattr(obj, name):
        return getattr(obj, name)
    try:
        return obj[name]
    except (KeyError, IndexError, TypeError, ValueError):
        pass
    if hasattr(obj, name):
        return getattr(obj, name)
    _fail(owner, type(obj).__name__, f"needs a field '{name}' (attribute or key)")
    return None  # unreachable


def _optional_field(obj: Any, name: str) -> Any:
    if obj is None:
        return None
    if not isinstance(obj, Mapping) and hasattr(obj, name):
        return getattr(obj, name)
    try:
        return obj[name]
    except (KeyError, IndexError, TypeError, ValueError):
        return getattr(obj, name, None)


# --------------------------------------------------------------------------------------------------
# Convex hull of a set of disks
# --------------------------------------------------------------------------------------------------


def _two_disk_hull_area(d: float, r1: float, r2: float) -> float:
    """Exact hull area of two disks whose centres are d apart, neither inside the other [m²]."""
    if r1 < r2:
        r1, r2 = r2, r1
    dr = r1 - r2
    beta = float(np.arcsin(min(1.0, dr / d)))
    tangent = float(np.sqrt(max(0.0, d * d - dr * dr)))
    return (
        tangent * (r1 + r2)
        + 0.5 * r1 * r1 * (np.pi + 2 * beta)
        + 0.5 * r2 * r2 * (np.pi - 2 * beta)
    )


def _hull_candidates(c: np.ndarray, r: np.ndarray, tol: float) -> np.ndarray:
    """Indices of the disks that can touch the hull boundary.

    With r_min the smallest radius, the hull of the disks contains the hull P of the centres grown
    by r_min, so a disk can reach the boundary only if its centre lies within r_j - r_min of the
    boundary of P. Returns all indices when the centres are collinear (Qhull cannot build P).
    """
    n = len(r)
    if n <= 16:  # not worth a Qhull call: the wrap handles every disk
        return np.arange(n)
    try:
        hull = ConvexHull(c)
    except (RuntimeError, ValueError):  # QhullError (collinear / coincident centres)
        return np.arange(n)
    keep = np.zeros(n, dtype=bool)
    keep[hull.vertices] = True
    slack = r - r.min()
    test = np.flatnonzero((slack > tol) & ~keep)
    if test.size:
        normals = hull.equations[:, :2]
        offsets = hull.equations[:, 2]
        for start in range(0, test.size, 4096):
            idx = test[start : start + 4096]
            # distance of an inside point to the boundary: min over facets of -(n·x + b)
            depth = -(c[idx] @ normals.T + offsets).max(axis=1)
            keep[idx[depth <= slack[idx] + tol]] = True
    return np.flatnonzero(keep)


def _drop_contained(c: np.ndarray, r: np.ndarray, tol: float) -> np.ndarray:
    """Indices of disks not contained in another disk (of near-duplicates the first is kept)."""
    n = len(r)
    keep = np.ones(n, dtype=bool)
    index = np.arange(n)
    for start in range(0, n, 1024):
        rows = slice(start, min(n, start + 1024))
        # contained[a, b]: disk b (row block) inside disk a
        dist = np.hypot(c[:, None, 0] - c[None, rows, 0], c[:, None, 1] - c[None, rows, 1])
        contained = dist + r[None, rows] <= r[:, None] + tol
        strictly_larger = r[:, None] > r[None, rows] + tol
        earlier = index[:, None] < index[None, rows]
        keep[rows] &= ~np.any(contained & (strictly_larger | earlier), axis=0)
    return np.flatnonzero(keep)


def _arc_term(center: np.ndarray, radius: float, a: float, b: float) -> float:
    """½∫(x dy - y dx) along the arc of a disk between polar angles a < b [m²]."""
    x, y = center
    sweep = x * (np.sin(b) - np.sin(a)) - y * (np.cos(b) - np.cos(a))
    return 0.5 * (radius * sweep + radius * radius * (b - a))


_FALLBACKS = [0]  # number of times the sampled fallback was used (diagnostics for tests)


def _wrap_disks(c: np.ndarray, r: np.ndarray, tol: float) -> float | None:
    """Exact hull area by wrapping the envelope of support functions (gift wrapping for disks).

    The support function of the union is h(θ) = max_i (c_i·u(θ) + r_i). Walking θ from 0 to 2π,
    the boundary is the arc of the current maximiser i, until another disk j overtakes it at the
    smallest upward crossing of (c_j - c_i)·u + (r_j - r_i) = 0; the hull then follows the common
    tangent segment to disk j. The area is ½∮(x dy - y dx): closed forms for the arcs and the
    segments. Returns None if the walk is inconsistent (numerically degenerate input).
    """
    m = len(r)
    f0 = c[:, 0] + r
    tied = np.flatnonzero(f0 >= f0.max() - tol)
    # winner just after θ = 0: largest f'(0) = y, then largest r (f''(0) = -x)
    start = int(tied[np.lexsort((r[tied], c[tied, 1]))[-1]])

    def pair_terms(rows):
        """Upward crossing angle, validity and squared tangent length of every disk vs. rows."""
        d = c[None, :, :] - c[rows, None, :]
        dr = r[None, :] - r[rows, None]
        dist = np.hypot(d[..., 0], d[..., 1])
        valid = dist > np.abs(dr) + tol  # excludes the disk itself and nested disks
        ratio = np.clip(-dr / np.where(valid, dist, 1.0), -1.0, 1.0)
        phi = np.arctan2(d[..., 1], d[..., 0]) - np.arccos(ratio)
        return np.where(valid, phi, np.nan), dist**2 - dr**2

    cache = pair_terms(np.arange(m)) if m <= 256 else None
    cur, theta, area = start, 0.0, 0.0
    ang_tol = 1e-12
    for _ in range(4 * m + 16):
        if cache is None:
            phi, tangent = (a[0] for a in pair_terms(np.array([cur])))
        else:
            phi, tangent = cache[0][cur], cache[1][cur]
        delta = np.mod(phi - theta, _TWO_PI)
        delta = np.where(delta < ang_tol, delta + _TWO_PI, delta)  # ties at θ were resolved already
        delta = np.where(np.isnan(delta), np.inf, delta)
        dmin = float(delta.min())
        end = theta + dmin
        if end >= _TWO_PI - ang_tol:
            end = _TWO_PI
            area += _arc_term(c[cur], r[cur], theta, end)
            if cur != start:
                # closing tangent segment at θ = 0; only valid if start and cur tie there
                if abs(f0[cur] - f0[start]) > 1e3 * tol:
                    return None
                p = c[cur] + r[cur] * np.array([1.0, 0.0])
                q = c[start] + r[start] * np.array([1.0, 0.0])
                area += 0.5 * (p[0] * q[1] - p[1] * q[0])
            return float(area)
        ties = np.flatnonzero(delta <= dmin + 1e3 * ang_tol)
        nxt = int(ties[np.argmax(tangent[ties])])  # farthest tangent point wins a tie
        area += _arc_term(c[cur], r[cur], theta, end)
        u = np.array([np.cos(end), np.sin(end)])
        p = c[cur] + r[cur] * u
        q = c[nxt] + r[nxt] * u
        area += 0.5 * (p[0] * q[1] - p[1] * q[0])
        cur, theta = nxt, end
    return None


def _sampled_hull_area(c: np.ndarray, r: np.ndarray, k: int = 4096) -> float:
    """Fallback hull area: mean of the hulls of inscribed and circumscribed k-gons of every disk.

    The true area lies between the two, so the relative error is below π²/(2k²) (3e-7 for k = 4096).
    """
    t = (np.arange(k) + 0.5) * (_TWO_PI / k)
    u = np.stack([np.cos(t), np.sin(t)], axis=1)

    def area(scale: float) -> float:
        pts = (c[:, None, :] + scale * r[:, None, None] * u[None, :, :]).reshape(-1, 2)
        return float(ConvexHull(pts).volume)

    inner = area(1.0)  # hull of inscribed k-gons: inside the true hull
    outer = area(1.0 / np.cos(np.pi / k))  # hull of circumscribed k-gons: contains it
    return 0.5 * (inner + outer)


def disk_hull_area(centers: Any, radii: Any) -> float:
    """Area of the convex hull of a set of disks [m²].

    Exact up to round-off: the hull boundary is made of circular arcs and common tangent segments,
    found by wrapping the upper envelope of the disks' support functions; the area is the
    closed-form ½∮(x dy - y dx) over these pieces. Disks that cannot reach the boundary (inside
    the hull of the centres by more than r_j - r_min, or inside another disk) are discarded first.

    Args:
        centers (array (n, 2)): disk centres [m].
        radii (array (n,)): disk radii [m], > 0.

    Returns:
        float: hull area [m²] (π r² for one disk).

    Raises:
        ParameterError: empty input, mismatched lengths, non-finite values or non-positive radii.

    Examples:
        >>> import numpy as np
        >>> round(disk_hull_area([[0, 0], [2, 0]], [1, 1]), 12) == round(4 + np.pi, 12)
        True
    """
    c = np.asarray(centers, dtype=float)
    r = np.asarray(radii, dtype=float)
    if c.ndim != 2 or c.shape[1:] != (2,) or len(c) == 0:
        _fail("centers", c.shape, "must have shape (n, 2) with n >= 1")
    if r.shape != (len(c),):
        _fail("radii", r.shape, f"must have shape ({len(c)},) like centers")
    if not (np.all(np.isfinite(c)) and np.all(np.isfinite(r))):
        _fail("centers/radii", "non-finite values", "must be finite")
    if np.any(r <= 0):
        _fail("radii", float(r.min()), "must be > 0 [m]")
    return _hull_area(c, r)


def _hull_area(c: np.ndarray, r: np.ndarray) -> float:
    """:func:`disk_hull_area` without input checks."""
    if len(r) == 1:
        return float(np.pi * r[0] ** 2)
    c = c - c.mean(axis=0)  # shoelace terms stay small
    scale = float(np.abs(c).max() + r.max())
    tol = 1e-12 * scale
    if len(r) == 2:
        d = float(np.hypot(*(c[1] - c[0])))
        if d <= abs(float(r[1] - r[0])) + tol:  # one disk inside the other
            return float(np.pi * r.max() ** 2)
        return _two_disk_hull_area(d, float(r[0]), float(r[1]))
    if float(r.max() - r.min()) <= tol:
        # equal radii: Steiner's formula, hull of the centres grown by r (exact)
        rr = float(r.mean())
        try:
            hull = ConvexHull(c)
            return float(hull.volume + hull.area * rr + np.pi * rr * rr)  # 2-D: volume = area
        except (RuntimeError, ValueError):  # collinear or coincident centres: a stadium
            far = c[np.argmax(np.hypot(*(c - c[0]).T))] - c[0]
            length = float(np.hypot(*far))
            if length <= tol:
                return float(np.pi * rr * rr)
            extent = float(np.ptp(c @ (far / length)))
            return float(2.0 * rr * extent + np.pi * rr * rr)
    idx = _hull_candidates(c, r, tol)
    c, r = c[idx], r[idx]
    idx = _drop_contained(c, r, tol)
    c, r = c[idx], r[idx]
    if len(r) == 1:
        return float(np.pi * r[0] ** 2)
    if len(r) == 2:
        return _two_disk_hull_area(float(np.hypot(*(c[1] - c[0]))), float(r[0]), float(r[1]))
    area = _wrap_disks(c, r, tol)
    if area is None or not np.isfinite(area) or area <= 0:
        _FALLBACKS[0] += 1
        area = _sampled_hull_area(c, r)
    return float(area)


# --------------------------------------------------------------------------------------------------
# Box and graph helpers
# --------------------------------------------------------------------------------------------------


def _parse_box(box: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Return (lo, length, periodic mask) or None when no axis is periodic."""
    if box is None:
        return None
    periodic = _optional_field(box, "periodic")
    if periodic is None:
        return None
    per = np.broadcast_to(np.asarray(periodic, dtype=bool), (2,)).copy()
    if not per.any():
        return None
    lo_raw, hi_raw = _field(box, "lo", "box"), _field(box, "hi", "box")
    lo = np.zeros(2)
    hi = np.ones(2)
    for axis in range(2):
        if not per[axis]:
            continue
        try:
            lo[axis] = float(np.broadcast_to(np.asarray(lo_raw, dtype=float), (2,))[axis])
            hi[axis] = float(np.broadcast_to(np.asarray(hi_raw, dtype=float), (2,))[axis])
        except (TypeError, ValueError):
            _fail("box", (lo_raw, hi_raw), "periodic axes need finite lo and hi [m]")
        if not (np.isfinite(lo[axis]) and np.isfinite(hi[axis]) and hi[axis] > lo[axis]):
            _fail(
                f"box.hi[{axis}]", hi[axis], f"must be finite and > box.lo[{axis}] = {lo[axis]} [m]"
            )
    return lo, hi - lo, per


def _minimum_image(d: np.ndarray, box: tuple[np.ndarray, np.ndarray, np.ndarray]) -> np.ndarray:
    _, length, per = box
    d = d.copy()
    for axis in np.flatnonzero(per):
        d[:, axis] -= length[axis] * np.round(d[:, axis] / length[axis])
    return d


def _unwrap(pos: np.ndarray, ii: np.ndarray, jj: np.ndarray, roots: np.ndarray, box) -> np.ndarray:
    """Unwrap positions along a BFS spanning forest of the bond graph (minimum-image steps).

    Each component root keeps its position; every other grain is placed at its BFS parent's
    unwrapped position plus the minimum-image displacement parent → grain. The path sums are
    accumulated by pointer jumping, O(N log depth), fully vectorised.
    """
    n = len(pos)
    virtual = n  # a virtual node linked to every component root gives one BFS over all components
    rows = np.concatenate([ii, np.full(len(roots), virtual)])
    cols = np.concatenate([jj, roots])
    graph = scipy.sparse.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n + 1, n + 1))
    _, pred = breadth_first_order(graph, virtual, directed=False, return_predecessors=True)
    pred = pred[:n]
    offset = np.zeros((n + 1, 2))
    child_of_root = pred == virtual
    internal = np.flatnonzero(~child_of_root)
    offset[:n][child_of_root] = pos[child_of_root]
    offset[internal] = _minimum_image(pos[internal] - pos[pred[internal]], box)
    anc = np.append(pred, virtual)
    while np.any(anc[:n] != virtual):
        offset = offset + offset[anc]
        offset[virtual] = 0.0
        anc = anc[anc]
    return offset[:n]


# --------------------------------------------------------------------------------------------------
# Result object
# --------------------------------------------------------------------------------------------------


class Floes:
    """Floes of a bonded-grain configuration (result of :func:`find_floes`).

    Attributes:
        ids (ndarray (N,) int): grain ids, in the order of ``labels``.
        labels (ndarray (N,) int): floe label of each grain, 0 .. n_floes-1; floes are numbered by
            decreasing grain count, ties broken by the smallest member id.
        n_floes (int): number of floes (lone grains included).
        sizes (ndarray (n_floes,) int): number of grains per floe.
        areas (ndarray (n_floes,) float): floe area Σ π r² [m²].
        centroids (ndarray (n_floes, 2) float): area-weighted centroid [m]; in periodic boxes
            computed from unwrapped positions and wrapped back into the box.
        solidity (ndarray (n_floes,) float): floe area / area of the convex hull of its disks [-];
            exactly 1 for a lone grain (computed on first access).
    """

    def __init__(
        self, ids: np.ndarray, labels: np.ndarray, position: np.ndarray, radius: np.ndarray, box
    ) -> None:
        self.ids = ids
        self.labels = labels
        self.n_floes = int(labels.max()) + 1 if labels.size else 0
        self.sizes = np.bincount(labels, minlength=self.n_floes).astype(np.int64)
        w = np.pi * radius**2
        self.areas = np.bincount(labels, weights=w, minlength=self.n_floes)
        cx = np.bincount(labels, weights=w * position[:, 0], minlength=self.n_floes)
        cy = np.bincount(labels, weights=w * position[:, 1], minlength=self.n_floes)
        cent = np.stack([cx, cy], axis=1) / np.where(self.areas > 0, self.areas, 1.0)[:, None]
        if box is not None:
            lo, length, per = box
            for axis in np.flatnonzero(per):
                cent[:, axis] = lo[axis] + np.mod(cent[:, axis] - lo[axis], length[axis])
        self.centroids = cent
        self._position = position  # unwrapped
        self._radius = radius
        self._order = np.argsort(labels, kind="stable")
        self._starts = np.concatenate([[0], np.cumsum(self.sizes)])

    def __len__(self) -> int:
        return self.n_floes

    def __repr__(self) -> str:
        largest = int(self.sizes[0]) if self.n_floes else 0
        return f"Floes(n_floes={self.n_floes}, n_grains={len(self.ids)}, largest={largest})"

    def _indices(self, k: int) -> np.ndarray:
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 <= k < self.n_floes:
            _fail("k", k, f"must be an integer floe label in [0, {self.n_floes - 1}]")
        return self._order[self._starts[k] : self._starts[k + 1]]

    def members(self, k: int) -> np.ndarray:
        """Ids of the grains of floe ``k``, ascending.

        Args:
            k (int): floe label, 0 <= k < n_floes.

        Returns:
            ndarray (sizes[k],) int: grain ids.

        Raises:
            ParameterError: k out of range.
        """
        return np.sort(self.ids[self._indices(k)])

    def positions(self, k: int) -> np.ndarray:
        """Member positions of floe ``k`` [m], unwrapped across periodic boundaries.

        Rows are in the order of :meth:`members` (ascending id).
        """
        idx = self._indices(k)
        return self._position[idx[np.argsort(self.ids[idx])]]

    @cached_property
    def hull_areas(self) -> np.ndarray:
        """Area of the convex hull of each floe's disks [m²] (see :func:`disk_hull_area`)."""
        out = np.pi * np.bincount(self.labels, weights=self._radius**2, minlength=self.n_floes)
        for k in np.flatnonzero(self.sizes > 1):
            idx = self._indices(int(k))
            out[k] = _hull_area(self._position[idx], self._radius[idx])
        return out

    @cached_property
    def solidity(self) -> np.ndarray:
        """Floe area / convex-hull area [-]; 1 exactly for lone grains.

        Can exceed 1 only if member disks overlap (compressed ice), since the area is Σ π r².
        """
        sol = np.ones(self.n_floes)
        multi = self.sizes > 1
        sol[multi] = self.areas[multi] / self.hull_areas[multi]
        return sol


# --------------------------------------------------------------------------------------------------
# Entry points
# --------------------------------------------------------------------------------------------------


def find_floes_from_arrays(
    ids: Any,
    position: Any,
    radius: Any,
    bond_i: Any,
    bond_j: Any,
    intact: Any = None,
    box: Any = None,
) -> Floes:
    """Find the floes (connected components of the intact-bond graph) of a set of grains.

    Args:
        ids (array (N,) int): distinct grain ids; the result's ``labels`` follow this order.
        position (array (N, 2)): grain centres [m].
        radius (array (N,)): grain radii [m], > 0.
        bond_i (array (B,) int): first grain id of each bond.
        bond_j (array (B,) int): second grain id of each bond.
        intact (array (B,) bool, optional): which bonds are intact; broken ones are ignored.
            Default: all intact.
        box (object or mapping, optional): with ``lo`` (2,) [m], ``hi`` (2,) [m] and ``periodic``
            (bool or (2,) bool). Periodic axes are unwrapped along the bonds (minimum image).

    Returns:
        Floes: labels, sizes, areas [m²], centroids [m], solidity [-], members(k).

    Raises:
        ParameterError: mismatched lengths, duplicate ids, bond ids not among the grain ids,
            non-finite positions, non-positive radii, an invalid periodic box.
    """
    ids_a = np.asarray(ids)
    if ids_a.ndim != 1:
        _fail("ids", ids_a.shape, "must be one-dimensional")
    if ids_a.size and not np.issubdtype(ids_a.dtype, np.integer):
        if not np.all(np.mod(np.asarray(ids_a, dtype=float), 1) == 0):
            _fail("ids", ids_a.dtype, "must be integers")
        ids_a = ids_a.astype(np.int64)
    ids_a = ids_a.astype(np.int64, copy=False)
    n = len(ids_a)
    pos = np.asarray(position, dtype=float)
    if pos.ndim != 2 or pos.shape != (n, 2):
        if not (n == 0 and pos.size == 0):
            _fail("position", pos.shape, f"must have shape ({n}, 2) (one row per id)")
        pos = pos.reshape(0, 2)
    rad = (
        np.asarray(radius, dtype=float).reshape(-1)
        if np.ndim(radius)
        else np.full(n, float(radius))
    )
    if rad.shape != (n,):
        _fail("radius", rad.shape, f"must have shape ({n},) (one per id)")
    if not np.all(np.isfinite(pos)):
        _fail("position", "non-finite values", "must be finite [m]")
    if n and (not np.all(np.isfinite(rad)) or np.any(rad <= 0)):
        _fail(
            "radius",
            float(np.nanmin(rad)) if np.any(np.isfinite(rad)) else rad[0],
            "must be finite and > 0 [m]",
        )
    order = np.argsort(ids_a, kind="stable")
    sorted_ids = ids_a[order]
    if n > 1 and np.any(sorted_ids[1:] == sorted_ids[:-1]):
        dup = sorted_ids[1:][sorted_ids[1:] == sorted_ids[:-1]][0]
        _fail("ids", int(dup), "must be distinct (duplicate id)")

    bi = np.asarray(bond_i).reshape(-1) if np.size(bond_i) else np.zeros(0, dtype=np.int64)
    bj = np.asarray(bond_j).reshape(-1) if np.size(bond_j) else np.zeros(0, dtype=np.int64)
    if bi.shape != bj.shape:
        _fail("bond_j", bj.shape, f"must have the same length as bond_i {bi.shape}")
    if intact is None:
        ok = np.ones(bi.shape, dtype=bool)
    else:
        ok = np.asarray(intact).reshape(-1) if np.size(intact) else np.zeros(0, dtype=bool)
        if ok.shape != bi.shape:
            _fail("intact", ok.shape, f"must have the same length as bond_i {bi.shape}")
        if ok.size and ok.dtype != bool:
            if not np.all(np.isin(ok, (0, 1))):
                _fail("intact", ok.dtype, "must be booleans")
            ok = ok.astype(bool)

    def to_index(name: str, bond_ids: np.ndarray) -> np.ndarray:
        if bond_ids.size == 0:
            return np.zeros(0, dtype=np.int64)
        if not np.issubdtype(bond_ids.dtype, np.integer):
            as_float = np.asarray(bond_ids, dtype=float)
            if not np.all(np.mod(as_float, 1) == 0):
                _fail(name, bond_ids.dtype, "must hold integer grain ids")
            bond_ids = as_float.astype(np.int64)
        pos_in = np.searchsorted(sorted_ids, bond_ids)
        found = (
            (pos_in < n) & (sorted_ids[np.minimum(pos_in, max(n - 1, 0))] == bond_ids)
            if n
            else np.zeros(bond_ids.shape, dtype=bool)
        )
        if not np.all(found):
            bad = int(bond_ids[~found][0])
            _fail(name, bad, "must be one of the grain ids")
        return order[pos_in]

    ii = to_index("bond_i", bi)[ok]  # every bond must name known grains, broken ones too
    jj = to_index("bond_j", bj)[ok]
    periodic = _parse_box(box)

    if n == 0:
        return Floes(ids_a, np.zeros(0, dtype=np.int64), pos, rad, periodic)

    adjacency = scipy.sparse.csr_matrix((np.ones(len(ii)), (ii, jj)), shape=(n, n))
    adjacency = (adjacency + adjacency.T).tocsr()
    n_comp, comp = connected_components(adjacency, directed=False)
    size = np.bincount(comp, minlength=n_comp)
    min_id = np.full(n_comp, np.iinfo(np.int64).max)
    np.minimum.at(min_id, comp, ids_a)
    rank = np.lexsort((min_id, -size))  # floe k = rank[k]
    relabel = np.empty(n_comp, dtype=np.int64)
    relabel[rank] = np.arange(n_comp)
    labels = relabel[comp]

    if periodic is not None and len(ii):
        # root of each component: its smallest-id member
        root_of = np.full(n_comp, -1, dtype=np.int64)
        by_id = order  # indices in ascending id order
        first = np.unique(comp[by_id], return_index=True)[1]
        root_of[comp[by_id][first]] = by_id[first]
        pos = _unwrap(pos, ii, jj, root_of, periodic)
    return Floes(ids_a, labels, pos, rad, periodic)


def find_floes(sim: Any) -> Floes:
    """Find the floes of a simulation (connected components of its intact-bond graph).

    Args:
        sim: a ``floes.Simulation`` or any object with ``grains`` (fields ``id`` (N,), ``position``
            (N, 2) [m], ``radius`` (N,) [m]), ``bonds`` (fields ``i``, ``j`` (grain ids) and
            ``intact`` (bool); may be empty or None) and optionally ``box`` (``lo``, ``hi`` [m],
            ``periodic``). Fields may be attributes or mapping keys.

    Returns:
        Floes: ordered by grain id (``fl.ids`` ascending).

    Raises:
        ParameterError: inconsistent grain or bond arrays (see :func:`find_floes_from_arrays`).
    """
    grains = _field(sim, "grains", "sim")
    ids = np.asarray(_field(grains, "id", "sim.grains"))
    pos = np.asarray(_field(grains, "position", "sim.grains"), dtype=float)
    rad = np.asarray(_field(grains, "radius", "sim.grains"), dtype=float)
    if ids.ndim == 1 and len(ids) > 1 and np.any(ids[1:] < ids[:-1]):
        order = np.argsort(ids, kind="stable")
        if pos.shape[:1] == ids.shape and rad.shape == ids.shape:
            ids, pos, rad = ids[order], pos[order], rad[order]
    bonds = _optional_field(sim, "bonds")
    if bonds is None:
        bi = bj = np.zeros(0, dtype=np.int64)
        intact = None
    else:
        bi = np.asarray(_field(bonds, "i", "sim.bonds"))
        bj = np.asarray(_field(bonds, "j", "sim.bonds"))
        intact = _optional_field(bonds, "intact")
    box = _optional_field(sim, "box")
    return find_floes_from_arrays(ids, pos, rad, bi, bj, intact=intact, box=box)
