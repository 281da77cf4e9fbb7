"""Sect. 8.1 of the paper (Herman 2016): a bonded sample of sea ice under uniaxial compression,
uniaxial tension or shear until terminal failure, at the paper's size (Table 1: N = 7 829 grains,
15 967 bonds) or reduced (--grains 1000).

Table 1 values (docs/model.md §7): radii uniform in [50, 150] m, h = 1.5 m, E = E_b = 6 GPa,
nu = 0.33, mu = 0.7, lambda_b = 0.8, lambda_R = 1, h_m = 1 m, delta_h = 0, lambda_ns = 2.5,
sigma_c,max = tau_max = 1 MPa, sigma_t,max = 0.1 MPa, contact law hertz-disk. The sample is a
square floes.sample.dense_packing bonded with the paper's bonds per grain (2 N_b / N = 4.08: the
N_b = round(N 15967/7829) pairs of smallest gap). Grains whose centres lie within 2 r_max of the
bottom edge are held; those within 2 r_max of the top edge move with v(t) = L0 eps_dot(t), the
strain rate rising linearly from eps_0 to eps_e = 1e-4 1/s over T_run (then held at eps_e).

The reference setting (docs/validation.md, Sect. 8.1) and every candidate of the contact-share
study are options: --bonds elastic | relaxation | retention, --gap (radii shrunk by gap/2 after
the packing, so touching grains are bonded across a gap), --t-run, --eps0 ...

Run:  python examples/paper/sect81.py --mode compression [--grains 7829] --out DIR
Writes DIR/summary.json (peak_stress, failure_time, failure_strain, contact_share_at_peak,
broken_fraction_end, events, the settings), DIR/case.toml + DIR/sample.npz (the case that was run:
`floes run DIR/case.toml` runs the same simulation, without the stop at failure), DIR/series.npz
and the figures DIR/<mode>_*.png. `--write-case DIR` writes only the case (for the study files).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import math
import os
import sys
import time as wallclock
from pathlib import Path

import floes
import numpy as np

R_MIN, R_MAX, H_GRAIN = 50.0, 150.0, 1.5
PAPER_GRAINS, PAPER_BONDS = 7829, 15967
DT0, GAMMA0 = 5e-4, 0.995  # DESIgn's reference: retention 0.995 per step of 5e-4 s
TAU0 = -DT0 / math.log(GAMMA0)  # the same as a relaxation time: 0.0998 s
AREA_FRACTION = 0.841  # of floes.sample.dense_packing for these radii
MODES = ("compression", "tension", "shear")
DIRECTION = {"tension": (0.0, 1.0), "compression": (0.0, -1.0), "shear": (1.0, 0.0)}

# the reference setting (see docs/validation.md, "Sect. 8.1", for the evidence)
REFERENCE = {
    "grains": PAPER_GRAINS,
    "seed": 1,
    "bonds": "elastic",
    "relaxation_time": TAU0,
    "gap": 0.02,
    "t_run": 4.9e5,
    "eps0": 0.0,
    "eps_e": 1e-4,
    "h_m": 1.0,
    "E_b": 6e9,
    "delta_h": 0.0,
    "lambda_ns": 2.5,
    "dt": 5e-3,
    "dt_safety": 0.2,
    "samples_per_100s": 100,
}


# the time series a run records (series.npz), which the summary and the figures read
SERIES = (
    "time",
    "strain",
    "stress",
    "stress_bonds",
    "stress_contacts",
    "broken_fraction",
    "contacts",
)


# ---------------------------------------------------------------------------- the sample
def sample(n_grains: int, seed: int, gap: float):
    """A square dense packing of about n_grains grains; radii shrunk by gap/2 (touching pairs then
    have the gap `gap`). Returns positions, radii, the side [m] and the bonding threshold [m] that
    bonds the paper's number of pairs (the N_b pairs of smallest gap)."""
    mean_area = np.pi * (R_MIN**2 + R_MIN * R_MAX + R_MAX**2) / 3.0
    side = float(np.sqrt(n_grains * mean_area / AREA_FRACTION))
    pos, rad = floes.sample.dense_packing(size=(side, side), radius=(R_MIN, R_MAX), seed=seed)
    rad = rad - 0.5 * gap
    from scipy.spatial import cKDTree

    pairs = cKDTree(pos).query_pairs(2 * R_MAX + gap + 10.0, output_type="ndarray")
    g = (
        np.linalg.norm(pos[pairs[:, 0]] - pos[pairs[:, 1]], axis=1)
        - rad[pairs[:, 0]]
        - rad[pairs[:, 1]]
    )
    g.sort()
    nb = round(len(rad) * PAPER_BONDS / PAPER_GRAINS)
    max_gap = 0.5 * (g[nb - 1] + g[nb])
    return pos, rad, side, float(max_gap)


