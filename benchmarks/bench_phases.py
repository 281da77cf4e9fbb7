"""Where a step goes: the time per grain-step of each phase of a step, against the memory traffic
that phase must move at least, on this machine's measured memory bandwidth (docs/benchmarks.md,
"Where a step goes").

Three cases (the first two by default), each at N = 1e3, 1e4, 1e5, 1e6 grains, 1 and 2 OpenMP
threads, each (case, N, threads) in its own process so that its peak RSS is its own:
  contacts  the squeezed periodic triangular lattice of benchmarks/bench_contacts.py (Table 1 ice,
            `hertz-disk`, overlap 1 % of the radius, six contacts per grain, small random velocities);
  bonded    the same lattice with every touching pair also bonded (the Table 2 bond type
            below; six bonded and touching neighbours: three bonds, three contacts and three
            candidate pairs per grain; the printed contacts/grain and bonds/grain count ends: 6), random
            velocities of at most 1 mm/s: no bond breaks and no contact ends, so that every size
            does the same work per grain (the issue's "cost per grain-step flat");
  compressed the Table 2 sample of benchmarks/bench_bonds.py (floes.sample.dense_packing, radii
            [12.5, 37.5] m, bonded at gaps below 0.36 r_min: 4.9 bonds per grain) on a square
            scaled to N, under slow uniaxial compression (bottom band held, top band driven at
            1e-5 side/s). Bonds break from the bands inwards and contacts form, so that a
            size's work per grain depends on the steps it runs (the 1e3 sample loses 90 % of its
            bonds in the 20 000 steps it runs by default, the 1e4 one 3.5 % in 500): the
            phases of a realistic sample, but not a comparison over the sizes.
Samples are cached (--cache); "1e6" is 3 x 3 tiles of the 1e5 packing (9.0e5 grains; packing
1e6 grains takes many minutes).

The phases are the core's own timers (Simulation.set_profiling: one steady_clock read per phase
per step): kick1, drift (with the neighbour-list displacement check; since the integration is one
pass per step these two hold only the first step's pass of each run() call, amortised over its
steps: the later drifts are fused into kick2), neighbours (list rebuilds, amortised over the
steps), contacts, walls, bonds (the pair stages), gather (every component's per-grain sums, with
the forcing), kick2, end_of_step (bond failures, scheduled bondings).

Cost per grain-step over the sizes (the issue's "flat within 30 %", printed last per case and
thread count): the process CPU time of whole run() calls with the timers off, each at least
PLAIN_SECONDS long, the least of --chunks chunks (and of --repeat processes), over the thread
count and their grain-steps; the wall time beside it. Why those choices: the process CPU clock
(what the profile's cpu_seconds and getrusage read) counts another running thread's CPU time
only at that thread's scheduler ticks (a few ms: --clock-check), so that on 2 threads a chunk of
~25 ms reads up to ~15 % low or high and the least of several picks the low errors, and a phase
of a few ms is off by far more: the long chunks keep that below 1 %. The wall clock counts the
time the host takes the core away (steal), which a chunk of seconds (10^6 grains) cannot dodge
and one of 50 ms can; the CPU clock does not. And the timers' CPU-clock reads (system calls, ten
a step) would add several ns per grain-step at 10^3 grains.

Bytes: the compulsory traffic of each phase, counted from the code (TRAFFIC below): each array
element the phase reads or writes, once per step, as STREAM counts (no write-allocate traffic,
gathers of grain data assumed to hit cache: the grains are sorted row by row). The bandwidth is a
STREAM triad (a = b + s c, 3 x 8 bytes per element, 2**23 doubles per array: 192 MB) run by the core
(floes._core.stream_triad) with the same thread count, and the same on 12 MB (a cache-resident
triad: the last-level cache's bandwidth where that holds 12 MB). "x limit" is the measured time over the
time that traffic takes at that bandwidth: 1 means the phase runs at the memory-bandwidth limit.

    python benchmarks/bench_phases.py                         # everything (about 15 minutes)
    python benchmarks/bench_phases.py --sizes 1e4 1e5 --cases contacts --threads 1
    python benchmarks/bench_phases.py --overhead              # cost of the timers themselves
    python benchmarks/bench_phases.py --clock-check --threads 2   # lag of the process CPU clock
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

PHASES = ["kick1", "drift", "neighbours", "contacts", "walls", "bonds", "other", "gather", "kick2",
          "end_of_step"]

# Compulsory bytes and flops of each phase, counted from the code (cpp/floes/...), as
# (per grain, per candidate contact pair, per touching contact, per bond). Doubles are 8 bytes,
# storage positions (Index) 4, flags 1. See docs/benchmarks.md, "Where a step goes".
TRAFFIC = {
    # integrate/VelocityVerlet.cc kick: reads prescribed (4), prescribed_omega (1), m, fx, fy, vx,
    # vy, wx, wy, wz, Ix, Iz, mx, my, mz (13 doubles); writes vx, vy, wx, wy, wz (5 doubles)
    "kick1": dict(bytes=(4 + 1 + 13 * 8 + 5 * 8, 0, 0, 0), flops=(26, 0, 0, 0)),
    # kick2 is the fused pass of every step but a run's last (VelocityVerlet::kick_kick_drift:
    # the second half kick, the first of the next step and its drift; kick1 and drift then only
    # count in a run's first step): reads the flags (4 + 1), m, Ix, Iz, fx, fy, mx, my, mz, vx,
    # vy, wx, wy, wz, x, y, tx, ty, phi, x0, y0 (20 doubles); writes vx .. wz, x, y, tx, ty, phi
    # (10 doubles)
    "kick2": dict(bytes=(4 + 1 + 20 * 8 + 10 * 8, 0, 0, 0), flops=(2 * 26 + 17, 0, 0, 0)),
    # drift: reads x, y, vx, vy, wx, wy, wz, tx, ty, phi, x0, y0 (12); writes x, y, tx, ty, phi (5)
    "drift": dict(bytes=(12 * 8 + 5 * 8, 0, 0, 0), flops=(17, 0, 0, 0)),
    # contact/GrainContacts.h compute: per grain (gathered, once) x, y, r, vx, vy, wz, m, h (8
    # doubles) and material (4); per candidate pair a, b (2 x 4), xi (read + write), on (1),
    # fx, fy, ta, tb (4 doubles written); flops: 8 per candidate (distance test), 77 more per
    # touching contact (9 divisions, 3 square roots)
    "contacts": dict(bytes=(8 * 8 + 4, 2 * 4 + 2 * 8 + 1 + 4 * 8, 0, 0), flops=(0, 8, 77, 0)),
    # bond/BondKernels.inc (planar): per grain (gathered, once) x, y, vx, vy, wx, wy, wz; per bond
    # a, b (2 x 4), intact (1), type (4), 10 precomputed constants, the 6 state scalars (read +
    # write), the 8 results fx .. mjz (read + write: broken bonds keep theirs), failing (r + w);
    # flops 114 per bond (5 divisions, 2 square roots)
    "bonds": dict(bytes=(7 * 8, 0, 0, 2 * 4 + 1 + 4 + 10 * 8 + 2 * 6 * 8 + 2 * 8 * 8 + 2),
                  flops=(0, 0, 0, 114)),
    # Simulation::gather + the components' gather_block: per grain the offsets of the contact and
    # bond lists (2 x 4, GatherIndex's 32-bit entries) and 7 doubles written (pfx, pfy, fx, fy,
    # mx, my, mz); per candidate contact pair 2 entries (2 x 4), on (1), fx, fy, ta, tb (4
    # doubles); per bond 2 entries, intact (1) and the 8 results; flops: 6 per touching contact,
    # 10 per bond
    "gather": dict(bytes=(2 * 4 + 7 * 8, 2 * 4 + 1 + 4 * 8, 0, 2 * 4 + 1 + 8 * 8),
                   flops=(0, 0, 6, 10)),
}

# In-plane runs (docs/design.md, "In-plane runs": nothing tilts, e.g. the contact lattice): the
# kicks and drifts leave omega_1, omega_2, theta_1, theta_2 alone and read no I_x, M_1, M_2 (2
# divisions per kick instead of 4), the bond loop leaves the bonds' out-of-plane state alone,
# and the gather writes 5 doubles (no M_1, M_2).
TRAFFIC_IN_PLANE = {
    # kick: reads the flags (4 + 1), m, Iz, fx, fy, mz, vx, vy, wz (8 doubles); writes vx, vy, wz
    "kick1": dict(bytes=(4 + 1 + 8 * 8 + 3 * 8, 0, 0, 0), flops=(14, 0, 0, 0)),
    # the fused pass: reads the flags, m, Iz, fx, fy, mz, vx, vy, wz, x, y, phi, x0, y0 (13
    # doubles); writes vx, vy, wz, x, y, phi (6)
    "kick2": dict(bytes=(4 + 1 + 13 * 8 + 6 * 8, 0, 0, 0), flops=(2 * 14 + 13, 0, 0, 0)),
    # drift: reads x, y, vx, vy, wz, phi, x0, y0 (8); writes x, y, phi (3)
    "drift": dict(bytes=(8 * 8 + 3 * 8, 0, 0, 0), flops=(13, 0, 0, 0)),
    # the bond loop with its out-of-plane state (f_z, m_tw, m_bt) at +0: per grain (gathered)
    # x, y, vx, vy, wz; per bond as TRAFFIC's but 6 constants (no k_t J, k_n I_x, R/J, h/I_x),
    # 3 state scalars (f_n, f_t, m_bz) read + write and the 4 results in the plane (fx, fy,
    # miz, mjz: Bonds::result); flops 114 less the 16 of the increments of m_tw and m_bt
    # (their relative rotation rates included)
    "bonds": dict(bytes=(5 * 8, 0, 0, 2 * 4 + 1 + 4 + 6 * 8 + 2 * 3 * 8 + 2 * 4 * 8 + 2),
                  flops=(0, 0, 0, 98)),
    # the gather reads a bond's 4 results in the plane only (TRAFFIC's per-grain part: model())
    "gather": dict(bytes=(0, 2 * 4 + 1 + 4 * 8, 0, 2 * 4 + 1 + 4 * 8), flops=(0, 0, 6, 6)),
}

SIDE_TABLE2 = 8700.0  # bench_bonds.py's Table 2 sample: 30 147 grains on this square side [m]
TABLE2_BOND = dict(width_ratio=1.0, length_ratio=0.4, young=9e9, stiffness_ratio=2.0,
                   tensile_strength=5e4, compressive_strength=5e5, shear_strength=5e4,
                   thickness=0.5, retention=0.995)
# Steps per chunk (one run() call) by size, else 4e6 / N. A run's first step does its drift in a
# pass of its own (the later steps' drift is fused with the kicks) and its last step the second
# half kick alone: about one integration pass more per run() than per step, i.e. 1/steps of a
# pass on every step's cost. At least 20 steps per chunk keep that below 0.5 ns per grain-step at
# every size (with 4 steps at 10^6 grains it added 2 ns, a size-dependent bias on the flatness).
# The chunks timed with the timers off run at least this long [s], so that the process CPU
# clock's lag (another thread's time counted at its scheduler ticks: --clock-check) stays below
# 1 % of a chunk's CPU time on 2 threads.
PLAIN_SECONDS = 0.5
DEFAULT_STEPS = {case: {10_000: 100, 100_000: 40, 1_000_000: 20}
                 for case in ("contacts", "bonded", "compressed")}


def build_contacts(floes, n: int, speed: float = 0.01):
    """bench_contacts.py's squeezed lattice (its Python child, packing 'lattice'), random
    velocities of at most `speed` [m/s]."""
    r0, squeeze = 50.0, 0.01
    a = 2 * r0 * (1 - squeeze)
    ratio = np.sqrt(3) / 2
    cols = max(4, int(np.sqrt(n / ratio)))
    cols += cols % 2
    rows = max(4, n // cols)
    rows += rows % 2
    box = floes.Box(lo=(0.0, 0.0), hi=(cols * a, rows * a * ratio), periodic=(True, True))
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    x = (c + 0.5 * (r % 2)) * a
    y = r * a * ratio
    rng = np.random.default_rng(1)
    pos = np.stack([x.ravel() % box.hi[0], y.ravel() % box.hi[1]], 1)
    sim = floes.Simulation(dt=5e-4, box=box)
    sim.add_grains(position=pos, radius=np.full(x.size, r0), thickness=1.5,
                   material=floes.Material(), velocity=rng.uniform(-speed, speed, pos.shape))
    return sim


def build_bonded_lattice(floes, n: int):
    """The squeezed lattice of build_contacts, every touching pair also bonded with the Table 2
    bond type (three bonds and three contacts per grain), random velocities of at most 1 mm/s:
    no bond breaks and every contact stays, so that every size does the same work per grain."""
    sim = build_contacts(floes, n, speed=1e-3)
    sim.bond_neighbours(max_gap=1.0, bond_type=floes.BondType(**TABLE2_BOND))
    return sim


def table2_sample(floes, n: int, cache: Path):
    """(side, positions, radii): the Table 2 packing on a square for about n grains; above
    2e5 grains, 3 x 3 tiles of the packing for 1e5 (9e5 grains: packing 1e6 grains takes many
    minutes)."""
    path = cache / f"table2_{n}.npz"
    if path.exists():
        d = np.load(path)
        return float(d["side"]), d["pos"], d["rad"]
    if n > 200_000:
        tile, tpos, trad = table2_sample(floes, 100_000, cache)
        side = 3 * tile
        pos = np.concatenate([tpos + (kx * tile, ky * tile) for ky in range(3) for kx in range(3)])
        rad = np.tile(trad, 9)
    else:
        side = SIDE_TABLE2 * np.sqrt(n / 30_147)
        pos, rad = floes.sample.dense_packing(size=(side, side), radius=(12.5, 37.5), seed=1)
    cache.mkdir(parents=True, exist_ok=True)
    np.savez(path, side=side, pos=pos, rad=rad)
    return side, pos, rad


def build_bonded(floes, n: int, cache: Path):
    """bench_bonds.py's Table 2 case on a square scaled to about n grains."""
    side, pos, rad = table2_sample(floes, n, cache)
    sim = floes.Simulation(dt=5e-4, seed=1)
    sim.add_grains(position=pos, radius=rad, thickness=1.5, material=floes.Material())
    sim.bond_neighbours(max_gap=0.36 * 12.5, bond_type=floes.BondType(**TABLE2_BOND))
    y = sim.grains.position[:, 1]
    band = 2 * 37.5
    sim.prescribe_motion(np.flatnonzero(y < band), velocity=(0.0, 0.0), omega=0.0)
    sim.prescribe_motion(np.flatnonzero(y > side - band), velocity=(0.0, -side * 1e-5), omega=0.0)
    return sim


