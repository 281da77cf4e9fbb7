"""Metrics of a study point, from its trajectory (docs/studies.md, "Metrics").

Built in, at the output's last frame: steps, time [s], bonds_made, bonds_intact, broken_fraction,
failures_tension / _compression / _shear, floe_count, largest_floe (grains), floes_over_10 (floes of
more than 10 grains); for each observable time series the output holds, the peak magnitude and the
time of that peak. Extra metrics are ``"module:function"`` (or ``"file.py:function"``) names of
functions taking the ``floes.Trajectory`` and returning a number or a dict of numbers.
"""

from __future__ import annotations

import importlib
import importlib.util
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from .spec import StudyError

__all__ = ["BUILTIN", "builtin_metrics", "extra_metrics", "load_metric"]

FAILURE_MODES = {1: "tension", 2: "compression", 3: "shear"}
BUILTIN = (
    "steps",
    "time",
    "bonds_made",
    "bonds_intact",
    "broken_fraction",
    "failures_tension",
    "failures_compression",
    "failures_shear",
    "floe_count",
    "largest_floe",
    "floes_over_10",
)
_TENSOR = ("xx", "xy", "yx", "yy")


def metric_name(name: str) -> str:
    """A column and NetCDF variable name: ``reaction_force/top`` → ``reaction_force_top``."""
    return re.sub(r"[^0-9A-Za-z_]", "_", name)


def _peak(name: str, t: np.ndarray, v: np.ndarray, out: dict) -> None:
    if v.size == 0:
        return
    mag = np.abs(v) if v.ndim == 1 else np.linalg.norm(v.reshape(len(v), -1), axis=1)
    if not np.any(np.isfinite(mag)):
        return
    k = int(np.nanargmax(mag))
    out[f"{name}_peak"] = float(mag[k])
    out[f"{name}_peak_time"] = float(t[k])


def builtin_metrics(traj) -> dict:
    """The built-in metrics of a ``floes.Trajectory`` (at its last frame)."""
    if traj.n_frames == 0:
        raise StudyError(f"{traj.path}: the output holds no frame")
    step = int(traj.step[-1])
    time = float(traj.time[-1])
    out: dict = {"steps": step, "time": time}
    b = traj.bonds
    if len(b) and "created" in b:
        made = int(np.count_nonzero(np.rint(b["created"] / traj.dt).astype(np.int64) <= step))
        intact = len(traj.bonds_at(-1))
    else:
        made = intact = 0
    out["bonds_made"] = made
    out["bonds_intact"] = intact
    out["broken_fraction"] = (made - intact) / made if made else 0.0
    f = traj.failures
    modes = np.asarray(f["mode"])[np.asarray(f["time"]) <= time] if len(f) else np.zeros(0)
    for code, word in FAILURE_MODES.items():
        out[f"failures_{word}"] = int(np.count_nonzero(modes == code))
    if "position" in traj.fields:
        fl = traj.floes_at(-1)
        out["floe_count"] = int(fl.n_floes)
        out["largest_floe"] = int(fl.sizes.max()) if fl.n_floes else 0
        out["floes_over_10"] = int(np.count_nonzero(fl.sizes > 10))
    t = np.asarray(traj.time)
    for name in sorted(traj.observables):
        v = np.asarray(traj.observables[name], dtype=float)
        col = metric_name(name)
        if v.ndim == 3 and v.shape[1:] == (2, 2):  # a stress tensor: each component
            for a in range(2):
                for c in range(a, 2):
                    _peak(f"{col}_{_TENSOR[2 * a + c]}", t, v[:, a, c], out)
        else:
            _peak(col, t, v, out)
    return out


def load_metric(spec: str, folder: Path | None = None) -> Callable:
    """The function named by ``"module:function"`` or ``"path/to/file.py:function"`` (a relative
    file is taken from `folder`, the study file's folder)."""
    mod_name, _, fn_name = spec.rpartition(":")
    if not mod_name or not fn_name:
        raise StudyError(f'study.metrics.extra: {spec!r} is not "module:function"')
    if mod_name.endswith(".py"):
        p = Path(mod_name).expanduser()
        if not p.is_absolute() and folder is not None:
            p = Path(folder) / p
        if not p.is_file():
            raise StudyError(f"study.metrics.extra: {spec!r}: no such file {p}")
        uniq = "floes_study_metric_" + re.sub(r"\W", "_", str(p.resolve()))
        s = importlib.util.spec_from_file_location(uniq, p)
        module = importlib.util.module_from_spec(s)
        s.loader.exec_module(module)  # type: ignore[union-attr]
    else:
        try:
            module = importlib.import_module(mod_name)
        except ImportError as e:
            raise StudyError(
                f"study.metrics.extra: {spec!r}: cannot import {mod_name}: {e}"
            ) from None
    fn = getattr(module, fn_name, None)
    if not callable(fn):
        raise StudyError(f"study.metrics.extra: {spec!r}: {mod_name} has no function {fn_name}")
    return fn


def _number(spec: str, name: str, v: Any) -> float:
    if isinstance(v, (bool, np.bool_)):
        return float(v)
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise StudyError(
            f"study.metrics.extra: {spec!r} returned {name} = {v!r}; a metric is a number"
        ) from None
    return x


def extra_metrics(traj, specs: list, folder: Path | None = None) -> dict:
    """The extra metrics: each function's number (column: the function's name) or dict of
    numbers (columns: its keys)."""
    out: dict = {}
    for spec in specs:
        fn = load_metric(spec, folder)
        try:
            value = fn(traj)
        except Exception as e:
            raise StudyError(f"metric {spec!r} failed: {type(e).__name__}: {e}") from e
        if isinstance(value, dict):
            for k, v in value.items():
                out[metric_name(str(k))] = _number(spec, str(k), v)
        else:
            out[metric_name(spec.rpartition(":")[2])] = _number(spec, "its value", value)
    return out