def bond_table(s: dict) -> str:
    if s["bonds"] == "elastic":
        relax = "retention = 1.0                # elastic bonds"
    elif s["bonds"] == "relaxation":
        relax = f"relaxation_time = {s['relaxation_time']!r}   # [s] Maxwell bonds"
    elif s["bonds"] == "retention":  # DESIgn's per-step retention at the run's own dt
        relax = f"retention = {GAMMA0!r}          # per step of this dt"
    else:
        raise ValueError(f"bonds = {s['bonds']!r}; allowed: elastic, relaxation, retention")
    return f"""[bond_types.ice]                 # Table 1
width_ratio = 1.0
length_ratio = 0.8
young = {s["E_b"]!r}               # E_b [Pa]
stiffness_ratio = {s["lambda_ns"]!r}     # lambda_ns
tensile_strength = 1e5
compressive_strength = 1e6
shear_strength = 1e6
thickness = {s["h_m"]!r}            # h_m [m]
thickness_spread = {s["delta_h"]!r}     # delta_h [m]
{relax}
"""


def ramp_velocity(s: dict, L0: float) -> tuple:
    dx, dy = DIRECTION[s["mode"]]
    v0, v1 = L0 * s["eps0"], L0 * s["eps_e"]
    return (v0 * dx + 0.0, v0 * dy + 0.0), (v1 * dx + 0.0, v1 * dy + 0.0)  # + 0.0: no -0.0


def case_text(
    s: dict,
    sample_name: str,
    side: float,
    max_gap: float,
    L0: float,
    t_end: float,
    output_every: int,
) -> str:
    (a0, a1), (b0, b1) = ramp_velocity(s, L0)
    band = 2.0 * R_MAX
    return f"""# Sect. 8.1 of the paper, {s["mode"]}: written by examples/paper/sect81.py
# {json.dumps({k: s[k] for k in sorted(s)})}
[simulation]
dt = {s["dt"]!r}
dt_safety = {s["dt_safety"]!r}
contact = "hertz-disk"
seed = {s["seed"]}

[materials.ice]
density = 910.0
young = 6e9
poisson = 0.33
friction = 0.7
restitution = 0.5

[[grains]]
material = "ice"
thickness = {H_GRAIN}
[grains.file]
path = "{sample_name}"

{bond_table(s)}
[[bond_neighbours]]
max_gap = {max_gap!r}   # [m]: bonds the paper's 2 N_b / N = 4.08 pairs of smallest gap
bond_type = "ice"

[[prescribe_motion]]
name = "bottom"
band = {{axis = "y", below = {band!r}}}
velocity = [0.0, 0.0]

[[prescribe_motion]]
name = "top"
band = {{axis = "y", above = {side - band!r}}}
velocity = {{start = [{a0!r}, {a1!r}], end = [{b0!r}, {b1!r}], t0 = 0.0, t1 = {s["t_run"]!r}}}   # L0 eps_dot, L0 = {L0!r} m

[run]
time = {t_end!r}

[output]
every = {output_every}
fields = ["position"]
"""


def prepare(
    s: dict,
    out: Path,
    t_end: float | None = None,
    sample_name: str | None = None,
    case_name: str = "case.toml",
    output_interval: float | None = None,
):
    """Writes out/sample.npz (or sample_name) and out/case.toml (or case_name) for the settings s;
    returns the case path and the geometry."""
    out.mkdir(parents=True, exist_ok=True)
    pos, rad, side, max_gap = sample(s["grains"], s["seed"], s["gap"])
    name = sample_name or "sample.npz"
    np.savez_compressed(out / name, position=pos, radius=rad)
    band = 2.0 * R_MAX
    L0 = float(np.mean(pos[pos[:, 1] > side - band, 1]) - np.mean(pos[pos[:, 1] < band, 1]))
    if t_end is None:
        t_end = expected_end(s)
    every = max(1, round((output_interval or 100.0 / s["samples_per_100s"]) / s["dt"]))
    path = out / case_name
    path.write_text(case_text(s, name, side, max_gap, L0, t_end, every))
    return path, {"side": side, "L0": L0, "max_gap": max_gap, "section": side * H_GRAIN}


def expected_end(s: dict) -> float:
    """A run length that passes the terminal failure: the time at which the strain reaches
    twice the failure strain measured at reduced size with the reference setting (compression
    7e-5, tension 1e-5, shear 5e-5)."""
    eps = 2.0 * {"compression": 7e-5, "tension": 1e-5, "shear": 5e-5}[s["mode"]]
    return time_at_strain(s, eps)


def strain_at(s: dict, t):
    """The imposed (engineering) strain at t: the integral of the ramped strain rate."""
    t = np.asarray(t, dtype=float)
    T, e0, e1 = s["t_run"], s["eps0"], s["eps_e"]
    tt = np.minimum(t, T)
    return e0 * tt + (e1 - e0) * tt**2 / (2 * T) + e1 * np.maximum(t - T, 0.0)


def time_at_strain(s: dict, eps: float) -> float:
    lo, hi = 0.0, 1.0
    while strain_at(s, hi) < eps:
        hi *= 2.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if strain_at(s, mid) < eps else (lo, mid)
    return hi


STUDY_GRAINS, STUDY_T_RUN = 300, 4.9e4
STUDY_T_END = {"compression": 300.0, "shear": 350.0, "tension": 150.0}


