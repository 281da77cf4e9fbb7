"""The simulation: a thin, validating wrapper around the C++ core (``floes._core.Simulation``).

``Simulation`` is composed of objects that own their part of the configuration, each bound to the
core: ``BondConfig`` (floes/bonds.py: bond types, bonds, prescribed motion, stresses), ``Forcing``
(floes/forcing.py) and ``Outputs`` (floes/output.py: outputs and periodic checkpoints). Their
public methods are the simulation's (``sim.set_wind`` is ``Forcing.set_wind``), delegated by
``_delegate``. The simulation keeps the construction record (``sim.recipe``): a method marked
``floes._record.recorded`` is recorded at each top-level call; every public method is marked
either ``recorded`` or ``not_recorded`` (tests/python/test_record.py).
"""

from __future__ import annotations

import functools
import inspect
import types
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from . import _core
from . import _validate as v
from ._record import is_recorded, not_recorded, record_entry, recorded
from .errors import CheckpointError, ParameterError
from .bonds import BondConfig
from .forcing import Forcing
from .materials import Material
from .output import Outputs, run_length
from .table import Table

CONTACT_LAWS = tuple(law["name"] for law in v.contact_laws())  # the core's registry; first: default
_QUASI3D = tuple(v.parameter_info("simulation", "quasi3d")["choices"])  # the core's; first: default


@dataclass(frozen=True)
class Box:
    """The domain: a rectangle [lo, hi] whose axes may be periodic.

    Args:
        lo (tuple[float, float]): lower corner [m].
        hi (tuple[float, float]): upper corner [m]; hi > lo on both axes.
        periodic (tuple[bool, bool]): periodic along x1, x2.

    Examples:
        >>> Box(lo=(0.0, 0.0), hi=(1000.0, 500.0), periodic=(True, False)).length
        (1000.0, 500.0)
    """

    lo: tuple = (0.0, 0.0)
    hi: tuple = (1.0, 1.0)
    periodic: tuple = (False, False)

    def __post_init__(self):
        # the ranges: the core's table, group "box" (hi > lo)
        lo = tuple(v.param("box", "lo", x, label=f"box.lo[{k}]") for k, x in enumerate(_pair("box.lo", self.lo)))
        hi = tuple(v.param("box", "hi", x, label=f"box.hi[{k}]", ref=lo[k], ref_label=f"box.lo[{k}]")
                   for k, x in enumerate(_pair("box.hi", self.hi)))
        per = _pair("box.periodic", self.periodic)
        if not all(isinstance(p, (bool, np.bool_)) for p in per):
            raise ParameterError(f"box.periodic = {self.periodic!r} is not allowed; give two booleans")
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        object.__setattr__(self, "periodic", tuple(bool(p) for p in per))

    @property
    def length(self) -> tuple:
        """Box lengths L1, L2 [m]."""
        return (self.hi[0] - self.lo[0], self.hi[1] - self.lo[1])


@dataclass(frozen=True)
class Linear:
    """The ``linear`` verification contact law (docs/model.md §3): constant normal stiffness.

    Args:
        stiffness (float): normal stiffness k_n ${stiffness}.
    """

    stiffness: float

    def __post_init__(self):  # the law's parameters and ranges: the core's registry and table
        for p in v.law_of_class(Linear)["parameters"]:
            object.__setattr__(self, p["name"], v.param(p["group"], p["name"], getattr(self, p["name"])))


Linear.__doc__ = v.fill_doc(Linear.__doc__, v.law_of_class(Linear)["name"])  # the core's table


def _per_grain(name: str, value: Any, n: int, width: int, unit: str) -> np.ndarray:
    """An (n, width) array of per-grain vectors; one vector (width,) is given to every grain."""
    if np.ndim(value) == 1 and not isinstance(value, (str, bytes)):
        a = v.array(name, value, (width,), unit)
        return np.tile(a, (n, 1))
    return v.array(name, value, (n, width), unit)


def _pair(name: str, value: Any) -> tuple:
    try:
        t = tuple(value)
    except TypeError:
        raise ParameterError(f"{name} = {value!r} is not allowed; give two values") from None
    if len(t) != 2:
        raise ParameterError(f"{name} = {value!r} is not allowed; give exactly two values")
    return t


