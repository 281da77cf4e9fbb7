"""Sect. 8.2 of the paper: a bonded ice cover broken up by regular deep-water waves (Figs. 12-14).

Table 2 values (docs/model.md §7): N = 30 000 grains with radii uniform in [12.5, 37.5] m,
h = 1.5 m, lambda_b = 0.4, lambda_R = 1, h_m = 0.5 m, delta_h = 0, lambda_ns = 2, E_b = 9 GPa,
sigma_c,max = 0.5 MPa, sigma_t,max = tau_max = 50 kPa, bond retention 0.995 per step at
dt = 5e-4 s, i.e. the relaxation time tau_b = 0.0998 s kept at any --dt (the physics stays the same);
one regular deep-water wave a = 1.5 m along +x. The grains' own elastic constants are not in
Table 2: E = 9 GPa, nu = 0.33, mu = 0.7, e = 0.5, as in examples/waves/.

The domain: the paper gives no dimensions; its Fig. 13 has kilometres on both axes, so the default
is a square (--aspect = extent along the wave / extent across it = 1; 8.8 km for 30 000 grains) of
floes.sample.dense_packing (area fraction 0.84). The bonds: the paper's sample has 73 421 bonds for
30 000 grains (4.89 bonds per grain, counting both ends); the pairs with the smallest gaps are
bonded up to that count (--bonds-per-grain; the gap threshold, ~5.5 m, is in summary.json).

The waves act through their torque alone (no drag), quasi3d = "planar" and a 30 s ramp: the
settings that reproduce the paper's regimes in docs/paper-cases.md (--quasi3d, --ramp 0 for the
others). The run stops when no bond has broken for --quiet-periods (2) wave periods after the
ramp, or at --t-max (or at --wall-limit, SIGTERM or Ctrl-C: the summary is still written, with
"converged": false and "stopped" saying why).

During the run, every --sample seconds (0.1 s), the script reads omega of all grains and keeps
(i) per block of --chunk seconds, the sums of omega_1 and omega_1^2 of every grain, (ii) once a
second, a float32 snapshot of the horizontal omega of all grains for the blocks that may turn out
to be quiet, and (iii) omega_1 and tilt_1 of 400 grains chosen at random, for the whole run.
omega_1 and tilt_1 are the paper's: the tilt along the waves' direction x1, i.e. the rotation
about x2 in floes's rotation angles (floes's omega[:, 1], tilt[:, 1]; see WAVE_AXIS).
The statistics of Fig. 14 and the spectra use the quiet blocks at the end (the floes no longer
change there). Nothing large is written.

Run:  python examples/paper/sect82.py --period 25 [--grains 30000] --out DIR
          [--aspect 1] [--quasi3d planar|design|heave] [--ramp 30] [--seed 1] [--dt 1.5e-3]
          [--thickness 0.5] [--bond-young 9e9] [--spread 0] [--superpose K] [--t-max 400]
Writes DIR/summary.json and DIR/fig12_rank.png, fig13_floes.png, fig14_omega.png, spectra.png
(and with --save-final DIR/final.npz, the final positions, radii and floe labels).
--grains 1000 (a reduced mode) runs in a minute or two on one core.
"""

from __future__ import annotations

import argparse
import collections
import json
import math
import os
import signal
import sys
import time as wallclock
from pathlib import Path

import floes
import floes.analysis as fa
import numpy as np
from scipy.spatial import cKDTree

R_MIN, R_MAX = 12.5, 37.5
THICKNESS = 1.5
ICE = floes.Material(density=910.0, young=9e9, poisson=0.33, friction=0.7, restitution=0.5)
DT_PAPER, GAMMA_PAPER = 5e-4, 0.995
TAU_B = -DT_PAPER / math.log(GAMMA_PAPER)  # 0.0998 s
BONDS_PER_GRAIN = 2 * 73421 / 30000  # the paper's sample (Table 2), both ends counted
PACKING = 0.84  # area fraction of floes.sample.dense_packing
N_TRACE = 400  # grains whose omega_1 and tilt_1 are kept for the spectra
SIZE_RANGES = ((2, 10), (11, 100), (101, None))  # floe sizes [grains] of Fig. 14b
# The paper's omega_1 and theta_1 are the tilt along x1, the direction of the waves; floes keeps
# rotation angles (docs/model.md §1, §5: theta_s = (atan s_2, -atan s_1)), so a wave along +x
# turns the grains about x2: the paper's omega_1 is floes's omega[:, 1] (up to its sign).
WAVE_AXIS = 1


