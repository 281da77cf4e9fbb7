"""Sect. 8.1 of the paper, reduced: a quick look at examples/paper/sect81.py (which this wraps).

A bonded sample of sea ice (Table 1 values, the paper's 4.08 bonds per grain) under uniaxial
tension, uniaxial compression or shear until terminal failure, with the reference setting of
docs/validation.md (Sect. 8.1: elastic bonds made across a 2 cm gap), on 2 000 grains and a fast
ramp (T_run = 1000 s) by default, so that it runs in seconds.

Run:  python examples/plane_stress/plane_stress.py --mode compression [--grains 2000] [--t-run 1000]
          [--retention 1] [--gap 0.02] [--out DIR]
Writes what sect81.py writes: DIR/summary.json, DIR/case.toml, DIR/series.npz and the figures
DIR/<mode>_stress.png, <mode>_damage.png, <mode>_normal_stress.png, <mode>_shear_stress.png.
--retention G < 1 gives Maxwell bonds with the relaxation time of a retention G per step of the
paper's dt0 = 5e-4 s (0.995: DESIgn's, tau_b = 0.0998 s), independent of --dt.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import sys
from pathlib import Path

_spec = importlib.util.spec_from_file_location(
    "sect81", Path(__file__).resolve().parents[1] / "paper" / "sect81.py"
)
sect81 = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("sect81", sect81)
_spec.loader.exec_module(sect81)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("--mode", choices=list(sect81.MODES), default="compression")
    p.add_argument("--grains", type=int, default=2000)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument(
        "--dt", type=float, default=None, help="time step [s] (default: sect81.py's, 5e-3 s)"
    )
    p.add_argument(
        "--t-run", type=float, default=1000.0, help="duration of the strain-rate ramp [s]"
    )
    p.add_argument(
        "--retention",
        type=float,
        default=1.0,
        help="bond retention per step of dt0 = 5e-4 s (1: elastic, the reference; 0.995: DESIgn's)",
    )
    p.add_argument(
        "--gap",
        type=float,
        default=sect81.REFERENCE["gap"],
        help="radii shrunk by gap/2 after the packing [m] (0: grains touching)",
    )
    p.add_argument("--threads", type=int, default=None)
    p.add_argument("--out", type=Path, default=Path("out/plane_stress"))
    a = p.parse_args(argv)
    args = [
        "--mode",
        a.mode,
        "--grains",
        str(a.grains),
        "--seed",
        str(a.seed),
        "--t-run",
        str(a.t_run),
        "--gap",
        str(a.gap),
        "--out",
        str(a.out),
    ]
    if not 0.0 < a.retention <= 1.0:
        p.error(f"--retention = {a.retention} is not allowed; it must lie in (0, 1]")
    if a.retention < 1.0:
        args += [
            "--bonds",
            "relaxation",
            "--relaxation-time",
            repr(-sect81.DT0 / math.log(a.retention)),
        ]
    if a.dt is not None:
        args += ["--dt", repr(a.dt)]
    if a.threads:
        args += ["--threads", str(a.threads)]
    return sect81.main(args)


if __name__ == "__main__":
    sys.exit(main())
