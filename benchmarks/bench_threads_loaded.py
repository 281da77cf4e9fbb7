"""Threads on a loaded machine: a small bonded sample run on one thread, on all threads with
the thread count fixed, and on all threads with run()'s choice by timing (ThreadChoice,
docs/design.md "Threads on a loaded machine"), first on the machine as it is, then with busy
processes on every core (docs/benchmarks.md, "Threads on a loaded machine").

    python benchmarks/bench_threads_loaded.py                 # 1 000 grains, 4 000 steps
    python benchmarks/bench_threads_loaded.py --grains 3000 --steps 2000 --busy 1

Prints the wall time and grain-steps per second of each; the results are the same bits in every
configuration (checked: the final positions are compared).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
import bench_phases  # noqa: E402  (the Table 2 bonded sample under slow compression)


def run(floes, n: int, steps: int, threads: int, adaptive: bool, cache: Path) -> dict:
    floes.set_num_threads(threads)
    floes.set_adaptive_threads(adaptive)
    sim = bench_phases.build_bonded(floes, n, cache)
    sim.run(steps=20)  # lists built, bonds' gather ready
    t0 = time.perf_counter()
    sim.run(steps=steps)
    wall = time.perf_counter() - t0
    choice = sim._cpp.thread_choice()
    return dict(wall=wall, rate=len(sim.grains) * steps / wall, choice=choice,
                pos=np.array(sim.grains.position), n=len(sim.grains))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grains", type=int, default=1000)
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--threads", type=int, default=os.cpu_count() or 2,
                    help="the threads of the multi-threaded runs (default: the cpus)")
    ap.add_argument("--busy", type=int, default=None,
                    help="busy processes in the loaded round (default: the cpus)")
    ap.add_argument("--cache", default="/tmp/floes_bench_phases", help="sample cache folder")
    args = ap.parse_args(argv)
    import floes

    busy_n = os.cpu_count() if args.busy is None else args.busy
    cache = Path(args.cache)
    print(f"# bench_threads_loaded: cpus {os.cpu_count()}; floes {Path(floes.__file__).parent}; "
          f"OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY', '(default)')}")
    configs = [("1 thread", 1, False), (f"{args.threads} threads, fixed", args.threads, False),
               (f"{args.threads} threads, chosen by timing", args.threads, True)]
    ref = None
    for label, busy in (("as it is", 0), (f"{busy_n} busy processes", busy_n)):
        procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"])
                 for _ in range(busy)]
        try:
            time.sleep(0.5 if busy else 0.0)
            load = os.getloadavg()[0]
            print(f"\n## machine {label} (load {load:.2f})")
            for name, threads, adaptive in configs:
                r = run(floes, args.grains, args.steps, threads, adaptive, cache)
                if ref is None:
                    ref = r["pos"]
                same = "same bits" if np.array_equal(r["pos"], ref) else "DIFFERENT RESULT"
                c = r["choice"]
                extra = ""
                if adaptive:
                    extra = (f"  (switches {c['switches']}, at the end {c['chosen']} thread(s); "
                             f"last measured {c['seconds_per_step_one'] * 1e6:.0f} us/step on "
                             f"1, {c['seconds_per_step_all'] * 1e6:.0f} on {threads})")
                print(f"{name:>34}: {r['wall']:7.2f} s  {r['rate']:.3g} grain-steps/s  "
                      f"[{same}]{extra}")
        finally:
            for p in procs:
                p.kill()
            for p in procs:
                p.wait()
    print(f"# {ref.shape[0]} grains, {args.steps} steps each")


if __name__ == "__main__":
    main()
