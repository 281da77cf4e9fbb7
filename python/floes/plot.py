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
    ax.set_title(f"t = {traj.time[k]:g} s: {fl.n_floes} floes, {len(b)} bonds")
    ax.figure.colorbar(coll, ax=ax, label="floe size [grains]", shrink=0.8)


def _lognorm(values):
    from matplotlib.colors import LogNorm, Normalize

    hi = max(1, int(np.max(values))) if len(values) else 1
    return LogNorm(vmin=1, vmax=hi) if hi > 1 else Normalize(vmin=0, vmax=1)


def _need(traj, names):
    for n in names:
        if n not in traj.observables:
            raise ParameterError(
                f"{traj.path}: the output has no observables/{n}; it was written "
                "without observables"
            )


def plot_file(path, what: str = "snapshot", time: Optional[float] = None, output=None) -> Path:
    """Draws one figure of an output and saves it to `output` (.png, .pdf, .svg)."""
    from .io.h5md import load

    if what not in KINDS:
        raise ParameterError(
            f"what = {what!r} is not allowed; choose one of {', '.join(map(repr, KINDS))}"
        )
    if output is None:
        raise ParameterError("plot: give the figure's file (-o fig.png)")
    traj = load(path)
    if traj.n_frames == 0:
        raise ParameterError(f"{path}: the output holds no frame")
    k = traj.index(time) if time is not None else traj.n_frames - 1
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
            2 if rf else 1, 1, figsize=(7, 7 if rf else 4), sharex=True, squeeze=False
        )
        ax = axes[0, 0]
        t = traj.time
        s, sb, sc = (traj.observables[n] for n in ("stress", "stress_bonds", "stress_contacts"))
        for (i, j), name in (((0, 0), "xx"), ((1, 1), "yy"), ((0, 1), "xy")):
            (line,) = ax.plot(t, s[:, i, j] / 1e3, label=f"σ_{name}")
            ax.plot(
                t, sc[:, i, j] / 1e3, ls=":", color=line.get_color(), label=f"σ_{name} contacts"
            )
        ax.set_ylabel("volume-averaged stress [kPa] (compression > 0)")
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
        del sb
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
        ax.set_title(f"t = {traj.time[k]:g} s: {fl.n_floes} floes")
    out = Path(output)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


__all__ = ["KINDS", "plot_file", "snapshot"]
