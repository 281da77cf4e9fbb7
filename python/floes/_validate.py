"""Small checks shared by the Python wrappers: every failure names the parameter, the value and
the allowed range, before any C++ runs.

The ranges, units and law names are not written here: they come from the core's one table
(cpp/floes/Parameters.cc, ``floes._core.parameter_ranges()``) and its contact-law registry
(cpp/floes/contact/Registry.h, ``floes._core.contact_laws()``); ``param`` checks a value against
its entry, ``field_bounds`` gives pydantic's bounds (floes.config), ``markdown_table`` the docs'.
"""

from __future__ import annotations

import functools
import math
import re
from typing import Any

import numpy as np

from . import _core
from .errors import ParameterError


def _show(value: Any) -> str:
    """A value in a message: floats as `%g` when that reads back exactly, else with the fewest
    digits that do (as the core's format_value, cpp/floes/Parameters.cc)."""
    if not isinstance(value, float):
        return repr(value)
    if not math.isfinite(value):
        return "nan" if value != value else ("inf" if value > 0 else "-inf")
    for digits in range(6, 18):
        text = f"{value:.{digits}g}"
        if float(text) == value:
            return text
    return text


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
           hi: float | None = None, lo_open: bool = False, hi_open: bool = False,
           relation: str = "") -> float:
    """A finite real number within [lo, hi] (ends open when asked). Strings and booleans are
    refused, as in case files: ``dt="1e-3"`` is an error, not a conversion. `relation` follows
    the range in messages (" (below 2 × thickness)")."""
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
        raise ParameterError(
            f"{name} = {_show(v)}{u} is not allowed; it must be a finite number in {rng}{u}{relation}")
    bad = (lo is not None and (v <= lo if lo_open else v < lo)) or (
        hi is not None and (v >= hi if hi_open else v > hi))
    if bad:
        raise ParameterError(f"{name} = {_show(v)}{u} is not allowed; it must lie in {rng}{u}{relation}")
    return v


def integer(name: str, value: Any, *, lo: float | None = None, hi: float | None = None) -> int:
    """An integer (Python or NumPy, not a bool) within [lo, hi]."""
    rng = range_text(lo, hi)
    whole = isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
    if not whole or (lo is not None and value < lo) or (hi is not None and value > hi):
        shown = str(int(value)) if whole else repr(value)
        raise ParameterError(f"{name} = {shown} is not allowed; it must be an integer in {rng}")
    return int(value)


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
          dtype=np.float64, finite: bool = True) -> np.ndarray:
    """An array of the given shape (None = any length, shared through `shape`) of finite values
    (`finite=False`: the caller checks the values, as ``param_array``)."""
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
    if finite and a.dtype.kind == "f" and not np.all(np.isfinite(a)):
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


# ----------------------------------------------------------------------------- the core's table
@functools.lru_cache(maxsize=None)
def _table() -> dict:
    return {(p["group"], p["name"]): p for p in _core.parameter_ranges()}


def parameter_info(group: str, name: str) -> dict:
    """The table's entry of group.name (a dict: unit, symbol, description, lo, hi, lo_open,
    hi_open, lo_of, hi_of, integer, choices, range)."""
    return _table()[(group, name)]


def parameter_group(group: str) -> list[dict]:
    """The entries of one group ("material", "bond_type", "simulation", "box", "drag", or a
    contact law's name), in the table's order."""
    return [p for (g, _), p in _table().items() if g == group]


def ends(p: dict, ref: float | None = None) -> tuple:
    """(lo, hi) of an entry, None for an infinite end; a relative end is factor × `ref`."""
    lo = p["lo_of"]["factor"] * ref if p["lo_of"] is not None else p["lo"]
    hi = p["hi_of"]["factor"] * ref if p["hi_of"] is not None else p["hi"]
    return (lo if math.isfinite(lo) else None, hi if math.isfinite(hi) else None)


