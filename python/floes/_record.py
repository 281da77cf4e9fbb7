"""The configuration record: the construction calls of a simulation, (method, args, kwargs) in
order, and their encodings (docs/design.md, "The Python package: layers").

- ``recorded`` marks a configuration method of ``floes.Simulation``: the simulation records each
  top-level call of it with its arguments (``sim.recipe``); a checkpoint stores the record and a
  restore replays it. ``not_recorded`` declares that a public method changes no configuration
  that a replay needs (queries, outputs, runs); every public method of ``floes.Simulation`` is
  one or the other (tests/python/test_record.py).
- ``record_entry`` makes the (method, args, kwargs) entry of one call, copied so that later
  changes by the caller cannot alter it.
- ``encode_recipe`` / ``decode_recipe``: the record as JSON text plus arrays (the checkpoint
  and prepared-case format), ``recipe_summary``: abbreviated for provenance, ``bound_calls``:
  every call with all its arguments by name (what the prepared case is translated from).
- ``read_case``: the case (``floes.Case``) of a case's TOML text; the case layer registers its
  reader with ``register_case_reader``, so that the layers below it (checkpoints, restore) can
  give a case back without importing it.

This module sits below io and the simulation: it imports only errors and the value types.
"""

from __future__ import annotations

import dataclasses
import datetime
import importlib
import inspect
import json
from collections.abc import Callable
from typing import Any

import numpy as np

from .errors import CheckpointError


# ----------------------------------------------------------------------------- recording
def recorded(fn):
    """Marks `fn` as a configuration method: ``floes.Simulation`` records its top-level calls."""
    fn._floes_recorded = True
    return fn


def not_recorded(fn):
    """Declares that `fn` changes nothing a replay of the record needs (outputs, queries ...)."""
    fn._floes_recorded = False
    return fn


def is_recorded(fn) -> bool | None:
    """True (``recorded``), False (``not_recorded``) or None (undeclared)."""
    return getattr(inspect.unwrap(fn), "_floes_recorded", getattr(fn, "_floes_recorded", None))


def _snapshot(value: Any) -> Any:
    """A copy of an argument that later changes by the caller cannot alter."""
    if isinstance(value, np.ndarray):
        return value.copy()
    if isinstance(value, list):
        return [_snapshot(v) for v in value]
    if isinstance(value, tuple):
        return tuple(_snapshot(v) for v in value)
    if isinstance(value, dict):
        return {k: _snapshot(v) for k, v in value.items()}
    return value


def _split(sig: inspect.Signature, bound: inspect.BoundArguments) -> tuple[list, dict]:
    """Bound arguments as (positional, keyword) for an exact replay."""
    args: list = []
    kwargs: dict = {}
    has_var = any(p.kind is p.VAR_POSITIONAL for p in sig.parameters.values())
    for name, value in bound.arguments.items():
        p = sig.parameters[name]
        if name == "self":
            continue
        if p.kind is p.POSITIONAL_ONLY or (p.kind is p.POSITIONAL_OR_KEYWORD and has_var):
            args.append(value)
        elif p.kind is p.VAR_POSITIONAL:
            args.extend(value)
        elif p.kind is p.VAR_KEYWORD:
            kwargs.update(value)
        else:
            kwargs[name] = value
    return args, kwargs


def record_entry(name: str, sig: inspect.Signature, obj, args, kwargs) -> tuple | None:
    """The record's entry (name, args, kwargs) of the call ``obj.name(*args, **kwargs)``, or None
    when the arguments do not bind (the call itself then raises its TypeError)."""
    try:
        bound = sig.bind(obj, *args, **kwargs)
    except TypeError:
        return None
    a, k = _split(sig, bound)
    return (name, _snapshot(a), _snapshot(k))


def bound_calls(recipe: list, cls) -> list:
    """The record's calls as (method, {parameter: value}) with every parameter of the method of
    `cls` (``floes.Simulation``) bound, defaults included: what each call did, however it was
    spelled (positional or keyword, defaults given or not). The file layer reads configurations
    through it (io/prepared.py)."""
    out = []
    for name, args, kwargs in recipe:
        fn = getattr(cls, name, None)
        if fn is None:
            raise CheckpointError(f"the record names Simulation.{name}, which this floes has not")
        sig = inspect.signature(inspect.unwrap(fn))
        bound = sig.bind(None, *args, **kwargs)  # None: the object (self)
        bound.apply_defaults()
        arguments = dict(bound.arguments)
        arguments.pop(next(iter(sig.parameters)))
        out.append((name, arguments))
    return out


# ----------------------------------------------------------------------------- the case reader
_CASE_READER: list = []


def register_case_reader(reader: Callable) -> None:
    """``reader(toml_text, base_dir, source)`` -> a case; registered by the case layer."""
    _CASE_READER[:] = [reader]


def read_case(toml_text: str, base_dir, source=None):
    """The case of a case's TOML text (see ``register_case_reader``)."""
    if not _CASE_READER:  # pragma: no cover - floes/__init__ imports the case layer
        raise CheckpointError("reading a case needs floes.config (import floes)")
    return _CASE_READER[0](toml_text, base_dir, source)


# ----------------------------------------------------------------------------- encodings
def _encode(value: Any, arrays: list, where: str) -> Any:
    """A recorded argument as JSON (arrays go to `arrays`, referenced by index)."""
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, float)):
        return value
    if isinstance(value, (np.datetime64, datetime.date)):  # a time origin: ISO text, UTC
        from .fields import origin_text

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
            cls = _floes_class(value["__dataclass__"])
            return cls(**{k: _decode(v, arrays) for k, v in value["fields"].items()})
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
        from .fields import origin_text

        return origin_text(value)
    if isinstance(value, np.generic):
        return value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if callable(value):
        return f"<callable {getattr(value, '__qualname__', repr(value))}>"
    return repr(value)


def recipe_summary(recipe: list) -> list:
    """The construction calls (method, args, kwargs) with large arrays abbreviated (for
    provenance)."""
    return [
        {
            "method": "Simulation" if n == "__init__" else n,
            "args": _summary(list(a)),
            "kwargs": _summary(k),
        }
        for n, a, k in recipe
    ]




__all__ = [
    "bound_calls",
    "decode_recipe",
    "encode_recipe",
    "is_recorded",
    "not_recorded",
    "read_case",
    "recipe_summary",
    "record_entry",
    "recorded",
    "register_case_reader",
]
