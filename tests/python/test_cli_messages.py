"""The command line's refusals and small things, through the real `floes` command: a forcing grid
too short for the run (floes run, floes prepare, floes-sim), a NetCDF grid without xarray, files
that are not what a command reads, and the figures (docs/cli.md)."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import floes
import h5py
import numpy as np
import pytest
from cli_tools import ENV, floes_cmd, floes_sim

CASE = """
[simulation]
dt = 0.01
contact = {{law = "linear", stiffness = 1000.0}}
[materials.ice]
[[grains]]
material = "ice"
thickness = 1.0
position = [[20.0, 30.0], [40.0, 30.0]]
radius = [5.0, 5.0]
[forcing.drag]
skin_air = 1.7e-3
skin_water = 5.5e-3
form_air = 0.1
form_water = 0.1
[forcing]
wind = {{grid = "{grid}"}}
[run]
time = {time}
[output]
every = 10
"""


def wind_npz(path: Path, t_end: float) -> None:
    x, y, t = np.array([0.0, 100.0]), np.array([0.0, 100.0]), np.array([0.0, t_end])
    np.savez(path, x=x, y=y, t=t, u=np.full((2, 2, 2), 10.0), v=np.zeros((2, 2, 2)))


def one_line_error(r: subprocess.CompletedProcess) -> str:
    assert r.returncode == 2, (r.returncode, r.stdout, r.stderr)
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    return lines[0]


# ----------------------------------------------------------------------------- item 3
def test_a_too_short_grid_is_refused_before_the_first_step(tmp_path):
    wind_npz(tmp_path / "wind.npz", 0.2)
    (tmp_path / "case.toml").write_text(CASE.format(grid="wind.npz", time=0.3))
    r = floes_cmd("run", "case.toml", "-o", "out.h5", cwd=tmp_path)
    m = one_line_error(r)
    assert "forcing.wind.grid = 'wind.npz' does not cover the run" in m
    assert "[0, 0.2] s" in m and "[0, 0.3] s" in m and "run.time = 0.3 s" in m
    assert not (tmp_path / "out.h5").exists()  # refused before the output was made
    r = floes_cmd("prepare", "case.toml", "-o", "prep.h5", cwd=tmp_path)
    assert "does not cover the run" in one_line_error(r)
    assert not (tmp_path / "prep.h5").exists()
    # a grid that covers the run: both go
    (tmp_path / "ok.toml").write_text(CASE.format(grid="wind.npz", time=0.2))
    assert floes_cmd("run", "ok.toml", "-o", "ok.h5", "--quiet", cwd=tmp_path).returncode == 0


def test_floes_sim_refuses_a_too_short_grid_before_the_first_step(tmp_path):
    exe = floes_sim()
    if exe is None:
        pytest.skip("floes-sim is not built here")
    from floes.io.prepared import write_prepared

    wind_npz(tmp_path / "wind.npz", 0.2)
    (tmp_path / "ok.toml").write_text(CASE.format(grid="wind.npz", time=0.2))
    (tmp_path / "long.toml").write_text(CASE.format(grid="wind.npz", time=0.3))
    sim = floes.Case.from_toml(tmp_path / "ok.toml").build()
    long = floes.Case.from_toml(tmp_path / "long.toml")  # (floes prepare refuses it)
    write_prepared(sim, long, tmp_path / "prep.h5")
    r = subprocess.run([exe, tmp_path / "prep.h5", "-o", tmp_path / "sim.h5"],
                       capture_output=True, text=True, env=ENV, timeout=120)
    if "built without" in r.stderr:
        pytest.skip("floes-sim was built without HDF5")
    assert r.returncode != 0
    assert "wind grid does not cover the run's times [0, 0.3] s" in r.stderr
    assert "progress" not in r.stdout and not (tmp_path / "sim.h5").exists()


# ----------------------------------------------------------------------------- item 8
def test_a_netcdf_grid_without_xarray_is_one_line_and_exit_2(tmp_path):
    (tmp_path / "wind.nc").write_bytes(b"CDF\x01")  # never opened: xarray is missing
    (tmp_path / "case.toml").write_text(CASE.format(grid="wind.nc", time=0.2))
    r = floes_cmd("run", "case.toml", "-o", "out.h5", cwd=tmp_path,
                  pre="import sys; sys.modules['xarray'] = None")
    m = one_line_error(r)
    assert "forcing.wind" in m and "needs xarray" in m and "pip install 'floes[netcdf]'" in m
    with pytest.raises(ImportError):  # also an ImportError for the Python API's callers
        raise floes.fields.MissingDependencyError("x")


# ----------------------------------------------------------------------------- item 9
@pytest.fixture
def files(tmp_path):
    """A case, its output, a checkpoint, a foreign HDF5 file and a text file."""
    wind_npz(tmp_path / "wind.npz", 0.2)
    case = tmp_path / "good.toml"
    case.write_text(CASE.format(grid="wind.npz", time=0.2))
    sim = floes.Case.from_toml(case).build()
    sim.add_output(tmp_path / "out.h5", every=5)
    sim.run(steps=20)
    sim.checkpoint(tmp_path / "ck.h5")
    sim.close_outputs()
    with h5py.File(tmp_path / "foreign.h5", "w") as f:
        f.create_dataset("temperature", data=np.arange(3.0))
    (tmp_path / "x.py").write_text("print('hello')\n")
    return tmp_path


def test_info_and_plot_say_what_a_file_is(files):
    m = one_line_error(floes_cmd("info", files / "good.toml"))
    assert "good.toml is a TOML case file (text), not an HDF5 file" in m
    assert "floes info reads a floes output, checkpoint or prepared case" in m
    assert "floes run" in m
    m = one_line_error(floes_cmd("info", files / "x.py"))
    assert "a Python script" in m and "h5py" not in m and "signature" not in m
    m = one_line_error(floes_cmd("plot", files / "ck.h5", "-o", files / "f.png"))
    assert "is a floes checkpoint" in m and "--restart" in m and "not an output" in m
    m = one_line_error(floes_cmd("plot", files / "good.toml", "-o", files / "f.png"))
    assert "TOML case file" in m
    r = floes_cmd("info", files / "foreign.h5")
    assert r.returncode == 0
    assert "not a floes file: an HDF5 file not written by floes" in r.stdout
    assert "floes hdf5" not in r.stdout and "temperature" in r.stdout
    m = one_line_error(floes_cmd("info", files))
    assert "is a folder" in m


# ----------------------------------------------------------------------------- item 13
def test_plot_without_a_suffix_writes_png_and_says_so(files):
    r = floes_cmd("plot", files / "out.h5", "-o", files / "noext")
    assert r.returncode == 0, r.stderr
    assert (files / "noext.png").exists() and not (files / "noext").exists()
    assert r.stdout.strip() == f"floes plot: wrote {files / 'noext.png'}"
    m = one_line_error(floes_cmd("plot", files / "out.h5", "-o", files / "f.xyz"))
    assert "'.xyz' is not allowed" in m and ".png" in m


def test_plot_refuses_a_time_past_the_frames(files):
    m = one_line_error(floes_cmd("plot", files / "out.h5", "--time", "1e6", "-o", files / "f.png"))
    assert "time = 1e+06 s is not allowed" in m and "[0, 0.2] s" in m
    assert not (files / "f.png").exists()
    r = floes_cmd("plot", files / "out.h5", "--time", "0.1", "-o", files / "f.png")
    assert r.returncode == 0 and (files / "f.png").exists()


def test_plot_help_explains_every_argument():
    r = floes_cmd("plot", "--help")
    assert r.returncode == 0
    text = " ".join(r.stdout.split())
    assert "path the output (.h5" in text
    assert "(default: snapshot)" in text and "(default: the last frame)" in text
    assert "without one: PNG" in text


def test_info_prints_matrices_on_one_line(files):
    r = floes_cmd("info", files / "out.h5")
    assert r.returncode == 0, r.stderr
    stress = [ln for ln in r.stdout.splitlines() if ln.strip().startswith("stress ")]
    assert stress, r.stdout
    assert re.search(r"last \[\[[^\[\]]+\], \[[^\[\]]+\]\]$", stress[0]), stress[0]


def test_figures_single_floe_colour_bar_and_counts(files):
    from floes.plot import figure

    # two unbonded grains: each its own floe, so no colour scale to read, and "2 floes"
    fig = figure(files / "out.h5", "snapshot")
    assert len(fig.axes) == 1  # no colour bar
    assert "2 floes, 0 bonds" in fig.axes[0].get_title()
    # one grain: "1 floe", "1 bond" never "1 floes"
    s = floes.Simulation(dt=1e-5, contact=floes.Linear(stiffness=1e6))
    s.add_grains([[0.0, 0.0], [2.0, 0.0]], [1.0, 1.0], 1.0, floes.Material())
    s.bond_neighbours(max_gap=0.1, bond_type=floes.BondType())
    s.add_output(files / "one.h5", every=1)
    s.run(steps=1)
    s.close_outputs()
    fig = figure(files / "one.h5", "snapshot")
    assert "1 floe, 1 bond" in fig.axes[0].get_title()
    assert len(fig.axes) == 2  # a floe of 2 grains: the colour bar is back
    # the stress figure's labels lie inside the figure
    fig = figure(files / "out.h5", "stress")
    fig.canvas.draw()
    box = fig.bbox
    for ax in fig.axes:
        for label in (ax.yaxis.label, ax.xaxis.label):
            if label.get_text():
                b = label.get_window_extent()
                assert b.x0 >= box.x0 - 0.5 and b.y0 >= box.y0 - 0.5, label.get_text()
                assert b.x1 <= box.x1 + 0.5 and b.y1 <= box.y1 + 0.5, label.get_text()


def test_to_toml_reads_like_a_hand_written_case(tmp_path):
    root = Path(__file__).resolve().parents[2] / "examples"
    for path in sorted(root.glob("*.toml")):
        case = floes.Case.from_toml(path)
        text = case.to_toml()
        assert floes.Case.from_toml_string(text, base_dir=path.parent) == case, path
        heads = [ln for ln in text.splitlines() if ln.startswith("[")]
        order = ["simulation", "box", "materials", "walls", "grains", "bond_types", "add_bonds",
                 "bond_neighbours", "schedule_bonding", "prescribe_motion", "forcing", "run",
                 "output", "checkpoint"]
        top = [h.strip("[]").split(".")[0] for h in heads]
        ranks = [order.index(t) for t in top]
        assert ranks == sorted(ranks), (path, top)
        assert not re.search(r"= \[\s*$", text, re.M), text  # no array spread over lines
    text = floes.Case.from_toml_string(
        '[simulation]\ndt = 1e-3\ncontact = {law = "linear", stiffness = 1e6}\n[materials.ice]\n'
        '[[grains]]\nmaterial = "ice"\nthickness = 1.0\nposition = [[0.0, 0.0], [3.0, 0.0]]\n'
        "radius = [1.0, 1.0]\n[run]\nsteps = 10\n").to_toml()
    assert "position = [[0.0, 0.0], [3.0, 0.0]]" in text
    assert 'contact = {law = "linear", stiffness = 1000000.0}' in text
    assert "[materials.ice]" in text
