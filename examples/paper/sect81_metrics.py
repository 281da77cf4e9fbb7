"""The Sect. 8.1 numbers of a study point (``floes sweep``, docs/studies.md), from its trajectory:
the same definitions as examples/paper/sect81.py's summary.json (peak_stress [Pa], failure_time
[s], failure_strain, contact_share_at_peak, broken_fraction_end, events), computed by its
``summarize`` from the point's observables (reaction force on the top band, volume-averaged
Love-Weber stress by source, the failure records).

In a study file:  [study.metrics]  extra = ["sect81_metrics.py:sect81"]
"""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import tomllib

_here = Path(__file__).resolve().parent
if "sect81" not in sys.modules:
    _spec = importlib.util.spec_from_file_location("sect81", _here / "sect81.py")
    _mod = importlib.util.module_from_spec(_spec)
    sys.modules["sect81"] = _mod
    _spec.loader.exec_module(_mod)
_s81 = sys.modules["sect81"]


def settings_of(traj) -> tuple[dict, float]:
    """The settings (mode, ramp) of the point's case and the loaded section [m^2]."""
    case = tomllib.loads(traj.case_toml)
    top = next(p for p in case["prescribe_motion"] if p.get("name") == "top")
    v = top["velocity"]
    start, end = np.asarray(v["start"], float), np.asarray(v["end"], float)
    mode = "shear" if abs(end[0]) > abs(end[1]) else ("tension" if end[1] > 0 else "compression")
    pos, rad = np.asarray(traj.position[0]), np.asarray(traj.radius)
    y = pos[:, 1]
    below = next(p for p in case["prescribe_motion"] if p.get("name") == "bottom")["band"]["below"]
    above = top["band"]["above"]
    L0 = float(np.mean(y[y > above]) - np.mean(y[y < below]))
    side = float(np.max(pos[:, 0] + rad) - np.min(pos[:, 0] - rad))
    s = {
        "mode": mode,
        "t_run": float(v["t1"]),
        "eps0": float(np.linalg.norm(start)) / L0,
        "eps_e": float(np.linalg.norm(end)) / L0,
    }
    return s, side * float(np.mean(traj.thickness))


def sect81(traj) -> dict:
    s, section = settings_of(traj)
    d = np.asarray(_s81.DIRECTION[s["mode"]])
    obs = traj.observables
    stress = -(np.asarray(obs["reaction_force/top"]) @ d) / section
    sb = _s81.component(s["mode"], obs["stress_bonds"])
    sc = _s81.component(s["mode"], obs["stress_contacts"])
    bf = np.asarray(obs["broken_fraction"])
    ft = np.asarray(traj.failures.time) if len(traj.failures) else np.zeros(0)
    n_bonds = int(np.asarray(obs["bond_count"])[0] + np.asarray(obs["failure_count"])[0])
    summ = _s81.summarize(s, np.asarray(traj.time), stress, sb, sc, bf, ft, n_bonds)
    keys = (
        "peak_stress",
        "peak_time",
        "peak_strain",
        "failure_time",
        "failure_strain",
        "contact_share_at_peak",
        "peak_stress_bonds",
        "peak_stress_contacts",
        "secant_modulus",
        "linearity",
        "broken_fraction_at_half_peak",
        "broken_fraction_end",
        "events",
    )
    return {k: (float(summ[k]) if summ[k] is not None else math.nan) for k in keys}
