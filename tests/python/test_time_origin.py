"""Dated forcing grids: one time origin for the run (``Simulation(time_origin=...)``,
``[simulation] time_origin``), simulation time 0 at that instant, every dated grid placed relative
to it; a dated grid without an origin is an error; CF time units in NetCDF are honoured
(docs/forcing.md, docs/case-files.md)."""

from __future__ import annotations

import floes
import numpy as np
import pytest
from cli_tools import floes_cmd
from floes.fields import Grid

xr = pytest.importorskip("xarray")

DRAG = dict(skin_air=1.7e-3, skin_water=5.5e-3, form_air=0.1, form_water=0.1)
X = np.array([-50000.0, 0.0, 50000.0])
Y = np.array([-50000.0, 50000.0])


def dated(start: str, hours, u0: float) -> Grid:
    t = np.datetime64(start) + np.asarray(hours, dtype="timedelta64[h]")
    n = len(hours)
    u = u0 + np.arange(n)[:, None, None] * np.ones((n, 2, 3))  # u0, u0 + 1, ... per record
    return Grid(x=X, y=Y, t=t, u=u, v=np.zeros_like(u))


def sim(origin=None) -> floes.Simulation:
    s = floes.Simulation(dt=60.0, contact=floes.Linear(stiffness=1e-3), check_dt=False,
                         time_origin=origin)
    s.add_grains([[0.0, 0.0]], [10.0], 1.0, floes.Material())
    s.set_drag(**DRAG)
    return s


def test_grids_are_placed_relative_to_the_time_origin():
    wind = dated("2024-03-01T00:00", [0, 1, 2, 3, 4, 5, 6, 7, 8], 10.0)
    current = dated("2024-03-01T06:00", [0, 1, 2], 0.1)
    s = sim("2024-03-01T00:00:00")
    s.set_wind(wind)
    s.set_current(current)
    # the case: both used to read as t in [0, ...]; the current starts 6 h after t = 0
    assert current.extent(s.time_origin)["t"] == (21600.0, 28800.0)
    assert wind.extent(s.time_origin)["t"] == (0.0, 28800.0)
    with pytest.raises(floes.ParameterError, match=r"current grid does not cover.*\[21600, 28800\]"):
        s.run(steps=1)
    # the same grids from an origin at 06:00: the wind's records then start at t = -6 h
    late = sim(np.datetime64("2024-03-01T06:00"))
    late.set_wind(wind)
    late.set_current(current)
    late.run(time=3600.0)
    # equal to numeric grids at those simulation times, bit for bit
    num = sim()
    num.set_wind(Grid(x=X, y=Y, t=np.arange(-6.0, 3.0) * 3600.0, u=wind.data[0], v=wind.data[1]))
    num.set_current(Grid(x=X, y=Y, t=np.arange(3.0) * 3600.0, u=current.data[0],
                         v=current.data[1]))
    num.run(time=3600.0)
    assert np.array_equal(late.grains.velocity, num.grains.velocity)
    assert np.abs(num.grains.velocity).max() > 1e-4


def test_a_dated_grid_without_an_origin_is_an_error():
    s = sim()
    with pytest.raises(floes.ParameterError, match=r"records are dates .*time_origin"):
        s.set_wind(dated("2024-03-01T00:00", [0, 1], 10.0))
    assert s.forcing["wind"] is None


@pytest.mark.parametrize(
    "origin",
    ["2024-03-01T06:00:00Z", "2024-03-01T06:00", np.datetime64("2024-03-01T06:00:00"),
     __import__("datetime").datetime(2024, 3, 1, 7, 0,
                                     tzinfo=__import__("datetime").timezone(
                                         __import__("datetime").timedelta(hours=1)))],
)
def test_time_origin_forms(origin):
    s = sim(origin)
    assert s.time_origin == np.datetime64("2024-03-01T06:00:00", "ns")


@pytest.mark.parametrize("bad", ["yesterday", 12.0, "2024-13-01"])
def test_bad_time_origins_are_refused(bad):
    with pytest.raises(floes.ParameterError, match="time_origin"):
        sim(bad)


def test_cf_time_units_are_honoured(tmp_path):
    pytest.importorskip("netCDF4")
    # hours since 06:00, not decoded by xarray: the records are dates from 06:00 on
    ds = xr.Dataset(
        {"u": (("time", "y", "x"), np.ones((3, 2, 3)), {"units": "m s-1"}),
         "v": (("time", "y", "x"), np.zeros((3, 2, 3)), {"units": "m s-1"})},
        coords={"x": ("x", X, {"units": "m"}), "y": ("y", Y, {"units": "m"}),
                "time": ("time", [0.0, 1.5, 3.0], {"units": "hours since 2024-03-01 06:00:00"})},
    )
    g = Grid.from_xarray(ds, u="u", v="v")
    assert g.dated
    assert g.t[0] == np.datetime64("2024-03-01T06:00:00")
    assert g.extent("2024-03-01T00:00")["t"] == (21600.0, 32400.0)
    assert g.uniform["x"]
    # written to NetCDF, decoded by xarray: the same dates
    path = tmp_path / "w.nc"
    ds.to_netcdf(path)
    h = Grid.from_netcdf(path, u="u", v="v")
    assert np.array_equal(h.t, g.t)
    # days since an epoch
    ds2 = ds.assign_coords(time=("time", [0.25, 0.3125, 0.375], {"units": "days since 2024-03-01"}))
    assert np.array_equal(Grid.from_xarray(ds2, u="u", v="v").t, g.t)
    # hours without a date: simulation time, as before
    ds3 = ds.assign_coords(time=("time", [0.0, 1.5, 3.0], {"units": "hours"}))
    k = Grid.from_xarray(ds3, u="u", v="v")
    assert not k.dated and k.extent()["t"] == (0.0, 10800.0)


