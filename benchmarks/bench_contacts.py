"""Contact-network benchmark: grain-steps per second and peak memory of a dense contact network.

Two systems (cpp/floes/io/BenchmarkCase.cc), both periodic, Table 1 ice, `hertz-disk`:
  lattice  a squeezed triangular lattice (overlap 1 % of the radius): six contacts per grain;
  poly     the same lattice with radii 1.0-1.1 x half the spacing and jittered centres: a dense
           polydisperse pack with nearly six overlapping contacts per grain.
at N = 1e4, 1e5, 1e6 grains with 1 and 2 OpenMP threads. Each case runs in its own process
(`floes-sim --benchmark`, or the Python API with --api python) so that its peak RSS is its own.
Prints a table; never asserts on time. The machine's load average is printed with every line: the
figures mean little when other work shares the cores. The table also gives the timed run's CPU time
over its wall time: about the thread count when the threads really ran; less means other processes
held the cores (floes-sim mode estimates it by subtracting a run with --steps 0). A case whose
threads did not all run is retried (--retries). With --api python the last column is the rate per
CPU second times the thread count (the wall rate the run would have had with its cores to itself,
less any time lost waiting at barriers: the figure to compare builds by on a loaded machine,
--by cpu).

Targets (the issue tracker, 2-core machine): >= 1e7 grain-steps/s with 2 threads at N = 1e5, parallel
efficiency >= 85 % from 1 to 2 threads, <= 1 KB per grain at N = 1e6.

    python benchmarks/bench_contacts.py                    # everything (about a minute)
    python benchmarks/bench_contacts.py --sizes 1e4 1e5 --packings poly --threads 2
    python benchmarks/bench_contacts.py --api python       # through floes.Simulation
    python benchmarks/bench_contacts.py --exe build/tests/cpp/app/floes-sim
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import re
import subprocess
import sys
import textwrap
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_STEPS = {10_000: 400, 100_000: 60, 1_000_000: 10}


def find_exe(given: str | None) -> str:
    if given:
        return given
    for pattern in ("build/tests/cpp/app/floes-sim", "build/*/cpp/app/floes-sim"):
        hits = sorted(glob.glob(str(ROOT / pattern)), key=os.path.getmtime, reverse=True)
        if hits:
            return hits[0]
    sys.exit("bench_contacts: floes-sim not found; build it (bash scripts/dev-build.sh NAME) "
             "or pass --exe")


def run_floes_sim(exe: str, n: int, packing: str, threads: int, steps: int, env: dict) -> dict:
    """One floes-sim run; its CPU time per wall time of the timed steps is estimated by
    subtracting a run with --steps 0 (set-up and the 5 warm-up steps only)."""
    r = _floes_sim_once(exe, n, packing, threads, steps, env)
    base = _floes_sim_once(exe, n, packing, threads, 0, env)
    r["cpu_per_wall"] = max(0.0, r["cpu"] - base["cpu"]) / r["seconds"]
    return r


def _floes_sim_once(exe: str, n: int, packing: str, threads: int, steps: int, env: dict) -> dict:
    cmd = [exe, "--benchmark", "--grains", str(n), "--packing", packing, "--steps", str(steps),
           "--threads", str(threads)]
    pid = os.fork()
    if pid == 0:  # child: exec floes-sim with stdout to a pipe file
        fd = os.open(f"/tmp/bench_contacts_{os.getpid()}.out",
                     os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        os.dup2(fd, 1)
        os.dup2(fd, 2)
        os.execve(exe, cmd, env)
    _, status, usage = os.wait4(pid, 0)
    path = f"/tmp/bench_contacts_{pid}.out"
    out = Path(path).read_text()
    os.unlink(path)
    if os.waitstatus_to_exitcode(status) != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{out}")
    m1 = re.search(r"grains (\d+) packing (\S+) threads (\d+) steps (\d+) contacts (\d+)", out)
    m2 = re.search(r"wall ([\d.]+) s\s+grain-steps/s ([\d.eE+infa-]+)\s+bytes/grain (\d+)", out)
    if not (m1 and m2):
        raise RuntimeError(f"unexpected floes-sim output:\n{out}")
    grains = int(m1.group(1))
    return {"grains": grains, "threads": int(m1.group(3)), "steps": int(m1.group(4)),
            "contacts": int(m1.group(5)),  # touching pairs
            "seconds": float(m2.group(1)),
            "rate": float(m2.group(2)), "core_bytes": float(m2.group(3)),
            "peak_rss": usage.ru_maxrss * 1024, "cpu": usage.ru_utime + usage.ru_stime}


PY_CHILD = textwrap.dedent("""
    import json, sys, time
    import numpy as np
    import floes
    n, packing, threads, steps = int(sys.argv[1]), sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    floes.set_num_threads(threads)
    getattr(floes, "set_adaptive_threads", lambda on: None)(False)  # the count as given (builds before 2026-12-22 have no choice)
    r0, squeeze = 50.0, 0.01
    a = 2 * r0 * (1 - squeeze)
    ratio = np.sqrt(3) / 2
    cols = max(4, int(np.sqrt(n / ratio))); cols += cols % 2
    rows = max(4, n // cols); rows += rows % 2
    box = floes.Box(lo=(0.0, 0.0), hi=(cols * a, rows * a * ratio), periodic=(True, True))
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    x = (c + 0.5 * (r % 2)) * a
    y = r * a * ratio
    rng = np.random.default_rng(1)
    radius = np.full(x.size, r0)
    if packing == "poly":
        radius = 0.5 * a * (1.05 + 0.05 * rng.uniform(-1, 1, x.size))
        x = x + 0.01 * a * rng.uniform(-1, 1, x.shape)
        y = y + 0.01 * a * rng.uniform(-1, 1, y.shape)
    pos = np.stack([x.ravel() % box.hi[0], y.ravel() % box.hi[1]], 1)
    sim = floes.Simulation(dt=5e-4, box=box)
    sim.add_grains(position=pos, radius=radius, thickness=1.5, material=floes.Material(),
                   velocity=rng.uniform(-0.01, 0.01, pos.shape))
    sim.run(steps=5)
    t, c = time.perf_counter(), time.process_time()
    sim.run(steps=steps)
    s, cpu = time.perf_counter() - t, time.process_time() - c
    hwm = 0
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            hwm = int(line.split()[1]) * 1024
    print(json.dumps({"grains": sim.n_grains, "threads": threads, "steps": steps,
                      "contacts": sim.contact_count(), "seconds": s,
                      "rate": sim.n_grains * steps / s,
                      "cpu_rate": sim.n_grains * steps * threads / cpu,
                      "core_bytes": sim._cpp.memory_bytes() / sim.n_grains, "peak_rss": hwm,
                      "cpu_per_wall": cpu / s}))
""")


def run_python(n: int, packing: str, threads: int, steps: int, env: dict) -> dict:
    p = subprocess.run([sys.executable, "-c", PY_CHILD, str(n), packing, str(threads), str(steps)],
                       capture_output=True, text=True, env=env)
    if p.returncode != 0:
        raise RuntimeError(p.stderr)
    return json.loads(p.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", nargs="+", type=float, default=[1e4, 1e5, 1e6])
    ap.add_argument("--packings", nargs="+", default=["lattice", "poly"],
                    choices=["lattice", "poly"])
    ap.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--steps", type=int, default=None, help="steps per case (default by size)")
    ap.add_argument("--repeat", type=int, default=1, help="best of this many runs per case")
    ap.add_argument("--by", choices=["wall", "cpu"], default="wall",
                    help="best of the repeats by wall-clock rate or by rate per CPU second x "
                         "threads (the one to use on a shared, loaded machine)")
    ap.add_argument("--retries", type=int, default=3,
                    help="extra tries for a case whose threads were not all running")
    ap.add_argument("--api", choices=["floes-sim", "python"], default="floes-sim")
    ap.add_argument("--exe", default=None, help="path of floes-sim")
    ap.add_argument("--json", default=None, help="also write the results to this file")
    args = ap.parse_args(argv)

    env = dict(os.environ)
    exe = find_exe(args.exe) if args.api == "floes-sim" else None
    print(f"# bench_contacts: api {args.api}{' ' + exe if exe else ''}; cpus {os.cpu_count()}; "
          f"OMP_WAIT_POLICY={env.get('OMP_WAIT_POLICY', '(default)')}")
    hdr = (f"{'N':>9} {'packing':>8} {'thr':>3} {'steps':>5} {'contacts/grain':>14} "
           f"{'grain-steps/s':>13} {'core B/N':>8} {'RSS B/N':>8} {'load1':>5} {'cpu/wall':>8} "
           f"{'per CPU s x thr':>15}")
    print(hdr)
    results = []
    for size in args.sizes:
        n = int(size)
        steps = args.steps or DEFAULT_STEPS.get(n, max(10, int(4e6 / n)))
        for packing in args.packings:
            for threads in args.threads:
                best = None
                tries = 0
                while tries < args.repeat or (tries < args.repeat + args.retries
                                              and best["cpu_per_wall"] < 0.9 * threads):
                    # a run whose threads did not all get a core is retried
                    tries += 1
                    load = os.getloadavg()[0]
                    if args.api == "floes-sim":
                        r = run_floes_sim(exe, n, packing, threads, steps, env)
                    else:
                        r = run_python(n, packing, threads, steps, env)
                    r.update(packing=packing, load=load)
                    key = "cpu_rate" if args.by == "cpu" and "cpu_rate" in r else "rate"
                    if best is None or r[key] > best[key]:
                        best = r
                results.append(best)
                r = best
                print(f"{r['grains']:>9} {packing:>8} {r['threads']:>3} {r['steps']:>5} "
                      f"{2 * r['contacts'] / r['grains']:>14.2f} {r['rate']:>13.4g} "
                      f"{r['core_bytes']:>8.0f} {r['peak_rss'] / r['grains']:>8.0f} "
                      f"{r['load']:>5.2f} {r.get('cpu_per_wall', float('nan')):>8.2f} "
                      f"{r.get('cpu_rate', float('nan')):>15.4g}", flush=True)
    # parallel efficiency
    print("\n# parallel efficiency (rate with 2 threads / (2 x rate with 1 thread))")
    for size in args.sizes:
        for packing in args.packings:
            one = [r for r in results if r["packing"] == packing and r["threads"] == 1
                   and abs(r["grains"] - size) / size < 0.01]
            two = [r for r in results if r["packing"] == packing and r["threads"] == 2
                   and abs(r["grains"] - size) / size < 0.01]
            if one and two:
                print(f"{int(size):>9} {packing:>8} speed-up {two[0]['rate'] / one[0]['rate']:.2f}"
                      f"  efficiency {100 * two[0]['rate'] / (2 * one[0]['rate']):.0f} %")
    print("# targets: >= 1e7 grain-steps/s (2 threads, N = 1e5); efficiency >= 85 %; "
          "<= 1000 B/grain at N = 1e6")
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    t0 = time.time()
    main()
    print(f"# total {time.time() - t0:.0f} s")