def bond_type(thickness=0.5, young=9e9, spread=0.0) -> floes.BondType:
    return floes.BondType(
        width_ratio=1.0,
        length_ratio=0.4,
        young=young,
        stiffness_ratio=2.0,
        tensile_strength=5e4,
        compressive_strength=5e5,
        shear_strength=5e4,
        thickness=thickness,
        thickness_spread=spread,
        relaxation_time=TAU_B,
    )


def domain(n_grains: int, aspect: float) -> tuple:
    """(Lx, Ly) [m] of a rectangle that holds about n_grains grains, Lx / Ly = aspect."""
    mean_area = math.pi * (R_MIN**2 + R_MIN * R_MAX + R_MAX**2) / 3.0
    area = n_grains * mean_area / PACKING
    lx = math.sqrt(area * aspect)
    return lx, area / lx


def gap_threshold(pos: np.ndarray, rad: np.ndarray, bonds_per_grain: float) -> float:
    """The gap [m] below which the pairs give n_grains * bonds_per_grain / 2 bonds."""
    n_bonds = round(bonds_per_grain * len(rad) / 2)
    pairs = cKDTree(pos).query_pairs(2 * R_MAX + 10.0, output_type="ndarray")
    gap = np.linalg.norm(pos[pairs[:, 0]] - pos[pairs[:, 1]], axis=1) - rad[pairs].sum(axis=1)
    gap = np.sort(gap)
    if n_bonds >= len(gap):
        raise ValueError(f"bonds_per_grain = {bonds_per_grain} is too many for this packing")
    return float(0.5 * (gap[n_bonds - 1] + gap[n_bonds]))


def make_waves(period, amplitude, ramp, superpose, seed) -> floes.Waves:
    """One wave along +x, or `superpose` waves of the same period and energy (a / sqrt(K) each),
    directions evenly over [-30, 30] degrees and phases drawn from the seed."""
    if superpose <= 1:
        return floes.Waves(
            amplitude=[amplitude], period=[period], direction=[0.0], phase=[0.0], ramp=ramp
        )
    k = int(superpose)
    direction = np.radians(np.linspace(-30.0, 30.0, k))
    phase = np.random.default_rng(seed).uniform(0.0, 2 * np.pi, k)
    return floes.Waves(
        amplitude=[amplitude / math.sqrt(k)] * k,
        period=[period] * k,
        direction=direction.tolist(),
        phase=phase.tolist(),
        ramp=ramp,
    )


def rank_curve(values: np.ndarray, n_points: int = 120) -> dict:
    """The rank-order curve (values descending, rank 1..n) at all ranks up to 20, then at about
    n_points log-spaced ranks: enough to redraw Fig. 12 without the whole list."""
    v, r = fa.rank_order(values)
    n = len(v)
    idx = np.unique(
        np.concatenate(
            [np.arange(min(n, 20)), np.geomspace(1, n, n_points).astype(int) - 1, [n - 1]]
        )
    )
    return {"rank": r[idx].astype(int).tolist(), "value": [float(x) for x in v[idx]]}


