"""Cost of each forcing term as a fraction of a step (prints figures; no asserts).

A periodic triangular lattice of N equal grains squeezed by 1 % of the radius (three contacts per
grain: a realistic contact load), stepped with and without each forcing term. The forcing is
evaluated inside the loop that gathers the pair forces, so its cost is the difference of step
times: "vs none" is a step's time against a step without forcing, "vs drag" against a step with
drag and Coriolis but no waves (the cost of the waves alone). Rounds are interleaved and the best
kept, so that a busy machine hurts every kind alike.

    none | drag + Coriolis (constants) | drag + gridded wind, current, latitude |
    drag + waves: 1 regular component | 100 JONSWAP components (wavenumber lattice: recurrences)
    | 100 JONSWAP components (uniform in frequency: direct path) | the same with average="disk"

usage: python benchmarks/bench_forcing.py [--grains 100000] [--steps 20] [--threads 1 2]
"""

from __future__ import annotations

import argparse
import math
import os
import time

os.environ.setdefault("OMP_WAIT_POLICY", "passive")  # shared machines: see tests/python/conftest.py

import floes
import numpy as np
from floes.fields import Grid

DRAG = floes.forcing.EXAMPLE_DRAG  # docs/model.md §5 example coefficients


def lattice_sim(n_grains: int, r: float = 10.0, squeeze: float = 0.01):
    nx = round(math.sqrt(n_grains))
    ny = nx + (nx % 2)  # even, for periodicity
    a = 2 * r * (1 - squeeze / 2)  # centre spacing: overlap = squeeze r
    i, j = np.meshgrid(np.arange(nx), np.arange(ny))
    pos = np.c_[((i + 0.5 * (j % 2)) * a).ravel(), (j * a * math.sqrt(3) / 2).ravel()]
    box = floes.Box(lo=(0.0, 0.0), hi=(nx * a, ny * a * math.sqrt(3) / 2), periodic=(True, True))
    sim = floes.Simulation(dt=2e-4, box=box, check_dt=False)
    sim.add_grains(pos, np.full(len(pos), r), 1.0, floes.Material())
    return sim, box


def configure(sim, box, kind):
    if kind == "none":
        return
    sim.set_drag(**DRAG)
    if kind == "drag+coriolis":
        sim.set_wind((10.0, 2.0))
        sim.set_current((0.1, -0.05))
        sim.set_coriolis(75.0)
        return
    if kind == "drag+grids":
        x = np.linspace(box.lo[0], box.hi[0], 64)
        y = np.linspace(box.lo[1], box.hi[1], 48)
        t = np.linspace(0.0, 3600.0, 4)
        T, Y, X = np.meshgrid(t, y, x, indexing="ij")
        sim.set_wind(Grid(x=x, y=y, t=t, u=10 + 1e-4 * X, v=2 - 1e-4 * Y + 1e-4 * T))
        sim.set_current(Grid(x=x, y=y, t=t, u=0.1 + 0 * X, v=-0.05 + 1e-6 * X))
        sim.set_coriolis(Grid(x=x, y=y, value=75.0 + 1e-5 * Y[0]))
        return
    sim.set_wind((10.0, 2.0))
    if kind == "waves-1":
        sim.set_waves(floes.Waves(amplitude=[1.5], period=[25.0], direction=[0.3], phase=[0.0]))
    elif kind == "jonswap-100":
        sim.set_waves(
            floes.Waves.jonswap(hs=2.0, tp=12.0, n_frequencies=20, n_directions=5, seed=1)
        )
    elif kind == "jonswap-100-10x10":
        sim.set_waves(
            floes.Waves.jonswap(hs=2.0, tp=12.0, n_frequencies=10, n_directions=10, seed=1)
        )
    elif kind == "jonswap-100-direct":
        sim.set_waves(
            floes.Waves.jonswap(
                hs=2.0, tp=12.0, n_frequencies=20, n_directions=5, seed=1, spacing="frequency"
            )
        )
    elif kind == "jonswap-100-disk":
        sim.set_waves(
            floes.Waves.jonswap(
                hs=2.0, tp=12.0, n_frequencies=20, n_directions=5, seed=1, average="disk"
            )
        )
    elif kind == "jonswap-100-direct-disk":
        sim.set_waves(
            floes.Waves.jonswap(
                hs=2.0,
                tp=12.0,
                n_frequencies=20,
                n_directions=5,
                seed=1,
                spacing="frequency",
                average="disk",
            )
        )
    else:
        raise ValueError(kind)


KINDS = (
    "none",
    "drag+coriolis",
    "drag+grids",
    "waves-1",
    "jonswap-100",
    "jonswap-100-10x10",
    "jonswap-100-direct",
    "jonswap-100-disk",
    "jonswap-100-direct-disk",
)


def time_steps(sim, steps: int) -> float:
    """Seconds per step of one batch."""
    t0 = time.perf_counter()
    sim.run(steps=steps)
    return (time.perf_counter() - t0) / steps


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grains", type=int, default=100_000)
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("--repeats", type=int, default=5, help="interleaved rounds; the best is kept")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--kinds", nargs="+", default=list(KINDS), choices=KINDS)
    args = ap.parse_args()
    info = floes.build_info()
    isa = info["simd"]  # FLOES_SIMD=generic|avx2|avx512 limits it
    print(
        f"floes {info['version']} ({info['compiler']}, openmp={info['openmp']}), "
        f"{os.cpu_count()} CPUs, forcing kernels: {isa}; N = {args.grains}; best of "
        f"{args.repeats} interleaved rounds of {args.steps} steps"
    )
    kinds = ["none"] + [k for k in args.kinds if k != "none"]
    sims = {}
    for kind in kinds:
        sim, box = lattice_sim(args.grains)
        configure(sim, box, kind)
        sim.run(steps=2)  # warm-up: lists built, first evaluation done
        sims[kind] = sim
    for threads in args.threads:
        floes.set_num_threads(threads)
        getattr(floes, "set_adaptive_threads", lambda on: None)(False)  # the count as given (builds before 2026-12-22 have no choice)
        best = {k: math.inf for k in kinds}
        for _ in range(args.repeats):  # interleaved, so that a busy machine hurts all alike
            for kind in kinds:
                best[kind] = min(best[kind], time_steps(sims[kind], args.steps))
        base = best["none"]
        drag = best.get("drag+coriolis")
        print(f"\nthreads = {threads}")
        print(
            f"{'forcing':26s} {'N':>8s} {'ms/step':>9s} {'vs none':>8s} {'vs drag':>8s} "
            f"{'grain-steps/s':>14s}"
        )
        for kind in kinds:
            t = best[kind]
            vs_drag = f"{t / drag:8.2f}" if drag is not None and kind.startswith(("wave", "jon")) else " " * 8
            print(
                f"{kind:26s} {sims[kind].n_grains:8d} {t * 1e3:9.2f} {t / base:8.2f} {vs_drag} "
                f"{sims[kind].n_grains / t:14.3e}",
                flush=True,
            )


if __name__ == "__main__":
    main()
