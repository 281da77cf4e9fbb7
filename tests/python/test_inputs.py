"""One input contract for the Python API and case files (a single vector for every grain, no
strings for numbers, DataArray or Dataset), messages that name the key, the value, the allowed
range and the unit (TOML keys for case files, never API calls), and overlapping grains refused
(docs/case-files.md "Errors", docs/forcing.md)."""

from __future__ import annotations

import floes
import numpy as np
import pytest
from floes import _validate as v
from floes.fields import Grid

ICE = floes.Material()


def new_sim(**kw) -> floes.Simulation:
    return floes.Simulation(dt=1e-3, contact=floes.Linear(stiffness=1e6), **kw)


# ----------------------------------------------------------------------------- item 11
def test_one_velocity_or_omega_is_given_to_every_grain():
    s = new_sim()
    ids = s.add_grains([[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]], [1.0, 1.0, 1.0], 1.0, ICE,
                       velocity=(1.0, -2.0), omega=(0.0, 0.0, 0.5))
    g = s.grains
    assert np.array_equal(g.velocity[ids], np.tile([1.0, -2.0], (3, 1)))
    assert np.array_equal(g.omega[ids], np.tile([0.0, 0.0, 0.5], (3, 1)))
    # one radius for every grain, as one thickness
    s.add_grains([[0.0, 30.0], [10.0, 30.0]], 2.0, 1.0, ICE)
    assert np.array_equal(s.grains.radius[3:], [2.0, 2.0])
    with pytest.raises(floes.ParameterError, match=r"velocity: shape \(3,\)"):
        s.add_grains([[0.0, 60.0]], [1.0], 1.0, ICE, velocity=(1.0, 0.0, 0.0))


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: floes.Simulation(dt="1e-3"), r"dt = '1e-3' is not allowed; it must be a number in \(0, inf\) s, not a string"),
        (lambda: new_sim(dt_safety="0.2"), "dt_safety = '0.2' is not allowed"),
        (lambda: new_sim(check_dt="yes"), "check_dt = 'yes' is not allowed"),
        (lambda: floes.Material(density="910"), "density = '910' is not allowed"),
        (lambda: new_sim().add_grains([["0", "0"]], [1.0], 1.0, ICE), "position: could not be read"),
        (lambda: new_sim().add_grains([[0.0, 0.0]], ["1"], 1.0, ICE), "radius: could not be read"),
        (lambda: new_sim().add_grains([[0.0, 0.0]], [1.0], "1", ICE), "thickness = '1' is not allowed"),
        (lambda: new_sim().set_wind(("10", "0")), "wind: could not be read"),
        (lambda: new_sim().set_coriolis("75"), "latitude = '75' is not allowed"),
        (lambda: new_sim().run(time="1"), "time = '1' is not allowed"),
        (lambda: floes.Waves(amplitude="1", period=10.0), "amplitude: could not be read"),
        (lambda: floes.sample.dense_packing(size=("100", 100.0), radius=(5.0, 10.0)),
         r"size: \('100', 100.0\) is not allowed"),
    ],
)
def test_strings_are_not_numbers(call, match):
    with pytest.raises(floes.ParameterError, match=match):
        call()


def test_from_xarray_accepts_a_data_array_or_a_dataset():
    xr = pytest.importorskip("xarray")
    x, y = np.linspace(0.0, 100.0, 3), np.linspace(0.0, 50.0, 2)
    lat = xr.DataArray(np.full((2, 3), 75.0), dims=("y", "x"), name="latitude",
                       coords={"x": x, "y": y}, attrs={"units": "degrees_north"})
    g = Grid.from_xarray(lat)
    assert g.components == 1 and np.all(g.data == 75.0)
    assert np.array_equal(Grid.from_xarray(lat.to_dataset(), value="latitude").data, g.data)
    with pytest.raises(floes.ParameterError, match="a DataArray .* holds one variable"):
        Grid.from_xarray(lat, u="u10", v="v10")
    with pytest.raises(floes.ParameterError, match="give an xarray.Dataset or xarray.DataArray"):
        Grid.from_xarray({"u": 1}, u="u", v="v")


# ----------------------------------------------------------------------------- item 10
def test_a_string_material_is_named_not_counted():
    with pytest.raises(floes.ParameterError, match=r"material = 'ice' is not allowed; give a floes.Material"):
        new_sim().add_grains([[0.0, 0.0]], [1.0], 1.0, "ice")
    with pytest.raises(floes.ParameterError, match=r"2 materials given for 1 grain;"):
        new_sim().add_grains([[0.0, 0.0]], [1.0], 1.0, [ICE, ICE])


def test_unbounded_ranges_are_printed_open():
    with pytest.raises(floes.ParameterError) as e:
        v.number("skin_air", -1.0, lo=0.0)
    assert "[0, inf)" in str(e.value) and "inf]" not in str(e.value)
    with pytest.raises(floes.ParameterError) as e:
        floes.Simulation(dt=float("inf"))
    assert "(0, inf) s" in str(e.value)
    assert v.range_text(None, 1.0) == "(-inf, 1]" and v.range_text(0.0, 1.0, True) == "(0, 1]"


BASE = """
[simulation]
dt = 1e-3
contact = {law = "linear", stiffness = 1e6}
[materials.ice]
"""
GRAINS = """
[[grains]]
material = "ice"
thickness = 1.0
position = [[0.0, 0.0], [3.0, 0.0]]
radius = [1.0, 1.0]
"""
DRAG = """
[forcing.drag]
skin_air = 1.7e-3
skin_water = 5.5e-3
form_air = 0.1
form_water = 0.1
"""
RUN = "\n[run]\nsteps = 10\n"


