"""Sect. 8.2 of the paper, reduced: a bonded ice cover broken up by a regular swell.

Table 2 values (docs/model.md §7): radii uniform in [12.5, 37.5] m, h = 1.5 m, lambda_b = 0.4,
lambda_R = 1, h_m = 0.5 m, lambda_ns = 2, E_b = 9 GPa, sigma_c,max = 0.5 MPa,
sigma_t,max = tau_max = 50 kPa, bond retention 0.995 per step at dt = 5e-4 s (tau_b = 0.0998 s);
one regular deep-water wave, a = 1.5 m, T = 25 s, along +x, ramped in over 30 s (docs/model.md §5: an
abrupt start excites the tilt mode). The grains' own elastic constants are not in Table 2; this
script uses E = E_b = 9 GPa, nu = 0.33, mu = 0.7, e = 0.5 (say so when you quote results).
Without --drag the waves act through their torque alone (the orbital current needs the water
drag); with --drag the example coefficients of docs/model.md §5 (C_ha = 1.7e-3, C_hw = 5.5e-3,
C_va = C_vw = 0.1) are used.

The run stops when no bond has broken for `--quiet-periods` wave periods after the ramp, or at
--t-max. Expected (Figs. 12-13): T = 25 s gives floes over orders of magnitude of size; T < 23 s
hardly any floe over 10 grains; T > 26 s a few floes hold most grains (with the default
quasi3d="planar"; "heave" shifts the regimes to longer periods, "design" shatters the ice up to
27 s: docs/model.md §4).

Run:  python examples/waves/wave_fragmentation.py [--period 25] [--grains 800]
          [--quasi3d planar|design|heave] [--drag] [--out DIR]
Writes DIR/waves_T<period>_<quasi3d>.npz (broken fraction over time, final floes) and a PNG of the
final floes and their rank-order size distribution (Fig. 12b) when matplotlib is available.
--dt changes the time step keeping tau_b of the reference (the physics stays the same); the
stable-step check still applies.
"""

from __future__ import annotations

import argparse
import time as wallclock
from pathlib import Path

import floes
import floes.analysis as fa
import numpy as np

TABLE2 = dict(
    radius=(12.5, 37.5),
    thickness=1.5,
    ice=floes.Material(density=910.0, young=9e9, poisson=0.33, friction=0.7, restitution=0.5),
)
DT0, GAMMA0 = 5e-4, 0.995
DRAG = floes.forcing.EXAMPLE_DRAG  # docs/model.md §5 example coefficients


def bond_type() -> floes.BondType:
    return floes.BondType(
        width_ratio=1.0,
        length_ratio=0.4,
        young=9e9,
        stiffness_ratio=2.0,
        tensile_strength=5e4,
        compressive_strength=5e5,
        shear_strength=5e4,
        thickness=0.5,
        thickness_spread=0.0,
        relaxation_time=-DT0 / np.log(GAMMA0),
    )


def build(n_grains: int, seed: int, dt: float, quasi3d: str, max_gap: float, wavelength: float):
    """A bonded rectangle two wavelengths long (along the wave) for about n_grains grains."""
    r0, r1 = TABLE2["radius"]
    mean_area = np.pi * (r0**2 + r0 * r1 + r1**2) / 3.0
    area = n_grains * mean_area / 0.83
    length = 2.0 * wavelength
    width = max(area / length, 8 * r1)
    pos, rad = floes.sample.dense_packing(size=(length, width), radius=(r0, r1), seed=seed)
    sim = floes.Simulation(dt=dt, contact="hertz-disk", seed=seed, quasi3d=quasi3d)
    sim.add_grains(position=pos, radius=rad, thickness=TABLE2["thickness"], material=TABLE2["ice"])
    n_bonds = sim.bond_neighbours(max_gap=max_gap, bond_type=bond_type())
    return sim, (length, width), n_bonds


