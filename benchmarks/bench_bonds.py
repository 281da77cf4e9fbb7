"""Bonded-sample benchmark (issue: bonds): the Table 1 sample (N ~ 7 829, ~16 000 bonds) and the
Table 2 sample (N = 30 000, ~73 000 bonds) under slow uniaxial compression, with 1 and 2 threads.

Prints grain-steps per second and peak memory. Each configuration runs in its own process so the
peak resident memory is its own. No assertions: figures only. The last column is the rate per CPU
second times the thread count: on a shared, loaded machine the figure to compare builds by (the
wall rate the run would have had with its cores to itself, less any time lost at barriers).

    python benchmarks/bench_bonds.py [--steps 2000] [--threads 1 2] [--which table1 table2]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time

import numpy as np

CASES = {
    # Table 1 (docs/model.md §7): radii [50, 150] m, side for ~7 829 grains
    # bonding gap thresholds (fractions of r_min) giving the paper's bonds per grain with
    # floes.sample.dense_packing: 0.011 -> 4.08 (Table 1: 4.08), 0.36 -> 4.9 (Table 2: 4.89)
    "table1": dict(radius=(50.0, 150.0), side=17800.0, gap=0.011, bond=dict(
        width_ratio=1.0, length_ratio=0.8, young=6e9, stiffness_ratio=2.5, tensile_strength=1e5,
        compressive_strength=1e6, shear_strength=1e6, thickness=1.0, retention=0.995)),
    # Table 2: radii [12.5, 37.5] m, N = 30 000
    "table2": dict(radius=(12.5, 37.5), side=8700.0, gap=0.36, bond=dict(
        width_ratio=1.0, length_ratio=0.4, young=9e9, stiffness_ratio=2.0, tensile_strength=5e4,
        compressive_strength=5e5, shear_strength=5e4, thickness=0.5, retention=0.995)),
}


def one(which: str, threads: int, steps: int, max_gap: float) -> dict:
    import floes

    floes.set_num_threads(threads)
    getattr(floes, "set_adaptive_threads", lambda on: None)(False)  # the count as given (builds before 2026-12-22 have no choice)
    c = CASES[which]
    side = c["side"]
    pos, rad = floes.sample.dense_packing(size=(side, side), radius=c["radius"], seed=1)
    sim = floes.Simulation(dt=5e-4, seed=1)
    sim.add_grains(position=pos, radius=rad, thickness=1.5, material=floes.Material())
    gap = c["gap"] if max_gap is None else max_gap
    nb = sim.bond_neighbours(max_gap=gap * c["radius"][0], bond_type=floes.BondType(**c["bond"]))
    y = sim.grains.position[:, 1]
    band = 2 * c["radius"][1]
    sim.prescribe_motion(np.flatnonzero(y < band), velocity=(0.0, 0.0), omega=0.0)
    sim.prescribe_motion(np.flatnonzero(y > side - band), velocity=(0.0, -side * 1e-5), omega=0.0)
    sim.run(steps=50)  # lists built, caches warm
    t0, c0 = time.perf_counter(), time.process_time()
    sim.run(steps=steps)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    n = sim.n_grains
    return dict(case=which, threads=threads, grains=n, bonds=nb, bonds_per_grain=2 * nb / n,
                steps=steps, wall=wall, grain_steps_per_s=n * steps / wall,
                per_cpu_s=n * steps * threads / cpu, load=os.getloadavg()[0],
                core_bytes_per_grain=sim._cpp.memory_bytes() / n,
                peak_rss_mb=resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    p.add_argument("--which", nargs="+", default=["table1", "table2"])
    p.add_argument("--max-gap", default=None,
                   help="bonding gap threshold / r_min (default: the paper's bonds per grain)")
    p.add_argument("--child", nargs=2)
    a = p.parse_args()
    if a.child:
        gap = None if a.max_gap in (None, "None") else float(a.max_gap)
        print(json.dumps(one(a.child[0], int(a.child[1]), a.steps, gap)))
        return
    print(f"{'case':8s} {'thr':>3s} {'grains':>7s} {'bonds':>7s} {'b/grain':>7s} "
          f"{'grain-steps/s':>14s} {'core B/grain':>12s} {'peak RSS MB':>11s} {'load':>5s} "
          f"{'per CPU s x thr':>15s}")
    for which in a.which:
        base = None
        for t in a.threads:
            out = subprocess.run([sys.executable, __file__, "--child", which, str(t), "--steps",
                                  str(a.steps), "--max-gap", str(a.max_gap)],
                                 capture_output=True, text=True, check=True)
            r = json.loads(out.stdout.strip().splitlines()[-1])
            base = base or r["grain_steps_per_s"]
            print(f"{r['case']:8s} {t:3d} {r['grains']:7d} {r['bonds']:7d} {r['bonds_per_grain']:7.2f} "
                  f"{r['grain_steps_per_s']:14.4g} {r['core_bytes_per_grain']:12.0f} {r['peak_rss_mb']:11.0f}"
                  f" {r['load']:5.2f} {r['per_cpu_s']:15.4g}"
                  f"   (speed-up {r['grain_steps_per_s'] / base:.2f})")


if __name__ == "__main__":
    main()