def relation_text(p: dict, ref_label: str | None = None) -> str:
    """" (below 2 × thickness)" for an entry with a relative end, "" otherwise; `ref_label` names
    the related parameter instead of its table name ("box.lo[0]")."""
    for end, word in (("hi_of", "below"), ("lo_of", "above")):
        e = p[end]
        if e is not None:
            who = ref_label or e["parameter"]
            factor = "" if e["factor"] == 1.0 else f"{e['factor']:g} × "
            return f" ({word} {factor}{who})"
    return ""


def param(group: str, name: str, value: Any, *, label: str | None = None,
          ref: float | None = None, ref_label: str | None = None):
    """`value` checked against the table's entry of group.name: a number in its range (with a
    relative end evaluated at `ref`), an integer, or one of its choices. Messages name `label`
    (default: the parameter's name), the value, the range and the unit."""
    p = parameter_info(group, name)
    who = label or name
    if p["choices"]:
        return choice(who, value, tuple(p["choices"]))
    lo, hi = ends(p, ref)
    if p["integer"]:
        return integer(who, value, lo=lo, hi=hi)
    return number(who, value, p["unit"], lo=lo, hi=hi, lo_open=p["lo_open"], hi_open=p["hi_open"],
                  relation=relation_text(p, ref_label))


def check_fields(obj: Any, group: str) -> None:
    """Every field of a frozen dataclass that the table's `group` lists checked (and stored back
    as checked) with ``param``; a relative end is evaluated at the field it names; a field that is
    None (not given) is skipped."""
    for p in parameter_group(group):
        name, value = p["name"], getattr(obj, p["name"])
        if value is not None:
            other = (p["hi_of"] or p["lo_of"] or {}).get("parameter")
            ref = getattr(obj, other) if other else None
            object.__setattr__(obj, name, param(group, name, value, ref=ref))


def param_array(group: str, name: str, values: np.ndarray, *, label: str | None = None) -> np.ndarray:
    """Each value of a 1-d float array checked against the table's entry of group.name: the first
    outside the range is refused as ``param`` refuses it, named "name[k]"."""
    p = parameter_info(group, name)
    lo, hi = ends(p)
    ok = np.isfinite(values)
    if lo is not None:
        ok &= values > lo if p["lo_open"] else values >= lo
    if hi is not None:
        ok &= values < hi if p["hi_open"] else values <= hi
    if not np.all(ok):
        k = int(np.flatnonzero(~ok)[0])
        param(group, name, float(values[k]), label=f"{label or name}[{k}]")
    return values


def field_bounds(group: str, name: str) -> dict:
    """pydantic's bounds of an entry ({"gt": 0, "le": 1}); a relative end is left to the caller
    (it is a cross check between two keys)."""
    p = parameter_info(group, name)
    out = {}
    if p["lo_of"] is None and math.isfinite(p["lo"]):
        out["gt" if p["lo_open"] else "ge"] = p["lo"]
    if p["hi_of"] is None and math.isfinite(p["hi"]):
        out["lt" if p["hi_open"] else "le"] = p["hi"]
    return out


def markdown_table(group: str, defaults: dict | None = None) -> str:
    """The entries of a group as a Markdown table (parameter, symbol, unit, allowed, default,
    meaning; a parameter missing from `defaults` is required): the docs' tables are made by this
    and checked against the table by the tests."""
    defaults = defaults or {}
    rows = ["| parameter | symbol | unit | allowed | default | meaning |",
            "| --- | --- | --- | --- | --- | --- |"]
    for p in parameter_group(group):
        allowed = ", ".join(f'"{c}"' for c in p["choices"]) if p["choices"] else p["range"]
        if p["integer"]:
            allowed += ", an integer"
        d = defaults.get(p["name"], ...)
        shown = ("required" if d is ... else "–" if d is None else f'"{d}"' if isinstance(d, str)
                 else _show(d).replace("e+0", "e").replace("e+", "e"))
        rows.append(f"| `{p['name']}` | {p['symbol'] or '–'} | {p['unit'] or '–'} | {allowed} "
                    f"| {shown} | {p['description']} |")
    return "\n".join(rows)