def peak_rss() -> int:
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def timed_run(sim, steps: int) -> tuple[float, float]:
    """Wall and process CPU seconds (user + system, all threads) of sim.run(steps)."""
    rb = resource.getrusage(resource.RUSAGE_SELF)
    t0 = time.perf_counter()
    sim.run(steps=steps)
    wall = time.perf_counter() - t0
    ra = resource.getrusage(resource.RUSAGE_SELF)
    return wall, (ra.ru_utime - rb.ru_utime) + (ra.ru_stime - rb.ru_stime)


def child(case: str, n: int, threads: int, steps: int, cache: Path, overhead: bool,
          chunks_of: int) -> dict:
    import floes
    from floes import _core

    floes.set_num_threads(threads)
    getattr(floes, "set_adaptive_threads", lambda on: None)(False)  # the count as given (builds before 2026-12-22 have no choice)
    builders = {"contacts": lambda: build_contacts(floes, n),
                "bonded": lambda: build_bonded_lattice(floes, n),
                "compressed": lambda: build_bonded(floes, n, cache)}
    sim = builders[case]()
    core = sim._cpp
    sim.run(steps=5)  # lists built, caches warm
    out = dict(case=case, grains=sim.n_grains, threads=threads, steps=steps)
    if overhead:  # rounds alternating timers off / on; best CPU time of each
        best = {False: np.inf, True: np.inf}
        for _ in range(5):
            for on in (False, True):
                core.set_profiling(on)
                c = time.process_time()
                sim.run(steps=steps)
                best[on] = min(best[on], time.process_time() - c)
        out.update(cpu_off=best[False], cpu_on=best[True])
        # the cost of one mark, read off the empty phases (walls, other: no walls, no added
        # component), with the wall clock only and with the CPU clock too
        for cpu in (False, True):
            core.set_profiling(True, cpu=cpu)
            core.reset_profile()
            sim.run(steps=steps)
            p = core.profile()
            t = p["cpu_seconds"] if cpu else p["seconds"]  # CPU: no preemption counted
            out["mark_cpu" if cpu else "mark_wall"] = 0.5 * (t["walls"] + t["other"]) / p["steps"]
            out["step_cpu" if cpu else "step_wall"] = sum(t.values()) / p["steps"]
        return out
    core.set_profiling(True, cpu=True)
    # `chunks` runs of `steps` steps: per phase the least time of a chunk (the machine is shared:
    # the least is the one least disturbed), but the neighbour lists' mean (rebuilds are rare)
    chunks = []
    for _ in range(chunks_of):
        core.reset_profile()
        wall, cpu = timed_run(sim, steps)
        chunks.append(dict(core.profile(), wall=wall, cpu=cpu))
    prof = {"rebuilds": sum(c["rebuilds"] for c in chunks)}
    for key in ("seconds", "cpu_seconds"):
        prof[key] = {p: (np.mean if p == "neighbours" else min)([c[key][p] for c in chunks])
                     for p in PHASES}
    best = min(chunks, key=lambda c: c["cpu"])
    wall, cpu = best["wall"], best["cpu"]
    # as many chunks with the timers off (the process CPU clock is a system call, 1-6 us a read,
    # ten reads a step), each of at least PLAIN_SECONDS: their least CPU time is the flatness
    # figure (spread(), cost_ns())
    core.set_profiling(False)
    plain_steps = max(steps, int(np.ceil(PLAIN_SECONDS * steps / wall)))
    plain = [timed_run(sim, plain_steps) for _ in range(chunks_of)]
    out.update(
        chunks=chunks_of, wall=wall, cpu=cpu, plain_steps=plain_steps,
        wall_best=min(c[0] for c in plain), cpu_best=min(c[1] for c in plain),
        seconds=prof["seconds"], cpu_seconds=prof["cpu_seconds"], rebuilds=prof["rebuilds"],
        candidates=int(core.candidate_pair_count()),
        contacts=int(sim.contact_count()), bonds=int(sim.bond_count()),
        core_bytes=int(core.memory_bytes()), peak_rss=peak_rss(),
        # an older build has no in-plane path
        in_plane=bool(getattr(core, "last_run_in_plane", lambda: False)()),
        load=os.getloadavg()[0],
        bandwidth=_core.stream_triad(1 << 23, 20),  # 192 MB: memory
        bandwidth_cache=_core.stream_triad(1 << 19, 100))  # 12 MB: the 32 MB L3 of the test machine
    return out


