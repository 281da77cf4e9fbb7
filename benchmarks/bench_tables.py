"""Cost of reading the bond and failure tables (``sim.bonds``, ``sim.failures``) of a sample
with ~10^5 bonds: the first read after a step (the force and moment columns are copied), further
reads in the same step (shared copies), the first read after new bonds (every column copied), and
``sim.failures`` (what the output writer reads every frame), also for a shaken sample whose bonds
mostly broke (a step plus a read, and a read again in the same step). The output writer reads the tables
at every frame; a script that reads several columns reads the table several times.

Prints microseconds of CPU time per call (the median of `--repeat` calls; CPU time, not wall time,
so that the figures hold on a shared, loaded machine) of the floes that is imported, so
run it once with the build before a change and once after on the same machine, e.g.

    PYTHONPATH=build/NAME/stage OMP_NUM_THREADS=1 python benchmarks/bench_tables.py

No assertions: figures only.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np


def sample(n_side: int, shaken: bool = False):
    """A triangular lattice of n_side x n_side touching grains, every neighbour pair bonded
    (~3 n_side^2 bonds), at rest; `shaken`: weak bonds and random velocities of 0.5 m/s, so that
    most bonds break within a few steps (a long failure table)."""
    import floes

    size = (2.0 * n_side, np.sqrt(3.0) * n_side)
    pos, rad = floes.sample.triangular_lattice(size=size, radius=1.0, gap=1e-6)
    sim = floes.Simulation(dt=1e-4, contact=floes.Linear(stiffness=1e6))
    vel = np.random.default_rng(1).normal(0.0, 0.5, (len(rad), 2)) if shaken else None
    sim.add_grains(position=pos, radius=rad, thickness=1.0, material=floes.Material(), velocity=vel)
    bond = floes.BondType(tensile_strength=1e4, shear_strength=1e4) if shaken else floes.BondType()
    sim.bond_neighbours(max_gap=1e-3, bond_type=bond)
    return sim


def per_call(fn, repeat: int) -> float:
    """Median CPU time of one call of fn() [us] (the process's CPU time: one thread)."""
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return 1e6 * statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--side", type=int, default=184, help="lattice side (184: ~1.0e5 bonds)")
    ap.add_argument("--repeat", type=int, default=30)
    args = ap.parse_args()
    import floes

    floes.set_num_threads(1)
    sim = sample(args.side)
    sim.run(steps=1)
    n_bonds = len(sim.bonds)

    def after_a_step():
        sim.run(steps=1)
        t0 = time.process_time()
        _ = sim.bonds
        return time.process_time() - t0

    first = 1e6 * statistics.median(after_a_step() for _ in range(args.repeat))
    _ = sim.bonds
    again = per_call(lambda: sim.bonds, args.repeat)
    column = per_call(lambda: sim.bonds.normal_force, args.repeat)
    failures = per_call(lambda: sim.failures, args.repeat)

    made = iter(range(sim.n_grains // 2))

    def after_new_bonds():
        k = next(made)  # a new pair of distant grains each time
        sim.add_bonds([k], [sim.n_grains - 1 - k], floes.BondType())
        t0 = time.process_time()
        _ = sim.bonds
        return time.process_time() - t0

    new = 1e6 * statistics.median(after_new_bonds() for _ in range(args.repeat))
    shaken = sample(args.side, shaken=True)
    shaken.run(steps=20)
    shaken_first = per_call(lambda: (shaken.run(steps=1), shaken.failures), 5)
    shaken_again = per_call(lambda: shaken.failures, args.repeat)
    figures = {
        "floes": floes.__file__,
        "grains": sim.n_grains,
        "bonds": n_bonds,
        "failures": len(sim.failures),
        "repeat": args.repeat,
        "us_first_read_after_a_step": round(first, 1),
        "us_read_again_same_step": round(again, 1),
        "us_one_column_same_step": round(column, 1),
        "us_failures": round(failures, 1),
        "us_first_read_after_new_bonds": round(new, 1),
        "shaken_failures": len(shaken.failures),
        "us_shaken_step_and_failures": round(shaken_first, 1),
        "us_shaken_failures_again": round(shaken_again, 1),
    }
    print(json.dumps(figures, indent=1))


if __name__ == "__main__":
    main()