def write_study_cases(folder: Path, grains: int = STUDY_GRAINS, t_run: float = STUDY_T_RUN) -> list:
    """The base cases of the study files examples/paper/sect81_<mode>_<parameter>.toml: the
    reference setting on 300 grains with T_run = 4.9e4 s, a frame every second, one sample file.

    Another size or ramp (`grains`, `t_run`): the base cases for them, and beside them a copy of
    every study file (the same parameters and values), so that `floes sweep FOLDER/<study>.toml`
    runs that study on them. The run lengths scale with sqrt(t_run / 4.9e4 s), so that every
    point reaches the same imposed strain as on 300 grains."""
    folder = Path(folder)
    scale = math.sqrt(t_run / STUDY_T_RUN)
    paths, eps0_studies = [], {}
    for mode in MODES:
        s = dict(REFERENCE, mode=mode, grains=grains, t_run=t_run)
        t_end = round(STUDY_T_END[mode] * scale)
        path, geo = prepare(
            s,
            folder,
            t_end=t_end,
            sample_name=f"sect81_sample_{grains}.npz",
            case_name=f"sect81_case_{mode}.toml",
            output_interval=1.0,
        )
        paths.append(path)
        eps0_studies[f"sect81_{mode}_eps0.toml"] = eps0_study(s, geo["L0"], t_end)
    here = Path(__file__).resolve().parent
    if folder.resolve() != here:
        for study in sorted(here.glob("sect81_*_*.toml")):
            if study.name.startswith("sect81_case_"):
                continue
            text = study.read_text()
            if study.name in eps0_studies:  # the velocities and run lengths are the sample's
                head, _, _ = text.partition("[study.parameters]")
                text = head + eps0_studies[study.name]
            metrics = os.path.relpath(here / "sect81_metrics.py", folder.resolve())
            text = text.replace('"sect81_metrics.py:', f'"{Path(metrics).as_posix()}:')
            note = (
                f"# A copy of examples/paper/{study.name} for the base case beside it: {grains} "
                f"grains, T_run = {t_run:g} s\n# (written by sect81.py --write-study-cases "
                f"{folder} --study-grains {grains} --study-t-run {t_run:g}).\n"
            )
            (folder / study.name).write_text(note + text)
            paths.append(folder / study.name)
    return paths


STUDY_EPS0 = (0.0, 1e-6, 1e-4)  # [1/s] the initial strain rates of the eps0 studies


def eps0_study(s: dict, L0: float, t_end: float) -> str:
    """The [study.parameters] and [study.metrics] of an eps0 study for the settings s: the top
    band's velocity ramp L0 eps_dot from eps_0 (each of STUDY_EPS0) to eps_e over T_run, each
    run as long as it takes to reach the strain the reference (eps_0 = 0) reaches at t_end, with
    about 300 frames."""
    target = float(strain_at(s, t_end))
    d = DIRECTION[s["mode"]]
    vel, times, every = [], [], []
    for e0 in STUDY_EPS0:
        se = dict(s, eps0=e0)
        t = t_end if e0 == 0.0 else round(time_at_strain(se, target), 1)
        v0, v1 = L0 * e0, L0 * s["eps_e"]
        vel.append(
            f"    {{start = [{v0 * d[0]!r}, {v0 * d[1]!r}], end = [{v1 * d[0]!r}, {v1 * d[1]!r}], "
            f"t0 = 0.0, t1 = {s['t_run']!r}}},"
        )
        times.append(float(t))
        every.append(round(1.0 / s["dt"]) if e0 == 0.0 else max(1, round(t / s["dt"] / 300)))
    return (
        "[study.parameters]\n"
        '"prescribe_motion[1].velocity" = [\n' + "\n".join(vel) + "\n]\n"
        f'"run.time" = {times!r}   # [s]\n'
        f'"output.every" = {every!r}\n\n'
        "[study.metrics]\n"
        'extra = ["sect81_metrics.py:sect81"]\n'
    )


# ---------------------------------------------------------------------------- the analysis
def component(mode: str, sig):
    """The loaded component of stress tensors (..., 2, 2), compression positive: sigma_yy under
    compression, -sigma_yy under tension, |sigma_xy| under shear."""
    sig = np.asarray(sig)
    return {
        "compression": sig[..., 1, 1],
        "tension": -sig[..., 1, 1],
        "shear": np.abs(sig[..., 0, 1]),
    }[mode]


def count_events(
    failure_times,
    n_bonds: int,
    t_ref: float,
    t_end: float,
    bin_frac: float = 0.02,
    min_rate: float = 0.25,
    min_size: float = 0.01,
) -> int:
    """Breaking avalanches (the paper's "events", Figs. 8-9). The failure times are binned at
    w = bin_frac * t_ref (t_ref: the failure time); a bin is active when its breaking rate is at
    least min_rate * n_bonds / t_ref (a quarter of the bonds per failure time, i.e. 0.5 % of the
    bonds per bin); an event is a run of active bins, interrupted by at most one quiet bin, that
    breaks at least min_size * n_bonds bonds (1 %: the steps of the full-size shear break 1.3-2 %
    each)."""
    t = np.asarray(failure_times, dtype=float)
    if t.size == 0 or not (t_ref > 0):
        return 0
    w = bin_frac * t_ref
    nbin = max(1, math.ceil(t_end / w) + 1)
    counts, _ = np.histogram(t, bins=nbin, range=(0.0, nbin * w))
    active = counts >= max(1.0, min_rate * n_bonds / t_ref * w)
    events, size, quiet = 0, 0, 0
    for c, a in zip(counts, active):
        if a:
            size += c
            quiet = 0
        elif size:
            quiet += 1
            size += c
            if quiet > 1:
                events += size >= min_size * n_bonds
                size, quiet = 0, 0
    events += size >= min_size * n_bonds
    return int(events)