def run(
    period: float = 25.0,
    n_grains: int = 800,
    quasi3d: str = "planar",
    drag: bool = False,
    seed: int = 1,
    dt: float = DT0,
    ramp: float = 30.0,
    amplitude: float = 1.5,
    t_max: float = 400.0,
    chunk: float = 5.0,
    quiet_periods: float = 2.0,
    max_gap: float = 1.0,
    out: Path | None = None,
    verbose: bool = True,
) -> dict:
    waves = floes.Waves(
        amplitude=[amplitude], period=[period], direction=[0.0], phase=[0.0], ramp=ramp
    )
    sim, size, n_bonds = build(n_grains, seed, dt, quasi3d, max_gap, float(waves.wavelength[0]))
    sim.set_waves(waves)
    if drag:
        sim.set_drag(**DRAG)
    if verbose:
        print(
            f"T = {period:g} s, quasi3d = {quasi3d!r}{', drag' if drag else ''}: {sim.n_grains} "
            f"grains, {n_bonds} bonds, box {size[0]:.0f} x {size[1]:.0f} m, wavelength "
            f"{waves.wavelength[0]:.0f} m, dt = {dt:g} s (stable {sim.stable_dt():.2e} s)"
        )
    rec = {"time": [0.0], "broken_fraction": [0.0]}
    last_break = 0.0
    start = wallclock.perf_counter()
    while sim.time < t_max - 1e-9:
        before = sim.bond_count()
        sim.run(time=min(chunk, t_max - sim.time))
        if sim.bond_count() < before:
            last_break = sim.time
        rec["time"].append(sim.time)
        rec["broken_fraction"].append(1.0 - sim.bond_count() / max(n_bonds, 1))
        if verbose:
            print(
                f"  t = {sim.time:6.1f} s  broken {rec['broken_fraction'][-1]:6.1%}  "
                f"({wallclock.perf_counter() - start:.0f} s wall)",
                flush=True,
            )
        if sim.time > ramp and sim.time - max(last_break, ramp) >= quiet_periods * period:
            break
    fl = fa.find_floes(sim)
    result = {k: np.asarray(v) for k, v in rec.items()}
    result.update(
        period=period,
        quasi3d=quasi3d,
        drag=drag,
        n_grains=sim.n_grains,
        n_bonds=n_bonds,
        floe_sizes=fl.sizes,
        floe_areas=fl.areas,
        labels=fl.labels,
        ids=fl.ids,
        position=sim.grains.position,
        radius=sim.grains.radius,
    )
    if verbose:
        big = fl.sizes[:5].tolist()
        print(
            f"done at t = {sim.time:.1f} s: {fl.n_floes} floes, largest {big}; floes over 10 "
            f"grains: {int(np.sum(fl.sizes > 10))}, share of grains in the largest: "
            f"{fl.sizes[0] / sim.n_grains:.0%}"
        )
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        stem = f"waves_T{period:g}_{quasi3d}_ramp{ramp:g}"
        np.savez_compressed(out / f"{stem}.npz", **result)
        plot(result, out / f"{stem}.png")
    return result


def plot(res: dict, path: Path) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.collections import PatchCollection
        from matplotlib.patches import Circle
    except ImportError:  # pragma: no cover
        return
    fig, (a0, a1) = plt.subplots(1, 2, figsize=(12, 4.5), gridspec_kw={"width_ratios": [2.2, 1]})
    order = np.argsort(res["ids"])
    labels = res["labels"][order]
    rng = np.random.default_rng(0)
    colours = rng.random((int(labels.max()) + 1, 3)) * 0.8 + 0.1
    disks = [Circle(p, r) for p, r in zip(res["position"], res["radius"])]
    a0.add_collection(PatchCollection(disks, facecolor=colours[labels], edgecolor="none"))
    a0.autoscale_view()
    a0.set_aspect("equal")
    a0.set_title(f"floes after the swell, T = {res['period']:g} s ({res['quasi3d']})")
    a0.set_xlabel("x [m]")
    a0.set_ylabel("y [m]")
    values, rank = fa.rank_order(res["floe_sizes"])
    a1.loglog(values, rank, "k.")
    a1.set_xlabel("floe size [grains]")
    a1.set_ylabel("rank")
    a1.set_title("rank-order floe sizes (Fig. 12b)")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--period", type=float, default=25.0, help="wave period T [s]")
    ap.add_argument("--grains", type=int, default=800)
    ap.add_argument("--quasi3d", choices=("planar", "design", "heave"), default="planar")
    ap.add_argument("--drag", action="store_true", help="air and water drag (example coefficients)")
    ap.add_argument("--dt", type=float, default=DT0, help="time step [s]")
    ap.add_argument("--t-max", type=float, default=400.0, help="longest run [s]")
    ap.add_argument("--ramp", type=float, default=30.0, help="wave ramp-in time [s] (0: abrupt start)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", type=Path, default=Path("out/waves"))
    a = ap.parse_args()
    run(
        period=a.period,
        n_grains=a.grains,
        quasi3d=a.quasi3d,
        drag=a.drag,
        dt=a.dt,
        t_max=a.t_max,
        ramp=a.ramp,
        seed=a.seed,
        out=a.out,
    )


if __name__ == "__main__":
    main()
