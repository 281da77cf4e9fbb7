"""Forcing fields (docs/model.md §5, §9.10): wind and current velocities [m/s] and latitude [degrees]
given as a regular grid in x, y and time, or as a Python function of (x, y, t).

A constant needs no class: ``sim.set_wind((10.0, 0.0))``, ``sim.set_coriolis(latitude=75.0)``.

* :class:`Grid` — uniform axes x, y [m] and t [s]; bilinear in space, linear in time, never
  extrapolated: a grain outside the grid, or a time outside its records, stops the run with an
  error that names the grain, its position and the grid's extent. One time record (or ``t=None``)
  is constant in time. Sampling is index arithmetic (no search), cheap in the force loop.
* :class:`Function` — ``fn(x, y, t)`` evaluated on arrays of all grain positions once per force
  evaluation, from C++ with the GIL held: the slow path (one Python call per step).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .errors import ParameterError

__all__ = ["Function", "Grid"]

# x/y units accepted by from_xarray, as factors to metres
_LENGTH_UNITS = {
    "m": 1.0,
    "meter": 1.0,
    "meters": 1.0,
    "metre": 1.0,
    "metres": 1.0,
    "km": 1000.0,
    "kilometer": 1000.0,
    "kilometers": 1000.0,
    "kilometre": 1000.0,
    "kilometres": 1000.0,
}
_TIME_UNITS = {
    "s": 1.0,
    "sec": 1.0,
    "second": 1.0,
    "seconds": 1.0,
    "min": 60.0,
    "minute": 60.0,
    "minutes": 60.0,
    "h": 3600.0,
    "hour": 3600.0,
    "hours": 3600.0,
    "d": 86400.0,
    "day": 86400.0,
    "days": 86400.0,
}
_SPEED_UNITS = {
    "m s-1": 1.0,
    "m/s": 1.0,
    "m s^-1": 1.0,
    "m.s-1": 1.0,
    "m s**-1": 1.0,
    "meter second-1": 1.0,
    "metre second-1": 1.0,
    "meters per second": 1.0,
    "metres per second": 1.0,
    "m s-1 ": 1.0,
    "cm s-1": 0.01,
    "cm/s": 0.01,
}
_DEGREE_UNITS = {
    "degrees",
    "degree",
    "degrees_north",
    "degree_north",
    "degree_n",
    "degrees_n",
    "deg",
    "degrees_east",
    "degree_east",
}


def _axis(name: str, values: Any, unit: str, *, min_len: int) -> np.ndarray:
    """A strictly increasing, uniform 1-D axis (uniform to 1e-5 of its spacing, plus the
    round-off of its stored precision)."""
    try:
        raw = np.asarray(values)
        a = raw.astype(np.float64)
    except (TypeError, ValueError):
        raise ParameterError(
            f"grid {name}: could not be read as an array of numbers [{unit}]"
        ) from None
    if a.ndim != 1:
        raise ParameterError(f"grid {name}: shape {a.shape} is not allowed; it must be 1-D (n,)")
    if a.size < min_len:
        raise ParameterError(f"grid {name}: {a.size} values; it needs at least {min_len} [{unit}]")
    if not np.all(np.isfinite(a)):
        k = int(np.flatnonzero(~np.isfinite(a))[0])
        raise ParameterError(f"grid {name}[{k}] = {a[k]} {unit} is not allowed; it must be finite")
    if a.size >= 2:
        d = np.diff(a)
        if not np.all(d > 0):
            k = int(np.flatnonzero(d <= 0)[0])
            raise ParameterError(
                f"grid {name} is not strictly increasing: {name}[{k}] = {a[k]:g} {unit}, "
                f"{name}[{k + 1}] = {a[k + 1]:g} {unit}; sort the axis (and the data with it)"
            )
        step = (a[-1] - a[0]) / (a.size - 1)
        eps = np.finfo(raw.dtype).eps if raw.dtype.kind == "f" else np.finfo(np.float64).eps
        tol = 1e-5 * step + 4.0 * eps * float(np.max(np.abs(a)))
        dev = np.abs(a - (a[0] + step * np.arange(a.size)))
        if dev.max() > tol:
            k = int(np.argmax(dev))
            raise ParameterError(
                f"grid {name} is not uniform: {name}[{k}] = {a[k]:g} {unit} is {dev[k]:g} {unit} "
                f"off the uniform spacing {step:g} {unit} (allowed: {tol:g} {unit}); floes samples "
                f"grids by index arithmetic and needs uniform axes: regrid first"
            )
    return a


class Grid:
    """A field on a regular grid: bilinear in x, y, linear in t, no extrapolation.

    Args:
        x (array (nx,)): x coordinates [m], strictly increasing and uniform, nx >= 2.
        y (array (ny,)): y coordinates [m], strictly increasing and uniform, ny >= 2.
        u, v (array (nt, ny, nx)): velocity components [m/s] (wind or current); with ``t=None``
            also (ny, nx).
        t (array (nt,) | None): record times [s] of simulation time, strictly increasing and
            uniform; None or one record: constant in time (docs/model.md §9.10).
        value (array (nt, ny, nx)): a scalar field instead of u, v (latitude [degrees]).

    Examples:
        >>> import numpy as np
        >>> x = np.linspace(0.0, 1000.0, 11); y = np.linspace(0.0, 500.0, 6)
        >>> u = np.ones((1, 6, 11)); v = np.zeros((1, 6, 11))
        >>> g = Grid(x=x, y=y, u=u, v=v)
        >>> g.components, g.shape
        (2, (1, 6, 11))
    """

    def __init__(self, x, y, u=None, v=None, *, t=None, value=None):
        xs = _axis("x", x, "m", min_len=2)
        ys = _axis("y", y, "m", min_len=2)
        ts = np.zeros(1) if t is None else _axis("t", t, "s", min_len=1)
        if value is None and (u is None or v is None):
            raise ParameterError(
                "Grid: give both u and v (a velocity field [m/s]) or value= "
                "(a scalar field, e.g. latitude [degrees])"
            )
        if value is not None and (u is not None or v is not None):
            raise ParameterError("Grid: give either u and v or value=, not both")
        names = ("value",) if value is not None else ("u", "v")
        arrays = (value,) if value is not None else (u, v)
        want = (ts.size, ys.size, xs.size)
        data = []
        for nm, arr in zip(names, arrays):
            try:
                a = np.asarray(arr, dtype=np.float64)
            except (TypeError, ValueError):
                raise ParameterError(
                    f"Grid {nm}: could not be read as an array of numbers"
                ) from None
            if a.shape == want[1:] and ts.size == 1:
                a = a[None]
            if a.shape != want:
                raise ParameterError(
                    f"Grid {nm}: shape {a.shape} is not allowed; it must be (len(t), len(y), "
                    f"len(x)) = {want}"
                )
            bad = ~np.isfinite(a)
            if bad.any():
                it, iy, ix = (int(q[0]) for q in np.nonzero(bad))
                raise ParameterError(
                    f"Grid {nm}[t={it}, y={iy}, x={ix}] = {a[it, iy, ix]} is not allowed; every "
                    f"value must be finite (fill gaps, e.g. land, before use)"
                )
            data.append(a)
        self.x, self.y, self.t = xs, ys, (None if t is None else ts)
        self._t = ts
        self._data = np.ascontiguousarray(np.stack(data))
        self._data.setflags(write=False)

    @property
    def components(self) -> int:
        """1 (scalar, e.g. latitude) or 2 (u, v)."""
        return self._data.shape[0]

    @property
    def shape(self) -> tuple:
        """(nt, ny, nx)."""
        return self._data.shape[1:]

    @property
    def data(self) -> np.ndarray:
        """The values, (components, nt, ny, nx), read-only."""
        return self._data

    def extent(self) -> dict:
        """The cover: {"x": (lo, hi) [m], "y": (lo, hi) [m], "t": (lo, hi) [s] or None}."""
        return {
            "x": (float(self.x[0]), float(self.x[-1])),
            "y": (float(self.y[0]), float(self.y[-1])),
            "t": None if self._t.size == 1 else (float(self._t[0]), float(self._t[-1])),
        }

    def _axes(self) -> tuple:
        def ax(a):
            n = a.size
            return float(a[0]), float((a[-1] - a[0]) / (n - 1)) if n > 1 else 1.0, int(n)

        return ax(self.x) + ax(self.y) + ax(self._t)

    def __repr__(self):
        return (
            f"<floes.fields.Grid: {self.components} component(s), shape {self.shape}, "
            f"extent {self.extent()}>"
        )

    # ------------------------------------------------------------------ xarray / NetCDF
    @classmethod
    def from_xarray(
        cls,
        ds,
        u: str | None = None,
        v: str | None = None,
        *,
        value: str | None = None,
        x: str | None = None,
        y: str | None = None,
        t: str | None = None,
        time_origin=None,
    ) -> Grid:
        """A grid from an xarray Dataset with CF-style coordinates.

        Args:
            ds (xarray.Dataset): the data set.
            u, v (str): names of the velocity variables (e.g. ``"uo"``, ``"vo"``) [m/s; units
                ``m s-1``, ``m/s`` or ``cm s-1`` if given]; or
            value (str): the name of a scalar variable (latitude [degrees]).
            x, y, t (str | None): coordinate names; None: found by the CF ``axis`` attribute
                (``X``, ``Y``, ``T``), then ``standard_name`` (``projection_x_coordinate``,
                ``projection_y_coordinate``, ``time``), then the names ``x``, ``y``, ``time``/``t``.
                x, y must be lengths (units ``m`` or ``km``; none given: metres): floes works on a
                plane, so longitude/latitude grids must be projected first.
            time_origin: the date of simulation time 0 for datetime coordinates (anything
                ``numpy.datetime64`` accepts); default: the first record. Numeric time
                coordinates are seconds (or their ``units``: s, min, h, days), taken as simulation
                time.

        Size-1 dimensions other than x, y, t (e.g. a depth level) are dropped.
        """
        try:
            import xarray as xr  # noqa: F401
        except ImportError:  # pragma: no cover
            raise ImportError("Grid.from_xarray needs xarray (pip install floes[netcdf])") from None
        if value is None and (u is None or v is None):
            raise ParameterError("from_xarray: give u= and v= (velocity variables) or value=")
        names = (value,) if value is not None else (u, v)
        for nm in names:
            if nm not in ds.variables:
                raise ParameterError(
                    f"from_xarray: variable {nm!r} is not in the data set; it has "
                    f"{sorted(map(str, ds.data_vars))}"
                )
        da0 = ds[names[0]]
        dims = list(da0.dims)
        xd = _find_dim(ds, dims, x, "X", ("projection_x_coordinate",), ("x", "X"), "x")
        yd = _find_dim(ds, dims, y, "Y", ("projection_y_coordinate",), ("y", "Y"), "y")
        td = _find_dim(ds, dims, t, "T", ("time",), ("time", "t", "T"), "t", required=False)
        xs = _coord_values(ds, xd, "x", _LENGTH_UNITS, "m")
        ys = _coord_values(ds, yd, "y", _LENGTH_UNITS, "m")
        ts = None if td is None else _time_values(ds, td, time_origin)
        keep = [d for d in (td, yd, xd) if d is not None]
        arrays = []
        for nm in names:
            da = ds[nm]
            if list(da.dims) != dims and set(da.dims) != set(dims):
                raise ParameterError(
                    f"from_xarray: {nm!r} has dimensions {da.dims}, {names[0]!r} has {da0.dims}"
                )
            extra = [d for d in da.dims if d not in keep]
            for d in extra:
                if da.sizes[d] != 1:
                    raise ParameterError(
                        f"from_xarray: {nm!r} has the dimension {d!r} of size {da.sizes[d]} besides "
                        f"x, y, t; select one level first (e.g. ds.isel({d}=0))"
                    )
            da = da.squeeze(extra, drop=True) if extra else da
            a = np.asarray(da.transpose(*keep).values, dtype=np.float64)
            units = str(da.attrs.get("units", "")).strip()
            if value is None:
                if units and units not in _SPEED_UNITS:
                    raise ParameterError(
                        f"from_xarray: {nm!r} has units {units!r}; floes needs a velocity in "
                        f"m/s (accepted: {', '.join(sorted(set(_SPEED_UNITS)))})"
                    )
                a = a * _SPEED_UNITS.get(units, 1.0)
            elif units and units.lower() not in _DEGREE_UNITS:
                raise ParameterError(
                    f"from_xarray: {nm!r} has units {units!r}; a latitude in degrees is needed"
                )
            if td is None:
                a = a[None]
            arrays.append(a)
        if value is not None:
            return cls(x=xs, y=ys, t=ts, value=arrays[0])
        return cls(x=xs, y=ys, t=ts, u=arrays[0], v=arrays[1])

    @classmethod
    def from_netcdf(
        cls,
        path,
        u: str | None = None,
        v: str | None = None,
        *,
        value: str | None = None,
        x: str | None = None,
        y: str | None = None,
        t: str | None = None,
        time_origin=None,
    ) -> Grid:
        """A grid from a NetCDF file (read with xarray; arguments as in :meth:`from_xarray`)."""
        try:
            import xarray as xr
        except ImportError:  # pragma: no cover
            raise ImportError(
                "Grid.from_netcdf needs xarray and netCDF4 (pip install floes[netcdf])"
            ) from None
        with xr.open_dataset(path) as ds:
            ds.load()
            return cls.from_xarray(ds, u, v, value=value, x=x, y=y, t=t, time_origin=time_origin)


def _find_dim(ds, dims, given, axis, standard_names, names, what, required=True):
    if given is not None:
        if given not in dims:
            raise ParameterError(
                f"from_xarray: {what} = {given!r} is not a dimension of the variable "
                f"(its dimensions: {tuple(dims)})"
            )
        return given
    for rule in ("axis", "standard_name", "name"):
        for d in dims:
            c = ds[d] if d in ds.variables else None
            attrs = c.attrs if c is not None else {}
            if rule == "axis" and str(attrs.get("axis", "")).upper() == axis:
                return d
            if rule == "standard_name" and attrs.get("standard_name") in standard_names:
                return d
            if rule == "name" and d in names:
                return d
    if required:
        raise ParameterError(
            f"from_xarray: no {what} dimension found among {tuple(dims)} (by the CF "
            f"axis attribute, standard_name or name); pass {what}='...'"
        )
    return None


def _coord_values(ds, dim, what, units_table, unit):
    if dim not in ds.variables:
        raise ParameterError(f"from_xarray: the dimension {dim!r} has no coordinate values")
    c = ds[dim]
    units = str(c.attrs.get("units", "")).strip()
    if units.lower() in _DEGREE_UNITS or c.attrs.get("standard_name") in ("longitude", "latitude"):
        raise ParameterError(
            f"from_xarray: {what} coordinate {dim!r} is in {units or 'degrees'}; floes works on a plane "
            f"in metres: project the data to x, y [m] first"
        )
    if units and units.lower() not in units_table:
        raise ParameterError(
            f"from_xarray: {what} coordinate {dim!r} has units {units!r}; give metres "
            f"(accepted: {', '.join(sorted(units_table))})"
        )
    raw = np.asarray(c.values)
    if raw.dtype.kind not in "fiu":
        raise ParameterError(f"from_xarray: {what} coordinate {dim!r} is not numeric ({raw.dtype})")
    # keep a float32 axis in float32 so that the uniformity test allows for its round-off
    return (
        raw * raw.dtype.type(units_table.get(units.lower(), 1.0))
        if raw.dtype.kind == "f"
        else raw.astype(np.float64) * units_table.get(units.lower(), 1.0)
    )


def _time_values(ds, dim, origin):
    c = ds[dim]
    raw = np.asarray(c.values)
    if raw.dtype.kind == "M":
        o = raw[0] if origin is None else np.datetime64(origin)
        return (raw - o) / np.timedelta64(1, "s")
    if raw.dtype.kind == "m":
        return raw / np.timedelta64(1, "s")
    units = str(c.attrs.get("units", "")).strip().lower()
    word = units.split(" since ")[0].strip() if units else ""
    if word and word not in _TIME_UNITS:
        raise ParameterError(
            f"from_xarray: time coordinate {dim!r} has units {units!r}; give seconds"
        )
    vals = raw.astype(np.float64) * _TIME_UNITS.get(word, 1.0)
    if origin is not None:
        vals = vals - float(origin)
    return vals


class Function:
    """A field given by a Python function, evaluated on arrays (the slow path).

    Args:
        fn (callable): ``fn(x, y, t)`` with x, y float arrays (n,) [m] and t a float [s]; returns
            ``(u, v)`` (each an array (n,) or a scalar) [m/s] for wind/current, or one array (n,)
            (or scalar) for latitude [degrees]. Called once per force evaluation from the C++ loop
            with the GIL held: about one Python call per step, so it is much slower than a Grid.

    Examples:
        >>> import numpy as np
        >>> f = Function(lambda x, y, t: (np.full_like(x, 5.0), 0.01 * y))
    """

    def __init__(self, fn: Callable):
        if not callable(fn):
            raise ParameterError(f"Function: {fn!r} is not callable; give fn(x, y, t)")
        self.fn = fn

    def _wrapped(self, components: int, name: str) -> Callable:
        fn = self.fn

        def call(x, y, t):
            out = fn(x, y, t)
            n = x.shape[0]
            parts = (out,) if components == 1 else out
            if components == 2:
                try:
                    parts = tuple(parts)
                except TypeError:
                    raise ParameterError(
                        f"{name} function returned {type(out).__name__}; it must "
                        f"return (u, v) [m/s]"
                    ) from None
                if len(parts) != 2:
                    raise ParameterError(
                        f"{name} function returned {len(parts)} values; it must return (u, v) [m/s]"
                    )
            res = np.empty((components, n))
            for c, p in enumerate(parts):
                try:
                    a = np.asarray(p, dtype=np.float64)
                except (TypeError, ValueError):
                    raise ParameterError(f"{name} function returned {p!r}, not numbers") from None
                if a.ndim == 0:
                    a = np.full(n, float(a))
                if a.shape != (n,):
                    raise ParameterError(
                        f"{name} function returned shape {a.shape}; it must be ({n},) or a scalar"
                    )
                res[c] = a
            if not np.all(np.isfinite(res)):
                k = int(np.flatnonzero(~np.isfinite(res).all(axis=0))[0])
                raise ParameterError(
                    f"{name} function returned a non-finite value at position "
                    f"({x[k]:g}, {y[k]:g}) m, t = {t:g} s"
                )
            return res

        return call

    def __repr__(self):
        return f"<floes.fields.Function: {getattr(self.fn, '__name__', self.fn)!r}>"