def model(phase: str, r: dict) -> tuple[float, float]:
    """Compulsory bytes and flops per grain-step of a phase."""
    planar = r.get("in_plane", False)
    t = (TRAFFIC_IN_PLANE if planar and phase in TRAFFIC_IN_PLANE else TRAFFIC).get(phase)
    if t is None:
        return float("nan"), float("nan")
    n = r["grains"]
    cand = r["candidates"]
    counts = (1.0, cand / n, r["contacts"] / n, r["bonds"] / n)
    if phase == "contacts" and r["candidates"] == 0:
        counts = (0.0, 0.0, 0.0, 0.0)
    if phase == "bonds" and r["bonds"] == 0:
        counts = (0.0, 0.0, 0.0, 0.0)
    if phase in ("kick1", "drift"):  # a run's first step only (then in kick2's fused pass)
        counts = tuple(c / r["steps"] for c in counts)
    if phase == "gather":  # a list with no pairs is skipped (its offsets not read)
        b = t["bytes"]
        per_grain = (5 if planar else 7) * 8 + (4 if cand else 0) + (4 if r["bonds"] else 0)
        return (per_grain + b[1] * counts[1] + b[3] * counts[3],
                sum(f * c for f, c in zip(t["flops"], counts)))
    return (sum(b * c for b, c in zip(t["bytes"], counts)),
            sum(f * c for f, c in zip(t["flops"], counts)))


