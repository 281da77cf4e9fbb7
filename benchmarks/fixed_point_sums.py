"""How large a change of rounding an order-independent (fixed-point) force sum would be
(docs/benchmarks.md, "Fewer streams, and forces summed where they are computed").

floes sums each grain's pair forces as doubles in the order of the partners' ids. A sum whose
bits do not depend on the order of its terms would round each pair force once onto a grid
q = 2^e and add integers (int64); e = ceil(log2(max |F|)) + H - 63 leaves H bits of headroom for
a grain's sum of up to 2^H forces of the largest size. This script takes the touching pairs of a
sample after some steps (Simulation.contacts(): i, j, the force on i) and compares, per grain and
component, the double sum in partner-id order and the fixed-point sum with the exact sum
(math.fsum), as a fraction of the grain's largest term. Contacts only (the bonds' forces would
be summed the same way).

    python benchmarks/fixed_point_sums.py          # about a minute
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import bench_phases as bp  # noqa: E402  (the benchmark samples)


def study(sim, label: str) -> None:
    t = sim.contacts()
    i, j = np.asarray(t["i"]), np.asarray(t["j"])
    fx, fy = np.asarray(t["fx"]), np.asarray(t["fy"])
    terms: list[list] = [[] for _ in range(sim.n_grains)]  # (partner id, fx, fy) per grain
    for a, b, x, y in zip(i, j, fx, fy):
        terms[a].append((b, x, y))
        terms[b].append((a, -x, -y))
    fmax = max(np.abs(fx).max(), np.abs(fy).max())
    print(f"{label}: {sim.n_grains} grains, {len(i)} touching pairs, largest force component "
          f"{fmax:.3g} N")
    for H in (4, 8, 12):
        e = math.ceil(math.log2(fmax)) + H - 63
        q = 2.0 ** e
        errd, errq, scale = [], [], []
        for ts in terms:
            ts.sort()
            for k in (1, 2):
                vals = [tt[k] for tt in ts]
                big = max((abs(v) for v in vals), default=0.0)
                if big == 0.0:
                    continue
                exact = math.fsum(vals)
                d = 0.0
                for v in vals:  # floes's order: by partner id
                    d += v
                fixed = sum(int(round(v / q)) for v in vals) * q
                errd.append(abs(d - exact) / big)
                errq.append(abs(fixed - exact) / big)
                scale.append(big / fmax)
        errd, errq, scale = map(np.asarray, (errd, errq, scale))
        print(f"  H = {H:2d}: q = 2^{e} = {q:.3g} N; error / largest term, median and most: "
              f"double {np.median(errd):.2g}, {errd.max():.2g}; fixed point "
              f"{np.median(errq):.2g}, {errq.max():.2g} (the grain whose largest term is "
              f"smallest: {scale.min():.2g} of the largest force)")


def main() -> None:
    import floes

    floes.set_num_threads(1)
    sim = bp.build_bonded(floes, 10_000, Path("/tmp/floes_bench_phases"))
    sim.run(steps=3000)  # compression: bonds break from the bands inwards, contacts form
    study(sim, "Table 2 sample under compression, 3 000 steps")
    sim = bp.build_contacts(floes, 10_000)
    sim.run(steps=50)
    study(sim, "squeezed contact lattice, 50 steps")


if __name__ == "__main__":
    main()
