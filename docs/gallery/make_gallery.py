"""Makes the figures of the documentation's gallery (docs/gallery.md) from small runs of the
examples, into docs/_generated/gallery/. Called by scripts/docs.sh; about half a minute of CPU.

    python docs/gallery/make_gallery.py [--force]

Without --force a figure that exists is kept (delete docs/_generated/ or pass --force after
changing the code). Every run is one of the examples as a user would start it, only smaller.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "_generated" / "gallery"


def run(*args: str, stdout: Path | None = None) -> None:
    """Runs one command from the repository root; its output goes to `stdout` or is dropped."""
    t0 = time.perf_counter()
    with open(stdout if stdout is not None else os.devnull, "w") as out:
        res = subprocess.run([sys.executable, *args], cwd=ROOT, stdout=out, stderr=subprocess.PIPE,
                             text=True, check=False)
    if res.returncode != 0:
        sys.stderr.write(res.stderr)
        raise SystemExit(f"make_gallery: {' '.join(args)} failed (exit {res.returncode})")
    print(f"  {' '.join(args)}  ({time.perf_counter() - t0:.1f} s)")


def floes_cli(*args: str) -> None:
    """The `floes` command line in this process (the same code as the command, one import)."""
    import floes.cli

    t0 = time.perf_counter()
    with open(os.devnull, "w") as out, contextlib.redirect_stdout(out):
        rc = floes.cli.main(list(args))
    if rc:
        raise SystemExit(f"make_gallery: floes {' '.join(args)} failed (exit {rc})")
    print(f"  floes {' '.join(args)}  ({time.perf_counter() - t0:.1f} s)")


def case(name: str, plots: tuple[str, ...], force: bool) -> None:
    """`floes run examples/<name>.toml`, then `floes plot` of each kind in `plots`."""
    pngs = [OUT / f"{name}_{what}.png" for what in plots]
    if not force and all(p.exists() for p in pngs):
        return
    h5 = OUT / f"{name}.h5"
    for stale in (h5, OUT / f"{name}.ckpt.h5", OUT / f"{name}.log"):
        stale.unlink(missing_ok=True)
    floes_cli("run", str(ROOT / "examples" / f"{name}.toml"), "-o", str(h5), "--quiet")
    for what, png in zip(plots, pngs):
        floes_cli("plot", str(h5), "--what", what, "-o", str(png))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--force", action="store_true", help="remake every figure")
    force = ap.parse_args().force
    OUT.mkdir(parents=True, exist_ok=True)
    print(f"gallery: {OUT}")
    case("tension", ("snapshot", "stress", "broken"), force)
    case("shear", ("snapshot", "broken"), force)
    if force or not (OUT / "collision.txt").exists():
        run("examples/collision.py", stdout=OUT / "collision.txt")
    ps = OUT / "plane_stress"
    if force or not (ps / "tension_stress.png").exists():
        run("examples/plane_stress/plane_stress.py", "--mode", "tension", "--grains", "300",
            "--t-run", "300", "--out", str(ps), stdout=OUT / "plane_stress.txt")
    wv = OUT / "waves"
    if force or not (wv / "waves_T25_planar_ramp30.png").exists():
        run("examples/waves/wave_fragmentation.py", "--grains", "200", "--out", str(wv),
            stdout=OUT / "waves.txt")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
