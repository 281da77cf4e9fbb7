"""``floes info``: a short description of an output, checkpoint or prepared case."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np

from .h5md import file_kind, load, open_for_reading


def _creator(f: h5py.File) -> str:
    if "h5md/creator" not in f:
        return "unknown creator"
    a = f["h5md/creator"].attrs
    get = lambda k: (a[k].decode() if isinstance(a[k], bytes) else str(a[k])) if k in a else "?"  # noqa: E731
    return f"{get('name')} {get('version')} (git {get('git_revision')})"


def describe(path) -> str:
    """A few lines saying what the file holds."""
    path = Path(path)
    kind = file_kind(path)
    lines = [f"{path}: floes {kind}"]
    if kind == "output":
        t = load(path)
        with open_for_reading(path) as f:
            lines.append(f"  written by {_creator(f)}")
        if t.box:
            b = t.box
            per = ", ".join(ax for ax, p in zip("xy", b["periodic"]) if p) or "none"
            box = (
                f"box [{b['lo'][0]:g}, {b['lo'][1]:g}] .. [{b['hi'][0]:g}, {b['hi'][1]:g}] m, "
                f"periodic: {per}"
            )
        else:
            box = "box unbounded"
        lines.append(f"  grains {t.n_grains}; {box}")
        if t.n_frames:
            lines.append(
                f"  frames {t.n_frames}: steps {t.step[0]} .. {t.step[-1]}, t = {t.time[0]:g} .. "
                f"{t.time[-1]:g} s (dt = {t.dt:g} s)"
            )
        else:
            lines.append("  frames 0")
        lines.append(f"  per-grain series: {', '.join(t.fields) or 'none'}")
        nb = len(t.bonds)
        if t.n_frames:
            intact = len(t.bonds_at(-1))
            lines.append(
                f"  bonds {nb} made, {intact} intact at the last frame; failures {len(t.failures)}"
            )
        else:
            lines.append(f"  bonds {nb}; failures {len(t.failures)}")
        if t.observables:
            obs = []
            for name, v in sorted(t.observables.items()):
                last = v[-1] if len(v) else None
                shown = (
                    (
                        f"{last:.4g}"
                        if np.ndim(last) == 0
                        else np.array2string(np.asarray(last), precision=3)
                    )
                    if last is not None
                    else "-"
                )
                unit = t.units.get(name, "")
                obs.append(f"    {name} [{unit}]: last {shown}")
            lines.append("  observables:")
            lines += obs
        lines.append(
            f"  case: {'TOML in parameters/case_toml' if t.case_toml else 'built through the Python API (parameters/recipe)'}"
        )
    elif kind == "checkpoint":
        from .checkpoint import Checkpoint

        ck = Checkpoint(path)
        with open_for_reading(path) as f:
            lines.append(f"  written by {_creator(f)}")
        lines.append(
            f"  step {ck.step}, t = {ck.time:g} s, dt = {ck.dt:g} s; grains {ck.n_grains}; "
            f"bonds {len(ck.state['bond_i'])} ({int(np.sum(ck.state['bond_intact']))} intact); "
            f"failures {len(ck.state['failure_time'])}"
        )
        lines.append(
            f"  construction: {len(ck.recipe)} recorded calls "
            f"({', '.join(sorted({n for n, _, _ in ck.recipe[1:]})) or 'none'})"
        )
        lines.append(f"  case: {'yes' if ck.case_toml else 'no (built through the Python API)'}")
        for o in ck.outputs:
            when = f"every {o['every']} steps" if o["every"] else f"every {o['interval']:g} s"
            lines.append(f"  output {o['path']} ({when})")
    elif kind == "prepared-case":
        with open_for_reading(path) as f:
            lines.append(f"  written by {_creator(f)}")
            c, r = f["config"], f["run"]
            n = len(f["config/grains/radius"])
            lines.append(
                f"  grains {n}; materials {len(c['materials'])}; walls {len(c['walls/start'])}; "
                f"bond types {len(c['bond_types'])}; bonds {len(f['state/bond_i'])}"
            )
            lines.append(
                f"  dt = {c.attrs['dt']:g} s, contact {c.attrs['contact']}, run {int(r.attrs['steps'])} steps"
            )
            lines.append(
                f"  prescribed-motion calls {len(c['motion'])}; bonding schedules {len(c['schedules'])}"
            )
            if "forcing" in c.attrs:
                lines.append(
                    f"  forcing: {', '.join(x['method'] for x in json.loads(c.attrs['forcing']))}"
                )
    else:
        with open_for_reading(path) as f:
            lines.append(f"  not written by floes; top-level groups: {', '.join(f.keys())}")
    return "\n".join(lines)