def summarize(
    s: dict,
    time,
    stress,
    stress_bonds,
    stress_contacts,
    broken_fraction,
    failure_times,
    n_bonds: int,
) -> dict:
    """The numbers of summary.json from the time series (stress = the reaction on the top band
    over the loaded section [Pa]; stress_bonds/contacts: the loaded component of the
    volume-averaged Love-Weber stress by source)."""
    time, stress = np.asarray(time), np.asarray(stress)
    sb, sc = np.asarray(stress_bonds), np.asarray(stress_contacts)
    k = int(np.argmax(stress))
    peak = float(stress[k])
    after = np.flatnonzero((np.arange(len(time)) > k) & (stress < 0.5 * peak))
    t_fail = float(time[after[0]]) if after.size else math.nan
    denom = abs(sb[k]) + abs(sc[k])
    eps = strain_at(s, time)

    def secant(frac):  # stress over strain where the stress first reaches frac * peak
        i = int(np.argmax(stress >= frac * peak))
        return float(stress[i] / eps[i]) if eps[i] > 0 else math.nan

    t_end = float(time[-1])
    ref_t = t_fail if np.isfinite(t_fail) else t_end
    return {
        "peak_stress": peak,
        "peak_time": float(time[k]),
        "peak_strain": float(strain_at(s, time[k])),
        "failure_time": t_fail,
        "failure_strain": float(strain_at(s, t_fail)) if np.isfinite(t_fail) else math.nan,
        "contact_share_at_peak": float(abs(sc[k]) / denom) if denom > 0 else math.nan,
        "peak_stress_bonds": float(np.max(sb)),
        "peak_stress_contacts": float(np.max(sc)),
        "peak_stress_love_weber": float(np.max(sb + sc)),
        "secant_modulus": secant(0.5),
        "linearity": secant(0.5) / secant(0.25) if secant(0.25) > 0 else math.nan,
        "broken_fraction_at_peak": float(broken_fraction[k]),
        "broken_fraction_at_half_peak": float(
            np.asarray(broken_fraction)[np.argmax(stress >= 0.5 * peak)]
        ),
        "broken_fraction_end": float(broken_fraction[-1]),
        "events": count_events(failure_times, n_bonds, ref_t, t_end),
        "t_end": t_end,
    }


