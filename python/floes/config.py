"""Case files: a whole simulation described in TOML, validated by pydantic models that mirror the
Python API one to one (docs/case-files.md).

    case = floes.Case.from_toml("case.toml")   # validated; errors name the key path
    sim = case.build()                         # a ready floes.Simulation
    text = case.to_toml()                      # round-trips: Case.from_toml_string(text) == case

Each table maps onto one call (``[simulation]`` → ``floes.Simulation(...)``, ``[materials.NAME]`` →
``floes.Material(...)``, ``[[grains]]`` → ``sim.add_grains(...)``, ``[[bond_neighbours]]`` →
``sim.bond_neighbours(...)`` ...), with the same names, defaults and units. Unknown keys are errors.
Every error (``floes.CaseError``, a ``floes.ParameterError``) names the key path, the value, the
allowed range and the unit, e.g. ``bond_types.ice.tensile_strength = -5 Pa is not allowed; it must
lie in (0, inf) Pa``.
"""

from __future__ import annotations

import datetime
import difflib
import re
import typing
from pathlib import Path
from typing import Annotated, Any, Literal, Optional, Union

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PrivateAttr,
    ValidationError,
    create_model,
    field_validator,
)

from . import _validate
from ._record import register_case_reader
from .errors import ParameterError

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

__all__ = ["Case", "CaseError", "reference_markdown"]


class CaseError(ParameterError):
    """A bad case file: the message names the key path, the value, the allowed range and unit."""


# ----------------------------------------------------------------------------- field helpers
def _range_text(gt=None, ge=None, lt=None, le=None) -> str:
    lo = "(" + f"{gt:g}" if gt is not None else ("[" + f"{ge:g}" if ge is not None else "(-inf")
    hi = f"{lt:g}" + ")" if lt is not None else (f"{le:g}" + "]" if le is not None else "inf)")
    return f"{lo}, {hi}"


def num(default: Any = ..., *, unit: str = "", doc: str = "", gt=None, ge=None, lt=None, le=None):
    """A number field with its unit and range recorded for messages and the reference."""
    extra = {"unit": unit}
    if any(b is not None for b in (gt, ge, lt, le)):
        extra["range"] = _range_text(gt, ge, lt, le)
    return Field(default, gt=gt, ge=ge, lt=lt, le=le, description=doc, json_schema_extra=extra)


def param(group: str, name: str, default: Any = ..., *, doc: str | None = None):
    """A number field whose unit and range are the core's (the parameter table, floes._validate):
    pydantic checks the fixed ends; a relative end (thickness_spread < 2 × thickness) is a cross
    check in Case._check."""
    p = _validate.parameter_info(group, name)
    extra = {"unit": p["unit"], "range": p["range"]}
    text = doc or p["description"]
    if p["symbol"] and p["symbol"] not in re.split(r"[\s(),;:=/]+", text):
        text += f" {p['symbol']}"  # "time step Δt"
    return Field(
        default,
        description=text,
        json_schema_extra=extra,
        **_validate.field_bounds(group, name),
    )


def opt(default: Any = ..., *, unit: str = "", doc: str = "", range: str | None = None):
    """A non-numeric (or compound) field with its unit and allowed values for the reference."""
    extra = {"unit": unit}
    if range:
        extra["allowed"] = range  # a description of the values (the reference shows it)
    return Field(default, description=doc, json_schema_extra=extra)


Vec2 = Annotated[list[float], Field(min_length=2, max_length=2)]
Vec3 = Annotated[list[float], Field(min_length=3, max_length=3)]
Bool2 = Annotated[list[bool], Field(min_length=2, max_length=2)]
PosVec2 = Annotated[list[Annotated[float, Field(gt=0)]], Field(min_length=2, max_length=2)]
Name = Annotated[str, Field(min_length=1)]


class _Model(BaseModel):
    model_config = ConfigDict(
        extra="forbid", strict=True, allow_inf_nan=False, validate_default=False, frozen=False
    )


# ----------------------------------------------------------------------------- the tables
def _law_model(law: dict) -> type:
    """The table of a contact law with parameters, ``contact = {law = NAME, PARAMETER = ...}`` →
    ``floes.Name(PARAMETER=...)``, made from the core's registry and parameter table."""
    name, cls = law["name"], _validate.law_class_name(law["name"])
    fields: dict = {
        "law": (
            Literal[name],
            opt(doc=f'the law "{name}": {law["description"]}', range=f'"{name}"'),
        )
    }
    for p in law["parameters"]:
        fields[p["name"]] = (float, param(p["group"], p["name"]))
    model = create_model(f"{cls}Contact", __base__=_Model, **fields)
    model.__doc__ = (
        f"``contact = {_validate.law_form(law, python=False)}`` → "
        f"``{_validate.law_form(law)}``."
    )
    return model


# one table per law with parameters (the laws without are given by name: contact = "hertz")
LAW_MODELS = {law["name"]: _law_model(law) for law in _validate.contact_laws() if law["parameters"]}
LinearContact = LAW_MODELS[_validate.law_of_class_name("Linear")["name"]]  # floes.Linear's table
_LAW_TABLES = tuple(LAW_MODELS.values())
_QUASI3D = tuple(_validate.parameter_info("simulation", "quasi3d")["choices"])


class SimulationTable(_Model):
    """``[simulation]`` → ``floes.Simulation(dt, contact, box, ...)``."""

    dt: float = param("simulation", "dt")
    contact: Union[(str, *_LAW_TABLES)] = opt(  # type: ignore[valid-type]
        _validate.contact_laws()[0]["name"],  # the registry's first law is the default
        doc="contact law (docs/model.md §3)",
        range=_validate.law_forms(python=False),
    )
    check_dt: bool = opt(True, doc="refuse a dt above the stable estimate")
    dt_safety: float = param("simulation", "dt_safety", 0.2)
    limit_force: bool = opt(False, doc="clamp attractive normal damping forces at zero")
    skin: Optional[float] = param("simulation", "skin", None)
    sort_every: int = param("simulation", "sort_every", 20)
    seed: int = param("simulation", "seed", 0)
    quasi3d: Literal[_QUASI3D] = opt(  # type: ignore[valid-type]
        _QUASI3D[0],
        doc=_validate.parameter_info("simulation", "quasi3d")["description"],
        range=", ".join(f'"{c}"' for c in _QUASI3D),
    )
    time_origin: Optional[Union[datetime.datetime, datetime.date, str]] = opt(
        None,
        unit="UTC",
        doc="the instant of t = 0; dated forcing grids are placed relative to it (needed by them)",
        range='a TOML date-time (2024-03-01T00:00:00Z) or a string "2024-03-01T00:00:00"',
    )

    @field_validator("time_origin", mode="after")
    @classmethod
    def _origin(cls, value):
        if value is None:
            return value
        from .fields import as_time_origin, origin_text

        try:
            origin = as_time_origin(value)
        except ParameterError as e:
            raise ValueError(str(e).split("is not allowed; ", 1)[-1]) from None
        return origin_text(origin)  # one form (ISO 8601, UTC) for the output and to_toml

    @field_validator("contact", mode="before")
    @classmethod
    def _contact(cls, value):
        forms = _validate.law_forms(python=False)
        if isinstance(value, str):
            if value not in _validate.plain_laws():
                law = {law["name"]: law for law in _validate.contact_laws()}.get(value)
                hint = (
                    f" (the {value} law needs "
                    + " and ".join(f"a {p['name']}" for p in law["parameters"])
                    + f": contact = {_validate.law_form(law, python=False)})"
                    if law is not None
                    else ""
                )
                raise ValueError(f"choose one of {forms}{hint}")
            return value
        if isinstance(value, dict):
            model = LAW_MODELS.get(value.get("law"), _LAW_TABLES[0])
            return model.model_validate(value)
        if isinstance(value, _LAW_TABLES):
            return value
        raise ValueError(f"choose one of {forms}")


class BoxTable(_Model):
    """``[box]`` → ``floes.Box(lo, hi, periodic)``; without it the plane is unbounded."""

    lo: Vec2 = opt([0.0, 0.0], unit="m", doc="lower corner", range="[x, y]")
    hi: Vec2 = opt(
        unit=_validate.parameter_info("box", "hi")["unit"],
        doc="upper corner",
        range="[x, y], each in " + _validate.parameter_info("box", "hi")["range"],
    )
    periodic: Bool2 = opt([False, False], doc="periodic along x1, x2", range="[bool, bool]")


class MaterialTable(_Model):
    """``[materials.NAME]`` → ``floes.Material(...)``."""

    density: float = param("material", "density", 910.0)
    young: float = param("material", "young", 6e9)
    poisson: float = param("material", "poisson", 0.33)
    friction: float = param("material", "friction", 0.7)
    restitution: float = param("material", "restitution", 0.5)


class WallTable(_Model):
    """``[[walls]]`` → ``sim.add_wall(start, end, material, velocity, infinite)``."""

    start: Vec2 = opt(unit="m", doc="first end point at t = 0", range="[x, y]")
    end: Vec2 = opt(unit="m", doc="second end point at t = 0", range="[x, y], ≠ start")
    material: Name = opt(doc="name of a [materials] table", range="a [materials] name")
    velocity: Vec2 = opt([0.0, 0.0], unit="m/s", doc="constant wall velocity", range="[vx, vy]")
    infinite: bool = opt(False, doc="the infinite line through start and end")