def report(results: list[dict]) -> None:
    """Per phase: wall and CPU time per grain-step (CPU of all threads over the thread count:
    the time the phase takes when its threads have the cores), the compulsory traffic and flops,
    the time that traffic takes at the measured triad bandwidth, and the ratio (x limit)."""
    for r in results:
        n, steps, thr = r["grains"], r["steps"], r["threads"]
        gs = n * steps
        # each phase's time includes one mark (a clock read); the empty phases (walls, other:
        # no walls, no added component) measure it: it is subtracted from every phase
        mark = min(r["cpu_seconds"]["walls"], r["cpu_seconds"]["other"])
        r = dict(r, cpu_seconds={k: max(0.0, v - mark) for k, v in r["cpu_seconds"].items()})
        shown = [p for p in PHASES if p not in ("walls", "other")]
        wall_total = sum(r["seconds"][p] for p in shown)
        cpu_total = sum(r["cpu_seconds"][p] for p in shown)
        bw = r["bandwidth"]
        print(f"\n## {r['case']}  N = {n}  threads {thr}  {r['chunks']} x {steps} steps  "
              f"rebuilds {r['rebuilds']}  {'in-plane  ' if r.get('in_plane') else ''}"
              f"load {r['load']:.2f}  cpu/wall {r['cpu'] / r['wall']:.2f}  "
              f"timer {1e6 * mark / steps:.1f} us/mark (subtracted)")
        print(f"# candidate pairs/grain {r['candidates'] / n:.2f}  "
              f"contacts/grain {2 * r['contacts'] / n:.2f}  bonds/grain {2 * r['bonds'] / n:.2f}  "
              f"triad {bw / 1e9:.1f} GB/s (12 MB: {r.get('bandwidth_cache', float('nan')) / 1e9:.1f})  "
              f"grain-steps/s {n * r['plain_steps'] / r['wall_best']:.3g} (wall, timers off), "
              f"{gs * thr / cpu_total:.3g} (CPU / threads)  core {r['core_bytes'] / n:.0f} B/grain  "
              f"peak RSS {r['peak_rss'] / n:.0f} B/grain")
        print(f"{'phase':>12} {'wall ns/gs':>10} {'CPU ns/gs':>9} {'share':>6} {'B/gs':>6} "
              f"{'flop/gs':>7} {'ns at BW':>8} {'x limit':>7} {'GB/s':>6} {'Gflop/s':>7}")
        tb = tf = tl = 0.0
        for p in PHASES:
            s, c = r["seconds"][p], r["cpu_seconds"][p]
            if p in ("walls", "other") or (p in ("bonds", "end_of_step") and not r["bonds"]):
                continue  # nothing to do in these cases (no walls, no added component)
            ns_w, ns = 1e9 * s / gs, 1e9 * c / thr / gs
            b, f = model(p, r)
            lim = 1e9 * b / bw if b == b else float("nan")
            if b == b:
                tb, tf, tl = tb + b, tf + f, tl + lim
            ratio = ns / lim if lim == lim and lim > 0 else float("nan")
            print(f"{p:>12} {ns_w:>10.1f} {ns:>9.1f} {100 * c / cpu_total:>5.1f}% {b:>6.0f} "
                  f"{f:>7.0f} {lim:>8.1f} {ratio:>7.2f} {b / ns if ns > 0 else float('nan'):>6.1f} "
                  f"{f / ns if ns > 0 else 0:>7.2f}")
        ns_w, ns = 1e9 * wall_total / gs, 1e9 * cpu_total / thr / gs
        print(f"{'step':>12} {ns_w:>10.1f} {ns:>9.1f} {100.0:>5.1f}% {tb:>6.0f} {tf:>7.0f} "
              f"{tl:>8.1f} {ns / tl:>7.2f} {tb / ns:>6.1f} {tf / ns:>7.2f}")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", nargs="+", type=float, default=[1e3, 1e4, 1e5, 1e6])
    ap.add_argument("--cases", nargs="+", default=["contacts", "bonded"],
                    choices=["contacts", "bonded", "compressed"])
    ap.add_argument("--threads", nargs="+", type=int, default=[1, 2])
    ap.add_argument("--steps", type=int, default=None, help="steps per case (default by size)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="best (least cost_ns: CPU time of a chunk) of this many runs per case")
    ap.add_argument("--chunks", type=int, default=5,
                    help="runs of --steps steps per case: per phase the least time of one")
    ap.add_argument("--cache", default="/tmp/floes_bench_phases", help="sample cache folder")
    ap.add_argument("--overhead", action="store_true",
                    help="instead: CPU time of runs with the timers off and on, alternating")
    ap.add_argument("--clock-check", action="store_true",
                    help="instead: how far the process CPU clock lags on --threads threads")
    ap.add_argument("--json", default=None, help="also write the results to this file")
    ap.add_argument("--child", nargs=3, metavar=("CASE", "N", "THREADS"))
    args = ap.parse_args(argv)
    cache = Path(args.cache)
    if args.clock_check:
        clock_check(max(args.threads))
        return
    if args.child:
        case, n, threads = args.child[0], int(args.child[1]), int(args.child[2])
        print(json.dumps(child(case, n, threads, args.steps, cache, args.overhead, args.chunks)))
        return
    import floes

    print(f"# bench_phases: cpus {os.cpu_count()}; floes {floes.__file__}; "
          f"OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY', '(default)')}")
    results = []
    for case in args.cases:
        for size in args.sizes:
            n = int(size)
            steps = args.steps or DEFAULT_STEPS[case].get(n, max(10, int(4e6 / n)))
            for threads in args.threads:
                best = None
                for _ in range(args.repeat):
                    p = subprocess.run([sys.executable, __file__, "--child", case, str(n),
                                        str(threads), "--steps", str(steps), "--cache",
                                        str(cache), "--chunks", str(args.chunks)] + (["--overhead"] if args.overhead else []),
                                       capture_output=True, text=True)
                    if p.returncode != 0:
                        sys.exit(p.stderr)
                    r = json.loads(p.stdout.strip().splitlines()[-1])
                    if args.overhead:
                        marks = len(PHASES)  # clock reads per step
                        print(f"{case:>8} N {r['grains']:>8} thr {threads}  CPU s timers off "
                              f"{r['cpu_off']:.4f} on {r['cpu_on']:.4f} "
                              f"({100 * (r['cpu_on'] / r['cpu_off'] - 1):+.2f} %); one mark "
                              f"{1e9 * r['mark_wall']:.0f} ns (wall clock: "
                              f"{100 * marks * r['mark_wall'] / r['step_wall']:.3f} % of a step), "
                              f"{1e9 * r['mark_cpu']:.0f} ns (with the CPU clock, its CPU time: "
                              f"{100 * marks * r['mark_cpu'] / r['step_cpu']:.2f} %)", flush=True)
                        best = r
                        break
                    if best is None or cost_ns(r) < cost_ns(best):
                        best = r
                results.append(best)
                if not args.overhead:
                    report([best])
                    sys.stdout.flush()
    if not args.overhead:
        spread(results)
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))