CASE = """
[simulation]
dt = 60.0
check_dt = false
contact = {{law = "linear", stiffness = 0.001}}
{origin}
[materials.ice]
[[grains]]
material = "ice"
thickness = 1.0
position = [[0.0, 0.0]]
radius = [10.0]
[forcing.drag]
skin_air = 1.7e-3
skin_water = 5.5e-3
form_air = 0.1
form_water = 0.1
[forcing]
wind = {{grid = "wind.nc", u = "u", v = "v"}}
current = {{grid = "current.nc", u = "u", v = "v"}}
[run]
time = 3600.0
"""


def write_nc(path, start: str, n: int, u: float) -> None:
    t = np.datetime64(start) + np.arange(n).astype("timedelta64[h]")
    xr.Dataset(
        {"u": (("time", "y", "x"), np.full((n, 2, 3), u), {"units": "m s-1"}),
         "v": (("time", "y", "x"), np.zeros((n, 2, 3)), {"units": "m s-1"})},
        coords={"x": ("x", X, {"units": "m"}), "y": ("y", Y, {"units": "m"}), "time": t},
    ).to_netcdf(path)


def test_case_files_place_dated_grids_by_simulation_time_origin(tmp_path):
    pytest.importorskip("netCDF4")
    write_nc(tmp_path / "wind.nc", "2024-03-01T00:00", 9, 5.0)
    write_nc(tmp_path / "current.nc", "2024-03-01T06:00", 3, 0.1)
    # no origin: an error naming the key, before any file is made
    (tmp_path / "a.toml").write_text(CASE.format(origin=""))
    r = floes_cmd("run", "a.toml", "-o", "a.h5", cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert "simulation.time_origin" in r.stderr and "dated records" in r.stderr
    assert "Traceback" not in r.stderr and not (tmp_path / "a.h5").exists()
    # origin at 00:00: the current (from 06:00) does not cover the run's first hour
    (tmp_path / "b.toml").write_text(CASE.format(origin="time_origin = 2024-03-01T00:00:00Z"))
    r = floes_cmd("run", "b.toml", "-o", "b.h5", cwd=tmp_path)
    assert r.returncode == 2 and "forcing.current.grid = 'current.nc' does not cover" in r.stderr
    assert "[21600, 28800] s" in r.stderr and not (tmp_path / "b.h5").exists()
    # origin at 06:00 (a string): both cover [0, 3600] s
    (tmp_path / "c.toml").write_text(CASE.format(origin='time_origin = "2024-03-01T06:00:00"'))
    r = floes_cmd("run", "c.toml", "-o", "c.h5", "--quiet", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    # floes prepare writes the records at their simulation times (floes-sim needs no dates)
    r = floes_cmd("prepare", "c.toml", "-o", "prep.h5", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    import h5py

    with h5py.File(tmp_path / "prep.h5", "r") as f:
        assert list(f["config/forcing/wind"].attrs["t"]) == [-21600.0, 3600.0, 9.0]
        assert list(f["config/forcing/current"].attrs["t"]) == [0.0, 3600.0, 3.0]
    case = floes.Case.from_toml(tmp_path / "c.toml")
    assert floes.Case.from_toml_string(case.to_toml(), base_dir=tmp_path) == case
    s = case.build()
    assert s.time_origin == np.datetime64("2024-03-01T06:00")
    assert s.forcing["wind"].extent(s.time_origin)["t"] == (-21600.0, 7200.0)


@pytest.mark.parametrize(
    "origin",
    ["2024-03-01T00:00", np.datetime64("2024-03-01T00:00"),
     __import__("datetime").datetime(2024, 3, 1)],
)
def test_a_dated_run_restores_bitwise(tmp_path, origin):
    s = sim(origin)
    s.set_wind(dated("2024-03-01T00:00", [0, 1, 2, 3, 4], 10.0))
    s.add_output(tmp_path / "out.h5", every=5)
    s.run(steps=10)
    s.checkpoint(tmp_path / "ck.h5")
    r = floes.Simulation.restore(tmp_path / "ck.h5", outputs=False)
    assert r.time_origin == np.datetime64("2024-03-01T00:00", "ns")
    s.run(steps=10)
    r.run(steps=10)
    assert np.array_equal(s.grains.velocity, r.grains.velocity)
    s.close_outputs()


def test_datetime_objects_and_cftime_dates_are_dates():
    import datetime as dt

    z = np.zeros((2, 2, 3))
    aware = [dt.datetime(2024, 3, 1, 7, tzinfo=dt.timezone(dt.timedelta(hours=1))),
             dt.datetime(2024, 3, 1, 7)]  # 06:00 UTC, then 07:00 UTC (naive: UTC)
    g = Grid(x=X, y=Y, t=aware, u=z, v=z)
    assert g.dated and g.extent("2024-03-01T06:00")["t"] == (0.0, 3600.0)
    cftime = pytest.importorskip("cftime")
    c = np.array([cftime.DatetimeGregorian(2024, 3, 1, 6), cftime.DatetimeGregorian(2024, 3, 1, 7)])
    assert np.array_equal(Grid(x=X, y=Y, t=c, u=z, v=z).t, g.t)
    noleap = np.array([cftime.DatetimeNoLeap(2024, 3, 1), cftime.DatetimeNoLeap(2024, 3, 2)])
    with pytest.raises(floes.ParameterError, match="'noleap' calendar"):
        Grid(x=X, y=Y, t=noleap, u=z, v=z)
