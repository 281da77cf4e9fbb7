"""Small checks shared by the Python wrappers: every failure names the parameter, the value and
the allowed range, before any C++ runs."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .errors import ParameterError


def _show(value: Any) -> str:
    return repr(value) if not isinstance(value, float) else f"{value:g}"


def range_text(lo: float | None = None, hi: float | None = None, lo_open: bool = False,
               hi_open: bool = False) -> str:
    """An interval as text: "(0, 1]", "[0, inf)" (an unbounded end is always open: inf is never
    an allowed value)."""
    left = "(" if (lo_open or lo is None) else "["
    right = ")" if (hi_open or hi is None) else "]"
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    return f"{left}{lo_s}, {hi_s}{right}"


def number(name: str, value: Any, unit: str = "", *, lo: float | None = None,
           hi: float | None = None, lo_open: bool = False, hi_open: bool = False) -> float:
    """A finite real number within [lo, hi] (ends open when asked). Strings and booleans are
    refused, as in case files: ``dt="1e-3"`` is an error, not a conversion."""
    u = f" {unit}" if unit else ""
    rng = range_text(lo, hi, lo_open, hi_open)
    if isinstance(value, (str, bytes, bool, np.bool_)) or not _is_real(value):
        kind = "a string" if isinstance(value, (str, bytes)) else type(value).__name__
        raise ParameterError(
            f"{name} = {value!r} is not allowed; it must be a number in {rng}{u}, not {kind}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {value!r} is not allowed; it must be a number in {rng}{u}") from None
    if not math.isfinite(v):
        raise ParameterError(f"{name} = {_show(v)}{u} is not allowed; it must be a finite number in {rng}{u}")
    bad = (lo is not None and (v <= lo if lo_open else v < lo)) or (
        hi is not None and (v >= hi if hi_open else v > hi))
    if bad:
        raise ParameterError(f"{name} = {_show(v)}{u} is not allowed; it must lie in {rng}{u}")
    return v


def _is_real(value: Any) -> bool:
    """A real scalar: a Python or NumPy number, or a 0-d numeric array."""
    if isinstance(value, (int, float, np.integer, np.floating)):
        return True
    if isinstance(value, np.ndarray) and value.ndim == 0:
        return value.dtype.kind in "iuf"
    return hasattr(value, "__float__") and not isinstance(value, complex)


def positive(name: str, value: Any, unit: str = "") -> float:
    return number(name, value, unit, lo=0.0, lo_open=True)


def array(name: str, value: Any, shape: tuple, unit: str = "", *, positive_values: bool = False,
          dtype=np.float64) -> np.ndarray:
    """An array of the given shape (None = any length, shared through `shape`) of finite values."""
    if isinstance(value, (str, bytes)):
        raise ParameterError(f"{name} = {value!r} is not allowed; it must be an array of numbers"
                             f"{' [' + unit + ']' if unit else ''}, not a string")
    try:
        raw = np.asarray(value)
        if raw.dtype.kind in "USb" or (raw.dtype.kind == "O" and any(
                isinstance(x, (str, bytes, bool)) for x in raw.ravel())):
            raise TypeError
        a = raw.astype(dtype)
    except (TypeError, ValueError):
        raise ParameterError(f"{name}: could not be read as an array of numbers"
                             f"{' [' + unit + ']' if unit else ''} (strings and booleans are "
                             "not numbers)") from None
    if a.ndim != len(shape) or any(s is not None and s != n for s, n in zip(shape, a.shape)):
        want = "(" + ", ".join("N" if s is None else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
        raise ParameterError(f"{name}: shape {a.shape} is not allowed; it must be {want}")
    if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
        # the first row holding a non-finite value (~ applies to the mask, then any over the row)
        bad = (~np.isfinite(a.reshape(a.shape[0], -1))).any(axis=1) if a.ndim else None
        k = int(np.flatnonzero(bad)[0]) if a.ndim else 0
        raise ParameterError(f"{name}[{k}] is not finite; every value must be a finite number")
    if positive_values and a.size and not np.all(a > 0):
        k = int(np.flatnonzero(a.reshape(-1) <= 0)[0])
        raise ParameterError(
            f"{name}[{k}] = {_show(float(a.reshape(-1)[k]))} {unit} is not allowed; it must be > 0 {unit}".rstrip())
    return a


def choice(name: str, value: Any, allowed: tuple) -> Any:
    if value not in allowed:
        raise ParameterError(f"{name} = {value!r} is not allowed; choose one of {', '.join(map(repr, allowed))}")
    return value
