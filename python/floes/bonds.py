"""Bonds, bond creation, prescribed motion and stress diagnostics (docs/model.md §4, §6, §9).

``BondConfig`` owns the bond configuration of one simulation (its bond types), bound to its core;
``floes.Simulation`` holds one and its bond, motion and stress methods are this class's.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _validate as v
from ._record import not_recorded, recorded
from .errors import ParameterError
from .table import Table

FAILURE_MODES = {1: "tension", 2: "compression", 3: "shear"}
_MODE_NAMES = np.array([FAILURE_MODES.get(k, "") for k in range(4)], dtype="<U11")  # by mode

#: The columns of ``sim.bonds`` in their order, in groups that change at different times: identity and
#: creation (fixed once a bond is made: a new copy when bonds are made or the state is put back),
#: the bond state (changes every step) and the failure record (changes when bonds fail).
_GROUPS = {
    "identity": ["i", "j", "type", "thickness", "created"],
    "state": ["normal_force", "shear_force", "vertical_shear", "twist", "bend_horizontal",
              "bend_vertical"],
    "status": ["intact", "failure_time", "failure_mode"],
}
#: When a group's copy is current: its key of the core's (generation, bonds, failures, step); the
#: generation counts the puts-back of a state (``set_state``), the only change of the table that
#: keeps the step and both counts.
_GROUP_KEYS = {
    "identity": lambda gen, nb, nf, step: (gen, nb),
    "state": lambda gen, nb, nf, step: (gen, nb, step),
    "status": lambda gen, nb, nf, step: (gen, nb, nf),
    "failures": lambda gen, nb, nf, step: (gen, nf),
}


@dataclass(frozen=True)
class BondType:
    """A family of parallel bonds (docs/model.md §1, Eqs. 11-22).

    Args:
        width_ratio (float): λ_R ${width_ratio}; bond half-width R = λ_R min(r_i, r_j).
        length_ratio (float): λ_b ${length_ratio}; bond length b = λ_b (r_i + r_j).
        young (float): bond Young modulus E_b ${young}; k_n = E_b / b.
        stiffness_ratio (float): λ_ns = k_n / k_t ${stiffness_ratio}.
        tensile_strength (float): σ_t,max ${tensile_strength}.
        compressive_strength (float): σ_c,max ${compressive_strength}.
        shear_strength (float): τ_max ${shear_strength}.
        thickness (float): mean bond thickness h_m ${thickness}.
        thickness_spread (float): δ_h ${thickness_spread}; each bond's h is uniform in
            [h_m − δ_h/2, h_m + δ_h/2], drawn from the simulation's seeded generator.
        retention (float | None): γ_d per step ${retention} (1 = purely elastic). Default 1.
        relaxation_time (float | None): τ_b ${relaxation_time} instead of `retention`:
            γ_d = exp(−Δt/τ_b).

    Examples:
        >>> bt = BondType(width_ratio=1.0, length_ratio=0.8, young=6e9, stiffness_ratio=2.5,
        ...               tensile_strength=1e5, compressive_strength=1e6, shear_strength=1e6,
        ...               thickness=1.0, thickness_spread=0.0, retention=0.995)
        >>> bt.retention
        0.995
    """

    width_ratio: float = 1.0
    length_ratio: float = 0.8
    young: float = 6e9
    stiffness_ratio: float = 2.5
    tensile_strength: float = 1e5
    compressive_strength: float = 1e6
    shear_strength: float = 1e6
    thickness: float = 1.0
    thickness_spread: float = 0.0
    retention: float | None = None
    relaxation_time: float | None = None

    def __post_init__(self):
        if self.retention is not None and self.relaxation_time is not None:
            raise ParameterError("BondType: give either retention (per step) or relaxation_time [s], not both")
        v.check_fields(self, "bond_type")  # the ranges: the core's table (retention etc.: None = not given)

    def gamma(self, dt: float) -> float:
        """The retention factor γ_d per step of length dt [s]."""
        if self.relaxation_time is not None:
            return float(np.exp(-dt / self.relaxation_time))
        return 1.0 if self.retention is None else self.retention


BondType.__doc__ = v.fill_doc(BondType.__doc__, "bond_type")  # units and ranges: the core's table


@dataclass(frozen=True)
class Ramp:
    """A value ramped linearly in time: `start` until t0, `end` after t1, linear between.

    Args:
        start (float | sequence): value at t <= t0 (velocity [m/s] or ω [rad/s]).
        end (float | sequence): value at t >= t1.
        t0 (float): ramp start [s].
        t1 (float): ramp end [s], > t0.
    """

    start: Any
    end: Any
    t0: float = 0.0
    t1: float = 1.0

    def __post_init__(self):
        v.number("t0", self.t0, "s")
        v.number("t1", self.t1, "s")
        if not self.t1 > self.t0:
            raise ParameterError(f"Ramp: t1 = {self.t1:g} s is not allowed; it must be > t0 = {self.t0:g} s")


def _vec3(name: str, value, n: int, unit: str) -> tuple:
    a = v.array(name, value, (n,), unit)
    out = np.zeros(3)
    out[:n] = a
    return tuple(out)


def _time_function(name: str, value, n: int, unit: str):
    """Encodes a constant, Ramp or callable for the core (3 components, first n used)."""
    if isinstance(value, Ramp):
        return ("ramp", _vec3(f"{name}.start", np.atleast_1d(value.start), n, unit),
                _vec3(f"{name}.end", np.atleast_1d(value.end), n, unit), float(value.t0),
                float(value.t1))
    if callable(value):
        fn: Callable = value

        def call(t):
            out = np.zeros(3)
            out[:n] = np.asarray(fn(t), dtype=float).reshape(-1)[:n]
            return tuple(out)

        return ("callback", call)
    return ("constant", _vec3(name, np.atleast_1d(value), n, unit))


def motion_functions(velocity, omega, time: float) -> tuple:
    """The core's encoding of a prescribed motion (``prescribe_motion``; the prepared case of
    floes-sim stores the same): (velocity function, omega function, omega_full, omega_free), the
    functions as ``_time_function`` gives them; a callable omega is called at `time` [s] for its
    size."""
    vel = _time_function("velocity", velocity, 2, "m/s")

    def size(x):
        if isinstance(x, Ramp):
            return np.size(x.start)
        if callable(x):
            return np.size(x(time))
        return np.size(x)

    free = omega is None
    n_omega = 1 if free else size(omega)
    if n_omega not in (1, 3):
        raise ParameterError(f"omega: give a scalar omega_z or a 3-vector [rad/s], not {n_omega} values")
    om = _time_function("omega", 0.0 if free else omega, n_omega, "rad/s")
    return vel, om, n_omega == 3, free


class BondConfig:
    """The bonds, prescribed motion and stress diagnostics of one simulation, bound to its core.

    Args:
        core: the simulation's ``floes._core.Simulation``.
        changed (callable): called when the forces (and so the grain snapshot) change.
    """

    def __init__(self, core, changed):
        self._core = core
        self._changed = changed
        self._types: dict[BondType, int] = {}  # the registered bond types and their indices
        self._copies: dict[str, tuple] = {}  # column group -> (key, {column: read-only copy})

    def type_index(self, bond_type: BondType) -> int:
        """The index of `bond_type` in the core, registering it at its first use."""
        if not isinstance(bond_type, BondType):
            raise ParameterError(f"bond_type = {bond_type!r} is not allowed; give a floes.BondType")
        table = self._types
        if bond_type not in table:
            retention = 1.0 if bond_type.retention is None else bond_type.retention
            relax = 0.0 if bond_type.relaxation_time is None else bond_type.relaxation_time
            table[bond_type] = self._core.add_bond_type(
                bond_type.width_ratio, bond_type.length_ratio, bond_type.young,
                bond_type.stiffness_ratio, bond_type.tensile_strength,
                bond_type.compressive_strength, bond_type.shear_strength, bond_type.thickness,
                bond_type.thickness_spread, retention, relax)
        return table[bond_type]

    def types(self) -> list:
        """The registered bond types, by type index."""
        return [bt for bt, _ in sorted(self._types.items(), key=lambda kv: kv[1])]

    def _ids(self, name: str, ids) -> np.ndarray:
        a = np.asarray(ids)
        if a.ndim == 0:
            a = a.reshape(1)
        if a.ndim != 1 or (a.size and a.dtype.kind not in "iu"):
            raise ParameterError(f"{name}: give a 1-D array of integer grain ids")
        n = self._core.n_grains
        bad = (a < 0) | (a >= n)
        if bad.any():
            raise ParameterError(f"{name}: grain id {int(a[bad][0])} is unknown; ids run from 0 to {n - 1}")
        return a.astype(np.int64)

    @recorded
    def add_bonds(self, i, j, bond_type: BondType) -> int:
        """Bonds grains i[k] and j[k] (ids) with new bonds of `bond_type` (zero initial state).

        Returns:
            int: the number of bonds made.
        """
        a, b = self._ids("i", i), self._ids("j", j)
        if a.shape != b.shape:
            raise ParameterError(f"add_bonds: i has {a.size} ids but j has {b.size}")
        same = a == b
        if same.any():
            raise ParameterError(f"add_bonds: bond {int(np.flatnonzero(same)[0])} joins grain {int(a[same][0])} to itself")
        k = self.type_index(bond_type)
        self._changed()
        return int(self._core.add_bonds(a.tolist(), b.tolist(), k))

    @recorded
    def bond_neighbours(self, max_gap: float, bond_type: BondType) -> int:
        """Bonds every not-yet-bonded pair whose gap d − r_i − r_j is below `max_gap` ${max_gap}.

        Returns:
            int: the number of bonds made.
        """
        gap = v.param("bonding", "max_gap", max_gap)
        k = self.type_index(bond_type)
        self._changed()
        return int(self._core.bond_neighbours(gap, k))

    @recorded
    def schedule_bonding(self, max_gap: float, bond_type: BondType, every: float | None = None,
                         at: Sequence[float] | None = None) -> None:
        """Repeats ``bond_neighbours`` at the times `at` [s] or every `every` seconds (refreezing).

        A bonding due at time T happens at the end of the first step with time >= T.

        Args:
            max_gap (float): pairs with a gap d − r_i − r_j below it are bonded ${max_gap}.
            bond_type (BondType): the new bonds' type.
            every (float | None): interval ${every}; or
            at (sequence of float | None): times [s], later than now.
        """
        gap = v.param("bonding", "max_gap", max_gap)
        if (every is None) == (at is None):
            raise ParameterError("schedule_bonding: give exactly one of every [s] or at (times [s])")
        k = self.type_index(bond_type)
        if every is not None:
            self._core.schedule_bonding(gap, k, v.param("bonding", "every", every), [])
        else:
            times = v.array("at", at, (None,), "s")
            if times.size == 0:
                raise ParameterError("at: give at least one time [s]")
            if np.any(times <= self._core.time):
                raise ParameterError(f"at: times must be later than the current time {self._core.time:g} s")
            self._core.schedule_bonding(gap, k, 0.0, times.tolist())

    def _columns(self, group: str, version: tuple) -> dict:
        """The read-only copies of one column group, copied again only when its key changes."""
        gen, n_bonds, n_failures, step = version
        key = _GROUP_KEYS[group](gen, n_bonds, n_failures, step)
        held = self._copies.get(group)
        if held is None or held[0] != key:
            cols = self._core.failures() if group == "failures" else self._core.bonds(_GROUPS[group])
            held = (key, cols)
            self._copies[group] = held
        return held[1]

    def table(self) -> Table:
        """All bonds ever made (broken ones with intact = False and their last state).

        Columns: i, j (grain ids, i < j), type, thickness [m], created [s], normal_force
        (f_n, + = compression) [N], shear_force (f_t) [N], vertical_shear (f_z) [N], twist
        (m_tw, about n) [N m], bend_horizontal (m_bt, about the horizontal axis t: out-of-plane
        bending) [N m], bend_vertical (m_bz, about z: in-plane bending) [N m], intact (bool),
        failure_time [s] (NaN while intact), failure_mode (0 none, 1 tension, 2 compression,
        3 shear).

        The columns are read-only snapshots of the table at the current step: a table taken
        earlier stays valid and unchanged while the simulation runs, bonds or breaks bonds.
        The copies are shared: a column group is copied from the core only when it can have
        changed (the identity and creation columns when bonds are made, the failure columns when
        bonds fail, the force and moment columns at each step), so several reads in one step
        copy once (docs/design.md, "Bond tables").
        """
        version = tuple(self._core.bonds_version())
        out = Table()
        for group in _GROUPS:  # the columns in the documented order
            out.update(self._columns(group, version))
        return out

    @not_recorded
    def bond_count(self) -> int:
        """Number of intact bonds."""
        return int(self._core.bond_count())

    def failure_table(self) -> Table:
        """Bond failures in order: columns time [s], i, j (ids), x, y (bond point) [m], mode
        (1 tension, 2 compression, 3 shear), mode_name ("tension", "compression", "shear"),
        bond (index into ``sim.bonds``)."""
        cols = self._columns("failures", tuple(self._core.bonds_version()))
        if "mode_name" not in cols:
            names = _MODE_NAMES[np.asarray(cols["mode"], dtype=np.intp)]
            names.setflags(write=False)
            cols["mode_name"] = names
        return Table(cols)

    @recorded
    def prescribe_motion(self, ids, velocity=(0.0, 0.0), omega=0.0) -> None:
        """Sets the velocity and angular velocity of a group of grains from time functions.

        Args:
            ids (array of int): the grains (ids). Calling again for a grain replaces its motion.
            velocity: (vx, vy) [m/s], a ``floes.Ramp`` of such, or a callable t -> (vx, vy).
            omega: a scalar ω_z [rad/s] (ω_1 = ω_2 = 0: tilt held), a 3-vector (ω_1, ω_2, ω_z),
                a ``floes.Ramp`` of either, a callable t -> either, or None: only the velocity
                is prescribed and the rotation is integrated (e.g. a free tip of a cantilever).

        The group's reaction force is ``group_force(ids)`` (docs/model.md §9.8).
        """
        a = self._ids("ids", ids)
        if a.size == 0:
            raise ParameterError("ids: the group names no grain")
        vel, om, full, free = motion_functions(velocity, omega, self._core.time)
        self._changed()
        self._core.prescribe_motion(a.tolist(), vel, om, full, free)

    @recorded
    def release_motion(self, ids) -> None:
        """Returns the grains to integrated motion."""
        self._core.release_motion(self._ids("ids", ids).tolist())
        self._changed()

    @not_recorded
    def group_force(self, ids) -> np.ndarray:
        """Sum of the contact, wall and bond forces on the grains [N] (2,), from the latest
        force evaluation (external forcing excluded): the reaction force of a strain test."""
        return np.array(self._core.group_force(self._ids("ids", ids).tolist()))

    @not_recorded
    def grain_stress(self, source: str = "all") -> np.ndarray:
        """Love-Weber stress tensor of each grain [Pa], (N, 2, 2) ordered by id, compression
        positive: σ_i = −(1/(π r_i² h_i)) Σ_j sym(ℓ_i n ⊗ F_ij) (docs/model.md §6).

        Args:
            source (str): "bonds", "contacts" (grain and wall contacts) or "all".
        """
        v.choice("source", source, ("bonds", "contacts", "all"))
        return np.asarray(self._core.grain_stress(source))


for _fn in (BondConfig.bond_neighbours, BondConfig.schedule_bonding):  # the core's table
    _fn.__doc__ = v.fill_doc(_fn.__doc__, "bonding")
