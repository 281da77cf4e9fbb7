"""floes.fields: Grid validation, xarray / NetCDF round trips with CF-style names, Function."""

from __future__ import annotations

import floes
import numpy as np
import pytest
from floes.fields import Function, Grid



@pytest.fixture
def xr():
    """xarray, for the tests that read data sets (the others run without it)."""
    return pytest.importorskip("xarray")


def axes():
    x = np.linspace(0.0, 4000.0, 5)
    y = np.linspace(-1000.0, 1000.0, 3)
    t = np.array([0.0, 3600.0, 7200.0])
    T, Y, X = np.meshgrid(t, y, x, indexing="ij")
    return x, y, t, 0.1 + 1e-5 * X - 2e-5 * Y + 1e-6 * T, -0.2 + 3e-5 * X + 1e-6 * T


def test_grid_shapes_and_extent():
    x, y, t, u, v = axes()
    g = Grid(x=x, y=y, t=t, u=u, v=v)
    assert g.components == 2 and g.shape == (3, 3, 5)
    assert g.extent() == {"x": (0.0, 4000.0), "y": (-1000.0, 1000.0), "t": (0.0, 7200.0)}
    c = Grid(x=x, y=y, u=u[0], v=v[0])  # t=None: (ny, nx), constant in time
    assert c.shape == (1, 3, 5) and c.extent()["t"] is None
    assert not c.data.flags.writeable


@pytest.mark.parametrize(
    "change, match",
    [
        (dict(x=[0.0, 2.0, 1.0, 3.0, 4.0]), "not strictly increasing"),
        (dict(x=[0.0, 1.0, 1.0, 3.0, 4.0]), "not strictly increasing"),
        (dict(y=[[0.0, 1.0, 2.0]]), "1-D"),
        (dict(x=[0.0]), "at least 2"),
        (dict(t=[0.0, 1.0]), r"shape \(3, 3, 5\) is not allowed"),
        (dict(u=np.zeros((3, 5, 3))), "shape"),
        (dict(v="wind"), "could not be read"),
        (dict(t=[0.0, np.nan, 2.0]), "finite"),
    ],
)
def test_bad_grids(change, match):
    x, y, t, u, v = axes()
    kw = dict(x=x, y=y, t=t, u=u, v=v)
    kw.update(change)
    with pytest.raises(floes.ParameterError, match=match):
        Grid(**kw)


def test_nan_in_a_grid_is_named():
    x, y, t, u, v = axes()
    u = u.copy()
    u[1, 2, 3] = np.nan
    with pytest.raises(floes.ParameterError, match=r"u\[t=1, y=2, x=3\]"):
        Grid(x=x, y=y, t=t, u=u, v=v)
    with pytest.raises(floes.ParameterError, match="u and v"):
        Grid(x=x, y=y, t=t, u=u)
    with pytest.raises(floes.ParameterError, match="not both"):
        Grid(x=x, y=y, t=t, u=u, v=v, value=u)


def dataset(time_kind="datetime", transpose=False, units="m"):
    import xarray as xr

    x, y, t, u, v = axes()
    if time_kind == "datetime":
        tc = np.datetime64("2024-03-01T00:00:00") + (t * 1e9).astype("timedelta64[ns]")
    else:
        tc = t / 3600.0
    dims = ("time", "lat_index", "lon_index")
    scale = 1e-3 if units == "km" else 1.0
    ds = xr.Dataset(
        {"uo": (dims, u, {"units": "m s-1"}), "vo": (dims, v * 100.0, {"units": "cm s-1"})},
        coords={
            "lon_index": ("lon_index", x * scale, {"axis": "X", "units": units}),
            "lat_index": (
                "lat_index",
                y * scale,
                {"standard_name": "projection_y_coordinate", "units": units},
            ),
            "time": ("time", tc, {} if time_kind == "datetime" else {"units": "hours"}),
        },
    )
    if transpose:
        ds = ds.transpose("lon_index", "time", "lat_index")
    return ds


@pytest.mark.parametrize(
    "kw", [dict(), dict(transpose=True), dict(time_kind="hours"), dict(units="km")]
)
def test_from_xarray_matches_arrays(kw, xr):
    x, y, t, u, v = axes()
    ref = Grid(x=x, y=y, t=t, u=u, v=v)
    # dated records are placed by a time origin (docs/forcing.md): t = 0 at the first record
    g = Grid.from_xarray(dataset(**kw), u="uo", v="vo", time_origin="2024-03-01T00:00:00")
    np.testing.assert_allclose(g.x, ref.x, rtol=1e-14)
    np.testing.assert_allclose(g.y, ref.y, rtol=1e-14, atol=1e-9)
    np.testing.assert_allclose(g.t, ref.t, rtol=1e-14)
    np.testing.assert_allclose(g.data, ref.data, rtol=1e-13, atol=1e-15)