# ---------------------------------------------------------------------------- the run
def run(
    s: dict,
    out: Path,
    quiet: bool = False,
    stop_after: float = 0.1,
    t_end: float | None = None,
    until_end: bool = False,
    figures: bool = True,
    wall_limit: float | None = None,
) -> dict:
    """Runs the case of settings s until shortly after the terminal failure (the stress below half
    its peak, then stop_after * that time more), the end of the case or wall_limit seconds of
    wall time (or SIGTERM), whichever comes first; writes the summary and the figures to out."""
    import signal

    stop = {"signal": None, "by": None}

    def _on_term(signum, frame):
        stop["signal"] = signum

    old_handler = signal.signal(signal.SIGTERM, _on_term)
    case_path, geo = prepare(s, out, t_end=t_end)
    case = floes.Case.from_toml(case_path)
    sim = case.build()
    n_bonds = sim.bond_count()
    top = (
        np.asarray(sim.group_labels["top"])
        if hasattr(sim, "group_labels") and "top" in (sim.group_labels or {})
        else None
    )
    if top is None:
        y = sim.grains.position[:, 1]
        top = np.flatnonzero(y > geo["side"] - 2 * R_MAX)
    dx, dy = DIRECTION[s["mode"]]
    volume = np.pi * sim.grains.radius**2 * sim.grains.thickness
    t_end = case.run.time
    chunk = max(1, round(100.0 / s["samples_per_100s"] / s["dt"]))
    rec = {k: [] for k in SERIES}
    t0 = wallclock.time()
    failed_at = None
    while sim.time < t_end - 0.5 * s["dt"]:
        sim.run(steps=chunk)
        t = sim.time
        f = sim.group_force(top)
        stress = -(f[0] * dx + f[1] * dy) / geo["section"]
        parts = [
            float(
                np.sum(component(s["mode"], sim.grain_stress(source=src)) * volume) / np.sum(volume)
            )
            for src in ("bonds", "contacts")
        ]
        rec["time"].append(t)
        rec["strain"].append(float(strain_at(s, t)))
        rec["stress"].append(stress)
        rec["stress_bonds"].append(parts[0])
        rec["stress_contacts"].append(parts[1])
        rec["broken_fraction"].append(1.0 - sim.bond_count() / n_bonds)
        rec["contacts"].append(sim.contact_count())
        if not quiet and len(rec["time"]) % 25 == 0:
            print(
                f"  t = {t:7.1f} s  stress = {stress / 1e3:9.2f} kPa  bonds {parts[0] / 1e3:8.2f}"
                f"  contacts {parts[1] / 1e3:8.2f} kPa  broken = {100 * rec['broken_fraction'][-1]:5.2f} %"
                f"  ({wallclock.time() - t0:.0f} s)",
                flush=True,
            )
        peak = max(rec["stress"])
        if (
            failed_at is None
            and peak > 0
            and stress < 0.5 * peak
            and rec["broken_fraction"][-1] > 0.005
        ):
            failed_at = t
        if failed_at is not None and t >= failed_at * (1.0 + stop_after) and not until_end:
            break
        if stop["signal"] is not None or (
            wall_limit is not None and wallclock.time() - t0 > wall_limit
        ):
            stop["by"] = "SIGTERM" if stop["signal"] is not None else "wall limit"
            if not quiet:
                print(f"  stopped at t = {t:.1f} s (wall limit or SIGTERM)", flush=True)
            break
    signal.signal(signal.SIGTERM, old_handler)
    wall = wallclock.time() - t0
    series = {k: np.asarray(v) for k, v in rec.items()}
    fails = sim.failures
    ftimes = np.asarray(fails["time"]) if len(fails) else np.zeros(0)
    summ = summarize(
        s,
        series["time"],
        series["stress"],
        series["stress_bonds"],
        series["stress_contacts"],
        series["broken_fraction"],
        ftimes,
        n_bonds,
    )
    summ.update(
        mode=s["mode"],
        n_grains=int(sim.n_grains),
        n_bonds=int(n_bonds),
        bonds_per_grain=2.0 * n_bonds / sim.n_grains,
        side=geo["side"],
        L0=geo["L0"],
        bond_max_gap=geo["max_gap"],
        steps=int(sim.step),
        wall_s=wall,
        grain_steps_per_s=sim.n_grains * sim.step / wall,
        threads=floes.get_num_threads() if hasattr(floes, "get_num_threads") else None,
        contacts_initial=int(rec["contacts"][0]) if rec["contacts"] else None,
        stopped_by=stop["by"],
        settings=s,
    )
    (out / "summary.json").write_text(json.dumps(summ, indent=2, default=float) + "\n")
    g = sim.grains
    final = {
        "position": g.position,
        "radius": g.radius,
        "bond_i": sim.bonds["i"],
        "bond_j": sim.bonds["j"],
        "intact": sim.bonds["intact"],
        "failure_times": ftimes,
        "failure_mode": np.asarray(fails["mode"]) if len(fails) else np.zeros(0, int),
    }
    for src in ("all", "bonds", "contacts"):
        final[f"grain_stress_{src}"] = sim.grain_stress(source=src)
    np.savez_compressed(out / "series.npz", **series, **final)
    if not quiet:
        print(
            f"{s['mode']}: {sim.n_grains} grains, {n_bonds} bonds ({summ['bonds_per_grain']:.2f} per grain), "
            f"{sim.step} steps in {wall:.0f} s; peak {summ['peak_stress'] / 1e3:.1f} kPa at "
            f"{summ['peak_time']:.0f} s, failure at {summ['failure_time']:.0f} s "
            f"(strain {summ['failure_strain']:.3g}), contact share {summ['contact_share_at_peak']:.3f}, "
            f"broken {100 * summ['broken_fraction_end']:.1f} %, events {summ['events']}",
            flush=True,
        )
    if figures:
        plot(s["mode"], series, final, summ, out)
    return summ


# ---------------------------------------------------------------------------- the figures
def _save(fig, path: Path, dpi: int, limit: int = 150_000) -> None:
    """Saves a figure; a PNG over `limit` bytes is quantised to 128 colours (the figures are
    committed: docs/validation.md)."""
    fig.savefig(path, dpi=dpi)
    if path.stat().st_size > limit:
        from PIL import Image

        with Image.open(path) as im:
            im.convert("RGB").quantize(colors=128).save(path, optimize=True)


