"""Timings and statistics of floes.sample.dense_packing (no assertions on time).

Run: ``python benchmarks/bench_sample.py [--quick]``

For the two reference samples of docs/model.md §7 (radii uniform in [50, 150] m, ~7 800 grains,
Table 1; radii uniform in [12.5, 37.5] m, ~30 000 grains, Table 2) it prints the number
of grains, the area fraction, the wall-clock time, the smallest gap and the mean number
of neighbours per grain within gap thresholds (pairs with d - r_i - r_j < threshold,
counted twice per pair: 2 N_pairs / N). The paper's bonded samples have 2 N_b / N =
4.08 (Table 1) and 4.89 (Table 2).
"""

import argparse
import time

import numpy as np
from scipy.spatial import cKDTree

from floes import sample

CASES = [
    # name, box [m], radii [m], periodic
    ("Table 1 (uniform [50, 150] m, ~7 800)",
     (17_800.0, 17_800.0), (50.0, 150.0), (False, False)),
    ("Table 2 (uniform [12.5, 37.5] m, ~30 000)",
     (8_680.0, 8_680.0), (12.5, 37.5), (False, False)),
    ("Table 2, periodic x", (8_680.0, 8_680.0), (12.5, 37.5), (True, False)),
]
THRESHOLDS = (0.0, 1e-6, 0.01, 0.05, 0.1, 0.2, 0.3)  # in units of r_min
TARGETS = (4.08, 4.89)  # 2 N_b / N of the paper's Table 1 and Table 2 samples


def gaps(pos, rad, size, periodic, reach):
    """Gaps d - r_i - r_j [m] of all pairs closer than 2 r_max + reach."""
    box = [size[a] if periodic[a] else 10.0 * size[a] + 1.0 for a in (0, 1)]
    pts = pos - pos.min(axis=0) * np.array([not p for p in periodic])
    pts = np.where(np.array(periodic), np.mod(pts, size), pts)
    tree = cKDTree(pts, boxsize=box)
    pairs = tree.query_pairs(2.0 * rad.max() + reach, output_type="ndarray")
    d = pos[pairs[:, 1]] - pos[pairs[:, 0]]
    for a in (0, 1):
        if periodic[a]:
            d[:, a] -= size[a] * np.round(d[:, a] / size[a])
    return np.hypot(d[:, 0], d[:, 1]) - rad[pairs[:, 0]] - rad[pairs[:, 1]]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="first case only")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    for name, size, radius, periodic in CASES[:1] if args.quick else CASES:
        t0, c0 = time.perf_counter(), time.process_time()
        pos, rad = sample.dense_packing(size, radius, seed=args.seed, periodic=periodic)
        elapsed, cpu = time.perf_counter() - t0, time.process_time() - c0
        r_min = radius[0]
        g = np.sort(gaps(pos, rad, size, periodic, 0.5 * r_min))
        n = len(rad)
        print(f"{name}: box {size[0]:g} m x {size[1]:g} m, periodic {periodic}")
        print(f"  N = {n}, area fraction = {sample.area_fraction(pos, rad, size):.4f}, "
              f"time = {elapsed:.2f} s (CPU {cpu:.2f} s), min gap = {g.min():.3g} m")
        for thr in THRESHOLDS:
            z = 2.0 * np.sum(g < thr * r_min) / n
            print(f"  neighbours per grain, gap < {thr:g} r_min: {z:.3f}")
        for target in TARGETS:
            m = round(target * n / 2.0)
            thr = g[m - 1] / r_min if m <= len(g) else float("nan")
            print(f"  {target} neighbours per grain need a gap threshold of {thr:.3g} r_min")


if __name__ == "__main__":
    main()