class DensePacking(_Model):
    """``[grains.dense_packing]`` → ``floes.sample.dense_packing(...)``."""

    size: PosVec2 = opt(unit="m", doc="box lengths Lx, Ly (each >= 2 r_max)", range="[Lx, Ly], > 0")
    radius: PosVec2 = opt(unit="m", doc="r_min, r_max", range="[r_min, r_max], 0 < r_min <= r_max")
    seed: int = num(1, ge=0, doc="seed of the packing's generator")
    distribution: Literal["uniform", "powerlaw"] = opt(
        "uniform", doc="radius distribution", range='"uniform", "powerlaw"'
    )
    exponent: Optional[float] = num(None, gt=0, doc="power-law exponent (powerlaw only)")
    periodic: Bool2 = opt(
        [False, False], doc="periodic x and y axes of the packing", range="[bool, bool]"
    )
    origin: Vec2 = opt([0.0, 0.0], unit="m", doc="lower-left corner", range="[x, y]")


class TriangularLattice(_Model):
    """``[grains.triangular_lattice]`` → ``floes.sample.triangular_lattice(...)``."""

    size: PosVec2 = opt(
        unit="m", doc="box lengths Lx, Ly (each >= 2 radius)", range="[Lx, Ly], > 0"
    )
    radius: float = num(unit="m", gt=0, doc="disk radius")
    gap: float = num(0.0, unit="m", ge=0, doc="gap between neighbours")
    origin: Vec2 = opt([0.0, 0.0], unit="m", doc="lower-left corner", range="[x, y]")


class SampleFile(_Model):
    """``[grains.file]``: positions and radii from a .npz, .csv or .h5 file."""

    path: Name = opt(doc="file, relative to the case file's folder", range=".npz, .csv or .h5")
    frame: int = opt(
        -1,
        doc="frame of a floes output file (.h5 with particles/ice)",
        range="an index (negative: from the end)",
    )


class GrainsTable(_Model):
    """``[[grains]]`` → ``sim.add_grains(position, radius, thickness, material, velocity, omega)``;
    the positions and radii come from exactly one of position + radius, dense_packing,
    triangular_lattice or file."""

    material: Name = opt(doc="name of a [materials] table", range="a [materials] name")
    thickness: Optional[float] = num(
        None, unit="m", gt=0, doc="grain thickness h (required unless the file has it)"
    )
    velocity: Optional[Vec2] = opt(
        None, unit="m/s", doc="initial velocity of every grain (default 0)", range="[vx, vy]"
    )
    omega: Optional[Vec3] = opt(
        None,
        unit="rad/s",
        doc="initial angular velocity of every grain (default 0)",
        range="[ω1, ω2, ωz]",
    )
    position: Optional[list[Vec2]] = opt(
        None, unit="m", doc="explicit centres", range="[[x, y], ...]"
    )
    radius: Optional[list[Annotated[float, Field(gt=0)]]] = opt(
        None, unit="m", doc="explicit radii (with position)", range="[r, ...], each > 0"
    )
    dense_packing: Optional[DensePacking] = opt(
        None, doc="a generated dense packing", range="a table"
    )
    triangular_lattice: Optional[TriangularLattice] = opt(
        None, doc="a generated lattice", range="a table"
    )
    file: Optional[SampleFile] = opt(None, doc="positions and radii from a file", range="a table")
    allow_overlap: bool = opt(
        False,
        doc="accept grains overlapping another by more than 1e-6 of the smaller radius",
    )


class BondTypeTable(_Model):
    """``[bond_types.NAME]`` → ``floes.BondType(...)``."""

    width_ratio: float = param("bond_type", "width_ratio", 1.0)
    length_ratio: float = param("bond_type", "length_ratio", 0.8)
    young: float = param("bond_type", "young", 6e9)
    stiffness_ratio: float = param("bond_type", "stiffness_ratio", 2.5)
    tensile_strength: float = param("bond_type", "tensile_strength", 1e5)
    compressive_strength: float = param("bond_type", "compressive_strength", 1e6)
    shear_strength: float = param("bond_type", "shear_strength", 1e6)
    thickness: float = param("bond_type", "thickness", 1.0)
    thickness_spread: float = param("bond_type", "thickness_spread", 0.0)
    retention: Optional[float] = param("bond_type", "retention", None)
    relaxation_time: Optional[float] = param("bond_type", "relaxation_time", None)


class AddBonds(_Model):
    """``[[add_bonds]]`` → ``sim.add_bonds(i, j, bond_type)``."""

    i: list[Annotated[int, Field(ge=0)]] = opt(doc="first grain ids", range="integers >= 0")
    j: list[Annotated[int, Field(ge=0)]] = opt(doc="second grain ids", range="integers >= 0, ≠ i")
    bond_type: Name = opt(doc="name of a [bond_types] table", range="a [bond_types] name")


class BondNeighbours(_Model):
    """``[[bond_neighbours]]`` → ``sim.bond_neighbours(max_gap, bond_type)``."""

    max_gap: float = param("bonding", "max_gap", doc="bond pairs with gap d − r_i − r_j below this")
    bond_type: Name = opt(doc="name of a [bond_types] table", range="a [bond_types] name")


class ScheduleBonding(_Model):
    """``[[schedule_bonding]]`` → ``sim.schedule_bonding(max_gap, bond_type, every= | at=)``."""

    max_gap: float = param("bonding", "max_gap", doc="gap threshold")
    bond_type: Name = opt(doc="name of a [bond_types] table", range="a [bond_types] name")
    every: Optional[float] = param("bonding", "every", None, doc="bonding interval")
    at: Optional[Annotated[list[Annotated[float, Field(gt=0)]], Field(min_length=1)]] = opt(
        None, unit="s", doc="bonding times", range="[t, ...], each > 0"
    )


class Band(_Model):
    """A region rule: the grains whose centre coordinate along `axis` lies below / above a value
    at build time (both: between)."""

    axis: Literal["x", "y"] = opt(doc="axis of the band", range='"x", "y"')
    below: Optional[float] = opt(None, unit="m", doc="centre coordinate < below", range="a number")
    above: Optional[float] = opt(None, unit="m", doc="centre coordinate > above", range="a number")


class RampVec2(_Model):
    """``{start = [..], end = [..], t0 = .., t1 = ..}`` → ``floes.Ramp(start, end, t0, t1)``."""

    start: Vec2 = opt(unit="m/s", doc="value until t0", range="[vx, vy]")
    end: Vec2 = opt(unit="m/s", doc="value after t1", range="[vx, vy]")
    t0: float = num(0.0, unit="s", doc="ramp start")
    t1: float = num(1.0, unit="s", doc="ramp end, > t0")


class RampOmega(_Model):
    """An ω ramp: scalars (ω_z) or 3-vectors (ω1, ω2, ωz)."""

    start: Union[float, Vec3] = opt(unit="rad/s", doc="value until t0", range="ω_z or [ω1, ω2, ωz]")
    end: Union[float, Vec3] = opt(unit="rad/s", doc="value after t1", range="as start")
    t0: float = num(0.0, unit="s", doc="ramp start")
    t1: float = num(1.0, unit="s", doc="ramp end, > t0")


class PrescribeMotion(_Model):
    """``[[prescribe_motion]]`` → ``sim.prescribe_motion(ids, velocity, omega)``; the grains by
    ``ids`` or by a ``band`` rule."""

    name: Optional[Name] = opt(
        None, doc="label of the group in the output (default groupK)", range="a string, distinct"
    )
    ids: Optional[list[Annotated[int, Field(ge=0)]]] = opt(
        None, doc="grain ids", range="integers >= 0"
    )
    band: Optional[Band] = opt(
        None, doc='region rule, e.g. {axis = "y", below = 150.0}', range="a table"
    )
    velocity: Union[Vec2, RampVec2] = opt(
        [0.0, 0.0],
        unit="m/s",
        doc="[vx, vy] or a ramp table",
        range="[vx, vy] or {start, end, t0, t1}",
    )
    omega: Union[float, Vec3, RampOmega, Literal["free"]] = opt(
        0.0,
        unit="rad/s",
        doc='ω_z, [ω1, ω2, ωz], a ramp table, or "free" (integrated)',
        range='ω_z, [ω1, ω2, ωz], {start, end, t0, t1} or "free"',
    )


class RunTable(_Model):
    """``[run]``: the run length (exactly one of steps or time) and default threads."""

    steps: Optional[int] = num(None, ge=0, doc="number of steps")
    time: Optional[float] = num(None, unit="s", ge=0, doc="simulated time (round(time/dt) steps)")
    threads: Optional[int] = num(None, ge=1, doc="OpenMP threads (the CLI's --threads wins)")


OUTPUT_FIELDS = ("position", "velocity", "omega", "tilt", "angle", "force", "moment")


class OutputTable(_Model):
    """``[output]`` → ``sim.add_output(path, every= | interval=, fields=, stress=)``."""

    path: Optional[Name] = opt(
        None,
        doc="output file (default: the case's name with .h5)",
        range="a path, relative to the case's folder",
    )
    every: Optional[int] = num(None, ge=1, doc="a frame every this many steps")
    interval: Optional[float] = num(None, unit="s", gt=0, doc="a frame every this many seconds")
    fields: list[Literal[OUTPUT_FIELDS]] = opt(  # type: ignore[valid-type]
        ["position", "velocity", "omega", "tilt"],
        doc="per-grain time series",
        range=", ".join(f'"{f}"' for f in OUTPUT_FIELDS),
    )
    stress: Optional[Literal["all", "bonds", "contacts"]] = opt(
        None, doc="per-grain stress source (default: none)", range='"all", "bonds", "contacts"'
    )


