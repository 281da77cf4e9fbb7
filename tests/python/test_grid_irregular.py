"""Gridded fields on non-uniform (monotonic) axes: accepted, located by search, interpolated
piecewise linearly between the given nodes, refused outside their cover as uniform grids are;
carried by prepared cases to floes-sim (docs/forcing.md, "Wind and current fields")."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import floes
import h5py
import numpy as np
import pytest
from cli_tools import ENV, floes_sim
from floes.fields import Grid

DRAG = dict(skin_air=1.7e-3, skin_water=5.5e-3, form_air=0.1, form_water=0.1)
# the subprocesses import the floes this test imports (also when PYTHONPATH is relative and the
# command runs in another folder)


def sim_with(wind: Grid, positions) -> floes.Simulation:
    sim = floes.Simulation(dt=0.01, contact=floes.Linear(stiffness=1e3))
    pos = np.asarray(positions, dtype=float)
    sim.add_grains(pos, np.full(len(pos), 5.0), 1.0, floes.Material())
    sim.set_drag(**DRAG)
    sim.set_wind(wind)
    return sim


def refine(nodes: np.ndarray, values: np.ndarray, axis: int, step: float):
    """The uniform axis of spacing `step` through the nodes, and the values linearly
    interpolated onto it along `axis`: the same piecewise-linear field."""
    fine = np.arange(nodes[0], nodes[-1] + 0.5 * step, step)
    out = np.apply_along_axis(lambda v: np.interp(fine, nodes, v), axis, values)
    return fine, out


def test_a_time_axis_with_a_gap_is_accepted_and_interpolated_right():
    # the axis: records at 0, 0.1 and 0.3 s; u at the records 2, 10, 4 m/s
    t = np.array([0.0, 0.1, 0.3])
    x = np.array([-100.0, 100.0])
    y = np.array([-100.0, 100.0])
    u = np.broadcast_to(np.array([2.0, 10.0, 4.0])[:, None, None], (3, 2, 2)).copy()
    g = Grid(x=x, y=y, t=t, u=u, v=np.zeros_like(u))
    assert g.uniform == {"x": True, "y": True, "t": False}
    # the same field on a uniform axis of 0.1 s (u(0.2) = 7 m/s, half-way from 10 to 4)
    tf, uf = refine(t, u, 0, 0.1)
    assert np.allclose(tf, [0.0, 0.1, 0.2, 0.3]) and np.allclose(uf[:, 0, 0], [2, 10, 7, 4])
    ref = Grid(x=x, y=y, t=tf, u=uf, v=np.zeros_like(uf))
    assert all(ref.uniform.values())
    a, b = sim_with(g, [[0.0, 0.0]]), sim_with(ref, [[0.0, 0.0]])
    fa, fb = [], []
    for _ in range(6):  # t = 0, 0.05, ..., 0.25: both intervals of the gap axis
        fa.append(a.grains.force[0, 0])
        fb.append(b.grains.force[0, 0])
        a.run(steps=5)
        b.run(steps=5)
    np.testing.assert_allclose(fa, fb, rtol=1e-12)
    # the air drag grows with the wind: samples at t = 0, 0.05, ..., 0.25 s see u = 2, 6, 10,
    # 8.5, 7, 5.5 m/s, the peak at the record t = 0.1 s; a uniform reading of [0, 0.1, 0.3]
    # (records at 0, 0.15, 0.3 s) would peak at 0.15 s (index 3)
    assert fa[0] < fa[1] < fa[2] and fa[2] > fa[3] > fa[4] > fa[5]


def test_non_uniform_space_axes_match_the_refined_uniform_grid():
    x = np.array([0.0, 100.0, 150.0, 400.0, 1000.0])  # stretched
    y = np.array([1000.0, 600.0, 500.0, 0.0])  # decreasing and stretched: taken reversed
    X, Y = np.meshgrid(x, y)
    u = (5.0 + 0.01 * X + np.sin(X / 80.0) + 1e-5 * Y * Y)[None]
    v = (1.0 - np.cos(Y / 120.0) + 0.002 * X)[None]
    g = Grid(x=x, y=y, u=u, v=v)
    assert g.uniform == {"x": False, "y": False, "t": True}
    assert np.all(np.diff(g.y) > 0) and g.extent()["y"] == (0.0, 1000.0)
    # refine along x (step 50) and y (step 100) after putting y in increasing order
    ys, us, vs = y[::-1], u[:, ::-1, :], v[:, ::-1, :]
    xf, uf = refine(x, us, 2, 50.0)
    _, vf = refine(x, vs, 2, 50.0)
    yf, uf = refine(ys, uf, 1, 100.0)
    _, vf = refine(ys, vf, 1, 100.0)
    ref = Grid(x=xf, y=yf, u=uf, v=vf)
    pos = [[10.0, 990.0], [120.0, 550.0], [149.0, 20.0], [600.0, 300.0], [999.0, 5.0]]
    fa = sim_with(g, pos).grains.force
    fb = sim_with(ref, pos).grains.force
    np.testing.assert_allclose(fa, fb, rtol=1e-12, atol=1e-9 * np.abs(fb).max())
    # and not what the uniform axis from 0 to 1000 m in 4 cells would give
    wrong = Grid(x=np.linspace(0.0, 1000.0, 5), y=ys, u=us, v=vs)
    assert not np.allclose(sim_with(wrong, pos).grains.force, fa, rtol=1e-3)


def test_a_decreasing_axis_is_the_increasing_one_with_the_data_reversed():
    x = np.linspace(0.0, 300.0, 4)
    y = np.linspace(0.0, 200.0, 3)
    rng = np.random.default_rng(1)
    u, v = rng.normal(size=(2, 1, 3, 4)) + 5.0
    up = Grid(x=x, y=y, u=u, v=v)
    down = Grid(x=x[::-1], y=y, u=u[:, :, ::-1], v=v[:, :, ::-1])
    assert np.array_equal(up.data, down.data) and np.array_equal(up.x, down.x)
    pos = [[50.0, 50.0], [299.0, 150.0]]
    assert np.array_equal(sim_with(up, pos).grains.force, sim_with(down, pos).grains.force)


def test_out_of_cover_errors_are_those_of_uniform_grids():
    t = np.array([0.0, 0.1, 0.3])
    x = np.array([0.0, 10.0, 100.0])
    y = np.array([0.0, 100.0])
    u = np.ones((3, 2, 3))
    g = Grid(x=x, y=y, t=t, u=u, v=u)
    sim = sim_with(g, [[50.0, 50.0]])
    with pytest.raises(floes.ParameterError, match=r"does not cover the run's times \[0, 0.4\] s"):
        sim.run(time=0.4)
    assert sim.step == 0  # refused before the first step
    sim.run(time=0.3)  # the last record is covered
    outside = floes.Simulation(dt=0.01, contact=floes.Linear(stiffness=1e3))
    outside.add_grains([[120.0, 50.0]], [5.0], 1.0, floes.Material())
    outside.set_drag(**DRAG)
    outside.set_wind(g)
    with pytest.raises(floes.ParameterError, match=r"grain id 0.*x in \[0, 100\] m"):
        outside.run(steps=1)


def test_repeated_values_are_refused():
    with pytest.raises(floes.ParameterError, match=r"not strictly increasing \(or decreasing\)"):
        Grid(x=[0.0, 1.0, 1.0, 2.0], y=[0.0, 1.0], u=np.zeros((2, 4)), v=np.zeros((2, 4)))
    with pytest.raises(floes.ParameterError, match="not strictly increasing"):
        Grid(x=[0.0, 1.0], y=[0.0, 1.0], t=[0.3, 0.1, 0.0], u=np.zeros((3, 2, 2)),
             v=np.zeros((3, 2, 2)))


def test_almost_uniform_axes_keep_the_fast_path_and_their_results():
    # float32 round-off in a uniform axis is not "non-uniform": the fast path (and its bits)
    x = (np.arange(50) * 0.1 + 1000.0).astype(np.float32)
    g = Grid(x=x, y=[0.0, 1.0], u=np.ones((2, 50)), v=np.zeros((2, 50)))
    assert g.uniform["x"]
    axes, nodes = g._axis_spec()
    assert nodes == {} and axes[2] == 50


# ----------------------------------------------------------------------------- floes-sim
CASE = """
[simulation]
dt = 0.01
contact = {{law = "linear", stiffness = 1000.0}}
[materials.ice]
[[grains]]
material = "ice"
thickness = 1.0
position = [[20.0, 30.0], [140.0, 60.0], [400.0, 90.0]]
radius = [5.0, 5.0, 5.0]
[forcing.drag]
skin_air = 1.7e-3
skin_water = 5.5e-3
form_air = 0.1
form_water = 0.1
[forcing]
wind = {{grid = "{grid}"}}
[run]
time = 0.5
[output]
every = 10
"""


def write_grid(path: Path, uniform: bool) -> None:
    x = np.linspace(0.0, 500.0, 6) if uniform else np.array([0.0, 30.0, 100.0, 250.0, 500.0])
    y = np.array([0.0, 50.0, 100.0]) if uniform else np.array([0.0, 40.0, 100.0])
    t = np.array([0.0, 0.25, 0.5]) if uniform else np.array([0.0, 0.1, 0.5])
    T, Y, X = np.meshgrid(t, y, x, indexing="ij")
    np.savez(path, x=x, y=y, t=t, u=8.0 + 0.01 * X + 10 * T * T, v=np.sin(Y / 30.0) + T)


@pytest.mark.parametrize("uniform", [True, False])
def test_prepared_cases_carry_non_uniform_axes_to_floes_sim(tmp_path, uniform):
    exe = floes_sim()
    if exe is None:
        pytest.skip("floes-sim is not built here")
    write_grid(tmp_path / "wind.npz", uniform)
    case = tmp_path / "case.toml"
    case.write_text(CASE.format(grid="wind.npz"))
    run = lambda *a: subprocess.run(  # noqa: E731
        [sys.executable, "-m", "floes.cli", *map(str, a)], capture_output=True, text=True,
        env=ENV, timeout=120)
    r = run("run", case, "-o", tmp_path / "py.h5", "--quiet")
    assert r.returncode == 0, r.stderr
    r = run("prepare", case, "-o", tmp_path / "prep.h5")
    assert r.returncode == 0, r.stderr
    with h5py.File(tmp_path / "prep.h5", "r") as f:
        w = f["config/forcing/wind"]
        assert int(f.attrs["floes_format"]) == (1 if uniform else 2)
        assert ("x_nodes" in w) == (not uniform) and ("t_nodes" in w) == (not uniform)
        if not uniform:
            assert np.array_equal(w["t_nodes"][()], [0.0, 0.1, 0.5])
    info = run("info", tmp_path / "prep.h5")
    assert info.returncode == 0, info.stderr
    assert ("wind (grid 5 x 3 x 3, non-uniform x/y/t, t in [0, 0.5] s)" if not uniform
            else "wind (grid 6 x 3 x 3, t in [0, 0.5] s)") in info.stdout, info.stdout
    r = subprocess.run([exe, tmp_path / "prep.h5", "-o", tmp_path / "sim.h5"], capture_output=True,
                       text=True, env=ENV, timeout=120)
    if "built without" in r.stderr:
        pytest.skip("floes-sim was built without HDF5")
    assert r.returncode == 0, r.stderr
    a, b = floes.load(tmp_path / "py.h5"), floes.load(tmp_path / "sim.h5")
    assert np.array_equal(a.position[:], b.position[:])
    assert np.array_equal(a.velocity[:], b.velocity[:])
    assert np.abs(a.velocity[-1]).max() > 1e-5  # the wind acted
