"""Sect. 8.1 of the paper, reduced: a bonded sample of sea ice under uniaxial tension,
uniaxial compression or shear until terminal failure.

Table 1 values (docs/model.md §7): radii uniform in [50, 150] m, h = 1.5 m, E = E_b = 6 GPa,
nu = 0.33, mu = 0.7, lambda_b = 0.8, lambda_R = 1, h_m = 1 m, lambda_ns = 2.5,
sigma_c,max = tau_max = 1 MPa, sigma_t,max = 0.1 MPa, bond retention 0.995 per step at
dt = 5e-4 s (tau_b = 0.0998 s), contact law hertz-disk. Grains within a band of the bottom edge
are held at rest; grains within a band of the top edge move with v(t) = L0 eps_dot(t), the strain
rate growing linearly from eps0 = 0 to eps_e = 1e-4 1/s over the run.

Run:  python examples/plane_stress/plane_stress.py --mode compression [--grains 2000] [--out DIR]
Writes DIR/<mode>.npz (time series and final state) and DIR/<mode>_stress.png,
DIR/<mode>_damage.png. --dt changes the time step, keeping the bond relaxation time
tau_b = -dt0/ln(0.995) of the reference (dt0 = 5e-4 s), so the physics stays the same.
"""

from __future__ import annotations

import argparse
import time as wallclock
from pathlib import Path

import numpy as np

import floes

TABLE1 = dict(
    radius=(50.0, 150.0), thickness=1.5,
    ice=floes.Material(density=910.0, young=6e9, poisson=0.33, friction=0.7, restitution=0.5),
)
DT0, GAMMA0 = 5e-4, 0.995


def bond_type(retention: float = GAMMA0) -> floes.BondType:
    """Table 1 bonds; `retention` is gamma_d per step of the reference dt0 (1: purely elastic)."""
    relax = dict(retention=1.0) if retention == 1.0 else dict(relaxation_time=-DT0 / np.log(retention))
    return floes.BondType(width_ratio=1.0, length_ratio=0.8, young=6e9, stiffness_ratio=2.5,
                          tensile_strength=1e5, compressive_strength=1e6, shear_strength=1e6,
                          thickness=1.0, thickness_spread=0.0, **relax)


def build(n_grains: int, seed: int, dt: float, max_gap: float, retention: float = GAMMA0):
    """A bonded rectangular sample, square, sized for about n_grains grains."""
    r0, r1 = TABLE1["radius"]
    mean_area = np.pi * (r0**2 + r0 * r1 + r1**2) / 3.0
    side = float(np.sqrt(n_grains * mean_area / 0.83))
    pos, rad = floes.sample.dense_packing(size=(side, side), radius=(r0, r1), seed=seed)
    sim = floes.Simulation(dt=dt, contact="hertz-disk", seed=seed)
    sim.add_grains(position=pos, radius=rad, thickness=TABLE1["thickness"], material=TABLE1["ice"])
    n_bonds = sim.bond_neighbours(max_gap=max_gap, bond_type=bond_type(retention))
    return sim, side, n_bonds