class CheckpointTable(_Model):
    """``[checkpoint]`` → ``sim.add_checkpoint(path, every= | interval=)``; without every or interval
    a checkpoint is written only on Ctrl-C (and at the end with at_end)."""

    path: Optional[Name] = opt(
        None,
        doc="checkpoint file (default: the output's name + .ckpt.h5)",
        range="a path, relative to the case's folder",
    )
    every: Optional[int] = num(None, ge=1, doc="a checkpoint every this many steps")
    interval: Optional[float] = num(
        None, unit="s", gt=0, doc="a checkpoint every this many seconds"
    )
    at_end: bool = opt(False, doc="write one at the end of the run")


class DragTable(_Model):
    """``[forcing.drag]`` → ``sim.set_drag(...)``: air and water drag (Eqs. 28–30). The coefficients
    have no default (docs/model.md §5); the examples use C_ha = 1.7e-3, C_hw = 5.5e-3, C_va = C_vw = 0.1."""

    air_density: float = param("drag", "air_density", 1.3)
    water_density: float = param("drag", "water_density", 1025.0)
    skin_air: float = param("drag", "skin_air")
    skin_water: float = param("drag", "skin_water")
    form_air: float = param("drag", "form_air")
    form_water: float = param("drag", "form_water")


class GridFile(_Model):
    """A gridded field from a file → ``floes.fields.Grid``: a .npz with arrays x [m], y [m],
    optional t [s], and u, v [m/s] (or value); or a NetCDF file (.nc, read with xarray:
    ``Grid.from_netcdf``) with the variables named by u, v (or value)."""

    grid: Name = opt(doc="the file, relative to the case file's folder")
    u: Optional[Name] = opt(None, doc="variable of the x component (NetCDF; npz: u)")
    v: Optional[Name] = opt(None, doc="variable of the y component (NetCDF; npz: v)")
    value: Optional[Name] = opt(None, doc="variable of a scalar field (latitude; npz: value)")
    x: Optional[Name] = opt(None, doc="name of the x coordinate (NetCDF)")
    y: Optional[Name] = opt(None, doc="name of the y coordinate (NetCDF)")
    t: Optional[Name] = opt(None, doc="name of the time coordinate (NetCDF)")


_WAVE_AVERAGES = tuple(_validate.parameter_info("waves", "average")["choices"])


def _per_component(name: str, default: Any):
    """A field of floes.Waves given as one number or one per component, in the table's range."""
    p = _validate.parameter_info("waves", name)
    text = p["description"]
    if p["symbol"] not in re.split(r"[\s(),;:=/]+", text):
        text += f" {p['symbol']}"
    return opt(default, unit=p["unit"], doc=text, range=f"{p['range']}: a number or one per component")


class WavesTable(_Model):
    """``[forcing.waves]`` → ``floes.Waves(amplitude, period, direction, phase, ...)``, or with a
    ``[forcing.waves.jonswap]`` table → ``floes.Waves.jonswap(...)``."""

    # one value or one per component, each in the table's range (floes.Waves checks them)
    amplitude: Optional[Union[float, list[float]]] = _per_component("amplitude", None)
    period: Optional[Union[float, list[float]]] = _per_component("period", None)
    direction: Union[float, list[float]] = _per_component("direction", 0.0)
    phase: Union[float, list[float]] = _per_component("phase", 0.0)
    depth: Optional[float] = param("waves", "depth", None)
    average: Literal[_WAVE_AVERAGES] = opt(
        _WAVE_AVERAGES[0],
        doc=_validate.parameter_info("waves", "average")["description"],
        range=", ".join(f'"{c}"' for c in _WAVE_AVERAGES),
    )
    ramp: float = param("waves", "ramp", 0.0)
    gravity: float = param("waves", "gravity", 9.81)
    jonswap: Optional["JonswapTable"] = opt(
        None, doc="a JONSWAP spectrum instead of amplitude, period"
    )


class JonswapTable(_Model):
    """``[forcing.waves.jonswap]`` → ``floes.Waves.jonswap(hs, tp, ...)`` (depth, average, ramp,
    gravity come from [forcing.waves])."""

    hs: float = param("jonswap", "hs")
    tp: float = param("jonswap", "tp")
    direction: float = num(0.0, unit="rad", doc="mean direction θ0")
    gamma: float = param("jonswap", "gamma", 3.3)
    spreading: Union[float, Literal["none"]] = opt(
        10.0,
        doc="spreading exponent s",
        range=f'{_validate.parameter_info("jonswap", "spreading")["range"]} or "none" (unidirectional)',
    )
    spreading_form: Literal["half-angle", "cosine"] = opt(
        "half-angle", doc="spreading function", range='"half-angle", "cosine"'
    )
    n_frequencies: int = param("jonswap", "n_frequencies", 20)
    n_directions: int = param("jonswap", "n_directions", 5)
    seed: int = param("jonswap", "seed", 1)
    frequency_range: PosVec2 = opt(
        [0.7, 2.5], doc="frequencies in units of ω_p", range="[lo, hi], 0 < lo < hi"
    )
    spacing: Literal["wavenumber", "frequency"] = opt(
        "wavenumber", doc="component spacing", range='"wavenumber", "frequency"'
    )


WavesTable.model_rebuild()


class ForcingTable(_Model):
    """``[forcing]``: external forcing (docs/model.md §5) → sim.set_drag, set_wind, set_current,
    set_coriolis, set_waves."""

    drag: Optional[DragTable] = opt(None, doc="air and water drag")
    wind: Optional[Union[Vec2, GridFile]] = opt(
        None,
        unit="m/s",
        doc="wind u_a → sim.set_wind",
        range="two components [u, v] or {grid = FILE, ...}",
    )
    current: Optional[Union[Vec2, GridFile]] = opt(
        None,
        unit="m/s",
        doc="current ū_w → sim.set_current",
        range="two components [u, v] or {grid = FILE, ...}",
    )
    latitude: Optional[Union[Annotated[float, Field(ge=-90, le=90)], GridFile]] = opt(
        None,
        unit="degrees",
        doc="Coriolis latitude, in [-90, 90] → sim.set_coriolis",
        range="a number in [-90, 90] or {grid = FILE, value = ...}",
    )
    waves: Optional[WavesTable] = opt(None, doc="surface waves")


