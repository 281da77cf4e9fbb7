"""Floe-size distribution (FSD) statistics: rank order, histograms and power-law fits (docs/model.md §6).

The values are floe sizes: grain counts (dimensionless, discrete) or areas [m²] (continuous), e.g.
``Floes.sizes`` or ``Floes.areas``.

Power-law fits follow Clauset, Shalizi & Newman (2009, SIAM Rev. 51, 661-703): the
maximum-likelihood exponent α of p(x) ∝ x^-α for x ≥ x_min, its standard error (α - 1)/√n, and x_min
chosen by minimising the Kolmogorov-Smirnov distance between the tail data and the fitted law.

Examples:
    >>> import numpy as np
    >>> from floes.analysis import power_law_fit, rank_order
    >>> values, rank = rank_order([3.0, 10.0, 1.0])
    >>> values.tolist(), rank.tolist()
    ([10.0, 3.0, 1.0], [1, 2, 3])
    >>> x = (1.0 - np.random.default_rng(0).random(20000)) ** (-1 / 1.5)  # Pareto, alpha = 2.5
    >>> fit = power_law_fit(x, xmin=1.0)
    >>> abs(fit.alpha - 2.5) < 3 * fit.sigma
    True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.special import zeta

from ..errors import ParameterError

__all__ = ["Histogram", "PowerLawFit", "histogram", "power_law_fit", "rank_order"]


def _fail(name: str, value: Any, allowed: str) -> None:
    text = repr(value)
    if len(text) > 120:
        text = text[:117] + "..."
    raise ParameterError(f"{name} = {text} is invalid: {allowed}")


def _values(values: Any, name: str = "values") -> np.ndarray:
    try:
        x = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        _fail(name, values, "must be a one-dimensional array of numbers")
    if x.ndim != 1:
        _fail(name, x.shape, "must be one-dimensional")
    if not np.all(np.isfinite(x)):
        _fail(name, "non-finite entries", "must be finite")
    return x


def rank_order(sizes_or_areas: Any) -> tuple[np.ndarray, np.ndarray]:
    """Rank-order statistics of floe sizes (the paper's Fig. 12).

    Args:
        sizes_or_areas (array (n,)): floe sizes (grain counts) or areas [m²].

    Returns:
        tuple: ``(values, rank)``: the values sorted in descending order (unit of the input) and
        their ranks 1..n (int); plotting ``rank`` against ``values`` on log axes gives Fig. 12.

    Raises:
        ParameterError: not one-dimensional or non-finite entries.
    """
    x = _values(sizes_or_areas, "sizes_or_areas")
    return np.sort(x)[::-1].copy(), np.arange(1, len(x) + 1, dtype=np.int64)


class Histogram(NamedTuple):
    """A histogram as returned by :func:`histogram` (unpacks as ``density, edges``).

    Attributes:
        density (ndarray (n_bins,)): count per bin divided by the bin width (and by the number of
            values if normalised) [1/unit of the values].
        edges (ndarray (n_bins + 1,)): bin edges [unit of the values].
    """

    density: np.ndarray
    edges: np.ndarray

    @property
    def widths(self) -> np.ndarray:
        """Bin widths [unit of the values]."""
        return np.diff(self.edges)

    @property
    def centers(self) -> np.ndarray:
        """Bin centres: geometric means of the edges if all are positive, else arithmetic means."""
        e = self.edges
        if np.all(e > 0):
            return np.sqrt(e[:-1] * e[1:])
        return 0.5 * (e[:-1] + e[1:])


def histogram(
    values: Any, bins: Any = "log", n_bins: int | None = None, normalized: bool = True
) -> Histogram:
    """Histogram of floe sizes as a density per bin width.

    Args:
        values (array (n,)): floe sizes or areas [m²]; > 0 for log bins.
        bins (str | array): ``"log"`` (logarithmically spaced between min and max, the usual choice
            for an FSD), ``"linear"``, or an increasing array of edges.
        n_bins (int, optional): number of bins for ``"log"``/``"linear"``; default
            ``ceil(log2(n)) + 1`` (Sturges).
        normalized (bool): if True (default), density = count / (n · width), a probability density
            that integrates to 1 over the bins; else count / width (number per unit size).

    Returns:
        Histogram: ``(density, edges)`` with properties ``centers`` and ``widths``. Values outside
        explicit edges are not counted; the last bin includes its right edge.

    Raises:
        ParameterError: empty input, non-positive values for log bins, invalid bins or n_bins.
    """
    x = _values(values)
    if len(x) == 0:
        _fail("values", "empty", "needs at least one value")
    if isinstance(bins, str):
        if bins not in ("log", "linear"):
            _fail("bins", bins, "must be 'log', 'linear' or an increasing array of edges")
        if n_bins is None:
            n_bins = int(np.ceil(np.log2(len(x)))) + 1
        if isinstance(n_bins, bool) or not isinstance(n_bins, (int, np.integer)) or n_bins < 1:
            _fail("n_bins", n_bins, "must be an integer >= 1")
        lo, hi = float(x.min()), float(x.max())
        if bins == "log":
            if lo <= 0:
                _fail("values", lo, "must be > 0 for log-spaced bins")
            if hi == lo:
                lo, hi = lo / np.sqrt(10.0), hi * np.sqrt(10.0)  # one decade around the value
            edges = np.geomspace(lo, hi, int(n_bins) + 1)
        else:
            if hi == lo:
                lo, hi = lo - 0.5, hi + 0.5
            edges = np.linspace(lo, hi, int(n_bins) + 1)
        edges[0], edges[-1] = lo, hi  # exact end points (geomspace round-off)
    else:
        edges = _values(bins, "bins")
        if len(edges) < 2 or np.any(np.diff(edges) <= 0):
            _fail("bins", edges, "edges must be strictly increasing, at least two")
        if n_bins is not None and n_bins != len(edges) - 1:
            _fail("n_bins", n_bins, f"must be None or len(bins) - 1 = {len(edges) - 1}")
    counts, _ = np.histogram(x, bins=edges)
    density = counts / np.diff(edges)
    if normalized:
        density = density / len(x)
    return Histogram(density=density, edges=edges)


@dataclass(frozen=True)
class PowerLawFit:
    """Result of :func:`power_law_fit`: p(x) ∝ x^-alpha for x >= xmin.

    Attributes:
        alpha (float): exponent of the density (of the probability mass function if discrete) [-].
        sigma (float): standard error of alpha, (alpha - 1)/√n_tail [-].
        xmin (float): lower bound of the power-law tail [unit of the values].
        n_tail (int): number of values >= xmin used in the fit.
        ks (float): Kolmogorov-Smirnov distance between the tail data and the fitted law [-].
        discrete (bool): True for the discrete (integer) law.
    """

    alpha: float
    sigma: float
    xmin: float
    n_tail: int
    ks: float
    discrete: bool = False


def _result(alpha: float, xmin: float, n_tail: int, ks: float, discrete: bool) -> PowerLawFit:
    alpha = float(alpha)
    return PowerLawFit(
        alpha=alpha,
        sigma=(alpha - 1.0) / float(np.sqrt(n_tail)),
        xmin=float(xmin),
        n_tail=int(n_tail),
        ks=float(ks),
        discrete=bool(discrete),
    )


def _alpha_continuous(tail: np.ndarray, xmin: float) -> float:
    s = float(np.sum(np.log(tail / xmin)))
    return np.inf if s <= 0 else 1.0 + len(tail) / s


def _alpha_discrete(tail: np.ndarray, xmin: float, exact: bool) -> float:
    s = float(np.sum(np.log(tail / (xmin - 0.5))))
    approx = 1.0 + len(tail) / s
    if not exact:
        return approx
    log_sum = float(np.sum(np.log(tail)))
    n = len(tail)

    def nll(a: float) -> float:
        return n * np.log(zeta(a, xmin)) + a * log_sum

    hi = max(approx * 2.0, 6.0)
    res = minimize_scalar(nll, bounds=(1.0 + 1e-6, hi), method="bounded", options={"xatol": 1e-10})
    return float(res.x)


def _ks_continuous(tail_sorted: np.ndarray, xmin: float, alpha: float) -> float:
    n = len(tail_sorted)
    model = 1.0 - (tail_sorted / xmin) ** (1.0 - alpha)
    i = np.arange(n)
    return float(max(np.max((i + 1) / n - model), np.max(model - i / n)))


def _ks_discrete(tail_sorted: np.ndarray, xmin: float, alpha: float) -> float:
    # Both CDFs are right-continuous steps on the integers. Between two distinct data values v_k and
    # v_k+1 the empirical CDF S is constant and the model P increases, so |S - P| is largest at v_k
    # or at v_k+1 - 1: compare S(v_k) with P(v_k), and S(v_k-1) with P(v_k - 1).
    v, counts = np.unique(tail_sorted, return_counts=True)
    emp = np.cumsum(counts) / len(tail_sorted)
    emp_below = np.concatenate([[0.0], emp[:-1]])
    norm = zeta(alpha, xmin)
    model_at = 1.0 - zeta(alpha, v + 1.0) / norm
    model_below = 1.0 - zeta(alpha, v) / norm
    return float(max(np.max(np.abs(emp - model_at)), np.max(np.abs(model_below - emp_below))))


def power_law_fit(
    values: Any,
    xmin: float | None = None,
    discrete: bool = False,
    exact: bool = False,
    min_tail: int = 10,
    max_candidates: int | None = 1000,
) -> PowerLawFit:
    """Maximum-likelihood power-law fit of a floe-size distribution (Clauset et al. 2009).

    Continuous (areas): α = 1 + n / Σ ln(x_i / x_min). Discrete (grain counts, integers >= 1):
    the approximation α ≈ 1 + n / Σ ln(x_i / (x_min - ½)) (Clauset et al. Eq. 3.7, accurate to ~1 %
    for x_min >= 6), or with ``exact=True`` the numerical maximum of the likelihood
    -n ln ζ(α, x_min) - α Σ ln x_i. The standard error is (α - 1)/√n in both cases.

    Args:
        values (array (n,)): floe areas [m²] or sizes (grain counts); values < x_min are ignored.
        xmin (float, optional): lower bound of the tail (> 0; >= 1 if discrete). If None, each
            distinct value with at least ``min_tail`` values above it is tried and the one giving
            the smallest KS distance is kept.
        discrete (bool): fit the discrete law (values must be integers >= 1).
        exact (bool): discrete only: maximise the exact likelihood instead of the approximation.
        min_tail (int): smallest tail considered when choosing x_min (capped at n; >= 2).
        max_candidates (int | None): if more distinct candidate values exist, only this many,
            evenly spaced in rank, are tried (None: all).

    Returns:
        PowerLawFit: alpha, sigma, xmin, n_tail, ks, discrete.

    Raises:
        ParameterError: fewer than 2 values (or fewer than 2 in the tail), xmin <= 0 (< 1 if
            discrete), non-integer values for a discrete fit, tail values all equal to x_min.
    """
    x = _values(values)
    if len(x) < 2:
        _fail("values", len(x), "a fit needs at least 2 values")
    if discrete:
        xd = x[x > 0]
        if np.any(np.mod(xd, 1.0) != 0) or np.any(x < 0):
            _fail("values", "non-integer or negative entries", "must be integers >= 1 if discrete")
    if exact and not discrete:
        _fail("exact", exact, "is only available for discrete=True")
    if isinstance(min_tail, bool) or not isinstance(min_tail, (int, np.integer)) or min_tail < 2:
        _fail("min_tail", min_tail, "must be an integer >= 2")
    positive = np.sort(x[x > 0])

    def fit_at(x0: float, tail: np.ndarray) -> tuple[float, float]:
        if discrete:
            a = _alpha_discrete(tail, x0, exact)
            return a, _ks_discrete(tail, x0, a)
        a = _alpha_continuous(tail, x0)
        return a, (np.inf if not np.isfinite(a) else _ks_continuous(tail, x0, a))

    if xmin is not None:
        x0 = float(xmin)
        if not np.isfinite(x0) or x0 <= 0.0 or (discrete and x0 < 1.0):
            _fail("xmin", xmin, "must be >= 1 for a discrete fit" if discrete else "must be > 0")
        if discrete and x0 != np.floor(x0):
            _fail("xmin", xmin, "must be an integer for a discrete fit")
        tail = positive[positive >= x0]
        if len(tail) < 2:
            _fail("xmin", xmin, f"leaves {len(tail)} values >= xmin; a fit needs at least 2")
        alpha, ks = fit_at(x0, tail)
        if not np.isfinite(alpha):
            _fail("values", "all tail values equal to xmin", "need at least two distinct values")
        return _result(alpha, x0, len(tail), ks, discrete)

    if len(positive) < 2:
        _fail("values", len(positive), "a fit needs at least 2 positive values")
    need = min(int(min_tail), len(positive))
    uniq, first = np.unique(positive, return_index=True)
    n_tail_at = len(positive) - first
    cand = np.flatnonzero(n_tail_at >= need)
    if discrete:
        cand = cand[uniq[cand] >= 1.0]
    if max_candidates is not None and len(cand) > max_candidates:
        if max_candidates < 1:
            _fail("max_candidates", max_candidates, "must be None or >= 1")
        cand = cand[
            np.unique(np.linspace(0, len(cand) - 1, int(max_candidates)).round().astype(int))
        ]
    best: PowerLawFit | None = None
    for k in cand:
        x0 = float(uniq[k])
        tail = positive[first[k] :]
        alpha, ks = fit_at(x0, tail)
        if not np.isfinite(alpha):
            continue
        if best is None or ks < best.ks:
            best = _result(alpha, x0, len(tail), ks, discrete)
    if best is None:
        _fail("values", "fewer than two distinct values", "a fit needs at least 2 distinct values")
    return best