def markdown_laws() -> str:
    """The contact laws as a Markdown table (name, what it is, parameters with unit and range)."""
    rows = ["| law | what it is | parameters |", "| --- | --- | --- |"]
    for law in contact_laws():
        ps = "; ".join(f"`{p['name']}` {p['symbol']} [{p['unit'] or '–'}] in {p['range']}"
                       for p in law["parameters"]) or "–"
        rows.append(f"| `{law['name']}` | {law['description']} | {ps} |")
    return "\n".join(rows)


def fill_doc(doc: str | None, group: str, **extra: str) -> str | None:
    """A docstring with each ``${name}`` replaced by that parameter's unit and range from the
    table ("[Pa] in (0, inf)"), or by `extra`'s text, so the API reference shows the core's
    ranges, not a copy."""
    if doc is None:  # python -OO
        return None

    def text(m):
        if m.group(1) in extra:
            return extra[m.group(1)]
        p = parameter_info(group, m.group(1))
        if p["choices"]:
            return "one of " + ", ".join(f'``"{c}"``' for c in p["choices"])
        kind = ", an integer" if p["integer"] else ""
        return f"[{p['unit'] or '-'}] in {p['range']}{kind}"

    return re.sub(r"\$\{(\w+)\}", text, doc)


# ----------------------------------------------------------------------------- contact laws
@functools.lru_cache(maxsize=None)
def contact_laws() -> tuple:
    """The core's contact laws (name, description, parameters), in the registry's order."""
    return tuple(_core.contact_laws())


def law_class_name(law: str) -> str:
    """The Python class of a law with parameters is named after it: "linear" → ``Linear``."""
    return "".join(part.capitalize() for part in law.split("-"))


def law_of_class(cls: type) -> dict:
    """The registry's entry of the law a parameter class (``floes.Linear``) stands for."""
    return law_of_class_name(cls.__name__)


def law_of_class_name(name: str) -> dict:
    for law in contact_laws():
        if law_class_name(law["name"]) == name:
            return law
    raise LookupError(f"no contact law of the core is named after class {name}")


def plain_laws() -> tuple:
    """The names of the laws without parameters, given as a string (``contact="hertz"``)."""
    return tuple(law["name"] for law in contact_laws() if not law["parameters"])


def law_forms(python: bool = True) -> str:
    """Every way to name a law, for messages: "'hertz-disk', 'hertz' or floes.Linear(stiffness=
    k_n [N/m])" (python) or the case file's '"hertz-disk", "hertz" or {law = "linear",
    stiffness = k_n [N/m]}'."""
    forms = [law_form(law, python) for law in contact_laws()]
    return ", ".join(forms[:-1]) + " or " + forms[-1] if len(forms) > 1 else forms[0]


def law_form(law: dict, python: bool = True) -> str:
    """How one law is named: 'hertz', floes.Linear(stiffness=k_n [N/m]) or, in a case file,
    "hertz" or {law = "linear", stiffness = k_n [N/m]}."""
    ps = law["parameters"]
    if not ps:
        return repr(law["name"]) if python else f'"{law["name"]}"'
    eq = "=" if python else " = "
    args = ", ".join(f"{p['name']}{eq}{p['symbol'] or p['name']}" + (f" [{p['unit']}]" if p["unit"] else "")
                     for p in ps)
    if python:
        return f"floes.{law_class_name(law['name'])}({args})"
    return "{law = " + f'"{law["name"]}", ' + args + "}"


def contact_law(value: Any, classes: tuple) -> tuple:
    """(law name, parameters dict) of a ``contact=`` argument: a law's name, or an instance of one
    of `classes` (the parameter classes, e.g. ``floes.Linear``)."""
    for cls in classes:
        if isinstance(value, cls):
            law = law_of_class(cls)
            return law["name"], {p["name"]: getattr(value, p["name"]) for p in law["parameters"]}
    by_name = {law["name"]: law for law in contact_laws()}
    if isinstance(value, str) and value in by_name and by_name[value]["parameters"]:
        law = by_name[value]
        need = " and ".join(f"a {p['name']}" for p in law["parameters"])
        raise ParameterError(f"contact = {value!r} needs {need}: use {law_form(law)}")
    if not (isinstance(value, str) and value in by_name):
        raise ParameterError(f"contact = {value!r} is not allowed; choose one of {law_forms()}")
    return value, {}
