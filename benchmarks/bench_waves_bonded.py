"""Waves on a bonded sample: the cost of a 100-component JONSWAP spectrum with the `planar` and
`heave` quasi-3-D variants (prints figures; no asserts).

A triangular lattice of N equal grains (r = 10 m), every neighbour pair bonded with unbreakable
bonds, drag on, stepped with and without waves. `heave` needs the waves' heave rate before the
bonds, at the half-step time (docs/forcing.md): one extra pass over the waves per step.

usage: python benchmarks/bench_waves_bonded.py [--side 6000] [--steps 5] [--threads 1 2]
"""

from __future__ import annotations

import argparse
import math
import os
import time

os.environ.setdefault("OMP_WAIT_POLICY", "passive")  # shared machines: see tests/python/conftest.py

import floes


def make(side: float, quasi3d: str, waves: bool):
    pos, rad = floes.sample.triangular_lattice(size=(side, side), radius=10.0, gap=0.0)
    sim = floes.Simulation(dt=1e-4, quasi3d=quasi3d)
    sim.add_grains(position=pos, radius=rad, thickness=1.0, material=floes.Material(density=910.0))
    sim.bond_neighbours(
        max_gap=1e-3,
        bond_type=floes.BondType(
            width_ratio=1.0, length_ratio=0.8, young=6e9, stiffness_ratio=2.5,
            tensile_strength=1e9, compressive_strength=1e9, shear_strength=1e9, thickness=1.0,
            retention=1.0,
        ),
    )
    sim.set_drag(**floes.forcing.EXAMPLE_DRAG)
    if waves:
        sim.set_waves(floes.Waves.jonswap(hs=2.0, tp=12.0, n_frequencies=20, n_directions=5, seed=1))
    sim.run(steps=3)
    return sim


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--side", type=float, default=6000.0, help="sample side [m] (6000: N ~ 1e5)")
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("--repeats", type=int, default=4)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    args = ap.parse_args()
    info = floes.build_info()
    print(f"floes {info['version']} ({info['compiler']}, simd {info['simd']}), {os.cpu_count()} CPUs")
    sims = {(q, w): make(args.side, q, w) for q in ("planar", "heave") for w in (False, True)}
    for threads in args.threads:
        floes.set_num_threads(threads)
        getattr(floes, "set_adaptive_threads", lambda on: None)(False)  # the count as given (builds before 2026-12-22 have no choice)
        best = {k: math.inf for k in sims}
        for _ in range(args.repeats):
            for k, sim in sims.items():
                t0 = time.perf_counter()
                sim.run(steps=args.steps)
                best[k] = min(best[k], (time.perf_counter() - t0) / args.steps)
        n = next(iter(sims.values())).n_grains
        print(f"\nthreads = {threads}, N = {n}, bonds = {next(iter(sims.values())).bond_count()}")
        print(f"{'quasi3d':8s} {'waves':>6s} {'ms/step':>9s}")
        for (q, w), t in best.items():
            print(f"{q:8s} {w!s:>6s} {t * 1e3:9.2f}")
        extra = (best[("heave", True)] - best[("planar", True)]) * 1e3
        print(f"heave over planar, with waves: {extra:+.2f} ms per step")


if __name__ == "__main__":
    main()
