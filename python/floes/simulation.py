"""The simulation: a thin, validating wrapper around the C++ core (``floes._core.Simulation``)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from . import _core
from . import _validate as v
from .errors import ParameterError
from .bonds import BondsMixin
from .forcing import ForcingMixin
from .materials import Material
from .output import OutputMixin, run_length
from .table import Table

CONTACT_LAWS = ("hertz-disk", "hertz", "linear")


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
        lo = tuple(v.number(f"box.lo[{k}]", x, "m") for k, x in enumerate(_pair("box.lo", self.lo)))
        hi = tuple(v.number(f"box.hi[{k}]", x, "m") for k, x in enumerate(_pair("box.hi", self.hi)))
        for k in range(2):
            if not hi[k] > lo[k]:
                raise ParameterError(
                    f"box.hi[{k}] = {hi[k]:g} m is not allowed; it must be > box.lo[{k}] = {lo[k]:g} m")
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
        stiffness (float): normal stiffness k_n [N/m], > 0.
    """

    stiffness: float

    def __post_init__(self):
        object.__setattr__(self, "stiffness", v.positive("stiffness", self.stiffness, "N/m"))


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


class Simulation(OutputMixin, BondsMixin, ForcingMixin):
    """A floes simulation: grains, walls and contacts stepped by velocity Verlet.

    Args:
        dt (float): time step Δt [s], > 0.
        contact (str | Linear): contact law, ``"hertz-disk"`` (default), ``"hertz"`` or
            ``floes.Linear(stiffness=k_n)`` (docs/model.md §3).
        box (Box | None): the domain; None for the unbounded plane.
        check_dt (bool): refuse a dt above ``stable_dt()`` with ``floes.StabilityError``.
        dt_safety (float): safety factor s of the stable time step rule, in (0, 1].
        limit_force (bool): clamp attractive normal damping forces at zero.
        skin (float | None): Verlet skin [m]; None: 0.1 × the largest radius.
        sort_every (int): re-sort grains along a space-filling curve every this many list builds.
        seed (int): seed of the simulation's random generator (bond thicknesses).
        quasi3d (str): vertical bond shear variant (docs/model.md §4): ``"planar"`` (default, the
            paper as printed: f_z ≡ 0), ``"design"`` (DESIgn's code: f_z of co-tilting
            neighbours acts) or ``"heave"`` (centres heave with the surface).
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

    def __init__(self, dt: float, contact: str | Linear = "hertz-disk", box: Box | None = None, *,
                 check_dt: bool = True, dt_safety: float = 0.2, limit_force: bool = False,
                 skin: float | None = None, sort_every: int = 20, seed: int = 0,
                 quasi3d: str = "planar", time_origin=None):
        from .fields import as_time_origin

        dt = v.positive("dt", dt, "s")
        origin = as_time_origin(time_origin)
        if isinstance(contact, Linear):
            law, k = "linear", contact.stiffness
        elif contact == "linear":
            raise ParameterError("contact = 'linear' needs a stiffness: use floes.Linear(stiffness=k_n)")
        else:
            law, k = v.choice("contact", contact, ("hertz-disk", "hertz")), 0.0
        if box is not None and not isinstance(box, Box):
            raise ParameterError(f"box = {box!r} is not allowed; give a floes.Box or None")
        dt_safety = v.number("dt_safety", dt_safety, lo=0.0, hi=1.0, lo_open=True)
        skin_value = -1.0 if skin is None else v.positive("skin", skin, "m")
        if isinstance(sort_every, bool) or not isinstance(sort_every, (int, np.integer)) or sort_every < 1:
            raise ParameterError(f"sort_every = {sort_every!r} is not allowed; it must be an integer >= 1")
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ParameterError(f"seed = {seed!r} is not allowed; it must be an integer >= 0")
        self.box = box
        self.contact = contact
        self.seed = int(seed)
        self.quasi3d = v.choice("quasi3d", quasi3d, ("planar", "design", "heave"))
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

    def add_grains(self, position, radius, thickness, material: Material | Sequence[Material],
                   velocity=None, omega=None, *, allow_overlap: bool = False) -> np.ndarray:
        """Adds N grains; returns their ids (consecutive integers, stable for the run).

        Args:
            position (array (N, 2)): centres x_i [m].
            radius (float | array (N,)): radii r_i [m], > 0 (one value: every grain).
            thickness (float | array (N,)): thicknesses h_i [m], > 0.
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
        if np.ndim(radius) == 0 and not isinstance(radius, (str, bytes)):
            rad = np.full(n, v.positive("radius", radius, "m"))
        else:
            rad = v.array("radius", radius, (n,), "m", positive_values=True)
        if np.ndim(thickness) == 0 and not isinstance(thickness, (str, bytes)):
            thk = np.full(n, v.positive("thickness", thickness, "m"))
        else:
            thk = v.array("thickness", thickness, (n,), "m", positive_values=True)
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
    def run(self, steps: int | None = None, time: float | None = None) -> None:
        """Advances the simulation by `steps` steps or by `time` [s] (round(time/dt) steps).

        Raises:
            StabilityError: dt > stable_dt() and the simulation was made with check_dt=True.
            NonFiniteError: a non-finite value appeared (names the grain id, step, quantity).
        """
        n = run_length(self.dt, steps, time)
        self._cache = None
        self._cpp.run(n)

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

    def kinetic_energy(self) -> dict:
        """Kinetic energy {"translational": J, "rotational": J}."""
        return dict(self._cpp.kinetic_energy())

    def momentum(self) -> np.ndarray:
        """Total linear momentum (2,) [kg m/s]."""
        return np.array(self._cpp.momentum())

    def angular_momentum(self, origin=(0.0, 0.0)) -> float:
        """Total angular momentum about `origin` [m], z component, orbital plus spin [kg m²/s]."""
        o = v.array("origin", origin, (2,), "m")
        return float(self._cpp.angular_momentum(tuple(o)))

    def contact_count(self) -> int:
        """Number of touching grain pairs in the latest force evaluation."""
        return int(self._cpp.contact_count())

    def contacts(self) -> Table:
        """Touching grain pairs by id: i, j, force on i (fx, fy) [N], spring history xi [m]."""
        self._cpp.ensure_forces()
        return Table(self._cpp.contact_pairs())

    def __repr__(self):
        return f"<floes.Simulation: {self.n_grains} grains, step {self.step}, t = {self.time:g} s>"