class Grains:
    """Read-only arrays of the grain state, ordered by grain id (a snapshot at one step).

    Attributes (N = number of grains): id (N,), material (N,) material index, position (N, 2) [m],
    velocity (N, 2) [m/s], omega (N, 3) [rad/s] (omega_1, omega_2, omega_z), tilt (N, 2) [rad],
    angle (N,) in-plane orientation [rad], radius (N,) [m], thickness (N,) [m], mass (N,) [kg],
    inertia (N, 3) [kg m^2] (I_x, I_x, I_z), force (N, 2) [N], moment (N, 3) [N m] of the latest
    force evaluation.
    """

    _fields = ("id", "material", "position", "velocity", "omega", "tilt", "angle", "radius",
               "thickness", "mass", "inertia", "force", "moment")

    def __init__(self, arrays: dict):
        self._a = arrays

    def __getattr__(self, name):
        try:
            return self._a[name]
        except KeyError:
            raise AttributeError(name) from None

    def __getitem__(self, name):
        return self._a[name]

    def __len__(self):
        return len(self._a["id"])

    def keys(self):
        return self._a.keys()

    def __repr__(self):
        return f"<floes.Grains: {len(self)} grains>"


def _delegate(component: str, fn):
    """The simulation's method `fn.__name__`: the same method of its component `component`."""
    name = fn.__name__

    @functools.wraps(fn)
    def method(self, *args, **kwargs):
        return getattr(getattr(self, component), name)(*args, **kwargs)

    method.__qualname__ = f"Simulation.{name}"
    method.__module__ = __name__
    return method


def _delegate_property(component: str, fn):
    """A read-only property of the simulation: the result of its component's method `fn`."""
    name = fn.__name__

    def get(self):
        return getattr(getattr(self, component), name)()

    return property(get, doc=fn.__doc__)


#: Calls whose only effects are bonds and generator draws, which a checkpoint's state replaces:
#: a restore registers their bond type (type indices follow first use) and records them, without
#: making bonds.
_STATE_ONLY = ("bond_neighbours", "add_bonds")


