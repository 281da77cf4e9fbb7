"""Forcing fields (docs/model.md §5, §9.10): wind and current velocities [m/s] and latitude [degrees]
given as a regular grid in x, y and time, or as a Python function of (x, y, t).

A constant needs no class: ``sim.set_wind((10.0, 0.0))``, ``sim.set_coriolis(latitude=75.0)``.

* :class:`Grid` — monotonic axes x, y [m] and t [s] (or dated records, placed by the
  simulation's ``time_origin``); bilinear in space, linear in time, never extrapolated: a grain
  outside the grid, or a time outside its records, stops the run with an error that names the
  grain, its position and the grid's extent. One time record (or ``t=None``) is constant in time.
  Uniform axes are sampled by index arithmetic (no search, cheap in the force loop), non-uniform
  ones by a binary search.
* :class:`Function` — ``fn(x, y, t)`` evaluated on arrays of all grain positions once per force
  evaluation, from C++ with the GIL held: the slow path (one Python call per step).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .errors import ParameterError

__all__ = ["Function", "Grid", "MissingDependencyError", "as_time_origin"]


class MissingDependencyError(ParameterError, ImportError):
    """An optional dependency is not installed (the message says what to install); a
    ParameterError, so the command line reports it in one line with exit status 2."""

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


def _axis(name: str, values: Any, unit: str, *, min_len: int) -> tuple:
    """A strictly monotonic 1-D axis: (its values increasing, float64; whether it was given
    decreasing; its nodes if it is not uniform, else None).

    An axis counts as uniform when every node lies within 1e-5 of the spacing (plus 4 ulp of its
    stored precision) of the uniform axis from its first to its last value: it is then sampled by
    index arithmetic (the fast path); otherwise by a binary search on its nodes."""
    try:
        raw = np.asarray(values)
        if raw.dtype.kind in "USO" or raw.dtype == bool:
            raise TypeError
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
    flipped = False
    if a.size >= 2:
        d = np.diff(a)
        if np.all(d < 0):  # a decreasing axis (e.g. y from north to south): taken reversed
            a, d, flipped = a[::-1].copy(), -d[::-1], True
        if not np.all(d > 0):
            k = int(np.flatnonzero(d <= 0)[0])
            raise ParameterError(
                f"grid {name} is not strictly increasing (or decreasing): {name}[{k}] = "
                f"{a[k]:g} {unit}, {name}[{k + 1}] = {a[k + 1]:g} {unit}; give an increasing (or "
                "decreasing) axis without repeated values"
            )
    eps = np.finfo(raw.dtype).eps if raw.dtype.kind == "f" else np.finfo(np.float64).eps
    return a, flipped, _irregular_nodes(a, eps)


def _irregular_nodes(a: np.ndarray, eps: float):
    """None for a uniform axis (to 1e-5 of its spacing plus 4 ulp of precision `eps`), else a."""
    if a.size < 3:
        return None
    step = (a[-1] - a[0]) / (a.size - 1)
    tol = 1e-5 * step + 4.0 * eps * float(np.max(np.abs(a)))
    dev = np.abs(a - (a[0] + step * np.arange(a.size)))
    return None if dev.max() <= tol else a.copy()


def _datetimes(values) -> np.ndarray | None:
    """Datetime records as int64 nanoseconds since 1970-01-01 (UTC), or None if `values` are not
    datetimes (numpy datetime64, datetime.datetime or cftime dates of a real calendar)."""
    raw = np.asarray(values)
    if raw.dtype.kind == "O" and raw.size and all(hasattr(v, "isoformat") for v in raw.ravel()):
        import datetime as _dt

        cal = str(getattr(raw.ravel()[0], "calendar", "standard") or "standard")
        if cal not in ("standard", "gregorian", "proleptic_gregorian", ""):
            raise ParameterError(
                f"grid t: dates of the {cal!r} calendar cannot be placed on the time axis; "
                "convert the time coordinate to real dates (or to seconds) first"
            )

        def one(v):  # datetime.datetime (naive: UTC; aware: converted), or a cftime date
            if isinstance(v, _dt.date):
                return as_time_origin(v, "grid t")
            return np.datetime64(v.isoformat(), "ns")

        raw = np.array([one(v) for v in raw.ravel()], dtype="datetime64[ns]").reshape(raw.shape)
    if raw.dtype.kind != "M":
        return None
    if np.any(np.isnat(raw)):
        k = int(np.flatnonzero(np.isnat(raw).ravel())[0])
        raise ParameterError(f"grid t[{k}] is not a date (NaT); every record needs a time")
    return raw.astype("datetime64[ns]").view(np.int64)


def as_time_origin(value, name: str = "time_origin") -> np.datetime64 | None:
    """A time origin (the instant of simulation time 0) as numpy.datetime64[ns], or None.

    Accepts an ISO 8601 string (``"2024-03-01T00:00"``; a trailing ``Z`` or ``+00:00`` means UTC),
    a numpy.datetime64 or a datetime.datetime (naive: UTC; aware: converted to UTC)."""
    if value is None:
        return None
    import datetime as _dt

    try:
        if isinstance(value, _dt.datetime):
            if value.tzinfo is not None:
                value = value.astimezone(_dt.timezone.utc).replace(tzinfo=None)
            out = np.datetime64(value, "ns")
        elif isinstance(value, _dt.date) and not isinstance(value, _dt.datetime):
            out = np.datetime64(value, "ns")
        elif isinstance(value, np.datetime64):
            out = value.astype("datetime64[ns]")
        elif isinstance(value, str):
            text = value.strip()
            if text.endswith("Z"):
                text = text[:-1]
            elif text.endswith("+00:00"):
                text = text[:-6]
            out = np.datetime64(text, "ns")
        else:
            raise TypeError
    except (TypeError, ValueError):
        raise ParameterError(
            f"{name} = {value!r} is not allowed; give a date and time, e.g. "
            f"'2024-03-01T00:00:00' (UTC), a numpy.datetime64 or a datetime.datetime"
        ) from None
    if np.isnat(out):
        raise ParameterError(f"{name} = {value!r} is not allowed; it must be a date, not NaT")
    return out


def origin_text(origin) -> str | None:
    """A time origin as ISO 8601 text (UTC): seconds when it has no fraction of a second."""
    o = as_time_origin(origin)
    if o is None:
        return None
    ns = int(o.view(np.int64))
    return str(o.astype("datetime64[s]")) if ns % 1_000_000_000 == 0 else str(o)


def _show_date(ns: int) -> str:
    return str(np.datetime64(int(ns), "ns").astype("datetime64[s]"))


class Grid:
    """A field on a rectilinear grid: bilinear in x, y, linear in t, no extrapolation.

    Args:
        x (array (nx,)): x coordinates [m], strictly monotonic, nx >= 2.
        y (array (ny,)): y coordinates [m], strictly monotonic, ny >= 2.
        u, v (array (nt, ny, nx)): velocity components [m/s] (wind or current); with ``t=None``
            also (ny, nx).
        t (array (nt,) | None): record times, strictly increasing: seconds of simulation time,
            or dates (numpy.datetime64, datetime.datetime), which the simulation places relative
            to its ``time_origin`` (``floes.Simulation(time_origin=...)``); None or one record:
            constant in time (docs/model.md §9.10).
        value (array (nt, ny, nx)): a scalar field instead of u, v (latitude [degrees]).

    Uniform axes (to 1e-5 of their spacing) are sampled by index arithmetic; non-uniform ones
    (gaps in the records, stretched grids) by a binary search on their nodes. A decreasing x or y
    axis is reversed, with the data.

    Examples:
        >>> import numpy as np
        >>> x = np.linspace(0.0, 1000.0, 11); y = np.linspace(0.0, 500.0, 6)
        >>> u = np.ones((1, 6, 11)); v = np.zeros((1, 6, 11))
        >>> g = Grid(x=x, y=y, u=u, v=v)
        >>> g.components, g.shape
        (2, (1, 6, 11))
        >>> Grid(x=x, y=y, t=[0.0, 0.1, 0.3], u=np.ones((3, 6, 11)), v=np.zeros((3, 6, 11))).shape
        (3, 6, 11)
    """

    def __init__(self, x, y, u=None, v=None, *, t=None, value=None):
        xs, xflip, xnodes = _axis("x", x, "m", min_len=2)
        ys, yflip, ynodes = _axis("y", y, "m", min_len=2)
        t_ns = None if t is None else _datetimes(t)
        if t is None:
            ts, tnodes = np.zeros(1), None
        elif t_ns is not None:  # dated records: placed on the simulation's time axis later
            if t_ns.ndim != 1 or t_ns.size < 1:
                raise ParameterError(f"grid t: shape {t_ns.shape} is not allowed; it must be 1-D (n,)")
            d = np.diff(t_ns)
            if not np.all(d > 0):
                k = int(np.flatnonzero(d <= 0)[0])
                raise ParameterError(
                    f"grid t is not strictly increasing: t[{k}] = {_show_date(t_ns[k])}, "
                    f"t[{k + 1}] = {_show_date(t_ns[k + 1])}; sort the records"
                )
            ts, tnodes = (t_ns - t_ns[0]) / 1e9, None
        else:
            ts, tflip, tnodes = _axis("t", t, "s", min_len=1)
            if tflip:
                raise ParameterError(
                    f"grid t is not strictly increasing: t[0] = {ts[-1]:g} s, t[1] = "
                    f"{ts[-2]:g} s; sort the records (and the data with them)"
                )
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
                raw = np.asarray(arr)
                if raw.dtype.kind in "USO" or raw.dtype == bool:
                    raise TypeError
                a = raw.astype(np.float64)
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
            if xflip:
                a = a[:, :, ::-1]
            if yflip:
                a = a[:, ::-1, :]
            data.append(a)
        self.x, self.y = xs, ys
        self._t = ts
        self._t_given = t is not None
        self._t_ns = t_ns
        self._x_nodes, self._y_nodes, self._t_nodes = xnodes, ynodes, tnodes
        self._data = np.ascontiguousarray(np.stack(data))
        self._data.setflags(write=False)

    @property
    def t(self):
        """The record times: seconds [s] of simulation time, numpy.datetime64 dates for a dated
        grid, or None (constant in time)."""
        if getattr(self, "_t_ns", None) is not None:
            return self._t_ns.view("datetime64[ns]")
        given = self.__dict__.get("_t_given", self.__dict__.get("t", 0) is not None)  # old pickles
        return self._t if given else None

    @property
    def dated(self) -> bool:
        """Whether the records are dates (placed by the simulation's time_origin)."""
        return getattr(self, "_t_ns", None) is not None

    @property
    def uniform(self) -> dict:
        """{"x", "y", "t": bool}: which axes are uniform (sampled by index arithmetic)."""
        return {
            "x": getattr(self, "_x_nodes", None) is None,
            "y": getattr(self, "_y_nodes", None) is None,
            "t": getattr(self, "_t_nodes", None) is None
            and (not self.dated or _irregular_nodes(self._t, np.finfo(float).eps) is None),
        }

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

    def extent(self, time_origin=None) -> dict:
        """The cover: {"x": (lo, hi) [m], "y": (lo, hi) [m], "t": (lo, hi) [s] or None}; for a
        dated grid "t" holds the first and last dates, or with `time_origin` their simulation
        times [s]."""
        if self._t.size == 1:
            tt = None
        elif self.dated and time_origin is None:
            tt = (self.t[0], self.t[-1])
        else:
            ts = self.times(time_origin)
            tt = (float(ts[0]), float(ts[-1]))
        return {
            "x": (float(self.x[0]), float(self.x[-1])),
            "y": (float(self.y[0]), float(self.y[-1])),
            "t": tt,
        }

    def times(self, time_origin=None, *, what: str = "grid") -> np.ndarray:
        """The record times as simulation time [s]: as given, or for a dated grid the seconds
        since `time_origin` (required then: ParameterError without it)."""
        if not self.dated:
            return self._t
        origin = as_time_origin(time_origin)
        if origin is None:
            raise ParameterError(
                f"{what}: the grid's records are dates ({_show_date(self._t_ns[0])} .. "
                f"{_show_date(self._t_ns[-1])}) and the simulation has no time origin; give "
                "floes.Simulation(..., time_origin='YYYY-MM-DDThh:mm:ss'), the instant of "
                "simulation time 0"
            )
        return (self._t_ns - origin.view(np.int64)).astype(np.float64) / 1e9

    def _axis_spec(self, time_origin=None, what: str = "grid") -> tuple:
        """((x0, dx, nx, y0, dy, ny, t0, dt, nt), {x_nodes, y_nodes, t_nodes}) for the core: a
        non-uniform axis carries its nodes (start and step are then its first value and mean
        spacing)."""
        ts = self.times(time_origin, what=what)
        tnodes = getattr(self, "_t_nodes", None)
        if self.dated:
            tnodes = _irregular_nodes(ts, np.finfo(np.float64).eps)
        nodes = {}
        out: tuple = ()
        for key, a, nd in (
            ("x", self.x, getattr(self, "_x_nodes", None)),
            ("y", self.y, getattr(self, "_y_nodes", None)),
            ("t", ts, tnodes),
        ):
            n = a.size
            out += (float(a[0]), float((a[-1] - a[0]) / (n - 1)) if n > 1 else 1.0, int(n))
            if nd is not None and n > 1:
                nodes[f"{key}_nodes"] = np.asarray(nd, dtype=np.float64)
        return out, nodes

    def _axes(self, time_origin=None) -> tuple:
        return self._axis_spec(time_origin)[0]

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
        """A grid from an xarray Dataset (or one DataArray) with CF-style coordinates.

        Args:
            ds (xarray.Dataset | xarray.DataArray): the data set; a DataArray is one variable
                (a scalar field by default, ``value=`` its name).
            u, v (str): names of the velocity variables (e.g. ``"uo"``, ``"vo"``) [m/s; units
                ``m s-1``, ``m/s`` or ``cm s-1`` if given]; or
            value (str): the name of a scalar variable (latitude [degrees]).
            x, y, t (str | None): coordinate names; None: found by the CF ``axis`` attribute
                (``X``, ``Y``, ``T``), then ``standard_name`` (``projection_x_coordinate``,
                ``projection_y_coordinate``, ``time``), then the names ``x``, ``y``, ``time``/``t``.
                x, y must be lengths (units ``m`` or ``km``; none given: metres): floes works on a
                plane, so longitude/latitude grids must be projected first.
            time_origin: optional; the instant of simulation time 0 (anything
                :func:`as_time_origin` accepts): dated records are then converted to seconds
                here. Without it a dated grid keeps its dates and the simulation places it by
                its own ``time_origin`` (``floes.Simulation(time_origin=...)``, case files:
                ``[simulation] time_origin``); a dated grid given to a simulation without one is
                an error. CF time units ``"<unit> since <date>"`` are honoured (as dates);
                other numeric time coordinates are seconds (or their ``units``: s, min, h,
                days) of simulation time.
        """
        try:
            import xarray as xr
        except ImportError:
            raise MissingDependencyError(
                "Grid.from_xarray needs xarray: pip install 'floes[netcdf]'"
            ) from None
        if isinstance(ds, xr.DataArray):
            name = str(ds.name) if ds.name is not None else "value"
            if u is not None or v is not None:
                raise ParameterError(
                    f"from_xarray: a DataArray ({name!r}) holds one variable, but u and v were "
                    "asked for; give the Dataset (e.g. ds[['u10', 'v10']]) with u=, v="
                )
            if value is None:
                value = name
            ds = ds.to_dataset(name=value)
        elif not isinstance(ds, xr.Dataset):
            raise ParameterError(
                f"from_xarray: ds = {type(ds).__name__} is not allowed; give an xarray.Dataset "
                "or xarray.DataArray"
            )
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
        ts = None if td is None else _time_values(ds, td, as_time_origin(time_origin))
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
        except ImportError:
            raise MissingDependencyError(
                f"reading the NetCDF grid {str(path)!r} needs xarray and netCDF4: "
                "pip install 'floes[netcdf]'"
            ) from None
        try:
            opened = xr.open_dataset(path)
        except ImportError as e:
            raise MissingDependencyError(
                f"reading the NetCDF grid {str(path)!r} needs netCDF4 ({e}): "
                "pip install 'floes[netcdf]'"
            ) from None
        except ValueError as e:
            if "backend" in str(e):  # xarray found no engine able to read the file
                raise MissingDependencyError(
                    f"reading the NetCDF grid {str(path)!r} needs netCDF4 (xarray has no "
                    "backend for it): pip install 'floes[netcdf]'"
                ) from None
            raise ParameterError(f"{str(path)!r}: cannot be read as NetCDF: {e}") from None
        except OSError as e:
            raise ParameterError(f"{str(path)!r}: cannot be read as NetCDF: {e}") from None
        with opened as ds:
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
        geo = [d for d in dims if _geographic(ds, d)]
        if geo:
            raise ParameterError(
                f"from_xarray: the variable's axes {tuple(geo)} are longitude/latitude; floes "
                f"works on a plane in metres: project the data to x, y [m] first (no {what} "
                "dimension in metres found)"
            )
        raise ParameterError(
            f"from_xarray: no {what} dimension found among {tuple(dims)} (by the CF "
            f"axis attribute, standard_name or name); pass {what}='...'"
        )
    return None


_GEO_NAMES = ("lon", "lat", "longitude", "latitude", "nav_lon", "nav_lat")


def _geographic(ds, dim) -> bool:
    """Whether a dimension is a longitude or latitude axis (by name, standard_name or units)."""
    if str(dim).lower() in _GEO_NAMES:
        return True
    if dim not in ds.variables:
        return False
    a = ds[dim].attrs
    units = str(a.get("units", "")).strip().lower()
    return a.get("standard_name") in ("longitude", "latitude") or (
        units in _DEGREE_UNITS and units not in ("deg", "degree", "degrees")
    )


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
    """The time coordinate: dates (numpy.datetime64[ns]) for datetime or CF ``"<unit> since
    <date>"`` coordinates, converted to seconds since `origin` when one is given; otherwise
    seconds of simulation time (units s, min, h, days)."""
    c = ds[dim]
    raw = np.asarray(c.values)
    if raw.dtype.kind == "m":
        return raw / np.timedelta64(1, "s")
    ns = _datetimes(raw)
    if ns is None:
        units = str(c.attrs.get("units", "")).strip()
        if raw.dtype.kind not in "fiu":
            raise ParameterError(
                f"from_xarray: time coordinate {dim!r} is not numeric nor dates ({raw.dtype})"
            )
        word, _, since = units.lower().partition(" since ")
        word = word.strip()
        if word and word not in _TIME_UNITS:
            raise ParameterError(
                f"from_xarray: time coordinate {dim!r} has units {units!r}; give seconds "
                f"(or {', '.join(sorted(set(_TIME_UNITS)))}, optionally 'since <date>')"
            )
        vals = raw.astype(np.float64) * _TIME_UNITS.get(word, 1.0)
        if not since:
            return vals
        date = units.partition(" since ")[2].strip()
        for tz in (" UTC", " utc", " GMT", "Z", "+00:00", " +00:00", "+0:00", " 00:00"):
            if date.endswith(tz) and len(date) > 10:
                date = date[: -len(tz)].strip()
        ref = as_time_origin(date.replace(" ", "T", 1), f"time coordinate {dim!r} units")
        ns = ref.view(np.int64) + np.round(vals * 1e9).astype(np.int64)
    if origin is None:
        return ns.view("datetime64[ns]")
    return (ns - origin.view(np.int64)).astype(np.float64) / 1e9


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
