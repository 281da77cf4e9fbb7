"""Checkpoints: the complete dynamic state of a simulation plus the recipe that rebuilds its
configuration (docs/model.md §8; docs/output.md).

A checkpoint file holds

    /                   floes_kind = "checkpoint", floes_format, step, time, dt, n_grains
    h5md/               provenance (as in outputs)
    state/              the arrays of ``sim._cpp.get_state()`` (grains by id incl. the last forces,
                        bonds with their six-scalar states, failures, schedule positions, contact and
                        wall histories); attributes rng_state, step
    recipe/             dataset calls (JSON text): the construction calls in order (Simulation kwargs,
                        add_grains, add_wall, add_bonds, bond_neighbours, schedule_bonding,
                        prescribe_motion, release_motion, forcing); its arrays as datasets a0, a1, ...
    case/               dataset toml, attributes base_dir, source (when the simulation came from a case)
    attachments/        attributes outputs, checkpoints (JSON), group_labels (JSON)

``restore`` replays the recipe on a fresh ``Simulation`` and puts the state back with
``set_state``: the run then continues bitwise as the uninterrupted run would.
"""

from __future__ import annotations

import dataclasses
import datetime
import importlib
import inspect
import json
import os
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from ..errors import ParameterError
from .h5md import open_for_reading, write_h5md_header

CHECKPOINT_FORMAT = 1


class CheckpointError(ParameterError):
    """The simulation cannot be checkpointed (e.g. a Python callable in its configuration), or a
    file is not a usable checkpoint."""