def test_netcdf_round_trip_gives_the_same_forces(tmp_path, xr):
    pytest.importorskip("netCDF4")
    path = tmp_path / "current.nc"
    dataset().to_netcdf(path)
    x, y, t, u, v = axes()
    grids = [
        Grid(x=x, y=y, t=t, u=u, v=v),
        Grid.from_netcdf(path, u="uo", v="vo", time_origin="2024-03-01T00:00:00"),
    ]
    out = []
    for grid in grids:
        sim = floes.Simulation(dt=10.0, contact=floes.Linear(stiffness=1e-6))
        sim.add_grains([[100.0, 0.0], [2900.0, 600.0]], [20.0, 20.0], 1.0, floes.Material())
        sim.set_drag(skin_air=1.7e-3, skin_water=5.5e-3, form_air=0.1, form_water=0.1)
        sim.set_current(grid)
        sim.run(time=3000.0)
        out.append(np.array(sim.grains.velocity))
    np.testing.assert_allclose(out[0], out[1], rtol=1e-12)
    assert np.abs(out[0]).max() > 0.01
    # the time origin shifts the records: starting at 1 h, the grid's cover ends at t = 3600 s
    late = Grid.from_netcdf(path, u="uo", v="vo", time_origin="2024-03-01T01:00:00")
    assert late.extent()["t"] == (-3600.0, 3600.0)


def test_from_xarray_refuses_what_it_cannot_use(xr):
    ds = dataset()
    with pytest.raises(floes.ParameterError, match="'wo' is not in the data set"):
        Grid.from_xarray(ds, u="wo", v="vo")
    bad = ds.copy()
    bad["lon_index"].attrs["units"] = "degrees_east"
    with pytest.raises(floes.ParameterError, match="project"):
        Grid.from_xarray(bad, u="uo", v="vo")
    bad = ds.copy()
    bad["uo"].attrs["units"] = "knots"
    with pytest.raises(floes.ParameterError, match="knots"):
        Grid.from_xarray(bad, u="uo", v="vo")
    deep = ds.expand_dims(depth=[0.0, 10.0])
    with pytest.raises(floes.ParameterError, match="depth"):
        Grid.from_xarray(deep, u="uo", v="vo")
    one = ds.expand_dims(depth=[5.0])  # a size-1 level is dropped
    assert Grid.from_xarray(one, u="uo", v="vo").shape == (3, 3, 5)
    nonuni = ds.assign_coords(
        lon_index=("lon_index", [0.0, 1000.0, 2100.0, 3000.0, 4000.0], {"axis": "X", "units": "m"})
    )
    assert not Grid.from_xarray(nonuni, u="uo", v="vo").uniform["x"]  # accepted: by search
    with pytest.raises(floes.ParameterError, match="no x dimension"):
        Grid.from_xarray(ds.rename(lon_index="a").drop_vars("a"), u="uo", v="vo")


def test_float32_coordinates_pass_the_uniformity_test(xr):
    x = (np.arange(200) * 0.1 + 1000.0).astype(np.float32)  # round-off of float32 spacing
    y = np.arange(3, dtype=np.float32)
    ds = xr.Dataset(
        {"lat": (("y", "x"), np.full((3, 200), 70.0), {"units": "degrees_north"})},
        coords={"x": x, "y": y},
    )
    g = Grid.from_xarray(ds, value="lat")
    assert g.components == 1 and g.shape == (1, 3, 200)


def test_function_validation():
    with pytest.raises(floes.ParameterError, match="not callable"):
        Function(3.0)
    f = Function(lambda x, y, t: (x, "a"))._wrapped(2, "wind")
    with pytest.raises(floes.ParameterError):
        f(np.zeros(3), np.zeros(3), 0.0)
    f = Function(lambda x, y, t: 1.0)._wrapped(2, "wind")
    with pytest.raises(floes.ParameterError, match=r"\(u, v\)"):
        f(np.zeros(3), np.zeros(3), 0.0)
    ok = Function(lambda x, y, t: 70.0)._wrapped(1, "latitude")
    np.testing.assert_array_equal(ok(np.zeros(3), np.zeros(3), 0.0), np.full((1, 3), 70.0))