def step_ns(r: dict) -> float:
    """CPU ns per grain-step of a whole step from the profile (all phases, the timer's cost
    subtracted), over the thread count; on 2 threads biased low at small N (see cost_ns)."""
    mark = min(r["cpu_seconds"]["walls"], r["cpu_seconds"]["other"])
    cpu = sum(max(0.0, r["cpu_seconds"][p] - mark) for p in PHASES if p not in ("walls", "other"))
    return 1e9 * cpu / r["threads"] / (r["grains"] * r["steps"])


def wall_ns(r: dict) -> float:
    """Wall ns per grain-step: the least wall time of the chunks timed with the timers off."""
    return 1e9 * r["wall_best"] / (r["grains"] * r["plain_steps"])


def cost_ns(r: dict) -> float:
    """CPU ns per grain-step over the thread count: the least CPU time of the chunks timed with
    the timers off (whole run() calls of at least PLAIN_SECONDS), the flatness figure. Exact on
    one thread and immune to the host taking the core away (steal time), which the wall clock
    counts: a chunk of seconds (10^6 grains) cannot dodge it where one of 50 ms (10^4) can. On
    2 threads the process CPU clock counts the other thread's time only at its scheduler ticks
    (--clock-check): over a chunk of 0.5 s that is below 1 % (the profile's per-phase CPU times,
    over one phase of a few ms, are far less exact: there the wall times are the figures)."""
    return 1e9 * r["cpu_best"] / r["threads"] / (r["grains"] * r["plain_steps"])