# ----------------------------------------------------------------------------- recipe encoding
def _encode(value: Any, arrays: list, where: str) -> Any:
    """A recorded argument as JSON (arrays go to `arrays`, referenced by index)."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, float)):
        return value
    if isinstance(value, (np.datetime64, datetime.date)):  # a time origin: ISO text, UTC
        from ..fields import origin_text

        return origin_text(value)
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        arrays.append(value)
        return {"__array__": len(arrays) - 1}
    if isinstance(value, tuple):
        return {"__tuple__": [_encode(v, arrays, f"{where}[{k}]") for k, v in enumerate(value)]}
    if isinstance(value, list):
        return [_encode(v, arrays, f"{where}[{k}]") for k, v in enumerate(value)]
    if isinstance(value, dict):
        if not all(isinstance(k, str) for k in value):
            raise CheckpointError(
                f"checkpoint: {where} is a dict with non-string keys; it cannot be checkpointed"
            )
        return {"__dict__": {k: _encode(v, arrays, f"{where}[{k!r}]") for k, v in value.items()}}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        cls = type(value)
        fields = {
            f.name: _encode(getattr(value, f.name), arrays, f"{where}.{f.name}")
            for f in dataclasses.fields(value)
            if f.init
        }
        return {"__dataclass__": f"{cls.__module__}:{cls.__qualname__}", "fields": fields}
    cls = type(value)
    if (
        cls.__module__.split(".")[0] == "floes"
        and hasattr(value, "__dict__")
        and not callable(value)
    ):
        # a floes value object (floes.Waves, floes.fields.Grid ...): its attributes
        state = {k: _encode(v, arrays, f"{where}.{k}") for k, v in vars(value).items()}
        return {"__object__": f"{cls.__module__}:{cls.__qualname__}", "state": state}
    if callable(value):
        name = getattr(value, "__qualname__", None) or repr(value)
        raise CheckpointError(
            f"checkpoint: {where} is a Python callable ({name}); a checkpoint cannot hold code. "
            "Give a constant or a floes.Ramp (or a field of values) instead to make the simulation "
            "checkpointable"
        )
    raise CheckpointError(
        f"checkpoint: {where} = {value!r} ({type(value).__name__}) cannot be checkpointed"
    )


def _decode(value: Any, arrays: dict) -> Any:
    if isinstance(value, list):
        return [_decode(v, arrays) for v in value]
    if isinstance(value, dict):
        if "__array__" in value:
            return arrays[f"a{value['__array__']}"]
        if "__tuple__" in value:
            return tuple(_decode(v, arrays) for v in value["__tuple__"])
        if "__dict__" in value:
            return {k: _decode(v, arrays) for k, v in value["__dict__"].items()}
        if "__object__" in value:
            cls = _floes_class(value["__object__"])
            obj = cls.__new__(cls)
            obj.__dict__.update({k: _decode(v, arrays) for k, v in value["state"].items()})
            return obj
        if "__dataclass__" in value:
            module, qual = value["__dataclass__"].split(":")
            if not module.startswith("floes"):
                raise CheckpointError(
                    f"checkpoint: refusing to rebuild {value['__dataclass__']}: only "
                    "floes classes are rebuilt from checkpoints"
                )
            obj: Any = importlib.import_module(module)
            for part in qual.split("."):
                obj = getattr(obj, part)
            return obj(**{k: _decode(v, arrays) for k, v in value["fields"].items()})
    return value


def _floes_class(name: str):
    module, qual = name.split(":")
    if module.split(".")[0] != "floes":
        raise CheckpointError(
            f"checkpoint: refusing to rebuild {name}: only floes classes are rebuilt "
            "from checkpoints"
        )
    obj: Any = importlib.import_module(module)
    for part in qual.split("."):
        obj = getattr(obj, part)
    return obj


def encode_recipe(recipe: list) -> tuple[str, list]:
    """The recorded calls as (JSON text, arrays). Raises CheckpointError naming a callable."""
    arrays: list = []
    calls = []
    for name, args, kwargs in recipe:
        label = "Simulation" if name == "__init__" else f"sim.{name}"
        enc_args = [_encode(a, arrays, f"{label}(argument {k})") for k, a in enumerate(args)]
        enc_kw = {k: _encode(v, arrays, f"{label}({k}=...)") for k, v in kwargs.items()}
        calls.append({"method": name, "args": enc_args, "kwargs": enc_kw})
    return json.dumps(calls), arrays


def decode_recipe(text: str, arrays: dict) -> list:
    out = []
    for c in json.loads(text):
        out.append(
            (
                c["method"],
                [_decode(a, arrays) for a in c["args"]],
                {k: _decode(v, arrays) for k, v in c["kwargs"].items()},
            )
        )
    return out


def _summary(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return f"<array {value.dtype} {value.shape}>" if value.size > 8 else value.tolist()
    if isinstance(value, (list, tuple)):
        if len(value) > 8:
            return f"<{type(value).__name__} of {len(value)}>"
        return [_summary(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _summary(v) for k, v in value.items()}
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {
            "__class__": type(value).__qualname__,
            **{f.name: _summary(getattr(value, f.name)) for f in dataclasses.fields(value)},
        }
    if isinstance(value, (np.datetime64, datetime.date)):
        from ..fields import origin_text

        return origin_text(value)
    if isinstance(value, np.generic):
        return value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if callable(value):
        return f"<callable {getattr(value, '__qualname__', repr(value))}>"
    return repr(value)


def recipe_summary(sim) -> list:
    """The construction calls of `sim` with large arrays abbreviated (for provenance)."""
    return [
        {
            "method": "Simulation" if n == "__init__" else n,
            "args": _summary(list(a)),
            "kwargs": _summary(k),
        }
        for n, a, k in sim.__dict__.get("_recipe", [])
    ]


# ----------------------------------------------------------------------------- files
def write_checkpoint(sim, path) -> Path:
    """Writes a checkpoint of `sim` to `path` atomically (a temporary file, then a rename), so a
    kill during the write leaves the previous checkpoint intact. Returns the path."""
    path = Path(path)
    recipe = sim.__dict__.get("_recipe")
    if not recipe or recipe[0][0] != "__init__":
        raise CheckpointError(
            "checkpoint: this simulation has no construction record (was it made "
            "with floes.Simulation(...)?)"
        )
    calls, arrays = encode_recipe(recipe)  # raises before anything is written
    for w in sim.__dict__.get("_events", []):
        if getattr(w, "kind", "") == "output":
            w.flush()
    state = sim._cpp.get_state()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with h5py.File(tmp, "w") as f:
            write_h5md_header(f)
            f.attrs["floes_kind"] = "checkpoint"
            f.attrs["floes_format"] = CHECKPOINT_FORMAT
            f.attrs["step"] = int(sim.step)
            f.attrs["time"] = float(sim.time)
            f.attrs["dt"] = float(sim.dt)
            f.attrs["n_grains"] = int(sim.n_grains)
            st = f.create_group("state")
            for k, v in state.items():
                if isinstance(v, np.ndarray):
                    st.create_dataset(k, data=v)
                elif k == "rng_state":
                    st.attrs[k] = np.uint64(v)
                else:
                    st.attrs[k] = v
            r = f.create_group("recipe")
            r.create_dataset("calls", data=calls, dtype=h5py.string_dtype())
            for q, a in enumerate(arrays):
                a = np.asarray(a)
                if a.dtype.kind in "OUS":
                    raise CheckpointError(
                        f"checkpoint: recorded array {q} has dtype {a.dtype}; only "
                        "numeric arrays can be checkpointed"
                    )
                r.create_dataset(f"a{q}", data=a)
            case = sim.__dict__.get("_case")
            if case is not None:
                c = f.create_group("case")
                c.create_dataset("toml", data=case.to_toml(), dtype=h5py.string_dtype())
                c.attrs["base_dir"] = str(case.base_dir)
                if case.source is not None:
                    c.attrs["source"] = str(Path(case.source).resolve())
            at = f.create_group("attachments")
            events = sim.__dict__.get("_events", [])
            at.attrs["outputs"] = json.dumps([w.describe() for w in events if w.kind == "output"])
            at.attrs["checkpoints"] = json.dumps(
                [w.describe() for w in events if w.kind == "checkpoint"]
            )
            at.attrs["group_labels"] = json.dumps(
                {str(k): v for k, v in sim.__dict__.get("_group_labels", {}).items()}
            )
        os.replace(tmp, path)
    except (OSError, RuntimeError) as e:  # h5py raises both for failed writes
        from ..errors import OutputError

        _discard(tmp)
        from .h5md import io_reason

        reason = io_reason(e)
        before = "the previous checkpoint there is intact" if path.exists() else "none was there"
        raise OutputError(
            f"checkpoint {path}: writing the state at step {sim.step} (t = {sim.time:g} s) "
            f"failed: {reason}; {before}"
        ) from e
    except BaseException:
        _discard(tmp)
        raise
    return path


def _discard(tmp: Path) -> None:
    """Removes a half-written temporary file (quietly: h5py may report failed closes)."""
    import gc
    import sys

    hook = sys.unraisablehook
    sys.unraisablehook = lambda *a: None
    try:
        gc.collect()
    finally:
        sys.unraisablehook = hook
    try:
        tmp.unlink()
    except FileNotFoundError:
        pass


class Checkpoint:
    """A checkpoint file read back: state (dict of arrays and scalars), recipe, case_toml, base_dir,
    outputs, checkpoints, group_labels, step, time."""

    def __init__(self, path):
        self.path = Path(path)
        with open_for_reading(self.path, "a floes checkpoint") as f:
            kind = f.attrs.get("floes_kind")
            kind = kind.decode() if isinstance(kind, bytes) else kind
            if kind != "checkpoint":
                what = {
                    "output": "an output of floes (H5MD), not a floes checkpoint",
                    "prepared-case": "a prepared case for floes-sim, not a floes checkpoint",
                }.get(kind, "an HDF5 file but not a floes checkpoint")
                raise CheckpointError(
                    f"{self.path} is {what}; checkpoints are written by sim.checkpoint, "
                    "sim.add_checkpoint and `floes run` ([checkpoint], Ctrl-C)"
                )
            fmt = int(f.attrs.get("floes_format", 0))
            if fmt > CHECKPOINT_FORMAT:
                raise CheckpointError(
                    f"{self.path}: checkpoint format {fmt} is newer than this floes "
                    f"reads ({CHECKPOINT_FORMAT})"
                )
            self.step = int(f.attrs["step"])
            self.time = float(f.attrs["time"])
            self.dt = float(f.attrs["dt"])
            self.n_grains = int(f.attrs["n_grains"])
            st = f["state"]
            self.state = {k: st[k][()] for k in st}
            for k, v in st.attrs.items():
                self.state[k] = int(v)
            r = f["recipe"]
            arrays = {k: r[k][()] for k in r if k != "calls"}
            self.recipe = decode_recipe(_s(r["calls"][()]), arrays)
            self.case_toml = _s(f["case/toml"][()]) if "case" in f else None
            self.base_dir = _s(f["case"].attrs["base_dir"]) if "case" in f else None
            self.source = (
                _s(f["case"].attrs["source"])
                if "case" in f and "source" in f["case"].attrs
                else None
            )
            at = f["attachments"]
            self.outputs = json.loads(_s(at.attrs["outputs"]))
            self.checkpoints = json.loads(_s(at.attrs["checkpoints"]))
            self.group_labels = {
                int(k): v for k, v in json.loads(_s(at.attrs["group_labels"])).items()
            }

    def case(self):
        """The case the simulation came from (``floes.Case``), or None."""
        if self.case_toml is None:
            return None
        from ..config import Case

        case = Case.from_toml_string(self.case_toml, base_dir=self.base_dir)
        if self.source is not None:
            case._source = Path(self.source)
        return case


def _s(v) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


def replay(cls, recipe: list):
    """A new simulation of class `cls` made by the recorded calls (without the runs)."""
    if not recipe or recipe[0][0] != "__init__":
        raise CheckpointError("checkpoint: the recipe does not start with the Simulation call")
    _, args, kwargs = recipe[0]
    sim = cls(*args, **kwargs)
    for name, args, kwargs in recipe[1:]:
        method = getattr(sim, name, None)
        if method is None:
            raise CheckpointError(
                f"checkpoint: this floes has no Simulation.{name}, which the "
                "checkpointed simulation was built with"
            )
        if name in _STATE_ONLY:
            # Their only effects are bonds and generator draws, which the state replaces: register
            # the bond type (indices follow first use) and record the call, without making bonds.
            fn = inspect.unwrap(getattr(cls, name))
            bound = inspect.signature(fn).bind(sim, *args, **kwargs)
            sim._bond_type_index(bound.arguments["bond_type"])
            sim.__dict__.setdefault("_recipe", []).append((name, list(args), dict(kwargs)))
            sim.__dict__["_config_version"] = sim.__dict__.get("_config_version", 0) + 1
            continue
        method(*args, **kwargs)
    return sim


_STATE_ONLY = ("bond_neighbours", "add_bonds")


def restore(cls, path, outputs: bool = True):
    """``floes.Simulation.restore``: the simulation of a checkpoint, ready to continue bitwise.

    Args:
        path: the checkpoint file.
        outputs (bool): reattach the outputs and periodic checkpoints the simulation had, the
            outputs in append mode (frames after the checkpoint's step are dropped from them at
            the first run, so that continuing the run does not duplicate frames).
    """
    ck = Checkpoint(path)
    sim = replay(cls, ck.recipe)
    if sim.n_grains != ck.n_grains:
        raise CheckpointError(
            f"{ck.path}: the recipe makes {sim.n_grains} grains, the state holds {ck.n_grains}"
        )
    sim._cpp.set_state(ck.state)
    sim._invalidate()
    sim.__dict__["_group_labels"] = dict(ck.group_labels)
    case = ck.case()
    if case is not None:
        sim.__dict__["_case"] = case
    if outputs:
        for o in ck.outputs:
            sim.add_output(
                o["path"],
                every=o["every"],
                interval=o["interval"],
                fields=tuple(o["fields"]),
                stress=o["stress"],
                observables=o["observables"],
                compression=o["compression"],
                append=True,
            )
        for c in ck.checkpoints:
            sim.add_checkpoint(c["path"], every=c["every"], interval=c["interval"])
    return sim


__all__ = [
    "Checkpoint",
    "CheckpointError",
    "decode_recipe",
    "encode_recipe",
    "recipe_summary",
    "replay",
    "restore",
    "write_checkpoint",
]