class Recorder:
    """What the figures need, read from the grains every `sample` seconds during the run."""

    def __init__(self, n, sample, snap_every, keep_blocks, rng):
        self.n = n
        self.sample = sample
        self.snap_every = snap_every
        self.blocks = collections.deque(maxlen=keep_blocks)
        self.trace_ids = np.sort(rng.choice(n, size=min(N_TRACE, n), replace=False))
        self.trace_t, self.trace_w, self.trace_tilt = [], [], []
        self.k = 0

    def new_block(self, t0):
        self.blocks.append(
            {
                "t0": t0,
                "t1": t0,
                "broke": False,
                "n": 0,
                "s": np.zeros(self.n),
                "s2": np.zeros(self.n),
                "snaps": [],
            }
        )

    def read(self, sim):
        g = sim.grains
        w = g.omega
        b = self.blocks[-1]
        b["s"] += w[:, WAVE_AXIS]
        b["s2"] += w[:, WAVE_AXIS] ** 2
        b["n"] += 1
        b["t1"] = sim.time
        if self.k % self.snap_every == 0:
            b["snaps"].append(w[:, :2].astype(np.float32))
        self.k += 1
        self.trace_t.append(sim.time)
        self.trace_w.append(w[self.trace_ids, WAVE_AXIS].astype(np.float32))
        self.trace_tilt.append(g.tilt[self.trace_ids, WAVE_AXIS].astype(np.float32))


