"""External forcing of the grains (docs/model.md §5): drag, Coriolis, wind and current fields, waves.

``Forcing`` owns the forcing configuration of one simulation, bound to its core; ``floes.Simulation``
holds one and its forcing methods (set_drag, set_wind ...) are this class's. The physics runs in the C++
force loop (``Forcing::apply``, after the pair forces are gathered: each grain's external force
depends on its own state only, so results are bitwise identical for any number of threads).
Units and decisions: docs/forcing.md.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _validate as v
from ._record import not_recorded, recorded
from .errors import ParameterError
from .fields import Function, Grid
from .waves import Waves

__all__ = ["EXAMPLE_DRAG", "Forcing"]



#: The drag coefficients the examples use (docs/model.md §5: C_ha = 1.7e-3, C_hw = 5.5e-3,
#: C_va = C_vw = 0.1, with rho_a = 1.3 and rho_w = 1025 kg/m^3). Not a default: drag is off until
#: ``set_drag`` is called. Use as ``sim.set_drag(**floes.forcing.EXAMPLE_DRAG)``.
EXAMPLE_DRAG = dict(
    air_density=1.3,
    water_density=1025.0,
    skin_air=1.7e-3,
    skin_water=5.5e-3,
    form_air=0.1,
    form_water=0.1,
)

class Forcing:
    """The forcing of one simulation (set_drag, set_wind, set_current, set_coriolis, set_waves,
    surface_elevation, heave_rate): the configuration as given (for repr, provenance and
    ``sim.forcing``), bound to the core.

    Args:
        core: the simulation's ``floes._core.Simulation``.
        changed (callable): called when the forces (and so the grain snapshot) change.
        time_origin (numpy.datetime64 | None): the simulation's instant of t = 0.
    """

    def __init__(self, core, changed, time_origin=None):
        self._core = core
        self._changed = changed
        self._time_origin = time_origin
        self._cfg: dict = {"drag": None, "wind": None, "current": None, "latitude": None, "waves": None}

    # ------------------------------------------------------------------ drag
    @recorded
    def set_drag(
        self,
        air_density: float = 1.3,
        water_density: float = 1025.0,
        *,
        skin_air: float,
        skin_water: float,
        form_air: float,
        form_water: float,
    ) -> None:
        """Air and water skin and form (body) drag, Eqs. 28–29, and the water drag on the spin,
        Eq. 30. The coefficients have no default (docs/model.md §5); without drag, wind and current
        cannot act (``run`` raises ParameterError) and waves act through their torque alone.

        Args:
            air_density (float): ρ_a ${air_density}.
            water_density (float): ρ_w ${water_density} (also used by the wave torque).
            skin_air (float): C_ha ${skin_air} (e.g. 1.7e-3).
            skin_water (float): C_hw ${skin_water} (e.g. 5.5e-3).
            form_air (float): C_va ${form_air} (e.g. 0.1).
            form_water (float): C_vw ${form_water} (e.g. 0.1).

        Examples:
            >>> import floes
            >>> sim = floes.Simulation(dt=0.01)
            >>> sim.set_drag(skin_air=1.7e-3, skin_water=5.5e-3, form_air=0.1, form_water=0.1)
        """
        given = dict(air_density=air_density, water_density=water_density, skin_air=skin_air,
                     skin_water=skin_water, form_air=form_air, form_water=form_water)
        p = {k: v.param("drag", k, x) for k, x in given.items()}  # the core's table, group "drag"
        if self._cfg["drag"] == p:
            return  # the same drag: nothing changes (see _unchanged)
        self._core.forcing_set_drag(
            p["air_density"],
            p["water_density"],
            p["skin_air"],
            p["skin_water"],
            p["form_air"],
            p["form_water"],
        )
        self._cfg["drag"] = p
        self._changed()

    @recorded
    def clear_drag(self) -> None:
        """Removes the drag (wind and current then cannot be run)."""
        self._core.forcing_clear_drag()
        self._cfg["drag"] = None
        self._changed()

    # ------------------------------------------------------------------ fields
    def _unchanged(self, key: str, value: Any) -> bool:
        """Is `value` what forcing `key` already is? Setting a forcing makes the core re-evaluate
        the forces of the next step from the current state (they were computed with the
        half-step velocities), so setting the same forcing again between runs must not touch the
        core: ``run(a); set_wind(same); run(b)`` is ``run(a + b)`` bit for bit."""
        current = self._cfg.get(key)
        if current is None or value is None:
            return current is None and value is None
        if isinstance(value, (tuple, float)) or isinstance(current, (tuple, float)):
            return type(current) is type(value) and current == value
        return current is value

    def _set_field(self, which: str, value: Any, components: int, unit: str) -> None:
        if value is None and self._unchanged(which, None):
            return
        if value is None:
            self._core.forcing_clear_field(which)
            kind = None
        elif isinstance(value, Grid):
            if value.components != components:
                need = "u and v" if components == 2 else "value="
                raise ParameterError(
                    f"{which}: the Grid has {value.components} component(s); "
                    f"{which} needs {need} [{unit}]"
                )
            if which == "latitude":
                _check_latitude(value.data, "latitude grid")
            axes, nodes = value._axis_spec(self._time_origin, what=which)
            self._core.forcing_set_grid(which, *axes, value.data, **nodes)
            kind = value
        elif isinstance(value, Function):
            self._core.forcing_set_function(which, value._wrapped(components, which))
            kind = value
        elif callable(value):
            raise ParameterError(
                f"{which}: wrap a function in floes.fields.Function(fn) (the slow "
                f"path, evaluated on arrays of positions)"
            )
        else:
            if components == 1:
                vals = [v.number(which, value, unit)]
                if which == "latitude":
                    _check_latitude(np.array(vals), "latitude")
            else:
                if np.ndim(value) == 1 and np.size(value) != 2 and not isinstance(value, str):
                    raise ParameterError(
                        f"{which} = {list(np.asarray(value).tolist())} is not allowed; it needs "
                        f"two components (u, v) [{unit}], {np.size(value)} given"
                    )
                a = v.array(which, value, (2,), unit)
                vals = [float(a[0]), float(a[1])]
            kind = tuple(vals) if components == 2 else vals[0]
            if self._unchanged(which, kind):
                return
            self._core.forcing_set_constant(which, vals)
        self._cfg["latitude" if which == "latitude" else which] = kind
        self._changed()

    @recorded
    def set_wind(self, wind) -> None:
        """The wind u_a [m/s] that drives the air drag (Eq. 28; 10-m wind as the paper).

        Args:
            wind: ``(u, v)`` constant [m/s], a :class:`floes.fields.Grid` with u, v, a
                :class:`floes.fields.Function` ``fn(x, y, t) -> (u, v)``, or None to remove it.
        """
        self._set_field("wind", wind, 2, "m/s")

    @recorded
    def set_current(self, current) -> None:
        """The (slowly varying) ocean current ū_w [m/s] of the water drag (Eq. 29); the waves'
        orbital current is added to it.

        Args:
            current: ``(u, v)`` [m/s], a Grid, a Function, or None (as :meth:`set_wind`).
        """
        self._set_field("current", current, 2, "m/s")

    @recorded
    def set_coriolis(self, latitude) -> None:
        """Coriolis force (Eq. 23), F = −m f n̂ × u, f = 2Ω sin(latitude), Ω = 7.2921e-5 s⁻¹.

        Args:
            latitude: degrees in [−90, 90] (a number, a Grid with ``value=`` or a Function
                ``fn(x, y, t) -> latitude``), or None to switch Coriolis off.
        """
        self._set_field("latitude", latitude, 1, "degrees")

    # ------------------------------------------------------------------ waves
    @recorded
    def set_waves(self, waves: Waves | None) -> None:
        """Surface waves (Sect. 6.3): the orbital current in the water drag and the wave torque on
        the grains' tilt (Eq. 34 in rotation angles). None removes them.

        Args:
            waves (Waves | None): see :class:`floes.Waves` and :meth:`floes.Waves.jonswap`.
        """
        current = self._cfg["waves"]
        if waves is current or (
            isinstance(waves, Waves)
            and isinstance(current, Waves)
            and _same_args(waves._args(), current._args())
        ):
            return  # the same waves: nothing changes (see _unchanged)
        if waves is None:
            self._core.forcing_clear_waves()
        elif not isinstance(waves, Waves):
            raise ParameterError(f"waves = {waves!r} is not allowed; give a floes.Waves or None")
        else:
            self._core.forcing_set_waves(*waves._args())
        self._cfg["waves"] = waves
        self._changed()

    @not_recorded
    def surface_elevation(self, x, y, t=None):
        """The sea-surface elevation ξ(x, y, t) of the waves at points (no grain averaging),
        ramp included [m]; 0 without waves.

        Args:
            x, y (float | array): positions [m] (broadcast together with t).
            t (float | array | None): times [s]; None: the simulation's current time.

        Returns:
            float | numpy.ndarray: ξ [m], the broadcast shape of x, y, t.
        """
        if t is None:
            t = self._core.time
        xb, yb, tb = np.broadcast_arrays(*(np.asarray(q, dtype=np.float64) for q in (x, y, t)))
        for name, a in (("x", xb), ("y", yb), ("t", tb)):
            if not np.all(np.isfinite(a)):
                raise ParameterError(f"surface_elevation: {name} has non-finite values")
        out = np.asarray(self._core.forcing_surface_elevation(xb.ravel(), yb.ravel(), tb.ravel()))
        out = out.reshape(xb.shape)
        return float(out) if out.ndim == 0 else out

    @not_recorded
    def heave_rate(self) -> np.ndarray:
        """ż_i = ∂ξ̄/∂t at each grain's position and the current time [m/s], by id, with the
        waves' averaging rule and the ramp's rate (the ``heave`` variant, docs/model.md §4); zeros
        without waves."""
        return np.asarray(self._core.forcing_heave_rate())

    def config(self) -> dict:
        """What forcing is set: {"drag": dict | None, "wind", "current", "latitude", "waves"}."""
        return dict(self._cfg)


Forcing.set_drag.__doc__ = v.fill_doc(Forcing.set_drag.__doc__, "drag")  # the core's table


def _same_args(a: tuple, b: tuple) -> bool:
    if len(a) != len(b):
        return False
    for x, y in zip(a, b):
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            if not (np.shape(x) == np.shape(y) and np.array_equal(x, y)):
                return False
        elif x != y:
            return False
    return True


def _check_latitude(values: np.ndarray, what: str) -> None:
    bad = (values < -90.0) | (values > 90.0)
    if np.any(bad):
        val = float(values[bad].ravel()[0])
        raise ParameterError(
            f"{what} = {val:g} degrees is not allowed; it must lie in [-90, 90] degrees"
        )
