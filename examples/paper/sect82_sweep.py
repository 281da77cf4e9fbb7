"""The Sect. 8.2 sweep: examples/paper/sect82.py over periods, seeds, variants and parameters.

Groups of runs (each one `sect82.py` process with OMP_NUM_THREADS=1, --jobs side by side):

  periods     T = 20, 22, 23, 24, 25, 26, 27, 28, 30 s (planar, 30 s ramp, seed 1)
  seeds       seeds 2 and 3 at T = 23, 25, 27 s (seed 1 is in `periods`)
  variants    quasi3d design and heave (30 s ramp), and planar with ramp 0, at T = 20, 25, 30 s
  params      at T = 25 s: h_m = 0.4, 0.6 m; E_b = 6, 12 GPa; delta_h = 0.25, 0.5 m
  superpose   three waves of T = 23, 25 s (directions -30, 0, 30 deg, random phases, same energy)
  aspect      T = 25 s on rectangles of aspect (along / across the wave) 0.1, 0.5, 4

A run whose DIR/<name>/summary.json exists is skipped (rerun the command to finish a sweep).
Then (and with --report alone) it writes DIR/sweep.md (a table of every run) and
DIR/fig12_periods.png (rank-order floe sizes in grains and in area for every T of `periods`).

Run:  python examples/paper/sect82_sweep.py --grains 3000 --out DIR [--groups periods seeds ...]
          [--jobs 2] [--report] [--validation docs/validation.md]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

HERE = Path(__file__).resolve().parent
PERIODS = [20, 22, 23, 24, 25, 26, 27, 28, 30]


def runs(groups, grains) -> list:
    """[(group, name, [sect82.py arguments])] of the groups asked for."""
    out = []

    def add(group, name, *args):
        out.append((group, name, [str(x) for x in args]))

    if "periods" in groups:
        for T in PERIODS:
            add("periods", f"T{T}", "--period", T)
    if "seeds" in groups:
        for T in (23, 25, 27):
            for seed in (2, 3):
                add("seeds", f"T{T}_seed{seed}", "--period", T, "--seed", seed)
    if "variants" in groups:
        for T in (20, 25, 30):
            add("variants", f"T{T}_design", "--period", T, "--quasi3d", "design")
            add("variants", f"T{T}_heave", "--period", T, "--quasi3d", "heave")
            add("variants", f"T{T}_ramp0", "--period", T, "--ramp", 0)
    if "params" in groups:
        for h in (0.4, 0.6):
            add("params", f"T25_hm{h:g}", "--period", 25, "--thickness", h)
        for e in (6e9, 12e9):
            add("params", f"T25_Eb{e / 1e9:g}GPa", "--period", 25, "--bond-young", e)
        for d in (0.25, 0.5):
            add("params", f"T25_dh{d:g}", "--period", 25, "--spread", d)
    if "superpose" in groups:
        for T in (23, 25):
            add("superpose", f"T{T}_3waves", "--period", T, "--superpose", 3)
    if "aspect" in groups:
        # 0.5: about the strip of examples/waves at 3 000 grains (two wavelengths along the
        # wave); 0.1: under one wavelength along it; 4: long along the wave, narrow across it
        for aspect in (0.1, 0.5, 4.0):
            add("aspect", f"T25_aspect{aspect:g}", "--period", 25, "--aspect", aspect)
    return out


def run_one(item, grains, out, extra) -> str:
    _, name, args = item
    folder = out / name
    if (folder / "summary.json").exists():
        return f"{name}: done before"
    folder.mkdir(parents=True, exist_ok=True)
    cmd = [
        sys.executable,
        str(HERE / "sect82.py"),
        "--grains",
        str(grains),
        "--out",
        str(folder),
        *args,
        *extra,
    ]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    t0 = time.perf_counter()
    with open(folder / "run.log", "w") as log:
        rc = subprocess.run(
            cmd, stdout=log, stderr=subprocess.STDOUT, env=env, check=False
        ).returncode
    return f"{name}: rc {rc}, {time.perf_counter() - t0:.0f} s"


def solidity(s: dict) -> str:
    v = s.get("solidity_median_over_10")
    return "–" if v is None else f"{v:.2f}"


def report(out: Path) -> None:
    rows = []
    for f in sorted(out.glob("*/summary.json")):
        s = json.loads(f.read_text())
        rows.append((f.parent.name, s))
    if not rows:
        return
    head = (
        "| run | T [s] | quasi3d | ramp [s] | seed | grains | bonds/grain | floes | largest | "
        "largest / all | 3 largest / all | floes > 10 | broken | decades (grains) | "
        "decades (area) | solidity (> 10) | t_end [s] | wall [s] |"
    )
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for name, s in sorted(rows, key=lambda r: (r[1]["settings"]["period_s"], r[0])):
        st = s["settings"]
        lines.append(
            f"| {name} | {st['period_s']:g} | {st['quasi3d']} | {st['ramp_s']:g} | {st['seed']} | "
            f"{s['n_grains']} | {s['bonds_per_grain']:.2f} | {s['floe_count']} | "
            f"{s['largest_floe']} | {s['largest_fraction']:.0%} | {s['largest3_fraction']:.0%} | "
            f"{s['floes_over_10']} | {s['broken_fraction']:.0%} | {s['orders_of_magnitude']:.2f} | "
            f"{s['orders_of_magnitude_area']:.2f} | {solidity(s)} | {s['t_end_s']:.0f}"
            f"{'' if s['converged'] else ' (cap)'} | {s['wall_s']:.0f} |"
        )
    (out / "sweep.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    periods = [(n, s) for n, s in rows if n.startswith("T") and n[1:].isdigit()]
    if not periods:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sys.path.insert(0, str(HERE))
    from sect82 import _save

    fig, (a0, a1) = plt.subplots(1, 2, figsize=(9, 3.8), dpi=100)
    cmap = plt.get_cmap("viridis")
    periods.sort(key=lambda r: r[1]["settings"]["period_s"])
    for k, (name, s) in enumerate(periods):
        T = s["settings"]["period_s"]
        c = cmap(k / max(len(periods) - 1, 1))
        ref = T == 25
        style = {
            "color": "k" if ref else c,
            "marker": "x" if ref else ".",
            "ms": 4 if ref else 3,
            "lw": 0.8,
            "label": f"T = {T:g} s",
        }
        a0.loglog(s["rank_order_grains"]["value"], s["rank_order_grains"]["rank"], **style)
        a1.loglog(s["rank_order_area"]["value"], s["rank_order_area"]["rank"], **style)
    a1.axvline(periods[0][1]["largest_grain_area_m2"], color="k", ls="--", lw=0.8)
    a0.set_xlabel("floe size [grains]")
    a0.set_ylabel("rank")
    a1.set_xlabel("floe area [m²]")
    a1.legend(fontsize=7, ncol=2)
    n = periods[0][1]["n_grains"]
    fig.suptitle(
        f"rank-order floe sizes against the wave period (Fig. 12), N = {n}; "
        "crosses: T = 25 s; dashed: the largest grain",
        fontsize=9,
    )
    fig.tight_layout()
    _save(fig, out / "fig12_periods.png")
    plt.close(fig)


def _pc(x: float) -> str:
    return f"{100 * x:.1f} %"


FIGURES = ("fig13_floes", "fig12_rank", "fig14_omega", "spectra")


def _between(text: str, begin: str, end: str, body: list) -> str:
    """text with the lines between the marker lines `begin` and `end` replaced by body."""
    a = text.index(begin) + len(begin)
    b = text.index(end)
    return text[:a] + "\n" + "\n".join(body) + "\n" + text[b:]


def validation_rows(out: Path, doc: Path, figure_dir: Path) -> None:
    """Writes the runs of `out` into docs/validation.md (`doc`): the table between the lines
    <!-- full-size table --> and <!-- end of the full-size table -->, the figure rows between
    <!-- full-size figures --> and <!-- end of the full-size figures -->. Each run's PNGs
    (out/<run>/<figure>.png, as sect82.py writes them) are moved to
    figure_dir/full_<run>_<figure>.png."""
    label, prefix, figs = "full-size", "full_", []
    head = (
        "| run | T [s] | seed | grains | floes | largest [grains] | largest / all | 3 largest / all "
        "| floes > 10 grains | broken | decades (grains / area) | solidity (floes > 10; largest) "
        "| last break / end [s] | wall / CPU [s] |"
    )
    rows = [head, "|" + "---|" * (head.count("|") - 1)]
    figure_dir.mkdir(parents=True, exist_ok=True)
    for f in sorted(out.glob("*/summary.json"), key=lambda f: f.parent.name):
        name, s = f.parent.name, json.loads(f.read_text())
        st = s["settings"]
        sol = s.get("solidity_median_over_10")
        sol = "–" if sol is None else f"{sol:.2f}; {s['solidity_largest']:.2f}"
        end = f"{s['t_end_s']:.0f}" + ("" if s["converged"] else " (wall limit)")
        cpu = s.get("cpu_s")
        rows.append(
            f"| {name} | {st['period_s']:g} | {st['seed']} | {s['n_grains']} | {s['floe_count']} | "
            f"{s['largest_floe']} | {_pc(s['largest_fraction'])} | {_pc(s['largest3_fraction'])} | "
            f"{s['floes_over_10']} | {_pc(s['broken_fraction'])} | "
            f"{s['orders_of_magnitude']:.2f} / {s['orders_of_magnitude_area']:.2f} | {sol} | "
            f"{s['t_last_break_s']:.0f} / {end} | {s['wall_s']:.0f} / "
            f"{'–' if cpu is None else f'{cpu:.0f}'} |"
        )
        for fig in FIGURES:
            png = f.parent / f"{fig}.png"
            if png.exists():
                png.replace(figure_dir / f"{prefix}{name}_{fig}.png")
        rel = os.path.relpath(figure_dir, doc.parent)
        cells = [
            f"![]({rel}/{prefix}{name}_{fig}.png)"
            if (figure_dir / f"{prefix}{name}_{fig}.png").exists()
            else "–"
            for fig in FIGURES
        ]
        figs.append(f"| {name} | " + " | ".join(cells) + " |")
    text = doc.read_text()
    text = _between(text, f"<!-- {label} table -->", f"<!-- end of the {label} table -->", rows)
    text = _between(text, f"<!-- {label} figures -->", f"<!-- end of the {label} figures -->", figs)
    doc.write_text(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--grains", type=int, default=3000)
    ap.add_argument("--out", type=Path, default=Path("out/sect82_sweep"))
    ap.add_argument(
        "--groups",
        nargs="+",
        default=["periods", "seeds", "variants", "params", "superpose", "aspect"],
    )
    ap.add_argument("--only", nargs="+", default=None, help="run names to run (e.g. T25 T23)")
    ap.add_argument("--jobs", type=int, default=2, help="runs side by side (1 thread each)")
    ap.add_argument("--report", action="store_true", help="only write the table and figure")
    ap.add_argument(
        "--validation",
        type=Path,
        default=None,
        metavar="DOC",
        help="also write the runs' table and figure rows into DOC (docs/validation.md, between "
        "its <!-- full-size table --> and <!-- full-size figures --> markers), the figures moved "
        "to docs/figures/validation/sect82/full_<run>_<figure>.png",
    )
    ap.add_argument("extra", nargs=argparse.REMAINDER, help="-- then more sect82.py arguments")
    a = ap.parse_args()
    extra = [x for x in a.extra if x != "--"]
    sys.path.insert(0, str(HERE))
    if not a.report:
        todo = [r for r in runs(a.groups, a.grains) if a.only is None or r[1] in a.only]
        with ThreadPoolExecutor(max_workers=a.jobs) as pool:
            for line in pool.map(lambda r: run_one(r, a.grains, a.out, extra), todo):
                print(line, flush=True)
    report(a.out)
    if a.validation:
        validation_rows(a.out, a.validation, a.validation.parent / "figures/validation/sect82")


if __name__ == "__main__":
    main()