def plot(mode: str, series: dict, final: dict, summ: dict, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import EllipseCollection, LineCollection

    t = series["time"]
    # Figs. 6-9: stress against time by source; broken fraction and breaking rate; stress vs broken
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.6))
    ax[0].plot(t, series["stress"] / 1e3, "k", label="total (reaction / section)")
    ax[0].plot(t, series["stress_bonds"] / 1e3, "b", lw=0.9, label="bonds (Love-Weber)")
    ax[0].plot(t, series["stress_contacts"] / 1e3, "r", lw=0.9, label="contacts (Love-Weber)")
    ax[0].set_xlabel("time [s]")
    ax[0].set_ylabel("stress [kPa]")
    ax[0].legend(fontsize=7)
    ax[0].set_title(f"{mode}: stress (Figs. 6-7)", fontsize=9)
    ax[1].plot(t, 100 * series["broken_fraction"], "k")
    ax[1].set_xlabel("time [s]")
    ax[1].set_ylabel("broken bonds [%]")
    ft = final["failure_times"]
    if ft.size:
        w = max(t[-1] / 200, 1.0)
        h, e = np.histogram(ft, bins=np.arange(0, t[-1] + w, w))
        tw = ax[1].twinx()
        tw.semilogy(0.5 * (e[1:] + e[:-1]), np.where(h > 0, h / w, np.nan), "r.", ms=3)
        tw.set_ylabel("breaking rate [1/s]", color="r")
    ax[1].set_title(
        f"broken fraction, breaking rate (Figs. 8-9a); events = {summ['events']}", fontsize=9
    )
    ax[2].plot(100 * series["broken_fraction"], series["stress"] / 1e3, "k.-", ms=2, lw=0.5)
    ax[2].set_xlabel("broken bonds [%]")
    ax[2].set_ylabel("stress [kPa]")
    ax[2].set_title("stress against broken fraction (Figs. 8-9b)", fontsize=9)
    fig.tight_layout()
    _save(fig, out / f"{mode}_stress.png", 80)
    plt.close(fig)

    pos, rad = final["position"], final["radius"]
    bi, bj, intact = final["bond_i"], final["bond_j"], final["intact"]

    def disks(ax, values=None, cmap="RdBu_r", vmax=None, label=""):
        kw = {"units": "xy", "offsets": pos, "offset_transform": ax.transData, "linewidths": 0.1}
        if values is None:
            c = EllipseCollection(2 * rad, 2 * rad, 0.0, facecolors="0.85", edgecolors="0.6", **kw)
        else:
            c = EllipseCollection(2 * rad, 2 * rad, 0.0, cmap=cmap, edgecolors="none", **kw)
            c.set_array(values)
            c.set_clim(-vmax if cmap == "RdBu_r" else 0.0, vmax)
            plt.colorbar(c, ax=ax, shrink=0.8, label=label)
        ax.add_collection(c)
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_xticks([])
        ax.set_yticks([])

    # Fig. 5: the damage pattern, intact bonds drawn
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    disks(ax)
    segs = np.stack([pos[bi], pos[bj]], axis=1)
    ax.add_collection(LineCollection(segs[intact], colors="0.25", linewidths=0.4))
    ax.set_title(f"{mode}: intact bonds at t = {t[-1]:.0f} s (Fig. 5)", fontsize=9)
    fig.tight_layout()
    _save(fig, out / f"{mode}_damage.png", 90)
    plt.close(fig)

    # Fig. 10: per-grain normal stress (mean of the principal stresses, compression > 0)
    sig = final["grain_stress_all"]
    normal = 0.5 * (sig[:, 0, 0] + sig[:, 1, 1])
    fig, ax = plt.subplots(figsize=(6, 5.2))
    disks(
        ax, normal, vmax=float(np.percentile(np.abs(normal), 98)) or 1.0, label="normal stress [Pa]"
    )
    ax.set_title(f"{mode}: per-grain normal stress, t = {t[-1]:.0f} s (Fig. 10)", fontsize=9)
    fig.tight_layout()
    _save(fig, out / f"{mode}_normal_stress.png", 80)
    plt.close(fig)

    # Fig. 11: per-grain shear stress sigma_xy from bonds and from contacts, apart
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.8))
    for a, src in zip(ax, ("bonds", "contacts")):
        sxy = final[f"grain_stress_{src}"][:, 0, 1]
        disks(a, sxy, vmax=float(np.percentile(np.abs(sxy), 98)) or 1.0, label="shear stress [Pa]")
        a.set_title(f"{mode}: shear stress from {src}, t = {t[-1]:.0f} s (Fig. 11)", fontsize=9)
    fig.tight_layout()
    _save(fig, out / f"{mode}_shear_stress.png", 80)
    plt.close(fig)


def resummarize(out: Path, figures: bool = True) -> dict:
    """Recomputes out/summary.json's numbers from out/series.npz with this summarize (the run's
    sample, steps and wall time are kept) and redraws the figures."""
    old = json.loads((out / "summary.json").read_text())
    s = old["settings"]
    z = dict(np.load(out / "series.npz"))
    summ = summarize(
        s,
        z["time"],
        z["stress"],
        z["stress_bonds"],
        z["stress_contacts"],
        z["broken_fraction"],
        z["failure_times"],
        old["n_bonds"],
    )
    old.update(summ)
    (out / "summary.json").write_text(json.dumps(old, indent=2, default=float) + "\n")
    if figures:
        series = {k: z[k] for k in SERIES}
        plot(s["mode"], series, z, old, out)
    return old


