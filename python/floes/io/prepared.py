"""Prepared cases for the standalone executable ``floes-sim`` (``floes prepare``; docs/output.md).

A prepared case holds everything floes-sim needs to build a ``floes::Simulation`` through its C++
API, and the initial state exactly as ``floes run`` would start from it:

    /            floes_kind = "prepared-case", floes_format
    h5md/        provenance;  parameters/  case_toml, dt, seed
    config/      attributes dt, contact, linear_stiffness, limit_force, check_dt, dt_safety, skin,
                 sort_every, quasi3d, seed
                 box/ (attributes bounded, lo, hi, periodic)
                 materials (M, 5): density, young, poisson, friction, restitution
                 walls/ start, end, velocity (W, 2), material, infinite (W,)
                 bond_types (T, 11): width_ratio, length_ratio, young, stiffness_ratio,
                     tensile_strength, compressive_strength, shear_strength, thickness,
                     thickness_spread, retention, relaxation_time
                 grains/ radius, thickness, material (N,) by id
                 motion/0, 1, ...: the prescribe_motion and release_motion calls in order
                     (attributes action, velocity_kind, velocity_start (3), velocity_end (3),
                     velocity_t0, velocity_t1, omega_kind, omega_start, omega_end, omega_t0,
                     omega_t1, omega_full, omega_free; dataset ids)
                 schedules/0, 1, ...: attributes max_gap, type, every; dataset at
                 forcing/ (when set): drag/ (attributes air_density ... form_water);
                     wind/, current/, latitude/ (attribute kind = "constant" with values, or
                     "grid" with x, y, t = [start, step, n], components and dataset data;
                     a non-uniform axis also has the dataset x_nodes, y_nodes or t_nodes with
                     its n values, start and step are then its first value and mean spacing,
                     and the file's floes_format is 2);
                     waves/ (datasets amplitude, omega, direction, phase; attributes depth
                     (inf: deep water), gravity, average, ramp, lattice, lattice_k)
    run/         attributes steps (the run length), every, interval (0 = unused), fields, stress;
                 checkpoint_every, checkpoint_interval, checkpoint_at_end, checkpoint_path
                 ([checkpoint]; 0 or "" = unset; older files have none)
                 groups/<label>: ids of the prescribed groups (for the reaction forces)
    recipe/      the construction record, as in a checkpoint (floes.io.checkpoint)
    state/       the state arrays, as in a checkpoint

The file is written from plain data (``SimulationData``: the record, the state and what the
calls registered), config/ translated from the record's calls; recipe/ and state/ by the functions
that write them into checkpoints.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from .. import _validate
from .._record import bound_calls
from ..errors import ParameterError
from .checkpoint import CheckpointError, encode_record, write_record, write_state
from .h5md import _sanitize, group_list, write_h5md_header, write_parameters

# 1: every grid axis uniform; 2 (written only when needed): non-uniform axes as NAME_nodes
PREPARED_FORMAT = 1


@dataclass(frozen=True)
class SimulationData:
    """The plain data a prepared case is written from, with no reference to a simulation: the
    construction record (``recipe``, and ``calls``: each call with all its arguments by name,
    ``floes._record.bound_calls``), the state (``sim.state()``), and what the calls registered:
    the materials and bond types by index, the grains' fixed properties by id (radius, thickness,
    material), the forcing as set (``sim.forcing``), the time origin, the prescribed groups'
    labels and the case. ``SimulationData.of(sim)`` gathers it from a simulation's public API.
    """

    recipe: list
    calls: list
    state: dict
    dt: float
    seed: int
    materials: list
    bond_types: list
    grains: dict
    forcing: dict
    time_origin: Any = None
    group_labels: dict | None = None
    case: Any = None

    @classmethod
    def of(cls, sim) -> SimulationData:
        recipe = sim.recipe
        if not recipe or recipe[0][0] != "__init__":
            raise ParameterError("floes prepare: the simulation has no construction record")
        g = sim.grains
        return cls(
            recipe=recipe,
            calls=bound_calls(recipe, type(sim)),
            state=sim.state(),
            dt=float(sim.dt),
            seed=int(sim.seed),
            materials=list(sim.materials),
            bond_types=list(sim.bond_types),
            grains={
                "radius": np.asarray(g.radius, float),
                "thickness": np.asarray(g.thickness, float),
                "material": np.asarray(g.material, np.int32),
            },
            forcing=dict(sim.forcing),
            time_origin=sim.time_origin,
            group_labels=dict(sim.group_labels),
            case=sim.case,
        )


def _time_function(spec: tuple, name: str) -> tuple:
    """(kind, start, end, t0, t1) of an encoded time function (floes.bonds._time_function)."""
    if spec[0] == "callback":
        raise CheckpointError(
            f"floes prepare: prescribe_motion({name}=...) is a Python callable; "
            "floes-sim runs without Python: give a constant or a floes.Ramp"
        )
    if spec[0] == "constant":
        return 0, spec[1], spec[1], 0.0, 1.0
    return 1, spec[1], spec[2], spec[3], spec[4]


def _motion(a: dict, time: float) -> dict:
    from ..bonds import motion_functions

    vel, om, full, free = motion_functions(a["velocity"], a["omega"], time)
    vk, vs, ve, v0, v1 = _time_function(vel, "velocity")
    ok, os_, oe, o0, o1 = _time_function(om, "omega")
    return {
        "action": "prescribe",
        "ids": np.atleast_1d(np.asarray(a["ids"], dtype=np.int64)),
        "velocity_kind": vk,
        "velocity_start": vs,
        "velocity_end": ve,
        "velocity_t0": v0,
        "velocity_t1": v1,
        "omega_kind": ok,
        "omega_start": os_,
        "omega_end": oe,
        "omega_t0": o0,
        "omega_t1": o1,
        "omega_full": int(full),
        "omega_free": int(free),
    }


def write_prepared(sim, case, path) -> Path:
    """Writes the prepared case of a simulation built from `case` (before it has run):
    ``write_prepared_file(path, SimulationData.of(sim), case)``."""
    return write_prepared_file(path, SimulationData.of(sim), case)


def write_prepared_file(path, data: SimulationData, case) -> Path:
    """Writes a prepared case from plain data (atomically: a temporary file, then a rename).

    Args:
        path: the file.
        data: the simulation's record, state and registries (``SimulationData``).
        case (floes.Case): the run ([run], [output], [checkpoint]) that floes-sim performs.

    The configuration (config/) is translated from the record's calls; the record itself and the
    state are written by the functions that write them into checkpoints (io/checkpoint.py).
    """
    path = Path(path)
    calls = data.calls
    if not calls or calls[0][0] != "__init__":
        raise ParameterError("floes prepare: the simulation has no construction record")
    init = calls[0][1]
    contact = init["contact"]
    law = contact if isinstance(contact, str) else _validate.law_of_class(type(contact))["name"]
    k_lin = 0.0 if isinstance(contact, str) else float(contact.stiffness)
    mats, bts = data.materials, data.bond_types
    time = int(data.state.get("step", 0)) * data.dt
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        with h5py.File(tmp, "w") as f:
            write_h5md_header(f)
            f.attrs["floes_kind"] = "prepared-case"
            f.attrs["floes_format"] = PREPARED_FORMAT
            write_parameters(f, data, group_list(data))  # copied as is into floes-sim's output
            c = f.create_group("config")
            c.attrs["dt"] = float(init["dt"])
            c.attrs["contact"] = law
            c.attrs["linear_stiffness"] = k_lin
            c.attrs["limit_force"] = int(bool(init["limit_force"]))
            c.attrs["check_dt"] = int(bool(init["check_dt"]))
            c.attrs["dt_safety"] = float(init["dt_safety"])
            c.attrs["skin"] = -1.0 if init["skin"] is None else float(init["skin"])
            c.attrs["sort_every"] = int(init["sort_every"])
            c.attrs["quasi3d"] = str(init["quasi3d"])
            c.attrs["seed"] = np.uint64(int(init["seed"]))
            box = c.create_group("box")
            b = init["box"]
            box.attrs["bounded"] = int(b is not None)
            box.attrs["lo"] = np.asarray(b.lo if b is not None else (0.0, 0.0), dtype=float)
            box.attrs["hi"] = np.asarray(b.hi if b is not None else (0.0, 0.0), dtype=float)
            box.attrs["periodic"] = np.asarray(
                b.periodic if b is not None else (False, False), dtype=np.int32
            )
            c.create_dataset(
                "materials",
                data=np.array(
                    [[m.density, m.young, m.poisson, m.friction, m.restitution] for m in mats],
                    dtype=float,
                ).reshape(len(mats), 5),
            )
            walls = [a for n, a in calls if n == "add_wall"]
            w = c.create_group("walls")
            for key in ("start", "end", "velocity"):
                w.create_dataset(
                    key, data=np.array([np.asarray(x[key], float) for x in walls]).reshape(-1, 2)
                )
            w.create_dataset(
                "material",
                data=np.array([mats.index(x["material"]) for x in walls], dtype=np.int32).reshape(-1),
            )
            w.create_dataset(
                "infinite",
                data=np.array([int(bool(x["infinite"])) for x in walls], dtype=np.int8).reshape(-1),
            )
            c.create_dataset(
                "bond_types",
                data=np.array(
                    [
                        [
                            t.width_ratio,
                            t.length_ratio,
                            t.young,
                            t.stiffness_ratio,
                            t.tensile_strength,
                            t.compressive_strength,
                            t.shear_strength,
                            t.thickness,
                            t.thickness_spread,
                            1.0 if t.retention is None else t.retention,
                            0.0 if t.relaxation_time is None else t.relaxation_time,
                        ]
                        for t in bts
                    ],
                    dtype=float,
                ).reshape(len(bts), 11),
            )
            gr = c.create_group("grains")
            for key, dtype in (("radius", float), ("thickness", float), ("material", np.int32)):
                gr.create_dataset(key, data=np.asarray(data.grains[key], dtype))
            mo = c.create_group("motion")
            sc = c.create_group("schedules")
            k_mo = k_sc = 0
            for name, a in calls[1:]:
                if name == "prescribe_motion":
                    m = _motion(a, time)
                    grp = mo.create_group(str(k_mo))
                    grp.create_dataset("ids", data=m.pop("ids"))
                    for key, value in m.items():
                        grp.attrs[key] = value
                    k_mo += 1
                elif name == "release_motion":
                    grp = mo.create_group(str(k_mo))
                    grp.attrs["action"] = "release"
                    grp.create_dataset(
                        "ids", data=np.atleast_1d(np.asarray(a["ids"], dtype=np.int64))
                    )
                    k_mo += 1
                elif name == "schedule_bonding":
                    grp = sc.create_group(str(k_sc))
                    grp.attrs["max_gap"] = float(a["max_gap"])
                    grp.attrs["type"] = int(bts.index(a["bond_type"]))
                    grp.attrs["every"] = 0.0 if a["every"] is None else float(a["every"])
                    grp.create_dataset(
                        "at", data=np.asarray([] if a["at"] is None else a["at"], dtype=float)
                    )
                    k_sc += 1
            _write_forcing(c, data.forcing, data.time_origin)
            r = f.create_group("run")
            o = case.output
            every = o.every if o is not None else None
            interval = o.interval if o is not None else None
            if every is None and interval is None:
                every = 100
            r.attrs["steps"] = np.int64(case.steps())
            r.attrs["every"] = np.int64(every or 0)
            r.attrs["interval"] = float(interval or 0.0)
            fields = list(o.fields) if o is not None else ["position", "velocity", "omega", "tilt"]
            r.attrs["fields"] = ",".join(fields)
            r.attrs["stress"] = (o.stress or "") if o is not None else ""
            # [checkpoint] for floes-sim (0 / "" = unset; files without these have none)
            ck = case.checkpoint
            r.attrs["checkpoint_every"] = np.int64(ck.every or 0) if ck is not None else 0
            r.attrs["checkpoint_interval"] = float(ck.interval or 0.0) if ck is not None else 0.0
            r.attrs["checkpoint_at_end"] = int(ck is not None and bool(ck.at_end))
            r.attrs["checkpoint_path"] = (
                str(case.checkpoint_path(path)) if ck is not None and ck.path is not None else ""
            )
            groups = r.create_group("groups")
            for q, (label, ids) in enumerate(group_list(data)):
                d = groups.create_dataset(f"{q:04d}", data=ids)
                d.attrs["label"] = _sanitize(label)
            # after config/, whose refusals of what floes-sim cannot run (a Python function as
            # forcing or motion) say so; the record's refusal of any other callable is generic
            write_record(f, encode_record(data.recipe))
            write_state(f, data.state)
        os.replace(tmp, path)
    except BaseException:
        if tmp.exists():
            tmp.unlink()
        raise
    return path


def _write_forcing(c: h5py.Group, cfg: dict, time_origin) -> None:
    """config/forcing/: the forcing as the C++ Forcing API takes it (drag parameters, constant or
    gridded wind, current and latitude fields, the wave components)."""
    from ..fields import Function, Grid
    from ..waves import Waves

    if not cfg or not any(v is not None for v in cfg.values()):
        return
    fo = c.create_group("forcing")
    if cfg.get("drag") is not None:
        d = fo.create_group("drag")
        for k, v in cfg["drag"].items():
            d.attrs[k] = float(v)
    for which in ("wind", "current", "latitude"):
        value = cfg.get(which)
        if value is None:
            continue
        g = fo.create_group(which)
        if isinstance(value, Function):
            raise CheckpointError(
                f"floes prepare: the {which} is a Python function (floes.fields.Function); "
                "floes-sim runs without Python: give a constant or a grid"
            )
        if isinstance(value, Grid):
            axes, nodes = value._axis_spec(time_origin, what=which)
            x0, dx, nx, y0, dy, ny, t0, dt, nt = axes
            g.attrs["kind"] = "grid"
            g.attrs["x"] = np.array([x0, dx, nx], dtype=float)
            g.attrs["y"] = np.array([y0, dy, ny], dtype=float)
            g.attrs["t"] = np.array([t0, dt, nt], dtype=float)
            for key, arr in nodes.items():  # a non-uniform axis: its nodes (format 2)
                g.create_dataset(key, data=np.asarray(arr, dtype=float))
                c.file.attrs["floes_format"] = max(int(c.file.attrs["floes_format"]), 2)
            g.attrs["components"] = int(value.components)
            g.create_dataset("data", data=np.ascontiguousarray(value.data, dtype=float).reshape(-1))
        else:
            g.attrs["kind"] = "constant"
            g.attrs["values"] = np.atleast_1d(np.asarray(value, dtype=float))
    waves = cfg.get("waves")
    if waves is not None:
        if not isinstance(waves, Waves):
            raise CheckpointError(f"floes prepare: waves = {waves!r} cannot be prepared")
        amp, omega, direction, phase, depth, gravity, average, ramp, nf, nd, k0, dk = waves._args()
        w = fo.create_group("waves")
        for name, arr in (
            ("amplitude", amp),
            ("omega", omega),
            ("direction", direction),
            ("phase", phase),
        ):
            w.create_dataset(name, data=np.asarray(arr, dtype=float))
        w.attrs["depth"] = float(depth)
        w.attrs["gravity"] = float(gravity)
        w.attrs["average"] = str(average)
        w.attrs["ramp"] = float(ramp)
        w.attrs["lattice"] = np.array([nf, nd], dtype=np.int64)
        w.attrs["lattice_k"] = np.array([k0, dk], dtype=float)


__all__ = ["SimulationData", "write_prepared", "write_prepared_file"]
