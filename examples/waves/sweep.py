"""Sweep of the reduced Sect. 8.2 case: wave periods x quasi-3-D variants x wave ramp.

Prints (and writes to DIR/sweep.md) a table of the final floes for each run: number of floes, the
largest floe, floes over 10 grains and the share of grains in the largest floe.

Run:  python examples/waves/sweep.py [--grains 800] [--periods 20 23 25 27 30]
          [--variants planar design heave] [--ramps 30 0] [--out DIR]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from wave_fragmentation import run


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grains", type=int, default=800)
    ap.add_argument("--periods", type=float, nargs="+", default=[20.0, 23.0, 25.0, 27.0, 30.0])
    ap.add_argument("--variants", nargs="+", default=["planar", "design", "heave"])
    ap.add_argument("--ramps", type=float, nargs="+", default=[30.0, 0.0])
    ap.add_argument("--t-max", type=float, default=300.0)
    ap.add_argument("--out", type=Path, default=Path("out/waves"))
    a = ap.parse_args()
    rows = ["| quasi3d | ramp [s] | T [s] | floes | largest (grains) | floes > 10 grains | "
            "largest / all | broken bonds | wall [s] |", "|---|---|---|---|---|---|---|---|---|"]
    for variant in a.variants:
        for ramp in a.ramps:
            for T in a.periods:
                t0 = time.perf_counter()
                r = run(period=T, n_grains=a.grains, quasi3d=variant, ramp=ramp, t_max=a.t_max,
                        out=a.out, verbose=False)
                s = np.asarray(r["floe_sizes"])
                row = (f"| {variant} | {ramp:g} | {T:g} | {len(s)} | {int(s[0])} | {int(np.sum(s > 10))} | "
                       f"{s[0] / r['n_grains']:.0%} | {r['broken_fraction'][-1]:.0%} | "
                       f"{time.perf_counter() - t0:.0f} |")
                print(row, flush=True)
                rows.append(row)
    a.out.mkdir(parents=True, exist_ok=True)
    (a.out / "sweep.md").write_text("\n".join(rows) + "\n")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