def run(a) -> dict:
    start = wallclock.perf_counter()
    if a.threads:
        floes.set_num_threads(a.threads)
    waves = make_waves(a.period, a.amplitude, a.ramp, a.superpose, a.seed)
    lx, ly = domain(a.grains, a.aspect)
    pos, rad = floes.sample.dense_packing(size=(lx, ly), radius=(R_MIN, R_MAX), seed=a.seed)
    max_gap = a.max_gap if a.max_gap is not None else gap_threshold(pos, rad, a.bonds_per_grain)
    sim = floes.Simulation(
        dt=a.dt, contact="hertz-disk", seed=a.seed, quasi3d=a.quasi3d, check_dt=not a.no_check_dt
    )
    sim.add_grains(position=pos, radius=rad, thickness=THICKNESS, material=ICE)
    n_bonds = sim.bond_neighbours(
        max_gap=max_gap, bond_type=bond_type(a.thickness, a.bond_young, a.spread)
    )
    sim.set_waves(waves)
    n = sim.n_grains
    stable = sim.stable_dt()
    print(
        f"T = {a.period:g} s, {a.quasi3d}, ramp {a.ramp:g} s, seed {a.seed}: {n} grains, "
        f"{n_bonds} bonds ({2 * n_bonds / n:.2f} per grain, gap < {max_gap:.2f} m), "
        f"{lx:.0f} x {ly:.0f} m, wavelength {waves.wavelength[0]:.0f} m, dt = {a.dt:g} s "
        f"(stable estimate {stable:.2e} s), {floes.get_num_threads()} threads",
        flush=True,
    )

    steps_per_sample = max(1, round(a.sample / a.dt))
    sample = steps_per_sample * a.dt
    samples_per_chunk = max(1, round(a.chunk / sample))
    quiet = a.quiet_periods * a.period
    keep = math.ceil((quiet + 2 * a.chunk) / (samples_per_chunk * sample)) + 1
    rec = Recorder(n, sample, max(1, round(1.0 / sample)), keep, np.random.default_rng(a.seed))
    history = {"time": [0.0], "broken_fraction": [0.0]}
    signalled = []  # a SIGTERM or Ctrl-C; "stopped" in the summary says why a run ended early
    previous = {}
    for sig in (signal.SIGTERM, signal.SIGINT):  # stop at the next chunk and write the summary
        previous[sig] = signal.signal(sig, lambda num, frame: signalled.append(num))
    try:
        converged, stopped, last_break = _loop(
            a,
            sim,
            rec,
            history,
            n_bonds,
            start,
            signalled,
            samples_per_chunk,
            steps_per_sample,
            quiet,
        )
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    wall = wallclock.perf_counter() - start

    fl = fa.find_floes(sim)
    g = sim.grains
    res = analyse(a, sim, fl, g, rec, last_break)
    sizes, areas = fl.sizes, fl.areas
    summary = {
        "floe_count": int(fl.n_floes),
        "largest_floe": int(sizes[0]),
        "largest_fraction": float(sizes[0] / n),
        "largest3_fraction": float(sizes[:3].sum() / n),
        "largest5_fraction": float(sizes[:5].sum() / n),
        "floes_over_10": int(np.sum(sizes > 10)),
        # branchy or holed floes have a low solidity (area / area of the disks' convex hull)
        "solidity_median_over_10": (
            float(np.median(fl.solidity[sizes > 10])) if np.any(sizes > 10) else None
        ),
        "solidity_largest": float(fl.solidity[0]),
        "grains_in_floes_over_10": float(sizes[sizes > 10].sum() / n),
        "broken_fraction": float(1.0 - sim.bond_count() / max(n_bonds, 1)),
        "orders_of_magnitude": float(np.log10(sizes[0] / sizes[-1])),
        "orders_of_magnitude_area": float(np.log10(areas.max() / areas.min())),
        "largest_area_m2": float(areas.max()),
        "largest_grain_area_m2": float(np.pi * np.max(g.radius) ** 2),
        "n_grains": int(n),
        "n_bonds": int(n_bonds),
        "bonds_per_grain": float(2 * n_bonds / n),
        "max_gap_m": max_gap,
        "domain_m": [lx, ly],
        "wavelength_m": float(waves.wavelength[0]),
        "t_end_s": float(sim.time),
        "t_last_break_s": float(last_break),
        "converged": converged,
        "stopped": stopped,
        "steps": int(sim.step),
        "wall_s": round(wall, 1),
        "cpu_s": round(wallclock.process_time(), 1),  # of the whole process (a shared machine)
        "threads": int(floes.get_num_threads()),
        "settings": {
            "period_s": a.period,
            "amplitude_m": a.amplitude,
            "quasi3d": a.quasi3d,
            "ramp_s": a.ramp,
            "seed": a.seed,
            "dt_s": a.dt,
            "stable_dt_estimate_s": stable,
            "tau_b_s": TAU_B,
            "aspect": a.aspect,
            "bonds_per_grain_target": a.bonds_per_grain,
            "h_m": a.thickness,
            "E_b": a.bond_young,
            "delta_h": a.spread,
            "superpose": a.superpose,
            "quiet_periods": a.quiet_periods,
            "t_max_s": a.t_max,
            "grains_requested": a.grains,
        },
        "command": "python examples/paper/sect82.py " + " ".join(getattr(a, "argv", ["(API)"])),
        "machine": f"{os.cpu_count()} cores, OMP threads {floes.get_num_threads()}",
        "rank_order_grains": rank_curve(sizes),
        "rank_order_area": rank_curve(areas),
        "broken_history": {
            "time": history["time"][::4],
            "broken_fraction": history["broken_fraction"][::4],
        },
    }
    summary.update(res["numbers"])
    a.out.mkdir(parents=True, exist_ok=True)
    if a.save_final:  # the final floes for a later look (small; not a trajectory)
        np.savez_compressed(
            a.out / "final.npz",
            position=g.position.astype(np.float32),
            radius=g.radius.astype(np.float32),
            labels=fl.labels.astype(np.int32),
        )
    (a.out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    if not a.no_figures:
        figures(a, sim, fl, g, res, summary)
    print(
        f"done at t = {sim.time:.1f} s (last break {last_break:.1f} s, converged {converged}) "
        f"in {wall:.0f} s: {fl.n_floes} floes, largest {sizes[:5].tolist()}, floes > 10 grains "
        f"{summary['floes_over_10']}, largest {summary['largest_fraction']:.1%}, broken "
        f"{summary['broken_fraction']:.1%}, decades {summary['orders_of_magnitude']:.2f} "
        f"(area {summary['orders_of_magnitude_area']:.2f})",
        flush=True,
    )
    return summary


def _loop(
    a, sim, rec, history, n_bonds, start, signalled, samples_per_chunk, steps_per_sample, quiet
):
    """Runs chunk by chunk until no bond broke for `quiet` seconds after the ramp (or a limit)."""
    last_break = 0.0
    converged = False
    stopped = None
    while sim.time < a.t_max - 1e-9:
        if signalled:
            stopped = "signal"
            break
        if a.wall_limit and wallclock.perf_counter() - start > a.wall_limit:
            stopped = "wall limit"
            break
        before = sim.bond_count()
        rec.new_block(sim.time)
        for _ in range(samples_per_chunk):
            sim.run(steps=steps_per_sample)
            rec.read(sim)
        if sim.bond_count() < before:
            last_break = sim.time
            rec.blocks[-1]["broke"] = True
        history["time"].append(sim.time)
        history["broken_fraction"].append(1.0 - sim.bond_count() / max(n_bonds, 1))
        if a.verbose:
            print(
                f"  t = {sim.time:6.1f} s  broken {history['broken_fraction'][-1]:6.1%}  "
                f"({wallclock.perf_counter() - start:.0f} s wall)",
                flush=True,
            )
        if sim.time > a.ramp and sim.time - max(last_break, a.ramp) >= quiet - 1e-9:
            converged = True
            break
    return converged, stopped, last_break


def analyse(a, sim, fl, g, rec, last_break) -> dict:
    """Fig. 14 and the spectra from the quiet blocks at the end of the run."""
    blocks = list(rec.blocks)
    quiet = [b for b in blocks if b["t0"] >= max(last_break, a.ramp) - 1e-9]
    if not quiet:  # the run reached --t-max while bonds still broke: the last blocks
        quiet = blocks[-2:]
    n = sum(b["n"] for b in quiet)
    s = sum(b["s"] for b in quiet)
    s2 = sum(b["s2"] for b in quiet)
    std_w1 = np.sqrt(np.maximum(s2 / n - (s / n) ** 2, 0.0))
    t0, t1 = quiet[0]["t0"], quiet[-1]["t1"]
    size_of = fl.sizes[fl.labels]  # floe size of each grain (grains by id = index)

    bonds = sim.bonds
    intact = np.asarray(bonds.intact, bool)
    bi, bj = np.asarray(bonds.i)[intact], np.asarray(bonds.j)[intact]
    bsize = size_of[bi]
    dw = [np.hypot(*(snap[bi] - snap[bj]).T) for b in quiet for snap in b["snaps"]]
    dw = np.concatenate(dw) if dw else np.zeros(0)
    bsize_all = np.tile(bsize, len(dw) // max(len(bsize), 1)) if len(bsize) else np.zeros(0)

    numbers = {"window_s": [float(t0), float(t1)], "window_samples": int(n)}
    classes = {}
    for lo, hi in SIZE_RANGES:
        m = (bsize_all >= lo) & ((bsize_all <= hi) if hi else True)
        gm = (size_of >= lo) & ((size_of <= hi) if hi else True)
        key = f"{lo}-{hi}" if hi else f">{lo - 1}"
        classes[key] = dw[m]
        numbers[f"domega_median_{key}"] = float(np.median(dw[m])) if m.any() else None
        numbers[f"std_omega1_median_{key}"] = float(np.median(std_w1[gm])) if gm.any() else None
    single = size_of == 1
    numbers["std_omega1_median_1"] = float(np.median(std_w1[single])) if single.any() else None
    numbers["std_omega1_size_spearman"] = spearman(size_of, std_w1)

    # spectra of tilt_1 and omega_1 of the traced grains over the quiet window
    tt = np.asarray(rec.trace_t)
    sel = tt >= t0 - 1e-9
    ids = rec.trace_ids
    big = ids[size_of[ids] == fl.sizes[0]] if fl.sizes[0] > 10 else ids[:0]
    small = ids[size_of[ids] <= 3]
    spectra = {}
    f_force = 1.0 / a.period
    for qty, series in (("tilt1", rec.trace_tilt), ("omega1", rec.trace_w)):
        w = np.asarray(series)[sel]
        for name, members in (("large", big), ("small", small)):
            key = f"spectrum_{qty}_{name}"
            if len(members) == 0 or w.shape[0] < 16:
                numbers[key] = None
                continue
            cols = np.searchsorted(ids, members)
            x = w[:, cols] - w[:, cols].mean(axis=0)
            win = np.hanning(x.shape[0])[:, None]
            p = np.abs(np.fft.rfft(x * win, axis=0)) ** 2
            f = np.fft.rfftfreq(x.shape[0], d=rec.sample)
            df = f[1]
            near = np.abs(f - f_force) <= 1.5 * df
            share = p[near].sum(axis=0) / np.maximum(p[1:].sum(axis=0), 1e-300)
            dom = f[1:][np.argmax(p[1:], axis=0)]
            p_norm = p / np.maximum(p[1:].sum(axis=0), 1e-300)  # each grain's spectrum, unit sum
            p_med = np.median(p_norm, axis=1)
            spectra[(qty, name)] = (f, p_med, len(members))
            numbers[key] = {
                "grains": len(members),
                "floe_sizes": sorted({int(x) for x in size_of[members]})[:10],
                "dominant_frequency_hz_median": float(np.median(dom)),
                "share_dominant_at_forcing": float(np.mean(np.abs(dom - f_force) <= 1.5 * df)),
                "power_share_near_forcing_median": float(np.median(share)),
                "peaks_over_1pc_of_max": int(count_peaks(p_med, 0.01)),
                "resolution_hz": float(df),
            }
    return {
        "std_w1": std_w1,
        "size_of": size_of,
        "classes": classes,
        "spectra": spectra,
        "numbers": numbers,
        "forcing_hz": f_force,
        "trace": (tt, rec),
    }


def spearman(x, y) -> float:
    rx = np.argsort(np.argsort(x)).astype(float)
    ry = np.argsort(np.argsort(y)).astype(float)
    return float(np.corrcoef(rx, ry)[0, 1])


def count_peaks(p, rel) -> int:
    """Local maxima of the mean spectrum above `rel` of its largest value (DC excluded)."""
    q = p[1:]
    top = q.max()
    m = (q[1:-1] > q[:-2]) & (q[1:-1] >= q[2:]) & (q[1:-1] > rel * top)
    return int(np.sum(m))


# ---------------------------------------------------------------------- figures
def _save(fig, path: Path) -> None:
    """PNG quantised to a palette (keeps the repository small)."""
    import io

    from PIL import Image

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=fig.dpi)
    img = Image.open(buf).convert("RGB").quantize(colors=64, method=Image.Quantize.MEDIANCUT)
    img.save(path, optimize=True)


def figures(a, sim, fl, g, res, summary) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle

    title = f"T = {a.period:g} s, {a.quasi3d}, N = {summary['n_grains']}" + (
        f", {a.superpose} waves" if a.superpose > 1 else ""
    )
    # Fig. 12: rank-order statistics
    fig, (a0, a1) = plt.subplots(1, 2, figsize=(8, 3.4), dpi=100)
    v, r = fa.rank_order(fl.sizes)
    a0.loglog(v, r, "k.", ms=3)
    a0.set_xlabel("floe size [grains]")
    a0.set_ylabel("rank")
    v, r = fa.rank_order(fl.areas)
    a1.loglog(v, r, "k.", ms=3)
    a1.axvline(summary["largest_grain_area_m2"], color="k", ls="--", lw=0.8)
    a1.set_xlabel("floe area [m²]")
    fig.suptitle(f"rank-order floe sizes (Fig. 12): {title}", fontsize=9)
    fig.tight_layout()
    _save(fig, a.out / "fig12_rank.png")
    plt.close(fig)

    # Fig. 13: the floe pattern (whole domain and a 2 km fragment)
    lab = fl.labels
    palette = plt.get_cmap("tab20")(np.arange(20))[:, :3]
    colour = palette[(lab * 7) % 20]
    colour[fl.sizes[lab] == 1] = (0.82, 0.82, 0.82)
    pos, rad = g.position, g.radius
    lx, ly = summary["domain_m"]
    side = min(2000.0, lx, ly)
    fig, axes = plt.subplots(
        1, 2, figsize=(9, 4.2), dpi=100, gridspec_kw={"width_ratios": [max(lx / ly, 0.3), 1]}
    )
    for ax, (x0, y0, w, h) in zip(
        axes, ((0, 0, lx, ly), ((lx - side) / 2, (ly - side) / 2, side, side))
    ):
        m = (
            (pos[:, 0] > x0 - R_MAX)
            & (pos[:, 0] < x0 + w + R_MAX)
            & (pos[:, 1] > y0 - R_MAX)
            & (pos[:, 1] < y0 + h + R_MAX)
        )
        disks = [Circle(p, r) for p, r in zip(pos[m], rad[m])]
        ax.add_collection(PatchCollection(disks, facecolor=colour[m], edgecolor="none"))
        ax.set_xlim(x0, x0 + w)
        ax.set_ylim(y0, y0 + h)
        ax.set_aspect("equal")
        ax.set_xlabel("x [m] (waves along +x)")
    axes[0].set_ylabel("y [m]")
    axes[0].set_title("whole domain", fontsize=9)
    axes[1].set_title(f"{side / 1000:.0f} km fragment (lone grains grey)", fontsize=9)
    fig.suptitle(f"floes at t = {sim.time:.0f} s (Fig. 13): {title}", fontsize=9)
    fig.tight_layout()
    _save(fig, a.out / "fig13_floes.png")
    plt.close(fig)

    # Fig. 14: std of omega_1 against floe size; bonded-pair omega differences
    fig, (a0, a1) = plt.subplots(1, 2, figsize=(9, 3.6), dpi=100)
    size_of, std = res["size_of"], res["std_w1"]
    pos_std = std[std > 0]
    if len(pos_std):
        xe = np.unique(np.round(np.geomspace(1, max(size_of.max(), 2) + 1, 25)))
        ye = np.geomspace(pos_std.min(), pos_std.max() * 1.0001, 40)
        h, _, _ = np.histogram2d(size_of, np.clip(std, ye[0], None), bins=(xe, ye))
        col = h.sum(axis=1, keepdims=True)
        hn = np.divide(h, col, out=np.zeros_like(h), where=col > 0)
        a0.pcolormesh(xe, ye, hn.T, cmap="Greys", shading="flat")
        k = np.digitize(size_of, xe) - 1
        med = [np.median(std[k == b]) if np.any(k == b) else np.nan for b in range(len(xe) - 1)]
        a0.plot(np.sqrt(xe[1:] * xe[:-1]), med, "r-", lw=1, label="median")
        a0.legend(fontsize=8)
        a0.set_xscale("log")
        a0.set_yscale("log")
    a0.set_xlabel("floe size [grains]")
    a0.set_ylabel("std of ω₁ (tilt rate along x1) [rad/s]")
    a0.set_title("(a) per-size-bin normalised histogram", fontsize=9)
    for (key, d), c in zip(res["classes"].items(), ("C0", "C1", "C2")):
        d = d[d > 0]
        if len(d) < 10:
            continue
        e = np.geomspace(max(d.min(), 1e-8), d.max() * 1.0001, 40)
        hh, _ = np.histogram(d, bins=e, density=True)
        a1.loglog(
            np.sqrt(e[1:] * e[:-1]),
            hh * np.sqrt(e[1:] * e[:-1]),
            color=c,
            label=f"floes of {key} grains",
        )
    a1.set_xlabel("|ω_i − ω_j| of bonded pairs [rad/s]")
    a1.set_ylabel("normalised density (per log unit)")
    a1.set_title("(b) instantaneous differences", fontsize=9)
    a1.legend(fontsize=8)
    fig.suptitle(
        f"tilt variability (Fig. 14), t = {res['numbers']['window_s'][0]:.0f}–"
        f"{res['numbers']['window_s'][1]:.0f} s: {title}",
        fontsize=9,
    )
    fig.tight_layout()
    _save(fig, a.out / "fig14_omega.png")
    plt.close(fig)

    # spectra (the FFT statement)
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), dpi=100)
    for ax, qty, sym in zip(axes, ("tilt1", "omega1"), ("θ₁", "ω₁")):
        for name, c in (("large", "C0"), ("small", "C3")):
            if (qty, name) not in res["spectra"]:
                continue
            f, p, k = res["spectra"][(qty, name)]
            label = (
                "grains of the largest floe" if name == "large" else "grains of floes of ≤ 3 grains"
            )
            ax.loglog(f[1:], p[1:], color=c, label=f"{label} ({k})")
        ax.axvline(res["forcing_hz"], color="k", ls=":", lw=0.8, label="wave frequency")
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"power of {sym} (median, unit sum per grain)")
        ax.legend(fontsize=7)
    fig.suptitle(
        f"spectra of the grains' tilt and angular velocity, "
        f"t = {res['numbers']['window_s'][0]:.0f}–{res['numbers']['window_s'][1]:.0f} s"
        f": {title}",
        fontsize=9,
    )
    fig.tight_layout()
    _save(fig, a.out / "spectra.png")
    plt.close(fig)


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--period", type=float, default=25.0, help="wave period T [s]")
    ap.add_argument("--grains", type=int, default=30000, help="number of grains (about)")
    ap.add_argument("--out", type=Path, default=Path("out/sect82"))
    ap.add_argument(
        "--aspect",
        type=float,
        default=1.0,
        help="domain extent along the wave / across it (1: a square)",
    )
    ap.add_argument("--quasi3d", choices=("planar", "design", "heave"), default="planar")
    ap.add_argument("--ramp", type=float, default=30.0, help="wave ramp-in time [s] (0: abrupt)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the sample (and of the phases)")
    ap.add_argument("--dt", type=float, default=1.5e-3, help="time step [s]")
    ap.add_argument(
        "--no-check-dt",
        action="store_true",
        help="allow a dt above the stable estimate (which has a safety factor 0.2)",
    )
    ap.add_argument("--amplitude", type=float, default=1.5, help="wave amplitude a [m]")
    ap.add_argument("--thickness", type=float, default=0.5, help="mean bond thickness h_m [m]")
    ap.add_argument("--bond-young", type=float, default=9e9, help="bond elastic modulus E_b [Pa]")
    ap.add_argument("--spread", type=float, default=0.0, help="bond thickness spread delta_h [m]")
    ap.add_argument(
        "--bonds-per-grain",
        type=float,
        default=BONDS_PER_GRAIN,
        help="2 N_b / N of the sample (default the paper's 73 421 / 30 000)",
    )
    ap.add_argument(
        "--max-gap",
        type=float,
        default=None,
        help="bond every pair with a gap below this [m] instead of --bonds-per-grain",
    )
    ap.add_argument(
        "--superpose",
        type=int,
        default=1,
        help="K > 1: K waves of period T, directions over +-30 deg, random phases",
    )
    ap.add_argument("--t-max", type=float, default=400.0, help="longest run [s]")
    ap.add_argument(
        "--quiet-periods",
        type=float,
        default=2.0,
        help="stop when no bond broke for this many periods after the ramp",
    )
    ap.add_argument(
        "--wall-limit",
        type=float,
        default=0.0,
        help="stop after this many seconds of wall time and write the summary "
        "(converged false; 0: none); SIGTERM and Ctrl-C do the same",
    )
    ap.add_argument("--chunk", type=float, default=5.0, help="check for breaks every .. [s]")
    ap.add_argument("--sample", type=float, default=0.1, help="read omega every .. [s]")
    ap.add_argument("--threads", type=int, default=0, help="OpenMP threads (0: as set)")
    ap.add_argument("--no-figures", action="store_true")
    ap.add_argument(
        "--save-final",
        action="store_true",
        help="also write DIR/final.npz: positions, radii and floe labels at the end",
    )
    ap.add_argument("--verbose", action="store_true", help="a line per chunk")
    return ap


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    a = parser().parse_args(argv)
    a.argv = argv
    run(a)


if __name__ == "__main__":
    main()