def spread(results: list[dict]) -> None:
    """The cost per grain-step over the sizes, per case and thread count: the dearest size over
    the cheapest (the issue's target: flat within 30 %), by cost_ns(); the wall time beside it."""
    groups: dict = {}
    for r in results:
        groups.setdefault((r["case"], r["threads"]), []).append(r)
    print("\n## cost per grain-step over the sizes (CPU ns / threads, whole run() calls, timers "
          "off; wall ns in brackets)")
    for (case, thr), rs in groups.items():
        if len(rs) < 2:
            continue
        ns = {r["grains"]: (cost_ns(r), wall_ns(r)) for r in rs}
        cells = "  ".join(f"N {n}: {c:.1f} ({w:.1f})" for n, (c, w) in sorted(ns.items()))
        ratios = []
        for k in (0, 1):
            v = [x[k] for x in ns.values()]
            ratios.append(max(v) / min(v))
        print(f"{case:>8} threads {thr}  {cells}  dearest / cheapest {ratios[0]:.2f} "
              f"({100 * (ratios[0] - 1):+.0f} %; wall {100 * (ratios[1] - 1):+.0f} %)")


def clock_check(threads: int) -> None:
    """How far the process CPU clock (what cpu=True profiles and getrusage read) lags behind
    the CPU time of `threads` busy threads: OpenMP triads (floes._core.stream_triad, 1.5 MB) of
    several lengths (their median printed), 40 of each, process CPU time over threads x wall time
    (1.00: exact)."""
    from floes import _core
    import floes

    floes.set_num_threads(threads)
    n = 1 << 16
    t = time.perf_counter()
    _core.stream_triad(n, 50)
    per_rep = (time.perf_counter() - t) / 50
    print(f"# process CPU time / ({threads} x wall time) of OpenMP triads (1.00: exact)")
    for ms in (0.3, 1.0, 3.0, 10.0, 30.0, 100.0):
        reps = max(1, int(1e-3 * ms / per_rep))
        q, w = [], []
        for _ in range(40):
            c, t = time.process_time(), time.perf_counter()
            _core.stream_triad(n, reps)
            w.append(time.perf_counter() - t)
            q.append((time.process_time() - c) / (threads * w[-1]))
        print(f"  {1e3 * np.median(w):7.2f} ms: mean {np.mean(q):.3f}  least {min(q):.3f}  "
              f"most {max(q):.3f}")


if __name__ == "__main__":
    t0 = time.time()
    main()
    if "--child" not in sys.argv:
        print(f"# total {time.time() - t0:.0f} s")
