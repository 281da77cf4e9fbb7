"""Global bond-breaking diagnostics (docs/model.md §6): broken fraction and breaking rate."""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError


def broken_fraction(intact, created=None, time: float | None = None) -> float:
    """Fraction of bonds broken [-]: 1 − intact / all bonds (created by `time` if given).

    Args:
        intact (array of bool): ``sim.bonds["intact"]``.
        created (array | None): creation times [s] (``sim.bonds["created"]``), to count only the
            bonds that existed at `time`.
        time (float | None): [s].
    """
    ok = np.asarray(intact, dtype=bool)
    if created is not None and time is not None:
        ok = ok[np.asarray(created) <= time]
    return 0.0 if ok.size == 0 else float(1.0 - ok.sum() / ok.size)


def breaking_rate(failure_times, t_start: float, t_end: float, bin_width: float):
    """Bond failures per second in bins of `bin_width` [s] from t_start to t_end.

    Returns:
        (centres [s], rate [1/s]) arrays.
    """
    if not bin_width > 0:
        raise ParameterError(f"bin_width = {bin_width!r} s is not allowed; it must be > 0")
    if not t_end > t_start:
        raise ParameterError(f"t_end = {t_end!r} s is not allowed; it must be > t_start = {t_start!r} s")
    edges = np.arange(t_start, t_end + 0.5 * bin_width, bin_width)
    if edges.size < 2:
        edges = np.array([t_start, t_end])
    counts, edges = np.histogram(np.asarray(failure_times, dtype=float), bins=edges)
    return 0.5 * (edges[1:] + edges[:-1]), counts / np.diff(edges)