# ---------------------------------------------------------------------------- the studies
def study_report(folders, out: Path) -> str:
    """For each `floes sweep` output folder of a Sect. 8.1 study: the metrics of every finished
    point, recomputed from its out.h5 (sect81_metrics.sect81), as a Markdown table, and a figure of
    the bonds' stress against time and the broken fraction against time, a line per point
    (Figs. 6-9). Returns the Markdown."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas as pd

    sys.modules.setdefault("sect81", sys.modules[__name__])
    spec = importlib.util.spec_from_file_location(
        "sect81_metrics", Path(__file__).with_name("sect81_metrics.py")
    )
    metrics = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(metrics)
    out.mkdir(parents=True, exist_ok=True)
    md = []
    for folder in map(Path, folders):
        table = pd.read_csv(folder / "results.csv")
        params = [c for c in table.columns if "." in c or "[" in c]  # the key paths
        fig, ax = plt.subplots(1, 2, figsize=(10, 3.4))
        rows, damage = [], []
        for _, row in table.iterrows():
            if row["status"] != "done":
                continue
            traj = floes.load(folder / "runs" / row["key"] / "out.h5")
            m = metrics.sect81(traj)
            s, _ = metrics.settings_of(traj)
            label = ", ".join(x for x in (_short(p, row[p], s) for p in params) if x)
            sb = component(s["mode"], traj.observables["stress_bonds"])
            ax[0].plot(traj.time, sb / 1e3, lw=0.9, label=label)
            ax[1].plot(
                traj.time,
                100 * np.asarray(traj.observables["broken_fraction"]),
                lw=0.9,
                label=label,
            )
            modes = np.asarray(traj.failures["mode"]) if len(traj.failures) else np.zeros(0, int)
            m["tension_failures"] = float(np.mean(modes == 1)) if modes.size else math.nan
            m["shear_failures"] = float(np.mean(modes == 3)) if modes.size else math.nan
            rows.append((label, m, row["wall_s"]))
            k = traj.index(time=float(traj.time[-1]))
            bonds = traj.bonds_at(k)
            damage.append(
                (
                    label,
                    np.asarray(traj.position[k]),
                    np.asarray(traj.radius),
                    np.asarray(bonds["i"]),
                    np.asarray(bonds["j"]),
                )
            )
        mode = s["mode"] if rows else "?"
        ax[0].set_xlabel("time [s]")
        ax[0].set_ylabel(("|shear|" if mode == "shear" else "normal") + " stress, bonds [kPa]")
        ax[1].set_xlabel("time [s]")
        ax[1].set_ylabel("broken bonds [%]")
        ax[0].legend(fontsize=7)
        fig.suptitle(f"{folder.name} (Figs. {'7, 9' if mode == 'shear' else '6, 8'})", fontsize=9)
        fig.tight_layout()
        _save(fig, out / f"{folder.name}.png", dpi=75)
        plt.close(fig)
        if damage:  # Fig. 5: the intact bonds at the end of each point
            from matplotlib.collections import LineCollection

            fig, axs = plt.subplots(1, len(damage), figsize=(3.2 * len(damage), 3.4))
            for a, (label, pos, rad, bi, bj) in zip(np.atleast_1d(axs), damage):
                a.add_collection(
                    LineCollection(
                        np.stack([pos[bi], pos[bj]], axis=1), colors="0.2", linewidths=0.5
                    )
                )
                a.set_xlim(pos[:, 0].min() - 150, pos[:, 0].max() + 150)
                a.set_ylim(pos[:, 1].min() - 150, pos[:, 1].max() + 150)
                a.set_aspect("equal")
                a.set_xticks([])
                a.set_yticks([])
                a.set_title(label, fontsize=8)
            fig.suptitle(f"{folder.name}: intact bonds at the end (Fig. 5)", fontsize=9)
            fig.tight_layout()
            _save(fig, out / f"{folder.name}_damage.png", dpi=70)
            plt.close(fig)
        md.append(f"\n**{folder.name}** ({len(rows)} points)\n")
        md.append(
            "| point | peak stress [kPa] | secant modulus [GPa] | peak strain | failure time [s] | "
            "contact share | broken at half peak | broken at end | events | tension / shear failures | wall [s] |"
        )
        md.append("|---|---|---|---|---|---|---|---|---|---|---|")
        for label, m, wall in rows:
            md.append(
                f"| {label} | {m['peak_stress'] / 1e3:.1f} | {m['secant_modulus'] / 1e9:.2f} | "
                f"{m['peak_strain']:.2e} | {m['failure_time']:.1f} | {m['contact_share_at_peak']:.3f} | "
                f"{100 * m['broken_fraction_at_half_peak']:.1f} % | {100 * m['broken_fraction_end']:.0f} % | "
                f"{m['events']:.0f} | {100 * m['tension_failures']:.0f} / {100 * m['shear_failures']:.0f} % | "
                f"{wall:.0f} |"
            )
    text = "\n".join(md) + "\n"
    (out / "studies.md").write_text(text)
    return text


def _short(param: str, value, s: dict) -> str:
    names = {
        "bond_types.ice.thickness": "h_m",
        "bond_types.ice.young": "E_b",
        "bond_types.ice.thickness_spread": "delta_h",
        "bond_types.ice.stiffness_ratio": "lambda_ns",
        "run.time": None,
        "output.every": None,
    }
    if param.startswith("prescribe_motion"):
        return f"eps_0 = {s['eps0']:.3g} 1/s"
    name = names.get(param, param)
    if name is None:
        return ""
    return f"{name} = {float(value):.3g}"


# ---------------------------------------------------------------------------- the command line
def settings_from_args(a) -> dict:
    s = dict(REFERENCE)
    s.update(
        mode=a.mode,
        grains=a.grains,
        seed=a.seed,
        bonds=a.bonds,
        gap=a.gap,
        t_run=a.t_run,
        eps0=a.eps0,
        eps_e=a.eps_e,
        h_m=a.h_m,
        E_b=a.E_b,
        delta_h=a.delta_h,
        lambda_ns=a.lambda_ns,
    )
    if a.relaxation_time is not None:
        s["relaxation_time"] = a.relaxation_time
    if a.dt is not None:
        s["dt"] = a.dt
    if a.dt_safety is not None:
        s["dt_safety"] = a.dt_safety
    return s


def main(argv=None):
    R = REFERENCE
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--mode", choices=MODES, default="compression")
    p.add_argument(
        "--grains",
        type=int,
        default=R["grains"],
        help="about this many grains (default 7829, Table 1)",
    )
    p.add_argument("--seed", type=int, default=R["seed"])
    p.add_argument(
        "--bonds",
        choices=["elastic", "relaxation", "retention"],
        default=R["bonds"],
        help="elastic (retention 1); relaxation: Maxwell bonds of --relaxation-time; "
        "retention: 0.995 per step of the run's dt (DESIgn)",
    )
    p.add_argument(
        "--relaxation-time",
        type=float,
        default=None,
        help=f"tau_b [s] for --bonds relaxation (default {TAU0:.4g} s = 0.995 per 5e-4 s)",
    )
    p.add_argument(
        "--gap", type=float, default=R["gap"], help="radii shrunk by gap/2 after the packing [m]"
    )
    p.add_argument(
        "--t-run", type=float, default=R["t_run"], help="duration of the strain-rate ramp T_run [s]"
    )
    p.add_argument("--eps0", type=float, default=R["eps0"], help="initial strain rate [1/s]")
    p.add_argument("--eps-e", type=float, default=R["eps_e"], help="final strain rate [1/s]")
    p.add_argument("--h-m", type=float, default=R["h_m"], help="mean bond thickness [m]")
    p.add_argument("--E-b", type=float, default=R["E_b"], help="bond Young modulus [Pa]")
    p.add_argument(
        "--delta-h",
        type=float,
        default=R["delta_h"],
        help="width of the bond thickness distribution [m]",
    )
    p.add_argument("--lambda-ns", type=float, default=R["lambda_ns"], help="k_n / k_t")
    p.add_argument("--dt", type=float, default=None, help=f"time step [s] (default {R['dt']})")
    p.add_argument(
        "--dt-safety",
        type=float,
        default=None,
        help="safety factor of the stable time step check (docs/contacts.md; default 0.2)",
    )
    p.add_argument("--threads", type=int, default=None)
    p.add_argument(
        "--write-case", action="store_true", help="write DIR/case.toml and its sample only"
    )
    p.add_argument(
        "--t-end",
        type=float,
        default=None,
        help="run length [s] (default: twice the failure strain measured at reduced size)",
    )
    p.add_argument(
        "--until-end",
        action="store_true",
        help="run to --t-end instead of stopping shortly after the terminal failure",
    )
    p.add_argument(
        "--write-study-cases",
        type=Path,
        default=None,
        metavar="FOLDER",
        help="write the study files' base cases sect81_case_<mode>.toml (300 grains) to FOLDER",
    )
    p.add_argument(
        "--study-grains",
        type=int,
        default=STUDY_GRAINS,
        help="with --write-study-cases: grains of the base cases (another FOLDER than "
        "examples/paper also gets a copy of every study file)",
    )
    p.add_argument(
        "--study-t-run",
        type=float,
        default=STUDY_T_RUN,
        help="with --write-study-cases: the ramp T_run of the base cases [s] (the reference: 4.9e5)",
    )
    p.add_argument(
        "--wall-limit",
        type=float,
        default=None,
        help="stop after this many seconds of wall time [s], writing the summary and figures",
    )
    p.add_argument(
        "--study-report",
        type=Path,
        nargs="+",
        default=None,
        metavar="SWEEP_DIR",
        help="tables and figures of finished `floes sweep` folders of the study files, to --out",
    )
    p.add_argument(
        "--resummarize",
        action="store_true",
        help="recompute DIR/summary.json from DIR/series.npz and redraw the figures",
    )
    p.add_argument("--no-figures", action="store_true", help="write no figures")
    p.add_argument("--out", type=Path, default=None, help="output folder (required to run)")
    a = p.parse_args(argv)
    if a.threads:
        floes.set_num_threads(a.threads)
    if a.write_study_cases:
        for path in write_study_cases(a.write_study_cases, a.study_grains, a.study_t_run):
            print(path)
        return 0
    if a.out is None:
        p.error("--out DIR is required")
    if a.resummarize:
        resummarize(a.out, figures=not a.no_figures)
        return 0
    if a.study_report:
        print(study_report(a.study_report, a.out))
        return 0
    s = settings_from_args(a)
    if a.write_case:
        path, _ = prepare(s, a.out, t_end=a.t_end)
        print(path)
        return 0
    run(
        s,
        a.out,
        t_end=a.t_end,
        until_end=a.until_end,
        figures=not a.no_figures,
        wall_limit=a.wall_limit,
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