def case_error(text: str) -> str:
    with pytest.raises(floes.ParameterError) as e:
        floes.Case.from_toml_string(text).build()
    return str(e.value)


def test_case_messages_name_keys_not_api_calls():
    m = case_error(BASE + GRAINS + "[forcing]\nlatitude = 750.0\n" + RUN)
    assert "forcing.latitude = 750 degrees is not allowed; it must be a number in [-90, 90]" in m
    assert "sim.set_coriolis" not in m and "degrees" in m
    m = case_error(BASE + GRAINS + DRAG + "[forcing]\nwind = [15.0, 5.0, 1.0]\n" + RUN)
    assert "forcing.wind" in m and "two components" in m and "sim.set_wind" not in m
    m = case_error(BASE + GRAINS + "[forcing]\nwind = [15.0, 5.0]\n" + RUN)
    assert "forcing.wind is set but there is no [forcing.drag] table" in m
    assert "set_drag" not in m
    m = case_error(BASE.replace("[materials.ice]", "[materials.ice]\ndensity = 1100.0")
                   + GRAINS + DRAG + RUN)
    assert "materials.ice.density = 1100 kg/m^3 is not allowed" in m
    assert "forcing.drag.water_density = 1025 kg/m^3" in m
    m = case_error(BASE + RUN)
    assert m.startswith("grains:") and "[[grains]]" in m and "add_output" not in m
    with pytest.raises(floes.StabilityError) as e:
        floes.Case.from_toml_string(BASE.replace("dt = 1e-3", "dt = 10.0") + GRAINS + RUN).build()
    m = str(e.value)
    assert "simulation.dt = 10 s exceeds the stable time step" in m
    assert "simulation.check_dt = false" in m and "check_dt=False" not in m


def test_build_time_errors_carry_the_key_path():
    floes.Case.from_toml_string(BASE + GRAINS + RUN).build()  # valid: builds
    second = GRAINS.replace("[[0.0, 0.0], [3.0, 0.0]]", "[[0.5, 0.0], [10.0, 0.0]]")
    text = BASE + GRAINS + second + RUN  # the second block overlaps the first
    m = case_error(text)
    assert m.startswith("grains[1]: existing grain id 0") and "new grain 0" in m
    assert "set grains[1].allow_overlap = true" in m and "allow_overlap=True" not in m
    floes.Case.from_toml_string(BASE + GRAINS + second.replace(
        "radius = [1.0, 1.0]", "radius = [1.0, 1.0]\nallow_overlap = true") + RUN).build()


def test_geographic_netcdf_axes_are_refused_as_documented():
    xr = pytest.importorskip("xarray")
    ds = xr.Dataset(
        {"u": (("time", "lat", "lon"), np.ones((2, 2, 3))),
         "v": (("time", "lat", "lon"), np.ones((2, 2, 3)))},
        coords={"lon": [0.0, 1.0, 2.0], "lat": [70.0, 71.0], "time": [0.0, 1.0]},
    )
    with pytest.raises(floes.ParameterError, match="longitude/latitude.*project the data to x, y"):
        Grid.from_xarray(ds, u="u", v="v")


# ----------------------------------------------------------------------------- item 12
def test_overlapping_grains_are_refused_unless_allowed():
    s = new_sim()
    s.add_grains([[0.0, 0.0]], [20.0], 1.0, ICE)
    s.run(steps=5)
    with pytest.raises(floes.ParameterError) as e:
        s.add_grains([[1.0, 0.0]], [20.0], 1.0, ICE)  # the case: 1 m apart, r = 20 m
    m = str(e.value)
    assert "existing grain id 0" in m and "new grain 0" in m and "overlap by 39 m" in m
    assert "allow_overlap=True" in m and s.n_grains == 1
    # among the grains of one call: the caller's set-up (a compressed contact), not checked
    s.add_grains([[100.0, 0.0], [109.0, 0.0]], [5.0, 5.0], 1.0, ICE)
    assert s.n_grains == 3
    s.add_grains([[1.0, 0.0]], [20.0], 1.0, ICE, allow_overlap=True)
    assert s.n_grains == 4
    # touching, and within the tolerance (1e-6 of the smaller radius): accepted
    s.add_grains([[200.0, 0.0]], [5.0], 1.0, ICE)
    s.add_grains([[210.0, 0.0]], [5.0], 1.0, ICE)
    s.add_grains([[219.999999, 0.0]], [5.0], 1.0, ICE)
    assert s.n_grains == 7
    with pytest.raises(floes.ParameterError, match="overlap"):
        s.add_grains([[229.9999, 0.0]], [5.0], 1.0, ICE)


def test_overlaps_across_a_periodic_boundary_are_found():
    s = floes.Simulation(dt=1e-3, contact=floes.Linear(stiffness=1e6),
                         box=floes.Box(lo=(0.0, 0.0), hi=(100.0, 50.0), periodic=(True, False)))
    s.add_grains([[1.0, 25.0]], [2.0], 1.0, ICE)
    with pytest.raises(floes.ParameterError, match="overlap by 1 m"):
        s.add_grains([[98.0, 25.0]], [2.0], 1.0, ICE)  # 3 m apart across x = 0
    s.add_grains([[96.0, 25.0]], [2.0], 1.0, ICE)  # 5 m apart: no overlap


def test_samples_pass_the_overlap_check():
    pos, rad = floes.sample.dense_packing(size=(400.0, 300.0), radius=(5.0, 10.0), seed=2)
    s = new_sim()
    s.add_grains(pos, rad, 1.0, ICE)
    assert s.n_grains == len(rad)