class Simulation:
    """A floes simulation: grains, walls and contacts stepped by velocity Verlet.

    Args:
        dt (float): time step Δt ${dt}.
        contact (str | Linear): contact law (docs/model.md §3, docs/contacts.md), a name or a
            law's parameters: ${contact}.
        box (Box | None): the domain; None for the unbounded plane.
        check_dt (bool): refuse a dt above ``stable_dt()`` with ``floes.StabilityError``.
        dt_safety (float): safety factor s of the stable time step rule ${dt_safety}.
        limit_force (bool): clamp attractive normal damping forces at zero.
        skin (float | None): Verlet skin ${skin}; None: 0.1 × the largest radius.
        sort_every (int): re-sort grains row by row (docs/contacts.md) every this many list
            builds, ${sort_every}.
        seed (int): seed of the simulation's random generator (bond thicknesses), ${seed}.
        quasi3d (str): vertical bond shear variant (docs/model.md §4), ${quasi3d}: ``"planar"``
            (default, the paper as printed: f_z ≡ 0), ``"design"`` (DESIgn's code: f_z of
            co-tilting neighbours acts) or ``"heave"`` (centres heave with the surface).
        time_origin (str | numpy.datetime64 | datetime.datetime | None): the instant of
            simulation time 0 (UTC), e.g. ``"2024-03-01T00:00:00"``. Forcing grids with dated
            records (``floes.fields.Grid`` with datetime ``t``, NetCDF time coordinates) are
            placed relative to it; a dated grid needs it (docs/forcing.md).

    Examples:
        >>> import floes
        >>> sim = floes.Simulation(dt=1e-3, contact=floes.Linear(stiffness=1e6))
        >>> ice = floes.Material()
        >>> ids = sim.add_grains(position=[[0.0, 0.0], [3.0, 0.0]], radius=[1.0, 1.0],
        ...                      thickness=1.0, material=ice, velocity=[[1.0, 0.0], [-1.0, 0.0]])
        >>> sim.run(time=2.0)
        >>> bool(sim.grains.velocity[0, 0] < 0)   # bounced
        True
    """

    _record_depth = 0  # the depth of nested recorded calls (only top-level calls are recorded)

    @recorded
    def __init__(self, dt: float, contact: str | Linear = CONTACT_LAWS[0], box: Box | None = None, *,
                 check_dt: bool = True, dt_safety: float = 0.2, limit_force: bool = False,
                 skin: float | None = None, sort_every: int = 20, seed: int = 0,
                 quasi3d: str = _QUASI3D[0], time_origin=None):
        from .fields import as_time_origin

        # the ranges and names: the core's table (group "simulation") and contact-law registry
        dt = v.param("simulation", "dt", dt)
        origin = as_time_origin(time_origin)
        law, law_params = v.contact_law(contact, (Linear,))
        k = float(law_params.get("stiffness", 0.0))
        if box is not None and not isinstance(box, Box):
            raise ParameterError(f"box = {box!r} is not allowed; give a floes.Box or None")
        dt_safety = v.param("simulation", "dt_safety", dt_safety)
        skin_value = -1.0 if skin is None else v.param("simulation", "skin", skin)
        sort_every = v.param("simulation", "sort_every", sort_every)
        seed = v.param("simulation", "seed", seed)
        self.box = box
        self.contact = contact
        self.seed = int(seed)
        self.quasi3d = v.param("simulation", "quasi3d", quasi3d)
        for name, flag in (("check_dt", check_dt), ("limit_force", limit_force)):
            if not isinstance(flag, (bool, np.bool_)):
                raise ParameterError(f"{name} = {flag!r} is not allowed; it must be True or False")
        self.time_origin = origin  # numpy.datetime64[ns] | None: the instant of t = 0
        self._materials: dict[Material, int] = {}
        self._material_list: list[Material] = []
        kw: dict[str, Any] = dict(dt=dt, contact=law, linear_stiffness=k, limit_force=bool(limit_force),
                                  check_dt=bool(check_dt), dt_safety=dt_safety, skin=skin_value,
                                  sort_every=int(sort_every), quasi3d=quasi3d, seed=int(seed))
        if box is not None:
            kw.update(bounded=True, lo=box.lo, hi=box.hi, periodic=box.periodic)
        self._cpp = _core.Simulation(**kw)
        self._cache: tuple | None = None
        self._bonds = BondConfig(self._cpp, self._invalidate)
        self._forcing = Forcing(self._cpp, self._invalidate, origin)
        self._outputs = Outputs(self)
        self._case = None  # the floes.Case the simulation was built from
        self._group_labels: dict[int, str] = {}  # labels of the prescribed groups, by call order

    # ------------------------------------------------------------------ set-up
    def _material_index(self, material: Material, name: str = "material") -> int:
        if not isinstance(material, Material):
            raise ParameterError(f"{name} = {material!r} is not allowed; give a floes.Material")
        if material not in self._materials:
            self._materials[material] = self._cpp.add_material(
                material.density, material.young, material.poisson, material.friction,
                material.restitution)
            self._material_list.append(material)
        return self._materials[material]

    @property
    def materials(self) -> list:
        """The registered materials, by material index."""
        return list(self._material_list)

    @recorded
    def add_grains(self, position, radius, thickness, material: Material | Sequence[Material],
                   velocity=None, omega=None, *, allow_overlap: bool = False) -> np.ndarray:
        """Adds N grains; returns their ids (consecutive integers, stable for the run).

        Args:
            position (array (N, 2)): centres x_i [m].
            radius (float | array (N,)): radii r_i ${radius} (one value: every grain).
            thickness (float | array (N,)): thicknesses h_i ${thickness}.
            material (Material | sequence of N Material): the grains' material.
            velocity (array (N, 2) | (2,) | None): initial velocities u_i [m/s] (default 0; one
                vector: every grain).
            omega (array (N, 3) | (3,) | None): initial angular velocities (ω1, ω2, ωz) [rad/s]
                (default 0; one vector: every grain).
            allow_overlap (bool): accept new grains that overlap a grain already in the
                simulation by more than the tolerance, 1e-6 of the smaller radius (a sample's
                contacts touch within round-off). Off by default: an overlap of a few percent of a
                radius stores a large elastic energy that the first step releases. Overlaps among
                the grains of one call are the caller's set-up (e.g. a compressed contact) and
                are not checked.

        Returns:
            numpy.ndarray: the new grains' ids, int64 (N,).
        """
        pos = v.array("position", position, (None, 2), "m")
        n = pos.shape[0]
        rad, thk = (
            np.full(n, v.param("grain", name, value))
            if np.ndim(value) == 0 and not isinstance(value, (str, bytes))
            else v.param_array("grain", name, v.array(name, value, (n,), "m", finite=False))
            for name, value in (("radius", radius), ("thickness", thickness))
        )
        if isinstance(material, Material):
            mat = np.full(n, self._material_index(material), dtype=np.int32)
        elif isinstance(material, (str, bytes)) or not isinstance(material, (list, tuple)):
            raise ParameterError(
                f"material = {material!r} is not allowed; give a floes.Material or a list of "
                f"{n} floes.Material (one per grain)")
        else:
            mats = list(material)
            if len(mats) != n:
                raise ParameterError(
                    f"material: {len(mats)} materials given for {n} grain{'s' if n != 1 else ''}; "
                    "give one floes.Material or one per grain")
            mat = np.array([self._material_index(m, f"material[{k}]") for k, m in enumerate(mats)],
                           dtype=np.int32)
        vel = np.zeros((n, 2)) if velocity is None else _per_grain("velocity", velocity, n, 2, "m/s")
        om = np.zeros((n, 3)) if omega is None else _per_grain("omega", omega, n, 3, "rad/s")
        if not isinstance(allow_overlap, (bool, np.bool_)):
            raise ParameterError(f"allow_overlap = {allow_overlap!r} is not allowed; it must be True or False")
        if self.box is not None:
            for k in range(2):
                if self.box.periodic[k]:
                    out = (pos[:, k] < self.box.lo[k]) | (pos[:, k] >= self.box.hi[k])
                    if out.any():
                        q = int(np.flatnonzero(out)[0])
                        raise ParameterError(
                            f"position[{q}, {k}] = {pos[q, k]:g} m lies outside the periodic box "
                            f"[{self.box.lo[k]:g}, {self.box.hi[k]:g}) m")
        if not allow_overlap:
            self._refuse_overlaps(pos, rad)
        ids = self._cpp.add_grains(pos, rad, thk, mat, vel, om)
        self._invalidate()
        return ids

    #: Overlap tolerated between grains by add_grains, as a fraction of the smaller radius.
    OVERLAP_TOLERANCE = 1e-6

    def _refuse_overlaps(self, pos: np.ndarray, rad: np.ndarray) -> None:
        """ParameterError if a new grain overlaps a grain already in the simulation by more than
        OVERLAP_TOLERANCE of the smaller radius; the distance is periodic in a periodic box."""
        from scipy.spatial import cKDTree

        n_old = self.n_grains
        if len(rad) == 0 or n_old == 0:
            return
        if n_old:
            g = self._cpp.grains()  # positions by id; no force evaluation needed
            all_pos = np.concatenate([np.asarray(g["position"]), pos])
            all_rad = np.concatenate([np.asarray(g["radius"]), rad])
            all_id = np.concatenate([np.asarray(g["id"]), -1 - np.arange(len(rad))])
        else:
            all_pos, all_rad, all_id = pos, rad, -1 - np.arange(len(rad))
        box = None
        shift = np.zeros(2)
        if self.box is not None and any(self.box.periodic):
            length = np.array(self.box.length)
            shift = np.array(self.box.lo)
            box = np.where(self.box.periodic, length, 0.0)
            if not all(self.box.periodic):  # cKDTree needs every axis periodic: pad the other
                span = np.ptp(all_pos, axis=0) + 4 * all_rad.max() + 1.0
                box = np.where(self.box.periodic, length, span)
                shift = np.where(self.box.periodic, shift, all_pos.min(axis=0) - 2 * all_rad.max())
        q = all_pos - shift
        if box is not None:
            q = np.mod(q, box)
            q = np.where(q >= box, 0.0, q)  # mod of a tiny negative can round up to the length
        tree = cKDTree(q, boxsize=box)
        pairs = tree.query_pairs(2.0 * float(all_rad.max()), output_type="ndarray")
        if not len(pairs):
            return
        i, j = pairs[:, 0], pairs[:, 1]
        new = (all_id[i] < 0) != (all_id[j] < 0)  # one new, one existing
        i, j = i[new], j[new]
        d = q[i] - q[j]
        if box is not None:
            d = d - box * np.round(d / box)
        dist = np.hypot(d[:, 0], d[:, 1])
        overlap = all_rad[i] + all_rad[j] - dist
        tol = self.OVERLAP_TOLERANCE * np.minimum(all_rad[i], all_rad[j])
        bad = np.flatnonzero(overlap > tol)
        if len(bad):
            k = bad[np.argmax(overlap[bad] / np.minimum(all_rad[i], all_rad[j])[bad])]
            a, b = sorted((int(i[k]), int(j[k])), key=lambda x: all_id[x] < 0)

            def name(x):
                return (f"existing grain id {int(all_id[x])}" if all_id[x] >= 0
                        else f"new grain {int(-1 - all_id[x])} (position[{int(-1 - all_id[x])}])")

            raise ParameterError(
                f"add_grains: {name(a)} at ({all_pos[a, 0]:g}, {all_pos[a, 1]:g}) m, r = "
                f"{all_rad[a]:g} m, and {name(b)} at ({all_pos[b, 0]:g}, {all_pos[b, 1]:g}) m, r = "
                f"{all_rad[b]:g} m overlap by {overlap[k]:g} m; overlaps above "
                f"{self.OVERLAP_TOLERANCE:g} of the smaller radius are refused ({len(bad)} "
                f"pair{'s' if len(bad) != 1 else ''} in all): move the grains apart, or pass "
                "allow_overlap=True")

    @recorded
    def add_wall(self, start, end, material: Material, velocity=(0.0, 0.0),
                 infinite: bool = False) -> int:
        """Adds a rigid wall: a segment from `start` to `end` (or the infinite line through them).

        Args:
            start (tuple[float, float]): first end point at t = 0 [m].
            end (tuple[float, float]): second end point at t = 0 [m].
            material (Material): the wall's material (E, ν, μ, e are used).
            velocity (tuple[float, float]): constant wall velocity [m/s].
            infinite (bool): an infinite line instead of a segment.

        Returns:
            int: the wall's index.
        """
        a = v.array("start", start, (2,), "m")
        b = v.array("end", end, (2,), "m")
        if np.allclose(a, b, rtol=0, atol=0):
            raise ParameterError(f"end = {tuple(b)} m equals start: a wall needs two distinct points")
        vel = v.array("velocity", velocity, (2,), "m/s")
        k = self._material_index(material, "material")
        self._invalidate()
        return self._cpp.add_wall(tuple(a), tuple(b), tuple(vel), k, bool(infinite))

    def _invalidate(self) -> None:
        self._cache = None

    # ------------------------------------------------------------------ running
    @not_recorded
    def run(self, steps: int | None = None, time: float | None = None) -> None:
        """Advances the simulation by `steps` steps or by `time` [s] (round(time/dt) steps),
        writing the attached outputs and checkpoints at exactly their steps.

        Raises:
            StabilityError: dt > stable_dt() and the simulation was made with check_dt=True.
            NonFiniteError: a non-finite value appeared (names the grain id, step, quantity).
        """
        self._outputs.run(self._advance, run_length(self.dt, steps, time))

    def _advance(self, n: int) -> None:
        self._cache = None
        self._cpp.run(n)

    @not_recorded
    def check_run(self, steps: int) -> None:
        """Refuses a run of `steps` steps that cannot start or complete (the time step above the
        stable estimate, a forcing that does not cover the grains or the run's times, wind
        without drag ...), without taking a step."""
        self._cpp.run(0)  # the checks of a run's start, without a step
        self.check_forcing((self.step + steps) * self.dt)

    @not_recorded
    def check_forcing(self, until: float) -> None:
        """Refuses (ParameterError) a forcing that cannot act on the grains until time `until`
        [s] (a grid that does not cover them or the times, wind or current without drag)."""
        self._cpp.forcing_check_run(until)

    @not_recorded
    def stable_dt(self) -> float:
        """The stable time-step estimate of docs/model.md §8 [s]."""
        return self._cpp.stable_dt()

    @property
    def dt(self) -> float:
        """Time step [s]."""
        return self._cpp.dt

    @property
    def time(self) -> float:
        """Simulated time, step × dt [s]."""
        return self._cpp.time

    @property
    def step(self) -> int:
        """Number of steps taken."""
        return self._cpp.step

    @property
    def n_grains(self) -> int:
        return self._cpp.n_grains

    # ------------------------------------------------------------------ state
    @property
    def grains(self) -> Grains:
        """Read-only arrays of the grain state ordered by id (see ``floes.Grains``)."""
        key = (self.step, self.n_grains)
        if self._cache is None or self._cache[0] != key:
            self._cpp.ensure_forces()
            self._cache = (key, Grains(self._cpp.grains()))
        return self._cache[1]

    @not_recorded
    def kinetic_energy(self) -> dict:
        """Kinetic energy {"translational": J, "rotational": J}."""
        return dict(self._cpp.kinetic_energy())

    @not_recorded
    def momentum(self) -> np.ndarray:
        """Total linear momentum (2,) [kg m/s]."""
        return np.array(self._cpp.momentum())

    @not_recorded
    def angular_momentum(self, origin=(0.0, 0.0)) -> float:
        """Total angular momentum about `origin` [m], z component, orbital plus spin [kg m²/s]."""
        o = v.array("origin", origin, (2,), "m")
        return float(self._cpp.angular_momentum(tuple(o)))

    @not_recorded
    def contact_count(self) -> int:
        """Number of touching grain pairs in the latest force evaluation."""
        return int(self._cpp.contact_count())

    @not_recorded
    def contacts(self) -> Table:
        """Touching grain pairs by id: i, j, force on i (fx, fy) [N], spring history xi [m]."""
        self._cpp.ensure_forces()
        return Table(self._cpp.contact_pairs())

    # ------------------------------------------------------------------ the record, case, state
    @property
    def recipe(self) -> list:
        """The recorded construction calls: (method, args, kwargs), the first the constructor."""
        return list(self._recipe)

    @property
    def config_version(self) -> int:
        """A counter of the recorded configuration calls made so far (it changes whenever the
        configuration does; outputs use it to know when the bond table can have changed)."""
        return self._config_version

    @property
    def case(self):
        """The ``floes.Case`` the simulation was built from (``Case.build``, ``floes run``, a
        restore of such a checkpoint), or None. Its TOML text goes into outputs and
        checkpoints."""
        return self._case

    @case.setter
    def case(self, case) -> None:
        self._case = case

    @property
    def group_labels(self) -> dict:
        """The labels of the prescribed groups {k: label}, k counting the prescribe_motion calls
        (a case's [[prescribe]] names; the others are "group<k>" in outputs)."""
        return dict(self._group_labels)

    @group_labels.setter
    def group_labels(self, labels: dict) -> None:
        self._group_labels = {int(k): str(v) for k, v in dict(labels).items()}

    @not_recorded
    def state(self) -> dict:
        """The complete dynamic state of the core as arrays and scalars (grains by id with the
        last forces, bonds and their states, failures, schedule positions, contact and wall
        histories, the generator's state): what a checkpoint stores."""
        return self._cpp.get_state()

    @not_recorded
    def set_state(self, state: dict) -> None:
        """Puts back a state of ``state()`` taken from a simulation built by the same record."""
        self._cpp.set_state(state)
        self._invalidate()

    # ------------------------------------------------------------------ checkpoints
    @classmethod
    def restore(cls, path, outputs: bool = True):
        """The simulation of a checkpoint: rebuilt by replaying its construction record and put in
        the checkpointed state, so that running it on is bitwise the uninterrupted run.

        Args:
            path: checkpoint file (``sim.checkpoint``, ``floes run``'s Ctrl-C or periodic ones).
            outputs (bool): reattach the outputs (appending; frames after the checkpoint are
                dropped at the next run) and periodic checkpoints.
        """
        from .io.checkpoint import Checkpoint

        ck = Checkpoint(path)
        sim = cls._replay(ck.recipe)
        if sim.n_grains != ck.n_grains:
            raise CheckpointError(
                f"{ck.path}: the recipe makes {sim.n_grains} grains, the state holds {ck.n_grains}"
            )
        sim.set_state(ck.state)
        sim.group_labels = ck.group_labels
        case = ck.case()
        if case is not None:
            sim.case = case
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

    @classmethod
    def _replay(cls, recipe: list):
        """A new simulation made by the recorded calls (without the runs)."""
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
                fn = inspect.unwrap(getattr(cls, name))
                bound = inspect.signature(fn).bind(sim, *args, **kwargs)
                sim._bonds.type_index(bound.arguments["bond_type"])
                sim._recipe.append((name, list(args), dict(kwargs)))
                sim._config_version += 1
                continue
            method(*args, **kwargs)
        return sim

    # ------------------------------------------------------------------ bonds (floes/bonds.py)
    add_bonds = _delegate("_bonds", BondConfig.add_bonds)
    bond_neighbours = _delegate("_bonds", BondConfig.bond_neighbours)
    schedule_bonding = _delegate("_bonds", BondConfig.schedule_bonding)
    prescribe_motion = _delegate("_bonds", BondConfig.prescribe_motion)
    release_motion = _delegate("_bonds", BondConfig.release_motion)
    bond_count = _delegate("_bonds", BondConfig.bond_count)
    group_force = _delegate("_bonds", BondConfig.group_force)
    grain_stress = _delegate("_bonds", BondConfig.grain_stress)
    bonds = _delegate_property("_bonds", BondConfig.table)
    failures = _delegate_property("_bonds", BondConfig.failure_table)
    bond_types = _delegate_property("_bonds", BondConfig.types)

    # ------------------------------------------------------------------ forcing (floes/forcing.py)
    set_drag = _delegate("_forcing", Forcing.set_drag)
    clear_drag = _delegate("_forcing", Forcing.clear_drag)
    set_wind = _delegate("_forcing", Forcing.set_wind)
    set_current = _delegate("_forcing", Forcing.set_current)
    set_coriolis = _delegate("_forcing", Forcing.set_coriolis)
    set_waves = _delegate("_forcing", Forcing.set_waves)
    surface_elevation = _delegate("_forcing", Forcing.surface_elevation)
    heave_rate = _delegate("_forcing", Forcing.heave_rate)
    forcing = _delegate_property("_forcing", Forcing.config)

    # ------------------------------------------------------------------ outputs (floes/output.py)
    add_output = _delegate("_outputs", Outputs.add_output)
    add_checkpoint = _delegate("_outputs", Outputs.add_checkpoint)
    close_outputs = _delegate("_outputs", Outputs.close_outputs)
    checkpoint = _delegate("_outputs", Outputs.checkpoint)
    outputs = _delegate_property("_outputs", Outputs.attached)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close_outputs()
        return False

    def __repr__(self):
        return f"<floes.Simulation: {self.n_grains} grains, step {self.step}, t = {self.time:g} s>"


def _recording(name: str, fn):
    """`fn` that appends each top-level call to the simulation's construction record."""
    sig = inspect.signature(fn)

    @functools.wraps(fn)
    def wrapper(self, *args, **kwargs):
        depth = self._record_depth
        entry = record_entry(name, sig, self, args, kwargs) if depth == 0 else None
        self._record_depth = depth + 1
        try:
            result = fn(self, *args, **kwargs)
        finally:
            self._record_depth = depth
        if entry is not None:
            if name == "__init__":
                self._recipe = [entry]
                self._config_version = 1
            else:
                self._recipe.append(entry)
                self._config_version += 1
        return result

    return wrapper


def _instrument(cls) -> None:
    """Wraps the methods of `cls` marked ``recorded`` so that the simulation records them."""
    for name in dir(cls):
        attr = inspect.getattr_static(cls, name)
        if isinstance(attr, types.FunctionType) and is_recorded(attr):
            setattr(cls, name, _recording(name, attr))


_instrument(Simulation)


Simulation.__doc__ = v.fill_doc(Simulation.__doc__, "simulation",  # the core's table and laws
                                contact=v.law_forms().replace("'", '"'))
Simulation.add_grains.__doc__ = v.fill_doc(Simulation.add_grains.__doc__, "grain")