def read_toml_file(path: str | Path, what: str, error: type = None) -> dict:
    """The tables of a TOML file, or `error` (default CaseError) naming `what` and the file when
    it cannot be read or is not valid TOML (case files, study files)."""
    error = error or CaseError
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as e:
        raise error(f"cannot read {what} {str(p)!r}: {e.strerror}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise error(f"{p}: not valid TOML: {e}") from None


class Case(_Model):
    """A whole simulation (see docs/case-files.md).

    Examples:
        >>> case = Case.from_toml_string('''
        ... [simulation]
        ... dt = 1e-3
        ... contact = {law = "linear", stiffness = 1e6}
        ... [materials.ice]
        ... [[grains]]
        ... material = "ice"
        ... thickness = 1.0
        ... position = [[0.0, 0.0], [3.0, 0.0]]
        ... radius = [1.0, 1.0]
        ... [run]
        ... steps = 10
        ... ''')
        >>> sim = case.build()
        >>> sim.n_grains
        2
    """

    simulation: SimulationTable = opt(doc="floes.Simulation(...)")
    box: Optional[BoxTable] = opt(None, doc="the domain (default: unbounded)")
    materials: dict[str, MaterialTable] = opt({}, doc="named materials")
    walls: list[WallTable] = opt([], doc="rigid walls")
    grains: list[GrainsTable] = opt([], doc="grain blocks")
    bond_types: dict[str, BondTypeTable] = opt({}, doc="named bond types")
    add_bonds: list[AddBonds] = opt([], doc="explicit bonds")
    bond_neighbours: list[BondNeighbours] = opt([], doc="bonding of neighbours at t = 0")
    schedule_bonding: list[ScheduleBonding] = opt([], doc="repeated bonding (refreezing)")
    prescribe_motion: list[PrescribeMotion] = opt([], doc="prescribed groups")
    forcing: Optional[ForcingTable] = opt(None, doc="external forcing")
    run: RunTable = opt(doc="run length")
    output: Optional[OutputTable] = opt(None, doc="the H5MD output")
    checkpoint: Optional[CheckpointTable] = opt(None, doc="checkpoints")

    _base_dir: Path = PrivateAttr(default_factory=Path.cwd)
    _source: Optional[Path] = PrivateAttr(default=None)

    def __eq__(self, other) -> bool:
        """Two cases are equal when they describe the same simulation (every key's value, defaults
        included); where they were read from does not matter."""
        if not isinstance(other, Case):
            return NotImplemented
        return self.full_dict() == other.full_dict()

    __hash__ = None  # mutable model

    # ------------------------------------------------------------------ reading and writing
    @classmethod
    def from_dict(
        cls, data: dict, base_dir: str | Path | None = None, source: str | Path | None = None
    ) -> "Case":
        """Validates a nested dict (the parsed TOML). Raises CaseError."""
        if not isinstance(data, dict):
            raise CaseError(f"a case must be a table of tables, not {type(data).__name__}")
        try:
            case = cls.model_validate(data)
        except ValidationError as e:
            raise CaseError(_format_errors(e, data, source)) from None
        case._base_dir = Path(base_dir) if base_dir is not None else Path.cwd()
        case._source = Path(source) if source is not None else None
        case._check()
        return case

    @classmethod
    def from_toml_string(cls, text: str, base_dir: str | Path | None = None) -> "Case":
        """Parses and validates TOML text; relative paths are taken from `base_dir` (default: the
        current folder)."""
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise CaseError(f"the case is not valid TOML: {e}") from None
        return cls.from_dict(data, base_dir=base_dir)

    @classmethod
    def from_toml(cls, path: str | Path) -> "Case":
        """Reads a TOML case file; relative paths in it are taken from the file's folder."""
        p = Path(path)
        data = read_toml_file(p, "the case file")
        return cls.from_dict(data, base_dir=p.resolve().parent, source=p)

    def to_dict(self) -> dict:
        """The case as a nested dict of TOML values (keys left unset keep their defaults)."""
        return _strip_none(self.model_dump(mode="python", exclude_unset=True))

    def to_toml(self) -> str:
        """The case as TOML text that reads like a hand-written case: the tables in the case's
        order ([simulation], [box], [materials.NAME], [[walls]], [[grains]], ... [run], [output],
        [checkpoint]), arrays and small tables inline (``position = [[0.0, 0.0], [3.0, 0.0]]``,
        ``contact = {law = "linear", stiffness = 1e6}``); keys left unset keep their defaults.
        ``Case.from_toml_string(case.to_toml()) == case``."""
        return _toml_document(self.to_dict())

    def full_dict(self) -> dict:
        """Every key with its value, defaults included (for the output's parameters/ group)."""
        return _strip_none(self.model_dump(mode="python"))

    @property
    def base_dir(self) -> Path:
        """The folder relative paths in the case are taken from."""
        return self._base_dir

    @property
    def source(self) -> Optional[Path]:
        """The case file this case was read from (None for text or dicts)."""
        return self._source

    # ------------------------------------------------------------------ derived values
    def steps(self) -> int:
        """The run length in steps: run.steps, or round(run.time / dt) (docs/model.md §9.2)."""
        if self.run.steps is not None:
            return int(self.run.steps)
        return int(round(self.run.time / self.simulation.dt))

    def output_path(self, override: str | Path | None = None) -> Path:
        """The output file: `override`, else output.path (relative to the case's folder), else the
        case file's name with .h5 (in the current folder for cases without a file)."""
        if override is not None:
            return Path(override)
        if self.output is not None and self.output.path is not None:
            return self._resolve(self.output.path)
        stem = self._source.stem if self._source is not None else "floes-out"
        folder = self._source.resolve().parent if self._source is not None else Path.cwd()
        return folder / f"{stem}.h5"

    def checkpoint_path(self, output: Path) -> Path:
        """The checkpoint file: checkpoint.path (relative to the case's folder), else the output's
        name with .ckpt.h5."""
        if self.checkpoint is not None and self.checkpoint.path is not None:
            return self._resolve(self.checkpoint.path)
        return output.with_name(output.stem + ".ckpt.h5")

    def _resolve(self, path: str) -> Path:
        p = Path(path).expanduser()
        return p if p.is_absolute() else self._base_dir / p

    # ------------------------------------------------------------------ cross checks
    def _check(self) -> None:
        errors: list[str] = []

        def ref(path, name, table, what):
            if name not in table:
                known = ", ".join(repr(k) for k in table)
                errors.append(
                    f"{path} = {name!r} is not allowed; it must name a [{what}] table "
                    + (f"(defined: {known})" if known else "(none is defined)")
                )

        def relative(group, name, value, ref, label, ref_label=None):
            """A range with an end relative to another key (the core's table)."""
            try:
                _validate.param(group, name, value, label=label, ref=ref, ref_label=ref_label)
            except ParameterError as e:
                errors.append(str(e))

        if self.box is not None:
            for k in range(2):
                relative("box", "hi", self.box.hi[k], self.box.lo[k], f"box.hi[{k}]", f"box.lo[{k}]")
        for k, w in enumerate(self.walls):
            ref(f"walls[{k}].material", w.material, self.materials, "materials")
            if w.start == w.end:
                errors.append(
                    f"walls[{k}].end = {w.end} m is not allowed; it must differ from start"
                )
        for k, g in enumerate(self.grains):
            p = f"grains[{k}]"
            ref(f"{p}.material", g.material, self.materials, "materials")
            given = [
                n
                for n in ("position", "dense_packing", "triangular_lattice", "file")
                if getattr(g, n) is not None
            ]
            if g.radius is not None and g.position is None:
                errors.append(
                    f"{p}.radius is given without {p}.position: explicit grains need both"
                )
            elif len(given) != 1:
                errors.append(
                    f"{p}: give exactly one source of grains: position (with radius), "
                    "dense_packing, triangular_lattice or file"
                    + (f" (given: {', '.join(given)})" if given else "")
                )
            if g.position is not None:
                if g.radius is None:
                    errors.append(
                        f"{p}.position is given without {p}.radius: explicit grains need both"
                    )
                elif len(g.radius) != len(g.position):
                    errors.append(
                        f"{p}.radius has {len(g.radius)} values for {len(g.position)} "
                        "positions; give one radius per position"
                    )
            if g.thickness is None and g.file is None:
                errors.append(f"{p}.thickness is missing; give the grain thickness h [m], > 0")
            dp = g.dense_packing
            if dp is not None:
                if dp.radius[0] > dp.radius[1]:
                    errors.append(
                        f"{p}.dense_packing.radius = {dp.radius} m is not allowed; it must be "
                        "[r_min, r_max] with r_min <= r_max"
                    )
                if dp.distribution == "powerlaw" and dp.exponent is None:
                    errors.append(
                        f'{p}.dense_packing.exponent is missing; distribution = "powerlaw" '
                        "needs an exponent in (0, inf)"
                    )
                if dp.distribution == "uniform" and dp.exponent is not None:
                    errors.append(
                        f"{p}.dense_packing.exponent = {dp.exponent:g} is not allowed with "
                        'distribution = "uniform"'
                    )
        for name, bt in self.bond_types.items():
            if bt.retention is not None and bt.relaxation_time is not None:
                errors.append(
                    f"bond_types.{name}: give either retention (per step) or "
                    "relaxation_time [s], not both"
                )
            p = f"bond_types.{name}"
            relative(
                "bond_type", "thickness_spread", bt.thickness_spread, bt.thickness,
                f"{p}.thickness_spread",
            )
        n_grains_known = all(g.position is not None for g in self.grains)
        n_explicit = sum(len(g.position) for g in self.grains if g.position is not None)
        for k, ab in enumerate(self.add_bonds):
            ref(f"add_bonds[{k}].bond_type", ab.bond_type, self.bond_types, "bond_types")
            if len(ab.i) != len(ab.j):
                errors.append(f"add_bonds[{k}]: i has {len(ab.i)} ids but j has {len(ab.j)}")
            for q, (a, b) in enumerate(zip(ab.i, ab.j)):
                if a == b:
                    errors.append(f"add_bonds[{k}]: bond {q} joins grain {a} to itself")
                    break
            if n_grains_known:
                for side in ("i", "j"):
                    bad = [x for x in getattr(ab, side) if x >= n_explicit]
                    if bad:
                        errors.append(
                            f"add_bonds[{k}].{side}: grain id {bad[0]} is unknown; ids run "
                            f"from 0 to {n_explicit - 1}"
                        )
        for k, bn in enumerate(self.bond_neighbours):
            ref(f"bond_neighbours[{k}].bond_type", bn.bond_type, self.bond_types, "bond_types")
        for k, sb in enumerate(self.schedule_bonding):
            ref(f"schedule_bonding[{k}].bond_type", sb.bond_type, self.bond_types, "bond_types")
            if (sb.every is None) == (sb.at is None):
                errors.append(
                    f"schedule_bonding[{k}]: give exactly one of every [s] or at (times [s])"
                )
        names = set()
        for k, pm in enumerate(self.prescribe_motion):
            p = f"prescribe_motion[{k}]"
            if (pm.ids is None) == (pm.band is None):
                errors.append(f"{p}: give exactly one of ids (grain ids) or band (a region rule)")
            if pm.ids is not None and len(pm.ids) == 0:
                errors.append(
                    f"{p}.ids = [] is not allowed; the group must name at least one grain"
                )
            if pm.ids is not None and n_grains_known:
                bad = [x for x in pm.ids if x >= n_explicit]
                if bad:
                    errors.append(
                        f"{p}.ids: grain id {bad[0]} is unknown; ids run from 0 to {n_explicit - 1}"
                    )
            if pm.band is not None and pm.band.below is None and pm.band.above is None:
                errors.append(f"{p}.band: give below and/or above (a centre coordinate [m])")
            for key, value in (("velocity", pm.velocity), ("omega", pm.omega)):
                if isinstance(value, (RampVec2, RampOmega)):
                    if not value.t1 > value.t0:
                        errors.append(
                            f"{p}.{key}.t1 = {value.t1:g} s is not allowed; it must be > "
                            f"t0 = {value.t0:g} s"
                        )
                    if isinstance(value, RampOmega) and np.size(value.start) != np.size(value.end):
                        errors.append(
                            f"{p}.omega: start and end must both be scalars (ω_z) or "
                            "both 3-vectors [rad/s]"
                        )
            label = pm.name or f"group{k}"
            if label in names:
                errors.append(f"{p}.name = {label!r} is not allowed; group names must be distinct")
            names.add(label)
        if (self.run.steps is None) == (self.run.time is None):
            errors.append("run: give exactly one of steps (an integer >= 0) or time [s] (>= 0)")
        for key in ("output", "checkpoint"):
            t = getattr(self, key)
            if t is not None and t.every is not None and t.interval is not None:
                errors.append(f"{key}: give at most one of every (steps) or interval [s]")
        if self.output is not None and len(set(self.output.fields)) != len(self.output.fields):
            errors.append(
                f"output.fields = {self.output.fields} is not allowed; a field is repeated"
            )
        if self.forcing is not None:
            errors.extend(_check_forcing(self.forcing))
            drag = self.forcing.drag
            if drag is not None:
                used = sorted({g.material for g in self.grains if g.material in self.materials})
                for name in used:
                    rho = self.materials[name].density
                    if not rho <= drag.water_density * (1.0 + 1e-12):
                        errors.append(
                            f"materials.{name}.density = {rho:g} kg/m^3 is not allowed with "
                            f"forcing.drag.water_density = {drag.water_density:g} kg/m^3: the "
                            "grains would not float (negative freeboard in Eq. 28); it must lie "
                            f"in (0, {drag.water_density:g}] kg/m^3"
                        )
            for key in ("wind", "current"):
                if getattr(self.forcing, key) is not None and drag is None:
                    errors.append(
                        f"forcing.{key} is set but there is no [forcing.drag] table to transmit "
                        "it: add [forcing.drag] with skin_air, skin_water, form_air and "
                        f"form_water (they have no default, docs/model.md §5), or remove "
                        f"forcing.{key}"
                    )
        if errors:
            raise CaseError(_header(self._source) + "\n".join(errors))

    # ------------------------------------------------------------------ building
    def build(self):
        """Makes the simulation the case describes: a ready ``floes.Simulation`` (outputs are not
        attached: see ``attach_outputs`` and ``floes run``).

        The calls, in this order: Simulation(...), add_wall for each [[walls]], add_grains for each
        [[grains]], add_bonds, bond_neighbours, schedule_bonding, prescribe_motion, forcing.
        """
        self._check()  # a Case made directly (not through from_dict) is checked here
        from . import simulation as _simulation
        from .bonds import BondType, Ramp
        from .materials import Material
        from .simulation import Box, Simulation

        s = self.simulation
        contact = s.contact
        if isinstance(contact, _LAW_TABLES):  # {law = NAME, ...} -> floes.Name(...)
            law_class = getattr(_simulation, _validate.law_class_name(contact.law))
            contact = law_class(**contact.model_dump(exclude={"law"}))
        box = (
            None
            if self.box is None
            else Box(
                lo=tuple(self.box.lo), hi=tuple(self.box.hi), periodic=tuple(self.box.periodic)
            )
        )
        with _context("simulation"):
            sim = Simulation(
                dt=s.dt,
                contact=contact,
                box=box,
                check_dt=s.check_dt,
                dt_safety=s.dt_safety,
                limit_force=s.limit_force,
                skin=s.skin,
                sort_every=s.sort_every,
                seed=s.seed,
                quasi3d=s.quasi3d,
                time_origin=s.time_origin,
            )
        mats = {}
        for name, m in self.materials.items():
            with _context(f"materials.{name}"):
                mats[name] = Material(**m.model_dump())
        for k, w in enumerate(self.walls):
            with _context(f"walls[{k}]"):
                sim.add_wall(
                    start=tuple(w.start),
                    end=tuple(w.end),
                    material=mats[w.material],
                    velocity=tuple(w.velocity),
                    infinite=w.infinite,
                )
        for k, g in enumerate(self.grains):
            with _context(
                f"grains[{k}]",
                {
                    "add_grains: ": "",
                    "pass allow_overlap=True": f"set grains[{k}].allow_overlap = true",
                },
            ):
                sim.add_grains(
                    material=mats[g.material],
                    allow_overlap=g.allow_overlap,
                    **_grain_arrays(g, self._base_dir, f"grains[{k}]"),
                )
        if sim.n_grains == 0:
            raise CaseError(
                _header(self._source)
                + "grains: the case has no grains; add a [[grains]] table with position and "
                "radius, dense_packing, triangular_lattice or file"
            )
        bts = {}
        for name, b in self.bond_types.items():
            with _context(f"bond_types.{name}"):
                bts[name] = BondType(**{k: v for k, v in b.model_dump().items() if v is not None})
        for k, ab in enumerate(self.add_bonds):
            with _context(f"add_bonds[{k}]"):
                sim.add_bonds(
                    np.asarray(ab.i, dtype=np.int64),
                    np.asarray(ab.j, dtype=np.int64),
                    bond_type=bts[ab.bond_type],
                )
        for k, bn in enumerate(self.bond_neighbours):
            with _context(f"bond_neighbours[{k}]"):
                sim.bond_neighbours(max_gap=bn.max_gap, bond_type=bts[bn.bond_type])
        for k, sb in enumerate(self.schedule_bonding):
            with _context(f"schedule_bonding[{k}]"):
                if sb.every is not None:
                    sim.schedule_bonding(
                        max_gap=sb.max_gap, bond_type=bts[sb.bond_type], every=sb.every
                    )
                else:
                    sim.schedule_bonding(
                        max_gap=sb.max_gap, bond_type=bts[sb.bond_type], at=list(sb.at)
                    )
        labels = {}
        for k, pm in enumerate(self.prescribe_motion):
            p = f"prescribe_motion[{k}]"
            with _context(p):
                ids = (
                    np.asarray(pm.ids, dtype=np.int64)
                    if pm.ids is not None
                    else _band(sim, pm.band, p)
                )
                vel = (
                    Ramp(
                        tuple(pm.velocity.start),
                        tuple(pm.velocity.end),
                        pm.velocity.t0,
                        pm.velocity.t1,
                    )
                    if isinstance(pm.velocity, RampVec2)
                    else tuple(pm.velocity)
                )
                om = pm.omega
                if isinstance(om, RampOmega):
                    om = Ramp(_scalar_or_tuple(om.start), _scalar_or_tuple(om.end), om.t0, om.t1)
                elif om == "free":
                    om = None
                elif isinstance(om, list):
                    om = tuple(om)
                sim.prescribe_motion(ids, velocity=vel, omega=om)
                labels[len(labels)] = pm.name or f"group{k}"
        sim.group_labels = labels
        if self.forcing is not None:
            _apply_forcing(sim, self.forcing, self._base_dir)
        self.check_run(sim)
        sim.case = self
        return sim

    def check_run(self, sim, start_time: float | None = None) -> None:
        """Refuses, before anything runs or any file is made, a run the case cannot complete:
        a forcing grid whose records end before (or begin after) the run's times
        [sim.time, steps × dt] (CaseError naming forcing.KEY and [run]); a time step above the
        stable estimate when simulation.check_dt is on (floes.StabilityError naming
        simulation.dt). ``build`` calls it; a restart from a checkpoint should too."""
        from .errors import StabilityError
        from .fields import Grid

        t0 = sim.time if start_time is None else float(start_time)
        t1 = self.steps() * sim.dt
        run_key = (
            f"run.steps = {self.run.steps}"
            if self.run.steps is not None
            else f"run.time = {self.run.time:g} s"
        )
        cfg = getattr(sim, "forcing", None) or {}
        for key in ("wind", "current", "latitude"):
            g = cfg.get(key)
            if not isinstance(g, Grid) or g.shape[0] < 2:
                continue
            ts = g.times(sim.time_origin, what=f"forcing.{key}")
            lo = ts[0] - 1e-9 * (ts[1] - ts[0])
            hi = ts[-1] + 1e-9 * (ts[-1] - ts[-2])
            if not (t0 >= lo and t1 <= hi):
                src = self.forcing and getattr(self.forcing, key, None)
                where = (
                    f"forcing.{key}.grid = {src.grid!r}"
                    if isinstance(src, GridFile)
                    else f"forcing.{key}"
                )
                dated = (
                    f" ({g.t[0].astype('datetime64[s]')} .. {g.t[-1].astype('datetime64[s]')} "
                    f"with simulation.time_origin = {sim.time_origin.astype('datetime64[s]')})"
                    if g.dated
                    else ""
                )
                raise CaseError(
                    _header(self._source)
                    + f"{where} does not cover the run: its records span t in "
                    f"[{ts[0]:g}, {ts[-1]:g}] s{dated}, the run needs t in [{t0:g}, {t1:g}] s "
                    f"({run_key}); no extrapolation (docs/model.md §9.10): extend the grid or "
                    "shorten the run"
                )
        with _context("forcing"):
            sim.check_forcing(t1)
        s = self.simulation
        if s.check_dt and sim.n_grains:
            sdt = sim.stable_dt()
            if sim.dt > sdt:
                raise StabilityError(
                    _header(self._source)
                    + f"simulation.dt = {sim.dt:g} s exceeds the stable time step {sdt:.4g} s "
                    f"(docs/model.md §8, simulation.dt_safety = {s.dt_safety:g}); reduce "
                    "simulation.dt, or set simulation.check_dt = false to run anyway"
                )

    def attach_outputs(
        self,
        sim,
        output: str | Path | None = None,
        append: bool = False,
        overwrite: bool = False,
        checkpoint: str | Path | None = None,
    ):
        """Adds the case's output (and periodic checkpoint, at `checkpoint` or the case's path) to
        `sim`; returns the output's path. An existing output is refused unless `append` or
        `overwrite`."""
        path = self.output_path(output)
        o = self.output or OutputTable()
        every = o.every if (o.every is not None or o.interval is not None) else 100
        sim.add_output(
            path,
            every=every if o.interval is None else None,
            interval=o.interval,
            fields=tuple(o.fields),
            stress=o.stress,
            append=append,
            overwrite=overwrite,
        )
        c = self.checkpoint
        if c is not None and (c.every is not None or c.interval is not None):
            sim.add_checkpoint(
                checkpoint if checkpoint is not None else self.checkpoint_path(path),
                every=c.every,
                interval=c.interval,
            )
        return path


# ----------------------------------------------------------------------------- build helpers
class _context:
    """Prefixes API errors raised while building with the case's key path."""

    def __init__(self, path: str, replace: dict | None = None):
        self.path = path
        self.replace = replace or {}  # API wording -> the case file's keys

    def __enter__(self):
        return self

    def __exit__(self, tp, value, tb):
        if tp is not None and issubclass(tp, ParameterError) and not isinstance(value, CaseError):
            text = str(value)
            for old, new in self.replace.items():
                text = text.replace(old, new)
            raise CaseError(f"{self.path}: {text}") from None
        return False


def _scalar_or_tuple(x):
    return x if isinstance(x, float) else tuple(x)


def _grain_arrays(g: GrainsTable, base_dir: Path, path: str) -> dict:
    from . import sample

    extra: dict = {}
    if g.position is not None:
        pos, rad = np.asarray(g.position, dtype=float), np.asarray(g.radius, dtype=float)
    elif g.dense_packing is not None:
        d = g.dense_packing
        with _context(f"{path}.dense_packing"):
            pos, rad = sample.dense_packing(
                size=tuple(d.size),
                radius=tuple(d.radius),
                seed=d.seed,
                distribution=d.distribution,
                exponent=d.exponent,
                periodic=tuple(d.periodic),
                origin=tuple(d.origin),
            )
    elif g.triangular_lattice is not None:
        t = g.triangular_lattice
        with _context(f"{path}.triangular_lattice"):
            pos, rad = sample.triangular_lattice(
                size=tuple(t.size), radius=t.radius, gap=t.gap, origin=tuple(t.origin)
            )
    else:
        pos, rad, extra = read_sample_file(base_dir / g.file.path, g.file.frame, f"{path}.file")
    n = len(rad)
    out = dict(position=pos, radius=rad)
    for key, value, shape in (
        ("thickness", g.thickness, ()),
        ("velocity", g.velocity, (2,)),
        ("omega", g.omega, (3,)),
    ):
        if value is not None and key in extra:
            raise CaseError(
                f"{path}.{key} is given both in the case and in the file "
                f"{g.file.path!r}; give it in one place"
            )
        if value is not None:
            out[key] = (
                value if key == "thickness" else np.tile(np.asarray(value, dtype=float), (n, 1))
            )
        elif key in extra:
            out[key] = extra[key]
    if "thickness" not in out:
        raise CaseError(
            f"{path}.thickness is missing and the file {g.file.path!r} has no "
            "thickness; give the grain thickness h [m], > 0"
        )
    return out


def read_sample_file(path: Path, frame: int = -1, key: str = "file") -> tuple:
    """Reads grain positions and radii (and optional thickness, velocity, omega) from a .npz
    (arrays position (N, 2), radius (N,) ...), a .csv (header with x, y, radius and optionally
    thickness, vx, vy, omega_1, omega_2, omega_z) or an .h5 file (datasets position, radius ... at
    its root, or a floes output: particles/ice at frame `frame`)."""
    if not path.exists():
        raise CaseError(f"{key}.path = {str(path)!r} is not allowed: no such file")
    suffix = path.suffix.lower()
    extra: dict = {}
    try:
        if suffix == ".npz":
            with np.load(path) as z:
                arrays = {k: np.asarray(z[k]) for k in z.files}
        elif suffix == ".csv":
            table = np.genfromtxt(path, delimiter=",", names=True, dtype=float, encoding="utf-8")
            table = np.atleast_1d(table)
            cols = table.dtype.names or ()
            arrays = {}
            if "x" in cols and "y" in cols:
                arrays["position"] = np.column_stack([table["x"], table["y"]])
            for c in ("radius", "thickness"):
                if c in cols:
                    arrays[c] = np.asarray(table[c])
            if "vx" in cols and "vy" in cols:
                arrays["velocity"] = np.column_stack([table["vx"], table["vy"]])
            if all(c in cols for c in ("omega_1", "omega_2", "omega_z")):
                arrays["omega"] = np.column_stack(
                    [table["omega_1"], table["omega_2"], table["omega_z"]]
                )
        elif suffix in (".h5", ".hdf5"):
            import h5py

            from .io.h5md import open_for_reading

            with open_for_reading(path) as f:
                if "particles/ice" in f:
                    ice = f["particles/ice"]
                    arrays = {"radius": ice["radius"][()], "thickness": ice["thickness"][()]}
                    for name in ("position", "velocity", "omega"):
                        if name in ice:
                            arrays[name] = ice[name]["value"][frame]
                else:
                    arrays = {
                        k: f[k][()]
                        for k in ("position", "radius", "thickness", "velocity", "omega")
                        if k in f and isinstance(f[k], h5py.Dataset)
                    }
        else:
            raise CaseError(
                f"{key}.path = {str(path)!r}: unknown file kind {suffix!r}; use .npz, .csv or .h5"
            )
    except CaseError:
        raise
    except Exception as e:  # a broken file: say which
        raise CaseError(f"{key}.path = {str(path)!r}: cannot read it: {e}") from None
    for need in ("position", "radius"):
        if need not in arrays:
            raise CaseError(
                f"{key}.path = {str(path)!r} holds no {need!r} "
                + ("(columns x, y)" if need == "position" and suffix == ".csv" else "")
            )
    pos = np.asarray(arrays["position"], dtype=float)
    rad = np.asarray(arrays["radius"], dtype=float).reshape(-1)
    if pos.ndim != 2 or pos.shape != (len(rad), 2):
        raise CaseError(
            f"{key}.path = {str(path)!r}: position has shape {pos.shape}; it must be "
            f"(N, 2) with N = {len(rad)} radii"
        )
    for k in ("thickness", "velocity", "omega"):
        if k in arrays:
            extra[k] = np.asarray(arrays[k], dtype=float)
    return pos, rad, extra


def _band(sim, band: Band, path: str) -> np.ndarray:
    ax = 0 if band.axis == "x" else 1
    g = sim.grains
    c = g.position[:, ax]
    keep = np.ones(len(c), dtype=bool)
    if band.below is not None:
        keep &= c < band.below
    if band.above is not None:
        keep &= c > band.above
    if not keep.any():
        rule = " and ".join(
            s
            for s in (
                f"{band.axis} < {band.below:g} m" if band.below is not None else "",
                f"{band.axis} > {band.above:g} m" if band.above is not None else "",
            )
            if s
        )
        raise CaseError(
            f"{path}.band = {{axis = {band.axis!r}, ...}} selects no grain ({rule}; "
            f"centres span {c.min():g} .. {c.max():g} m)"
            if len(c)
            else f"{path}.band selects no grain: the case has no grains"
        )
    return np.asarray(g.id[keep], dtype=np.int64)


# ----------------------------------------------------------------------------- TOML text
# tables written as [headers]; every other table value is written inline ({k = v})
_SUBTABLES = {"dense_packing", "triangular_lattice", "file", "drag", "waves", "jonswap"}
_NAMED_TABLES = {"materials", "bond_types"}  # [materials.NAME]


def _toml_document(d: dict) -> str:
    out: list[str] = []
    for key, value in d.items():
        if key in _NAMED_TABLES:
            for name, table in value.items():
                _toml_table([key, name], table, out, array=False)
        elif isinstance(value, list):
            for item in value:
                _toml_table([key], item, out, array=True)
        else:
            _toml_table([key], value, out, array=False)
    return "\n".join(out).lstrip("\n") + "\n"


def _toml_table(path: list, d: dict, out: list, array: bool) -> None:
    head = ".".join(_toml_key(k) for k in path)
    out.append("")
    out.append(f"[[{head}]]" if array else f"[{head}]")
    subs = []
    for key, value in d.items():
        if key in _SUBTABLES and isinstance(value, dict):
            subs.append((key, value))
        else:
            out.append(f"{_toml_key(key)} = {_toml_inline(value)}")
    for key, value in subs:
        _toml_table(path + [key], value, out, array=False)


def _toml_key(key) -> str:
    k = str(key)
    if k and all(c.isascii() and (c.isalnum() or c in "_-") for c in k):
        return k
    return _toml_string(k)


def _toml_string(text: str) -> str:
    import json

    return json.dumps(text, ensure_ascii=False)


def _toml_inline(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        f = float(v)
        if f != f:
            return "nan"
        if f in (float("inf"), float("-inf")):
            return "inf" if f > 0 else "-inf"
        return repr(f)
    if isinstance(v, str):
        return _toml_string(v)
    if isinstance(v, (datetime.datetime, datetime.date)):
        return v.isoformat()
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_inline(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_inline(x) for x in v) + "]"
    raise CaseError(f"to_toml: {v!r} ({type(v).__name__}) has no TOML form")


def _strip_none(d):
    if isinstance(d, dict):
        return {k: _strip_none(v) for k, v in d.items() if v is not None}
    if isinstance(d, list):
        return [_strip_none(v) for v in d]
    return d


# ----------------------------------------------------------------------------- error messages
_EXPECTED = {
    "float_type": "a number",
    "int_type": "an integer",
    "bool_type": "true or false",
    "string_type": "a string",
    "list_type": "an array",
    "dict_type": "a table",
    "model_type": "a table",
    "model_attributes_type": "a table",
    "finite_number": "a finite number",
}


def _header(source) -> str:
    return f"{source}: " if source is not None else ""


def _field_info(loc: tuple):
    """The pydantic FieldInfo of the last named key along `loc` and the model that key leads to."""
    model: Any = Case
    info = None
    i = 0
    while i < len(loc):
        key = loc[i]
        if not (isinstance(model, type) and issubclass(model, BaseModel) and isinstance(key, str)):
            return info, model
        if key not in model.model_fields:
            return info, model
        info = model.model_fields[key]
        tp = info.annotation
        i += 1
        # containers: a dict consumes its key, a list its index
        for _ in range(4):
            nxt = loc[i] if i < len(loc) else None
            origin = typing.get_origin(tp)
            args = [a for a in typing.get_args(tp) if a is not type(None)]
            if origin is Annotated:
                tp = args[0]
            elif origin is Union or str(origin) == "types.UnionType":
                tp = _unwrap(tp, loc[i + 1] if isinstance(nxt, int) and i + 1 < len(loc) else nxt)
            elif origin is dict and isinstance(nxt, str) and len(args) == 2:
                tp, i = args[1], i + 1
            elif origin is list and isinstance(nxt, int):
                tp, i = args[0], i + 1
            else:
                break
        model = tp
    return info, model


def _unwrap(tp, next_key):
    for _ in range(6):
        origin = typing.get_origin(tp)
        if origin is None:
            return tp
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if origin is Annotated:
            tp = args[0]
        elif origin is Union or str(origin) == "types.UnionType":
            models = [a for a in args if isinstance(a, type) and issubclass(a, BaseModel)]
            if isinstance(next_key, str) and models:
                for m in models:
                    if next_key in m.model_fields:
                        return m
                return models[0]
            tp = args[0] if len(args) == 1 else (models[0] if models else args[0])
        elif origin is dict:
            if isinstance(next_key, str) and len(args) == 2:
                tp = args[1]
            else:
                return tp
        elif origin is list:
            tp = args[0]
        else:
            return tp
    return tp


def _path(loc: tuple) -> str:
    out = ""
    for key in loc:
        if isinstance(key, int):
            out += f"[{key}]"
        else:
            out += ("." if out else "") + str(key)
    return out


def _show(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {_show(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(_show(v) for v in value) + "]"
    return repr(value)


def _lookup(data, loc):
    cur = data
    for key in loc:
        try:
            cur = cur[key]
        except (KeyError, IndexError, TypeError):
            return None
    return cur


def _format_errors(e: ValidationError, data: dict, source) -> str:
    lines = []
    seen = set()
    for err in e.errors(include_url=False):
        loc = _clean_loc(err["loc"])
        path = _path(loc)
        kind = err["type"]
        value = err.get("input")
        info, model = _field_info(loc)
        extra = (info.json_schema_extra or {}) if info is not None else {}
        unit = extra.get("unit", "")
        rng = extra.get("range")
        u = f" {unit}" if unit else ""
        if kind == "extra_forbidden":
            parent, key = loc[:-1], loc[-1]
            _, pm = _field_info(parent) if parent else (None, Case)
            allowed = (
                list(pm.model_fields) if isinstance(pm, type) and issubclass(pm, BaseModel) else []
            )
            close = difflib.get_close_matches(str(key), allowed, n=1)
            where = _path(parent) or "the case"
            msg = f"{path}: unknown key {str(key)!r} in {where}"
            if close:
                msg += f"; did you mean {close[0]!r}?"
            if allowed:
                msg += f" (allowed keys: {', '.join(allowed)})"
        elif kind == "missing":
            what = info.description if info is not None and info.description else "a value"
            if isinstance(model, type) and issubclass(model, BaseModel):
                msg = f"{path} is missing; give a [{path}] table ({what})"
            else:
                msg = f"{path} is missing; give {what}"
                if rng:
                    msg += f": {_kind_word(info)} in {rng}{u}"
                elif unit:
                    msg += f" [{unit}]"
        elif kind in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
            bound = rng or _range_text(
                **{k: v for k, v in (err.get("ctx") or {}).items() if k in ("gt", "ge", "lt", "le")}
            )
            msg = f"{path} = {_show(value)}{u} is not allowed; it must lie in {bound}{u}"
        elif kind in ("too_short", "too_long"):
            want = info.description if info is not None and info.description else ""
            msg = f"{path} = {_show(value)}{u} is not allowed; {err['msg'].lower()}" + (
                f" ({want})" if want else ""
            )
        elif kind == "literal_error":
            allowed = (err.get("ctx") or {}).get("expected", rng or "")
            msg = f"{path} = {_show(value)} is not allowed; choose one of {allowed}"
        elif kind in _EXPECTED or kind.endswith("_type") or kind.endswith("_parsing"):
            want = _EXPECTED.get(kind, kind.replace("_type", "").replace("_", " "))
            msg = f"{path} = {_show(value)} is not allowed; it must be {want}"
            if rng and want in ("a number", "an integer", "a finite number"):
                msg += f" in {rng}{u}"
            elif unit:
                msg += f" [{unit}]"
        elif kind == "value_error":
            text = str((err.get("ctx") or {}).get("error", err["msg"]))
            msg = f"{path} = {_show(value)} is not allowed; {text}"
        elif kind == "union_tag_invalid" or kind == "union_tag_not_found":
            msg = f"{path} = {_show(value)} is not allowed; {err['msg']}"
        else:
            msg = f"{path} = {_show(value)}{u} is not allowed; {err['msg']}"
        if msg not in seen:
            seen.add(msg)
            lines.append(msg)
    return _header(source) + "\n".join(_drop_parents(_merge_union_lines(lines)))


def _clean_loc(loc: tuple) -> tuple:
    """Drops the union-member tags pydantic inserts into error locations."""
    out = []
    for key in loc:
        if isinstance(key, str) and (
            key.startswith(("literal[", "list[", "function-", "json-or-"))
            or key in ("float", "int", "str", "bool", "constrained-float")
            or (key[:1].isupper() and key in _MODEL_NAMES)
        ):
            continue
        out.append(key)
    return tuple(out)


def _drop_parents(lines: list[str]) -> list[str]:
    """A union member that matched more closely reports a deeper path: drop the other members'
    messages about the parent key."""
    paths = [line.split(" ", 1)[0].rstrip(":") for line in lines]
    out = []
    for line, p in zip(lines, paths):
        if any(q != p and (q.startswith(p + ".") or q.startswith(p + "[")) for q in paths):
            continue
        out.append(line)
    return out


def _kind_word(info) -> str:
    text = str(info.annotation) if info is not None else ""
    return "an integer" if "int" in text and "float" not in text else "a number"


def _merge_union_lines(lines: list[str]) -> list[str]:
    """A value that matches no member of a union yields one line per member; keep one per path."""
    by_path: dict[str, list[str]] = {}
    order = []
    for line in lines:
        p = line.split(" ", 1)[0]
        if p not in by_path:
            order.append(p)
        by_path.setdefault(p, []).append(line)
    out = []
    for p in order:
        group = by_path[p]
        if len(group) == 1:
            out.append(group[0])
            continue
        # one path with several messages: a union; say what the key accepts (its allowed
        # values, not the API call it maps to)
        info, _ = _field_info(tuple(_split_path(p)))
        extra = (info.json_schema_extra or {}) if info is not None else {}
        desc = extra.get("range") or extra.get("allowed") or (info.description if info else "")
        unit = extra.get("unit", "")
        value = (
            group[0].split(" = ", 1)[1].split(" is not allowed", 1)[0] if " = " in group[0] else ""
        )
        if any("unknown key" in g for g in group) or any("missing" in g for g in group):
            out.extend(group)
            continue
        shown_unit = unit and not value.endswith(f" {unit}")
        out.append(
            f"{p} = {value} is not allowed; it must be {desc}" + (f" [{unit}]" if shown_unit else "")
        )
    return out


def _split_path(p: str) -> list:
    parts: list = []
    for chunk in p.split("."):
        while "[" in chunk:
            head, rest = chunk.split("[", 1)
            if head:
                parts.append(head)
            idx, chunk = rest.split("]", 1)
            parts.append(int(idx))
        if chunk:
            parts.append(chunk)
    return parts


_MODEL_NAMES = {
    *(m.__name__ for m in _LAW_TABLES),
    "RampVec2",
    "RampOmega",
    "Band",
    "DensePacking",
    "TriangularLattice",
    "SampleFile",
    "GridFile",
    "DragTable",
    "WavesTable",
    "JonswapTable",
}


# ----------------------------------------------------------------------------- reference
def reference_markdown() -> str:
    """The parameter reference (every key, its unit, range and default) as Markdown tables, made
    from the models themselves (docs/case-files.md includes it)."""
    sections = [
        ("[simulation]", SimulationTable),
        *((f'contact = {{law = "{name}", ...}}', m) for name, m in LAW_MODELS.items()),
        ("[box]", BoxTable),
        ("[materials.NAME]", MaterialTable),
        ("[[walls]]", WallTable),
        ("[[grains]]", GrainsTable),
        ("[grains.dense_packing]", DensePacking),
        ("[grains.triangular_lattice]", TriangularLattice),
        ("[grains.file]", SampleFile),
        ("[bond_types.NAME]", BondTypeTable),
        ("[[add_bonds]]", AddBonds),
        ("[[bond_neighbours]]", BondNeighbours),
        ("[[schedule_bonding]]", ScheduleBonding),
        ("[[prescribe_motion]]", PrescribeMotion),
        ("band = {...}", Band),
        ("velocity = {start, end, t0, t1}", RampVec2),
        ("omega = {start, end, t0, t1}", RampOmega),
        ("[forcing]", ForcingTable),
        ("[forcing.drag]", DragTable),
        ("wind / current / latitude = {grid = ...}", GridFile),
        ("[forcing.waves]", WavesTable),
        ("[forcing.waves.jonswap]", JonswapTable),
        ("[run]", RunTable),
        ("[output]", OutputTable),
        ("[checkpoint]", CheckpointTable),
    ]
    out = []
    for title, model in sections:
        doc = " ".join((model.__doc__ or "").split()).replace("docs/model.md", "model.md")
        out.append(f"### `{title}`\n\n{doc}\n")
        out.append("| key | unit | allowed | default | meaning |")
        out.append("| --- | --- | --- | --- | --- |")
        for name, info in model.model_fields.items():
            extra = info.json_schema_extra or {}
            default = (
                "required"
                if info.is_required()
                else _toml_value(info.default)
                if info.default is not None
                else "—"
            )
            allowed = extra.get("range") or extra.get("allowed") or _kind(info)
            # the page lives in docs/: its references to docs/*.md are relative
            desc = (info.description or "").replace("docs/model.md", "model.md")
            out.append(
                f"| `{name}` | {extra.get('unit', '') or '–'} | {allowed} "
                f"| {default} | {desc} |"
            )
        out.append("")
    return "\n".join(out)


def parameter_markdown(block: str) -> str:
    """A generated block of docs/contacts.md, docs/forcing.md ("waves", "jonswap") or
    docs/bonds.md ("bonding"), from the core's law registry and parameter table:
    "contact-laws", or a group of parameters ("material", "simulation", "linear", ...) with the
    Python API's defaults (tests/python/test_parameter_table.py checks the page)."""
    import dataclasses
    import inspect

    from . import bonds, forcing, materials, simulation, waves
    from .bonds import BondType

    if block == "contact-laws":  # the page lives in docs/: its references to docs/*.md are relative
        return _validate.markdown_laws().replace("docs/model.md", "model.md")
    defaults: dict = {}
    if block == "material":
        defaults = {f.name: f.default for f in dataclasses.fields(materials.Material)}
    elif block == "bond_type":
        defaults = {f.name: f.default for f in dataclasses.fields(BondType)}
    elif block in ("simulation", "drag", "waves", "jonswap", "bonding"):
        fn = {"simulation": simulation.Simulation.__init__, "drag": forcing.Forcing.set_drag,
              "waves": waves.Waves.__init__, "jonswap": waves.Waves.jonswap,
              "bonding": bonds.BondConfig.schedule_bonding}[block]
        defaults = {
            k: p.default
            for k, p in inspect.signature(fn).parameters.items()
            if p.default is not inspect.Parameter.empty
        }
    return _validate.markdown_table(block, defaults).replace("docs/model.md", "model.md")


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, float):
        text = f"{v:g}"
        return text.replace("e+0", "e").replace("e+", "e").replace("e-0", "e-")
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{}" if not v else str(v)
    return str(v)


def _kind(info) -> str:
    tp = info.annotation
    text = str(tp).replace("typing.", "")
    if tp is float or text in ("Optional[float]", "float | None"):
        return "a number"
    if tp is bool:
        return "true / false"
    if tp is str or "Annotated[str" in text:
        return "string"
    if tp is int:
        return "integer"
    if "list[float]" in text or "list[typing.Annotated[float" in str(tp):
        return "array of numbers"
    if "list[bool]" in text:
        return "two booleans"
    if "int" in text and "list" in text:
        return "array of integers"
    return "table" if "Table" in text or "Model" in text else "see text"


# ----------------------------------------------------------------------------- forcing
def _check_forcing(f: ForcingTable) -> list[str]:
    errors = []
    w = f.waves
    if w is not None:
        regular = w.amplitude is not None or w.period is not None
        if w.jonswap is not None and regular:
            errors.append(
                "forcing.waves: give either amplitude and period or a [forcing.waves.jonswap] "
                "table, not both"
            )
        elif w.jonswap is None and (w.amplitude is None or w.period is None):
            errors.append(
                "forcing.waves: give amplitude [m] and period [s] (or a [forcing.waves.jonswap] table)"
            )
        if w.jonswap is not None and (
            np.size(w.direction) != 1
            or np.size(w.phase) != 1
            or w.direction != 0.0
            or w.phase != 0.0
        ):
            errors.append(
                "forcing.waves: with jonswap give the mean direction in [forcing.waves.jonswap]"
            )
        if (
            w.jonswap is not None
            and isinstance(w.jonswap.spreading, float)
            and not w.jonswap.spreading > 0
        ):
            errors.append(
                f"forcing.waves.jonswap.spreading = {w.jonswap.spreading:g} is not allowed; it must "
                'lie in (0, inf) or be "none"'
            )
        if (
            w.jonswap is not None
            and not w.jonswap.frequency_range[0] < w.jonswap.frequency_range[1]
        ):
            errors.append("forcing.waves.jonswap.frequency_range: it must be [lo, hi] with lo < hi")
    for key in ("wind", "current", "latitude"):
        g = getattr(f, key)
        if isinstance(g, GridFile):
            want_value = key == "latitude"
            if want_value and (g.u is not None or g.v is not None):
                errors.append(f"forcing.{key}: a latitude grid has value =, not u, v")
            if not want_value and g.value is not None:
                errors.append(f"forcing.{key}: a velocity grid has u, v, not value =")
    return errors


def _grid(g: GridFile, key: str, base_dir: Path, scalar: bool):
    from .fields import Grid

    path = base_dir / g.grid
    if not path.exists():
        raise CaseError(f"forcing.{key}.grid = {g.grid!r} is not allowed: no such file ({path})")
    with _context(f"forcing.{key}"):
        if path.suffix.lower() == ".npz":
            with np.load(path) as z:
                a = {k: z[k] for k in z.files}
            names = ("value",) if scalar else ("u", "v")
            cols = {n: getattr(g, n) or n for n in names}
            for n, col in cols.items():
                if col not in a:
                    raise CaseError(
                        f"forcing.{key}.grid = {g.grid!r} holds no array {col!r} "
                        f"(it has {', '.join(sorted(a))})"
                    )
            for ax in ("x", "y"):
                if ax not in a:
                    raise CaseError(
                        f"forcing.{key}.grid = {g.grid!r} holds no coordinate array {ax!r}"
                    )
            t = a.get("t")
            if scalar:
                return Grid(x=a["x"], y=a["y"], t=t, value=a[cols["value"]])
            return Grid(x=a["x"], y=a["y"], t=t, u=a[cols["u"]], v=a[cols["v"]])
        if scalar:
            return Grid.from_netcdf(path, value=g.value or "latitude", x=g.x, y=g.y, t=g.t)
        return Grid.from_netcdf(path, u=g.u or "u", v=g.v or "v", x=g.x, y=g.y, t=g.t)


def _apply_forcing(sim, f: ForcingTable, base_dir: Path) -> None:
    """sim.set_drag, set_wind, set_current, set_coriolis, set_waves in this order."""
    for name in ("set_drag", "set_wind", "set_current", "set_coriolis", "set_waves"):
        if not hasattr(sim, name):  # pragma: no cover - a build without the forcing API
            raise CaseError(f"forcing: this floes has no Simulation.{name}; remove [forcing]")
    if f.drag is not None:
        with _context("forcing.drag"):
            sim.set_drag(**f.drag.model_dump())
    for key, method, scalar in (
        ("wind", sim.set_wind, False),
        ("current", sim.set_current, False),
        ("latitude", sim.set_coriolis, True),
    ):
        value = getattr(f, key)
        if value is None:
            continue
        if isinstance(value, GridFile):
            src = value
            value = _grid(value, key, base_dir, scalar)
            if value.dated and sim.time_origin is None:
                raise CaseError(
                    f"forcing.{key}.grid = {src.grid!r} has dated records "
                    f"({value.t[0].astype('datetime64[s]')} .. "
                    f"{value.t[-1].astype('datetime64[s]')}) but the case has no time origin: "
                    "give simulation.time_origin, the instant of t = 0, e.g. "
                    f"time_origin = {value.t[0].astype('datetime64[s]')}Z in [simulation]"
                )
        elif isinstance(value, list):
            value = tuple(value)
        with _context(f"forcing.{key}"):
            method(value)
    if f.waves is not None:
        from .waves import Waves

        w = f.waves
        common = dict(depth=w.depth, average=w.average, ramp=w.ramp, gravity=w.gravity)
        with _context("forcing.waves"):
            if w.jonswap is not None:
                j = w.jonswap.model_dump()
                j["spreading"] = None if j["spreading"] == "none" else j["spreading"]
                j["frequency_range"] = tuple(j["frequency_range"])
                waves = Waves.jonswap(**j, **common)
            else:
                waves = Waves(
                    amplitude=w.amplitude,
                    period=w.period,
                    direction=w.direction,
                    phase=w.phase,
                    **common,
                )
            sim.set_waves(waves)


def _read_case(text: str, base_dir, source=None) -> Case:
    """The case of a checkpoint's TOML text, with its base folder and source file."""
    case = Case.from_toml_string(text, base_dir=base_dir)
    if source is not None:
        case._source = Path(source)
    return case


register_case_reader(_read_case)  # checkpoints (floes.io.Checkpoint.case, restore) give cases back