def run(mode: str, n_grains: int = 2000, seed: int = 1, dt: float = 2e-3, t_run: float = 1000.0,
        eps_e: float = 1e-4, max_gap: float = 0.55, samples: int = 400, stop_after_failure: float = 0.1,
        out: Path | None = None, quiet: bool = False, retention: float = GAMMA0):
    sim, side, n_bonds = build(n_grains, seed, dt, max_gap, retention)
    g = sim.grains
    y, r = g.position[:, 1], g.radius
    band = 2.0 * TABLE1["radius"][1]
    bottom = np.flatnonzero(y - r < band)
    top = np.flatnonzero(y + r > side - band)
    L0 = float(np.mean(y[top]) - np.mean(y[bottom]))
    direction = {"tension": (0.0, 1.0), "compression": (0.0, -1.0), "shear": (1.0, 0.0)}[mode]
    # v(t) = L0 eps_dot(t), eps_dot = eps_e t / t_run: a linear ramp of the velocity
    v_end = L0 * eps_e
    sim.prescribe_motion(bottom, velocity=(0.0, 0.0), omega=0.0)
    sim.prescribe_motion(top, velocity=floes.Ramp((0.0, 0.0), (v_end * direction[0], v_end * direction[1]),
                                                  0.0, t_run), omega=0.0)
    section = side * TABLE1["thickness"]
    volume = np.pi * r**2 * g.thickness
    rec = {k: [] for k in ("time", "strain", "stress", "stress_bonds", "stress_contacts",
                           "broken_fraction", "contacts")}
    chunk = max(1, int(round(t_run / samples / dt)))
    t0 = wallclock.time()
    failed_at = None
    while sim.time < t_run - 0.5 * dt:
        sim.run(steps=chunk)
        t = sim.time
        reaction = sim.group_force(top)
        # the stress on the top band: the force the sample exerts on it against the drive,
        # over the loaded section (positive: the sample resists the imposed strain)
        stress = -(reaction[0] * direction[0] + reaction[1] * direction[1]) / section
        # volume-averaged Love-Weber stress (compression positive) by source
        parts = {}
        for src in ("bonds", "contacts"):
            s = sim.grain_stress(source=src)
            comp = {"compression": s[:, 1, 1], "tension": -s[:, 1, 1], "shear": np.abs(s[:, 0, 1])}[mode]
            parts[src] = float(np.sum(comp * volume) / np.sum(volume))
        rec["time"].append(t)
        rec["strain"].append(eps_e * t**2 / (2.0 * t_run))
        rec["stress"].append(stress)
        rec["stress_bonds"].append(parts["bonds"])
        rec["stress_contacts"].append(parts["contacts"])
        rec["broken_fraction"].append(1.0 - sim.bond_count() / n_bonds)
        rec["contacts"].append(sim.contact_count())
        if not quiet and len(rec["time"]) % 20 == 0:
            print(f"  t = {t:7.1f} s  stress = {stress / 1e3:9.2f} kPa  broken = "
                  f"{100 * rec['broken_fraction'][-1]:5.2f} %  ({wallclock.time() - t0:.0f} s)")
        # terminal failure: the stress dropped to below half its maximum after breaking began
        peak = max(abs(s) for s in rec["stress"])
        if failed_at is None and rec["broken_fraction"][-1] > 0.01 and abs(stress) < 0.5 * peak:
            failed_at = t
        if failed_at is not None and t > failed_at * (1.0 + stop_after_failure):
            break
    wall = wallclock.time() - t0
    result = {k: np.asarray(v) for k, v in rec.items()}
    result.update(mode=mode, n_grains=sim.n_grains, n_bonds=n_bonds, side=side, wall=wall,
                  steps=sim.step, failure_time=np.nan if failed_at is None else failed_at,
                  position=sim.grains.position, radius=sim.grains.radius,
                  bond_i=sim.bonds["i"], bond_j=sim.bonds["j"], intact=sim.bonds["intact"],
                  failure_time_of_bond=sim.bonds["failure_time"], failure_mode=sim.bonds["failure_mode"])
    if not quiet:
        print(f"{mode}: {sim.n_grains} grains, {n_bonds} bonds ({2 * n_bonds / sim.n_grains:.2f} per grain), "
              f"{sim.step} steps in {wall:.0f} s ({sim.n_grains * sim.step / wall:.3g} grain-steps/s); "
              f"peak stress {np.max(np.abs(result['stress'])) / 1e3:.1f} kPa, "
              f"terminal failure at t = {result['failure_time']:.0f} s, "
              f"broken {100 * result['broken_fraction'][-1]:.1f} %")
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        tag = mode if retention == GAMMA0 else f"{mode}_retention{retention:g}"
        result["mode"] = tag
        np.savez_compressed(out / f"{tag}.npz", **result)
        plot(result, out)
    return result


def plot(res: dict, out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    mode = str(res["mode"])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for ax, x, label in ((axes[0], res["time"], "time [s]"), (axes[1], res["strain"], "strain [-]")):
        ax.plot(x, res["stress"] / 1e3, "k", label="reaction / section")
        ax.plot(x, res["stress_bonds"] / 1e3, "b--", lw=0.8, label="grain stress, bonds")
        ax.plot(x, res["stress_contacts"] / 1e3, "r--", lw=0.8, label="grain stress, contacts")
        ax.set_xlabel(label)
        ax.set_ylabel("stress [kPa]")
        twin = ax.twinx()
        twin.plot(x, 100 * res["broken_fraction"], color="tab:orange")
        twin.set_ylabel("broken bonds [%]", color="tab:orange")
    axes[0].legend(loc="upper left", fontsize=8)
    fig.suptitle(f"uniaxial {mode}" if mode != "shear" else "shear")
    fig.tight_layout()
    fig.savefig(out / f"{mode}_stress.png", dpi=120)
    plt.close(fig)

    pos, rad = res["position"], res["radius"]
    fig, ax = plt.subplots(figsize=(7, 7))
    from matplotlib.collections import EllipseCollection
    ax.add_collection(EllipseCollection(2 * rad, 2 * rad, 0.0, units="xy", offsets=pos,
                                        transOffset=ax.transData, facecolors="0.85",
                                        edgecolors="0.5", linewidths=0.2))
    bi, bj, intact = res["bond_i"], res["bond_j"], res["intact"]
    segs = np.stack([pos[bi], pos[bj]], axis=1)
    ax.add_collection(LineCollection(segs[intact], colors="tab:blue", linewidths=0.4))
    broken = ~intact
    mid = 0.5 * (pos[bi[broken]] + pos[bj[broken]])
    ax.plot(mid[:, 0], mid[:, 1], "r.", ms=2, label="broken bonds")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_title(f"damage pattern, {mode} (intact bonds blue, broken red)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    fig.tight_layout()
    fig.savefig(out / f"{mode}_damage.png", dpi=120)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--mode", choices=["tension", "compression", "shear"], default="compression")
    p.add_argument("--grains", type=int, default=2000)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--dt", type=float, default=2e-3)
    p.add_argument("--t-run", type=float, default=1000.0, help="duration of the strain-rate ramp [s]")
    p.add_argument("--max-gap", type=float, default=0.55, help="bonding gap threshold [m] (0.55 m = 0.011 r_min gives the paper's 4.1 bonds per grain)")
    p.add_argument("--retention", type=float, default=GAMMA0,
                   help="bond retention per step of dt0 = 5e-4 s (default 0.995 as in DESIgn; 1: elastic)")
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("--out", type=Path, default=Path("out/plane_stress"))
    a = p.parse_args()
    if a.threads:
        floes.set_num_threads(a.threads)
    run(a.mode, a.grains, a.seed, a.dt, a.t_run, max_gap=a.max_gap, out=a.out, retention=a.retention)


if __name__ == "__main__":
    main()
