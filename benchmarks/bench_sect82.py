"""Where a step of the paper's Sect. 8.2 run goes (prints figures; no asserts): the set-up of
examples/paper/sect82.py (Table 2 bonds on a dense packing, one regular deep-water wave acting
through its torque, `planar`), profiled by phase after some seconds of waves, then the same state
with the waves removed (the grains stay tilted, so the 3-D kernels still run): the difference is
the waves' cost in the gather. The lattices of bench_phases.py are in-plane runs; this is a
tilting one, with bonds breaking.

Wall ns per grain-step by phase (Simulation._cpp.set_profiling; the least of --chunks chunks of
--steps steps). See docs/benchmarks.md, "The 3-D bond gather in one pass over the entries".

    python benchmarks/bench_sect82.py                       # 30 000 grains, 1 thread, ~3 min
    python benchmarks/bench_sect82.py --grains 5000 --threads 2 --warm 10
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples" / "paper"))

import floes  # noqa: E402
import sect82  # noqa: E402  (the paper case's set-up)


def profile(sim, steps: int, chunks: int) -> dict:
    core = sim._cpp
    core.set_profiling(True)
    best = None
    for _ in range(chunks):
        core.reset_profile()
        sim.run(steps=steps)
        p = core.profile()
        if best is None or sum(p["seconds"].values()) < sum(best["seconds"].values()):
            best = p
    core.set_profiling(False)
    return best


def show(label: str, p: dict, n: int) -> None:
    gs = n * p["steps"]
    cells = "  ".join(f"{k} {1e9 * v / gs:.1f}" for k, v in p["seconds"].items() if v > 0.0)
    print(f"{label:>10}: {cells}  | step {1e9 * sum(p['seconds'].values()) / gs:.1f} ns per "
          f"grain-step, {p['rebuilds']} list rebuilds", flush=True)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--grains", type=int, default=30_000)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--period", type=float, default=25.0, help="wave period [s]")
    ap.add_argument("--dt", type=float, default=1.5e-3, help="time step [s]")
    ap.add_argument("--warm", type=float, default=45.0, help="seconds of waves before profiling")
    ap.add_argument("--steps", type=int, default=300, help="steps per profiled chunk")
    ap.add_argument("--chunks", type=int, default=3)
    a = ap.parse_args(argv)
    floes.set_num_threads(a.threads)
    floes.set_adaptive_threads(False)  # the count as given
    lx, ly = sect82.domain(a.grains, 1.0)
    pos, rad = floes.sample.dense_packing(size=(lx, ly), radius=(sect82.R_MIN, sect82.R_MAX), seed=1)
    gap = sect82.gap_threshold(pos, rad, sect82.BONDS_PER_GRAIN)
    sim = floes.Simulation(dt=a.dt, contact="hertz-disk", seed=1, quasi3d="planar")
    sim.add_grains(position=pos, radius=rad, thickness=sect82.THICKNESS, material=sect82.ICE)
    bonds = sim.bond_neighbours(max_gap=gap, bond_type=sect82.bond_type())
    sim.set_waves(sect82.make_waves(a.period, 1.5, 30.0, 0, 1))
    t0 = time.perf_counter()
    sim.run(steps=round(a.warm / a.dt))
    print(f"# {sim.n_grains} grains, {bonds} bonds, T = {a.period:g} s, dt = {a.dt:g} s, "
          f"{floes.get_num_threads()} threads; after {a.warm:g} s of waves "
          f"({time.perf_counter() - t0:.0f} s wall) {sim.bond_count()} bonds intact; "
          f"floes {floes.__file__}")
    show("waves", profile(sim, a.steps, a.chunks), sim.n_grains)
    sim.set_waves(None)
    show("no waves", profile(sim, a.steps, a.chunks), sim.n_grains)


if __name__ == "__main__":
    main()
