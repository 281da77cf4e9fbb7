"""Figures of an output, the paper's kinds (matplotlib, Agg backend): ``floes plot``.

- ``snapshot``: the grains as disks coloured by the size of their floe, intact bonds as lines
  (Figs. 5, 12a);
- ``stress``: the volume-averaged stress (σ_xx, σ_yy, σ_xy; bonds and contacts) and the reaction
  forces of the prescribed groups against time (Figs. 6–7);
- ``broken``: the fraction of broken bonds and the breaking rate against time (Figs. 8–9);
- ``fsd``: the floe-size distribution at one time, rank-order (Fig. 12b).
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np

from .errors import ParameterError

KINDS = ("snapshot", "stress", "broken", "fsd")


def _figure():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def snapshot(ax, traj, k: int) -> None:
    from matplotlib.collections import EllipseCollection, LineCollection

    pos = traj.position[k]
    fl = traj.floes_at(k)
    size = fl.sizes[fl.labels]
    d = 2 * traj.radius
    coll = EllipseCollection(
        d,
        d,
        np.zeros_like(d),
        units="xy",
        offsets=pos,
        offset_transform=ax.transData,
        cmap="viridis",
        norm=_lognorm(size),
        edgecolors="k",
        linewidths=0.2,
    )
    coll.set_array(size.astype(float))
    ax.add_collection(coll)
    b = traj.bonds_at(k)
    if len(b):
        index_of = np.empty(int(traj.id.max()) + 1, dtype=np.int64)
        index_of[traj.id] = np.arange(len(traj.id))
        segs = np.stack([pos[index_of[b["i"]]], pos[index_of[b["j"]]]], axis=1)
        ax.add_collection(LineCollection(segs, colors="w", linewidths=0.5))
    r = traj.radius.max()
    ax.set_xlim(pos[:, 0].min() - r, pos[:, 0].max() + r)
    ax.set_ylim(pos[:, 1].min() - r, pos[:, 1].max() + r)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"t = {traj.time[k]:g} s: {_count(fl.n_floes, 'floe')}, {_count(len(b), 'bond')}")
    if int(np.max(size)) > 1:
        ax.figure.colorbar(coll, ax=ax, label="floe size [grains]", shrink=0.8)
    else:  # every grain is its own floe: one colour, no scale to read
        coll.set_array(None)
        coll.set_facecolor(_single_colour())
        ax.text(0.01, 0.99, "every grain is a floe of its own (size 1)", transform=ax.transAxes,
                va="top", ha="left", fontsize=8)


def _single_colour():
    """The colour of floes of one grain (the bottom of the snapshot's colour map)."""
    import matplotlib

    return matplotlib.colormaps["viridis"](0.0)


def _count(n: int, word: str) -> str:
    """'1 floe', '3 floes'."""
    return f"{n} {word}" + ("" if n == 1 else "s")


def _lognorm(values):
    from matplotlib.colors import LogNorm, Normalize

    hi = max(1, int(np.max(values))) if len(values) else 1
    return LogNorm(vmin=1, vmax=hi) if hi > 1 else Normalize(vmin=0.5, vmax=1.5)


def _need(traj, names):
    for n in names:
        if n not in traj.observables:
            raise ParameterError(
                f"{traj.path}: the output has no observables/{n}; it was written "
                "without observables"
            )


def _figure_path(output) -> Path:
    """The figure's file: its suffix names the format (png, pdf, svg, ... as matplotlib writes);
    without one, PNG and ``.png`` is added."""
    if output is None:
        raise ParameterError("plot: give the figure's file (-o fig.png)")
    out = Path(output)
    if out.is_dir():
        raise ParameterError(f"output = {str(out)!r} is a folder; give a file such as fig.png")
    if out.suffix == "":
        return out.with_name(out.name + ".png")
    import matplotlib

    matplotlib.use("Agg", force=True)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    kinds = FigureCanvasAgg(Figure()).get_supported_filetypes()
    if out.suffix.lower().lstrip(".") not in kinds:
        raise ParameterError(
            f"output = {str(out)!r}: the format {out.suffix!r} is not allowed; give one of "
            f"{', '.join('.' + k for k in sorted(kinds))}"
        )
    return out


def figure(path, what: str = "snapshot", time: Optional[float] = None):
    """The figure of one kind (KINDS) of an output, at the frame nearest to `time` [s] (default:
    the last), as a matplotlib Figure."""
    from .io.h5md import load
    from .io.info import check_floes_file

    if what not in KINDS:
        raise ParameterError(
            f"what = {what!r} is not allowed; choose one of {', '.join(map(repr, KINDS))}"
        )
    check_floes_file(path, "floes plot", want=("output",))
    traj = load(path)
    if traj.n_frames == 0:
        raise ParameterError(f"{path}: the output holds no frame")
    k = traj.n_frames - 1
    if time is not None:
        from ._validate import number

        t = number("time", time, "s")
        t0, t1 = float(traj.time[0]), float(traj.time[-1])
        half = 0.5 * (float(np.min(np.diff(traj.time))) if traj.n_frames > 1 else traj.dt)
        if not (t0 - half <= t <= t1 + half):
            raise ParameterError(
                f"time = {t:g} s is not allowed; the output's frames span t in [{t0:g}, {t1:g}] s "
                f"({traj.n_frames} frames): give a time within them"
            )
        k = traj.index(t)
    plt = _figure()
    if what == "snapshot":
        if "position" not in traj.fields:
            raise ParameterError(f"{path}: the output has no position series")
        pos = traj.position[k]
        span = np.ptp(pos, axis=0) + 2 * traj.radius.max()
        aspect = float(np.clip(span[1] / span[0], 0.25, 4.0)) if span[0] > 0 else 1.0
        fig, ax = plt.subplots(figsize=(8.0, max(3.0, 6.5 * aspect)))
        snapshot(ax, traj, k)
    elif what == "stress":
        _need(traj, ("stress", "stress_bonds", "stress_contacts"))
        rf = sorted(n for n in traj.observables if n.startswith("reaction_force/"))
        fig, axes = plt.subplots(
            2 if rf else 1, 1, figsize=(7, 7 if rf else 4.5), sharex=True, squeeze=False
        )
        ax = axes[0, 0]
        t = traj.time
        s, sc = (traj.observables[n] for n in ("stress", "stress_contacts"))
        for (i, j), name in (((0, 0), "xx"), ((1, 1), "yy"), ((0, 1), "xy")):
            (line,) = ax.plot(t, s[:, i, j] / 1e3, label=f"σ_{name}")
            ax.plot(
                t, sc[:, i, j] / 1e3, ls=":", color=line.get_color(), label=f"σ_{name} contacts"
            )
        ax.set_ylabel("stress [kPa]\n(volume average, compression > 0)")
        ax.legend(fontsize=8)
        if rf:
            ax2 = axes[1, 0]
            for n in rf:
                f = traj.observables[n]
                ax2.plot(t, f[:, 0] / 1e3, label=f"{n.split('/', 1)[1]} x")
                ax2.plot(t, f[:, 1] / 1e3, label=f"{n.split('/', 1)[1]} y")
            ax2.set_ylabel("reaction force [kN]")
            ax2.legend(fontsize=8)
        axes[-1, 0].set_xlabel("t [s]")
    elif what == "broken":
        _need(traj, ("broken_fraction", "breaking_rate"))
        fig, ax = plt.subplots(figsize=(7, 4))
        ax.plot(traj.time, traj.observables["broken_fraction"], color="C0")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("broken fraction [-]", color="C0")
        ax2 = ax.twinx()
        ax2.plot(traj.time, traj.observables["breaking_rate"], color="C3", lw=0.8)
        ax2.set_ylabel("breaking rate [1/s]", color="C3")
    else:  # fsd
        from .analysis import rank_order

        if "position" not in traj.fields:
            raise ParameterError(f"{path}: the output has no position series")
        fl = traj.floes_at(k)
        fig, ax = plt.subplots(figsize=(6, 5))
        values, rank = rank_order(fl.areas)
        ax.loglog(values, rank, "o", ms=3)
        ax.set_xlabel("floe area [m²]")
        ax.set_ylabel("rank [-]")
        ax.set_title(f"t = {traj.time[k]:g} s: {_count(fl.n_floes, 'floe')}")
    fig.tight_layout()
    return fig


def plot_file(path, what: str = "snapshot", time: Optional[float] = None, output=None) -> Path:
    """Draws one figure of an output and saves it to `output`; returns the file written.

    The suffix of `output` names the format (.png, .pdf, .svg, ...); without a suffix the figure
    is PNG and ``.png`` is added. `time` [s] picks the frame nearest to it (default: the last);
    a time outside the output's frames is refused."""
    out = _figure_path(output)
    fig = figure(path, what=what, time=time)
    plt = _figure()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


__all__ = ["KINDS", "figure", "plot_file", "snapshot"]
