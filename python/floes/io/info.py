"""``floes info``: a short description of an output, checkpoint or prepared case."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from ..errors import ParameterError
from .h5md import file_kind, load, open_for_reading

_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
_EXPECTED = "a floes output, checkpoint or prepared case (HDF5, .h5)"


def _is_hdf5(path: Path) -> bool:
    """Whether the file carries the HDF5 signature (at byte 0, 512, 1024, ... as the format
    allows a user block before it)."""
    try:
        with open(path, "rb") as fh:
            off = 0
            size = path.stat().st_size
            while off + 8 <= size:
                fh.seek(off)
                if fh.read(8) == _HDF5_SIGNATURE:
                    return True
                off = 512 if off == 0 else 2 * off
    except OSError:
        return False
    return False


def what_is(path) -> str:
    """What a file that is not HDF5 looks like, in a few words (from its name and first bytes)."""
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            head = fh.read(512)
    except OSError as e:
        return f"unreadable ({e.strerror})"
    suffix = path.suffix.lower()
    if head.startswith(b"CDF\x01") or head.startswith(b"CDF\x02"):
        return "a NetCDF-3 file"
    if suffix == ".toml" or (b"[simulation]" in head):
        return "a TOML case file (text)"
    if suffix == ".py":
        return "a Python script (text)"
    if suffix in (".npz", ".zip") or head.startswith(b"PK\x03\x04"):
        return "a NumPy .npz / zip archive"
    if suffix == ".csv":
        return "a CSV table (text)"
    if suffix in (".png", ".pdf", ".svg") or head.startswith((b"\x89PNG", b"%PDF")):
        return "a figure"
    if not head:
        return "an empty file"
    try:
        head.decode("utf-8")
        return "a text file"
    except UnicodeDecodeError:
        return "a binary file that is not HDF5"


def check_floes_file(path, command: str, want: tuple = ("output", "checkpoint", "prepared-case")):
    """The kind of a floes file ('output', 'checkpoint', 'prepared-case'), or a ParameterError
    saying what the file is and what `command` expected (a folder, a text file, a foreign HDF5
    file, a checkpoint where an output is needed ...)."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    if path.is_dir():
        raise ParameterError(f"{path} is a folder; {command} reads {_expected(want)}")
    if not _is_hdf5(path):
        hint = ""
        if what_is(path).startswith("a TOML"):
            hint = f"; run the case first: floes run {path} -o out.h5"
        raise ParameterError(
            f"{path} is {what_is(path)}, not an HDF5 file; {command} reads {_expected(want)}{hint}"
        )
    kind = file_kind(path)
    if kind not in want:
        raise ParameterError(f"{path} is {_kind_text(path, kind)}; {command} reads {_expected(want)}")
    return kind


def _expected(want) -> str:
    if tuple(want) == ("output",):
        return "a floes output (the .h5 written by floes run, floes-sim or add_output)"
    return _EXPECTED


def _kind_text(path, kind: str) -> str:
    if kind == "checkpoint":
        return (
            "a floes checkpoint (the state of one step, for restarts: floes run CASE --restart "
            f"{path}), not an output"
        )
    if kind == "prepared-case":
        return f"a floes prepared case (run it with: floes-sim {path} -o out.h5), not an output"
    if kind == "output":
        return "a floes output"
    return "an HDF5 file not written by floes (no floes_kind attribute, no h5md/ and particles/)"


def _matrix(a) -> str:
    """A small array on one line: [[1, 2], [3, 4]]."""
    a = np.asarray(a)
    if a.ndim == 0:
        return f"{float(a):.4g}"
    return "[" + ", ".join(_matrix(x) for x in a) + "]"


def _creator(f: h5py.File) -> str:
    if "h5md/creator" not in f:
        return "unknown creator"
    a = f["h5md/creator"].attrs
    get = lambda k: (a[k].decode() if isinstance(a[k], bytes) else str(a[k])) if k in a else "?"  # noqa: E731
    return f"{get('name')} {get('version')} (git {get('git_revision')})"


def describe(path) -> str:
    """A few lines saying what the file holds."""
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    if path.is_dir() or not _is_hdf5(path):
        check_floes_file(path, "floes info")  # raises, saying what the file is
    kind = file_kind(path)
    if kind not in ("output", "checkpoint", "prepared-case"):
        with open_for_reading(path) as f:
            groups = ", ".join(f.keys()) or "none"
        return (
            f"{path}: not a floes file: {_kind_text(path, kind)}\n"
            f"  top-level groups: {groups}\n"
            f"  floes info describes {_EXPECTED}"
        )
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
                shown = _matrix(last) if last is not None else "-"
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
            if "forcing" in c:
                lines.append(f"  forcing: {_prepared_forcing(c['forcing'])}")
            a = f.attrs
            if int(a.get("floes_sim_checkpoint", 0)):
                lines.append(
                    f"  a floes-sim checkpoint at step {int(a['checkpoint_step'])} "
                    f"(t = {float(a['checkpoint_time']):g} s) of the output "
                    f"{_text(a['checkpoint_output'])}; continue it with: floes-sim {path} "
                    "--restart"
                )
    return "\n".join(lines)


def _text(v) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


def _prepared_forcing(fo: h5py.Group) -> str:
    """config/forcing/ of a prepared case in words: drag, the fields (constant values or grid
    sizes, naming non-uniform axes and the records' times), waves."""
    parts = []
    if "drag" in fo:
        parts.append("drag")
    for which in ("wind", "current", "latitude"):
        if which not in fo:
            continue
        g = fo[which]
        kind = g.attrs["kind"]
        kind = kind.decode() if isinstance(kind, bytes) else str(kind)
        if kind == "grid":
            n = [int(g.attrs[a][2]) for a in ("x", "y", "t")]
            odd = [a for a in ("x", "y", "t") if f"{a}_nodes" in g]
            t0, dt, nt = g.attrs["t"]
            t1 = g["t_nodes"][-1] if "t_nodes" in g else t0 + (nt - 1) * dt
            when = f", t in [{t0:g}, {t1:g}] s" if nt > 1 else ""
            irregular = f", non-uniform {'/'.join(odd)}" if odd else ""
            parts.append(f"{which} (grid {n[0]} x {n[1]} x {n[2]}{irregular}{when})")
        else:
            parts.append(f"{which} {_matrix(g.attrs['values'])}")
    if "waves" in fo:
        parts.append(f"waves ({len(fo['waves/amplitude'])} components)")
    return ", ".join(parts) or "none"
