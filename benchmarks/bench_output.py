"""Output and checkpoint costs (prints figures, never asserts on time).

1. Output overhead: the same run with and without an H5MD output writing a frame every 100 steps
   (position, velocity, omega, tilt and the observables), N = 1e5 grains by default.
   Target: at most 10 % more wall time.
2. Checkpoint: writing (and reading back) a checkpoint of N = 1e6 bonded grains. Target: < 5 s.

The system is a bonded triangular lattice (radius 10 m, gap 1 cm) with small random velocities, so
that there are contacts, bonds and histories to write.

    PYTHONPATH=build/NAME/stage python benchmarks/bench_output.py [--grains 100000] [--steps 1000]
        [--ckpt-grains 1000000] [--threads T] [--dir /tmp]
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import time
from pathlib import Path

import numpy as np

import floes


def lattice_sim(n: int, seed: int = 1) -> floes.Simulation:
    r = 10.0
    a = 2 * r + 0.01
    nx = int(math.sqrt(n * math.sqrt(3) / 2))
    ny = int(math.ceil(n / nx))
    size = (nx * a + r, ny * a * math.sqrt(3) / 2 + 2 * r)
    pos, rad = floes.sample.triangular_lattice(size=size, radius=r, gap=0.01)
    pos, rad = pos[:n], rad[:n]
    sim = floes.Simulation(dt=5e-4, seed=seed)
    rng = np.random.default_rng(seed)
    sim.add_grains(
        position=pos,
        radius=rad,
        thickness=1.0,
        material=floes.Material(),
        velocity=rng.normal(0.0, 0.01, size=(len(rad), 2)),
    )
    sim.bond_neighbours(
        max_gap=0.05, bond_type=floes.BondType(tensile_strength=1e5, retention=0.995)
    )
    return sim


def bench_output(n: int, steps: int, every: int, folder: Path, repeat: int) -> None:
    print(
        f"== output overhead: N = {n} grains, {steps} steps, a frame every {every} steps, "
        f"{floes.get_num_threads()} threads, best of {repeat}"
    )
    labels = ("no output", "output", "uncompressed")
    wall: dict = {k: [] for k in labels}
    cpu: dict = {k: [] for k in labels}
    for k in range(repeat):
        for label in labels:
            sim = lattice_sim(n)
            sim.run(steps=1)  # list build and first forces outside the timing
            w = None
            if label != "no output":
                comp = "gzip" if label == "output" else None
                w = sim.add_output(folder / "bench.h5", every=every, compression=comp)
            t0, c0 = time.perf_counter(), time.process_time()
            sim.run(steps=steps)
            if w is not None:
                sim.close_outputs()
            t, c = time.perf_counter() - t0, time.process_time() - c0
            wall[label].append(t)
            cpu[label].append(c)
            extra = ""
            if w is not None:
                size = os.path.getsize(folder / "bench.h5") / 1e6
                extra = f", {w.frames_written} frames, file {size:.1f} MB"
            print(
                f"  {label:12s} run {k + 1}: {t:7.2f} s wall, {c:7.2f} s CPU, "
                f"{n * steps / t:.3g} grain-steps/s{extra}"
            )
    frames = max(1, steps // every)
    # the parts of a frame, timed one by one (robust on a loaded machine): the gather on the run's
    # thread and the write (compression, I/O, flush) on the writer thread
    sim = lattice_sim(n)
    sim.run(steps=1)
    w = sim.add_output(folder / "parts.h5", every=1)
    w.start(sim)
    tg = ta = 0.0
    for _ in range(3):
        t0 = time.perf_counter()
        job = w._gather(sim)
        t1 = time.perf_counter()
        w._apply(job)
        ta += time.perf_counter() - t1
        tg += t1 - t0
        w.frames_written += 1
    w.close()
    t0 = time.perf_counter()
    sim.run(steps=every)
    t_steps = time.perf_counter() - t0
    tg, ta = tg / 3, ta / 3
    print(
        f"  per frame: gather {tg * 1e3:.0f} ms (run's thread), write {ta * 1e3:.0f} ms (writer "
        f"thread); {every} steps take {t_steps:.2f} s"
    )
    print(
        f"  estimated overhead: {100 * tg / t_steps:.1f} % wall with a free core for the writer, "
        f"{100 * (tg + ta) / t_steps:.1f} % CPU"
    )
    for name, d in (("wall", wall), ("CPU", cpu)):
        plain = min(d["no output"])
        for label in ("output", "uncompressed"):
            out = min(d[label])
            print(
                f"  overhead, {label} ({name} time, best runs): {100 * (out - plain) / plain:+.1f} % "
                f"(target <= 10 %); {(out - plain) / frames * 1e3:.0f} ms per frame"
            )


def bench_checkpoint(n: int, folder: Path) -> None:
    print(f"== checkpoint: N = {n} grains, {floes.get_num_threads()} threads")
    t0 = time.perf_counter()
    sim = lattice_sim(n)
    sim.run(steps=2)
    print(
        f"  set-up: {time.perf_counter() - t0:.1f} s; {sim.n_grains} grains, {sim.bond_count()} bonds, "
        f"{sim.contact_count()} contacts"
    )
    path = folder / "bench.ckpt.h5"
    for k in range(2):
        t0 = time.perf_counter()
        sim.checkpoint(path)
        t = time.perf_counter() - t0
        print(
            f"  write {k + 1}: {t:.2f} s (target < 5 s), file {os.path.getsize(path) / 1e6:.0f} MB"
        )
    t0 = time.perf_counter()
    b = floes.Simulation.restore(path, outputs=False)
    print(f"  restore (rebuild + set_state): {time.perf_counter() - t0:.2f} s, step {b.step}")
    path.unlink()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--grains", type=int, default=100_000)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--every", type=int, default=100)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--ckpt-grains", type=int, default=1_000_000)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--dir", default=None, help="folder for the files (default: a temporary one)")
    ap.add_argument("--skip-output", action="store_true")
    ap.add_argument("--skip-checkpoint", action="store_true")
    a = ap.parse_args()
    if a.threads:
        floes.set_num_threads(a.threads)
        getattr(floes, "set_adaptive_threads", lambda on: None)(False)  # the count as given (builds before 2026-12-22 have no choice)
    print(f"floes {floes.__version__} {floes.build_info()}")
    with tempfile.TemporaryDirectory(dir=a.dir) as d:
        if not a.skip_output:
            bench_output(a.grains, a.steps, a.every, Path(d), a.repeat)
        if not a.skip_checkpoint:
            bench_checkpoint(a.ckpt_grains, Path(d))


if __name__ == "__main__":
    main()
