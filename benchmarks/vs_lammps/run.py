"""floes against LAMMPS on the same samples, side by side (docs/benchmarks.md, "floes against LAMMPS").

Cases (one generator, sample.py, writes each for both codes):
  bonded    30 000 Table 2 disks, about 73 400 bonds, slow uniaxial compression (bottom band
            held, top band driven down at side · 1e-5 s⁻¹);
  fracture  the same sample with the whole of it loaded at once (affine compression velocity
            field, 2e-4 s⁻¹): about half of the bonds break over the timed steps; the rate is
            over that breaking phase;
  contacts  10⁵ disks, contacts only: the squeezed periodic crystal of bench_contacts.py;
  physics   the checks where the models overlap: bond stiffness (reaction force of the bonded
            sample at a small strain; two bonded disks stretched, sheared and bent) and the
            contact law (two-disk normal force at an overlap, restitution of a collision).

LAMMPS (benchmarks/vs_lammps/.venv from setup.sh) runs on 1 and 2 MPI ranks, floes (the Python
that runs this script) on 1 and 2 OpenMP threads, each in its own process, interleaved, for the
same steps with the same Δt after the same warm-up steps. Timed: LAMMPS's loop time of the timed
`run` (its log), floes's `sim.run`. Set-up is excluded from both. Prints grain-steps/s, the
ratio floes/LAMMPS at equal worker counts, each run's CPU time over wall time (about the worker
count when the workers had the cores) and the 1-minute load average during the run.

    bash benchmarks/vs_lammps/setup.sh && python benchmarks/vs_lammps/run.py
    python benchmarks/vs_lammps/run.py --cases bonded contacts --steps 200 --ranks 1 --threads 1

No assertions: figures only. Not part of the tests.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import sample as S

VENV = HERE / ".venv"


# ----------------------------------------------------------------------------- LAMMPS
def lammps_env() -> tuple[list, dict]:
    """The command prefix of the wheel's lmp and the environment it needs."""
    py = VENV / "bin" / "python"
    if not py.exists():
        sys.exit("run.py: no LAMMPS environment; run: bash benchmarks/vs_lammps/setup.sh")
    code = "import os, lammps; print(os.path.join(os.path.dirname(lammps.__file__), 'lmp'))"
    lmp = subprocess.run([str(py), "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = str(VENV / "lib") + (":" + env["LD_LIBRARY_PATH"]
                                                  if env.get("LD_LIBRARY_PATH") else "")
    env["OMP_NUM_THREADS"] = "1"  # pure MPI
    return [lmp], env


def run_lammps(script: str, workdir: Path, name: str, ranks: int = 1, timeout: float = 900) -> str:
    """Runs a LAMMPS input on `ranks` MPI ranks; returns its log."""
    cmd, env = lammps_env()
    inp = workdir / f"in.{name}"
    log = workdir / f"log.{name}"
    inp.write_text(script)
    full = [str(VENV / "bin" / "mpiexec"), "-n", str(ranks)] + cmd + [
        "-in", str(inp), "-log", str(log), "-screen", "none", "-nocite"]
    p = subprocess.run(full, cwd=workdir, env=env, capture_output=True, text=True, timeout=timeout,
                       check=False)
    text = log.read_text() if log.exists() else ""
    if p.returncode != 0:
        raise RuntimeError(f"LAMMPS failed ({' '.join(full)}):\n{p.stdout[-3000:]}\n"
                           f"{p.stderr[-3000:]}\n{text[-3000:]}")
    return text


def lammps_values(log: str) -> dict:
    """The `print "VALUE name x"` lines of a log."""
    return {m.group(1): float(m.group(2))
            for m in re.finditer(r"^VALUE (\S+) (\S+)$", log, re.MULTILINE)}


def bench_lammps(case: str, s: S.Sample, data: Path, ranks: int, steps: int, warm: int) -> dict:
    lines = [S.lammps_settings(s, str(data)),
             "fix integrate free nve/bpm/sphere disc"]
    if s.ids(S.DRIVEN).size:
        lines.append(f"fix drive driven move linear 0 {s.driven_velocity[1]:.17g} 0")
    lines += ["fix plane all enforce2d",
              "thermo_style custom step atoms bonds" if s.n_bonds else "thermo_style custom step atoms",
              f"thermo {max(steps, warm)}",
              f"run {warm}",
              f"run {steps}"]
    if s.n_bonds:
        lines.append('print "VALUE bonds $(bonds)"')
    load = LoadSampler()
    with load:
        log = run_lammps("\n".join(lines) + "\n", data.parent, f"{case}_{ranks}", ranks)
    loops = re.findall(r"Loop time of (\S+) on (\d+) procs for (\d+) steps", log)
    wall = float(loops[-1][0])
    cpu = re.findall(r"^(\S+)% CPU use with", log, re.MULTILINE)
    out = dict(code="LAMMPS", workers=ranks, grains=s.n_grains, steps=steps, wall=wall,
               rate=s.n_grains * steps / wall, cpu_per_wall=float(cpu[-1]) / 100 * ranks,
               load=load.mean, bonds0=s.n_bonds)
    if s.n_bonds:
        out["bonds"] = int(lammps_values(log)["bonds"])
    return out


# ----------------------------------------------------------------------------- floes
FLOES_CHILD = """
import json, pickle, sys, time
sys.path.insert(0, sys.argv[1])
import floes
import sample as S
s = pickle.load(open(sys.argv[2], "rb"))
threads, steps, warm, contact = int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5]), sys.argv[6]
floes.set_num_threads(threads)
getattr(floes, "set_adaptive_threads", lambda on: None)(False)  # the count as given (builds before 2026-12-22 have no choice)
sim = S.build_floes(s, contact=contact)
sim.run(steps=warm)
t, c = time.perf_counter(), time.process_time()
sim.run(steps=steps)
wall, cpu = time.perf_counter() - t, time.process_time() - c
print(json.dumps(dict(code="floes", workers=threads, grains=sim.n_grains, steps=steps, wall=wall,
                      rate=sim.n_grains * steps / wall, cpu_per_wall=cpu / wall,
                      bonds0=s.n_bonds, bonds=sim.bond_count(), contacts=sim.contact_count())))
"""


def bench_floes(case: str, pkl: Path, threads: int, steps: int, warm: int, contact: str,
                wait_policy: str | None = None) -> dict:
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    if wait_policy:
        env["OMP_WAIT_POLICY"] = wait_policy
    load = LoadSampler()
    with load:
        p = subprocess.run([sys.executable, "-c", FLOES_CHILD, str(HERE), str(pkl), str(threads),
                            str(steps), str(warm), contact], capture_output=True, text=True, env=env,
                           check=False)
    if p.returncode != 0:
        raise RuntimeError(f"floes run failed:\n{p.stderr[-3000:]}")
    out = json.loads(p.stdout.strip().splitlines()[-1])
    out["load"] = load.mean
    return out


class LoadSampler:
    """The mean 1-minute load average over a block, sampled every second (and at its ends)."""

    def __enter__(self):
        self.samples = [os.getloadavg()[0]]
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()
        return self

    def _run(self):
        while not self._stop.wait(1.0):
            self.samples.append(os.getloadavg()[0])

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.samples.append(os.getloadavg()[0])
        self.mean = float(np.mean(self.samples))


# ----------------------------------------------------------------------------- cases
def make_sample(case: str, args) -> S.Sample:
    if case == "bonded":
        return S.bonded(side=args.side, strain_rate=1e-5, cache=args.work, name="bonded")
    if case == "fracture":
        return S.bonded(side=args.side, strain_rate=args.fracture_rate, compression_field=True,
                        cache=args.work, name="fracture")
    if case == "contacts":
        return S.crystal(n=int(args.grains))
    raise ValueError(case)


def benchmark(case: str, args) -> list:
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    s = make_sample(case, args)
    pkl = work / f"{case}.pkl"
    pkl.write_bytes(pickle.dumps(s))
    data = work / f"{case}.data"
    info = S.write_lammps_data(s, data, bins=args.bins)
    extra = (f", {s.n_bonds} bonds in {info['bond_types']} LAMMPS bond types (K_r within "
             f"{100 * info['kr_error']:.1f} % of each bond's)" if s.n_bonds else "")
    print(f"\n## {case}: {s.n_grains} grains{extra}; {args.steps} steps after {args.warm}, "
          f"dt = {s.dt:g} s", flush=True)
    results = []
    runs = [(code, n) for ranks, threads in zip_longest_workers(args.ranks, args.threads)
            for code, n in (("LAMMPS", ranks), ("floes", threads)) if n is not None]
    for _ in range(args.repeat):  # rounds, the codes interleaved in each
        for code, n in runs:
            if code == "LAMMPS":
                r = bench_lammps(case, s, data, n, args.steps, args.warm)
            else:
                r = bench_floes(case, pkl, n, args.steps, args.warm, args.contact,
                                args.omp_wait_policy)
            r["case"] = case
            results.append(r)
            broken = (f"  broken {1 - r['bonds'] / r['bonds0']:6.1%}" if s.n_bonds else "")
            unit = "ranks" if r["code"] == "LAMMPS" else "threads"
            print(f"{r['code']:>7} {r['workers']:>2} {unit:7} {r['wall']:8.2f} s "
                  f"{r['rate']:11.4g} grain-steps/s ({r['rate'] / max(r['cpu_per_wall'], 1e-9):9.3g}"
                  f" per CPU-s)  cpu/wall {r['cpu_per_wall']:4.2f}  load {r['load']:5.2f}{broken}",
                  flush=True)
    return results


def zip_longest_workers(ranks, threads):
    n = max(len(ranks), len(threads))
    return [(ranks[k] if k < len(ranks) else None, threads[k] if k < len(threads) else None)
            for k in range(n)]


def best(results: list) -> list:
    """The fastest run of each (case, code, workers)."""
    out: dict = {}
    for r in results:
        key = (r["case"], r["code"], r["workers"])
        if key not in out or r["rate"] > out[key]["rate"]:
            out[key] = r
    return list(out.values())


def summary(results: list) -> None:
    print("\n## floes / LAMMPS (grain-steps/s at equal worker counts: threads vs ranks; "
          "best of the rounds)")
    results = best(results)
    for case in dict.fromkeys(r["case"] for r in results):
        rows = [r for r in results if r["case"] == case]
        for w in sorted({r["workers"] for r in rows}):
            f = [r for r in rows if r["code"] == "floes" and r["workers"] == w]
            lm = [r for r in rows if r["code"] == "LAMMPS" and r["workers"] == w]
            if f and lm:
                print(f"{case:9s} {w} vs {w}: floes {f[0]['rate']:.3g}, LAMMPS {lm[0]['rate']:.3g}"
                      f"  ratio {f[0]['rate'] / lm[0]['rate']:.2f}")
        for code in ("floes", "LAMMPS"):
            by = {r["workers"]: r["rate"] for r in rows if r["code"] == code}
            if 1 in by and 2 in by:
                print(f"{case:9s} {code} speed-up from 1 to 2: {by[2] / by[1]:.2f}")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", nargs="+", default=["bonded", "fracture", "contacts", "physics"],
                    choices=["bonded", "fracture", "contacts", "physics"])
    ap.add_argument("--steps", type=int, default=300, help="timed steps per run")
    ap.add_argument("--warm", type=int, default=20, help="untimed steps before them")
    ap.add_argument("--repeat", type=int, default=1, help="rounds of runs (the best is summed up)")
    ap.add_argument("--ranks", type=int, nargs="*", default=[1, 2], help="LAMMPS MPI ranks")
    ap.add_argument("--threads", type=int, nargs="*", default=[1, 2], help="floes threads")
    ap.add_argument("--side", type=float, default=8700.0,
                    help="side of the bonded samples [m] (8 700: 30 000 grains)")
    ap.add_argument("--grains", type=float, default=1e5, help="grains of the contacts case")
    ap.add_argument("--fracture-rate", type=float, default=2e-4,
                    help="strain rate of the fracture case [1/s]")
    ap.add_argument("--bins", type=int, default=32,
                    help="LAMMPS bond types: bins x bins cells in (R, b); 0: one type per bond")
    ap.add_argument("--contact", default="hertz-disk", choices=["hertz-disk", "hertz"],
                    help="floes's contact law in the benchmark (LAMMPS: hertz/material)")
    ap.add_argument("--omp-wait-policy", default=None, choices=["active", "passive"],
                    help="OMP_WAIT_POLICY of the floes runs (default: as in the environment)")
    ap.add_argument("--work", default="/tmp/floes_vs_lammps", help="folder for samples and logs")
    ap.add_argument("--json", default=None, help="also write the results to this file")
    args = ap.parse_args(argv)

    import floes

    t0 = time.time()
    with open("/proc/cpuinfo") as f:
        cpu = next((ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name")), "?")
    print(f"# floes {floes.__version__} ({Path(floes.__file__).parent}); LAMMPS from {VENV}; "
          f"{cpu}, {os.cpu_count()} cpus; floes OMP_WAIT_POLICY="
          f"{args.omp_wait_policy or os.environ.get('OMP_WAIT_POLICY', '(default)')}; "
          f"load {os.getloadavg()[0]:.2f}; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    results = []
    for case in args.cases:
        if case == "physics":
            import physics

            physics.main(Path(args.work), args.bins)
        else:
            results += benchmark(case, args)
    if results:
        summary(results)
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    print(f"# total {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
