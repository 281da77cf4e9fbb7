"""The `floes` command line (progress, summary, log, Ctrl-C checkpoint and restart, info, plot,
export, prepare) and the standalone floes-sim (bitwise the same as `floes run`)."""

from __future__ import annotations

import os
import queue
import re
import select
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import floes
import h5py
import numpy as np
import pytest
from cli_tools import ENV, floes_cmd, floes_sim
from floes import cli

ROOT = Path(__file__).resolve().parents[2]
TENSION = ROOT / "examples" / "tension.toml"
WAIT = 120  # [s] the most any read of a child process may wait


@pytest.fixture(autouse=True)
def one_thread(threads):
    threads.set(1)


def readline_within(stream, timeout: float) -> str:
    """One line from a child's pipe, or AssertionError after `timeout` seconds."""
    box: queue.Queue = queue.Queue()
    threading.Thread(target=lambda: box.put(stream.readline()), daemon=True).start()
    try:
        return box.get(timeout=timeout)
    except queue.Empty:
        raise AssertionError(f"no line from the child process within {timeout:g} s") from None


def same_outputs(a: Path, b: Path) -> None:
    ta, tb = floes.load(a), floes.load(b)
    assert list(ta.step) == list(tb.step)
    assert np.array_equal(ta.time, tb.time)
    assert ta.fields == tb.fields
    for name in ta.fields:
        assert np.array_equal(getattr(ta, name)[:], getattr(tb, name)[:]), name
    for name in ta.bonds:
        assert np.array_equal(ta.bonds[name], tb.bonds[name], equal_nan=True), name
    for name in ta.failures:
        assert np.array_equal(ta.failures[name], tb.failures[name]), name
    assert ta.observables.keys() == tb.observables.keys()
    for name in ta.observables:
        assert np.allclose(
            ta.observables[name],
            tb.observables[name],
            rtol=1e-12,
            atol=1e-12 * float(np.abs(ta.observables[name]).max() or 1.0),
        ), name


@pytest.fixture(scope="module")
def tension_run(tmp_path_factory):
    """examples/tension.toml run in-process once: (output, checkpoint)."""
    d = tmp_path_factory.mktemp("tension")
    assert cli.main(["run", str(TENSION), "-o", str(d / "t.h5"), "--quiet"]) == 0
    return d / "t.h5", d / "t.ckpt.h5"


# ----------------------------------------------------------------------------- floes run
def test_run_prints_progress_summary_and_logs(tmp_path):
    out = tmp_path / "t.h5"
    r = floes_cmd("run", TENSION, "-o", out, "--threads", "1")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    prog = [x for x in lines if x.startswith("progress:")]
    pat = re.compile(
        r"progress: step (\d+)/3000 \((\d+) %\)  t = [\d.e+-]+ / 1\.5 s  ETA \d\d:\d\d  "
        r"[\d.e+-]+ grain-steps/s"
    )
    assert len(prog) >= 5 and all(pat.fullmatch(x) for x in prog), prog
    steps = [int(pat.fullmatch(x).group(1)) for x in prog]
    assert steps == sorted(steps) and steps[-1] == 3000
    assert re.search(
        r"^floes run: done: 3000 steps \(1\.5 s simulated, t = 1\.5 s\) in [\d.]+ s wall, "
        r"[\d.e+]+ grain-steps/s, 1 threads$",
        r.stdout,
        re.M,
    ), r.stdout
    assert re.search(
        r"^  grains 164, bonds \d+ intact of 340 \(broken \d+: \d+ tension, \d+ compression, "
        r"\d+ shear\), contacts \d+$",
        r.stdout,
        re.M,
    ), r.stdout
    assert f"  output {out}: 31 frames; log {tmp_path / 't.log'}" in lines
    log = (tmp_path / "t.log").read_text()
    assert "INFO floes" in log and "progress: step 3000/3000" in log and "floes run: done" in log
    assert floes.load(out).n_frames == 31
    assert (tmp_path / "t.ckpt.h5").exists()  # [checkpoint] every = 1000
    q = floes_cmd("run", TENSION, "-o", tmp_path / "q.h5", "--quiet")
    assert q.returncode == 0 and q.stdout == "" and q.stderr == ""
    assert "floes run: done" in (tmp_path / "q.log").read_text()


def test_run_on_a_terminal_shows_a_progress_bar(tmp_path):
    """On a terminal (a pseudo-terminal here) the progress is a rich bar: simulated time, ETA and
    grain-steps per second."""
    import pty

    master, slave = pty.openpty()
    p = subprocess.Popen(
        [sys.executable, "-m", "floes.cli", "run", str(TENSION), "-o", str(tmp_path / "t.h5")],
        stdout=slave,
        stderr=slave,
        env=dict(ENV, COLUMNS="120", TERM="xterm"),
    )
    os.close(slave)
    chunks = []
    deadline = time.monotonic() + WAIT
    try:
        while True:
            left = deadline - time.monotonic()
            assert left > 0, f"the run did not close its terminal within {WAIT} s"
            ready, _, _ = select.select([master], [], [], left)
            if not ready:
                continue
            try:
                data = os.read(master, 65536)
            except OSError:  # EIO: the child closed the terminal
                break
            if not data:
                break
            chunks.append(data)
        assert p.wait(timeout=WAIT) == 0
    finally:
        os.close(master)
        if p.poll() is None:
            p.kill()
            p.wait(timeout=WAIT)
    text = re.sub(r"\x1b\[[0-9;?]*[A-Za-z]", "", b"".join(chunks).decode("utf-8", "replace"))
    frames = [x for x in re.split(r"[\r\n]+", text) if x.startswith("floes run ")]
    assert frames, text
    assert re.search(
        r"floes run .*t = 1\.5 / 1\.5 s ETA 0:00:00 [\d.e+]+ grain-steps/s", frames[-1]
    ), frames[-1]
    assert "━" in frames[-1]
    assert "progress: step" not in text, "no plain progress lines on a terminal"
    assert "floes run: done: 3000 steps" in text


def test_run_reports_bad_input(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(TENSION.read_text().replace("dt = 5e-4", "dt = -5e-4"))
    r = floes_cmd("run", bad, "-o", tmp_path / "o.h5")
    assert r.returncode == 2
    assert (
        f"floes run: error: {bad}: simulation.dt = -0.0005 s is not allowed; it must lie in (0, inf) s"
        in r.stderr
    )
    r = floes_cmd("run", tmp_path / "missing.toml")
    assert r.returncode == 2 and "cannot read the case file" in r.stderr
    r = floes_cmd("run")
    assert r.returncode == 2 and "give a case file" in r.stderr
    r = floes_cmd("run", TENSION, "--threads", "0")
    assert r.returncode == 2 and "argument --threads: 0 is not allowed; it must be >= 1" in r.stderr
    unstable = tmp_path / "unstable.toml"
    unstable.write_text(TENSION.read_text().replace("dt = 5e-4", "dt = 5e-2"))
    r = floes_cmd("run", unstable, "-o", tmp_path / "u.h5", "--quiet")
    assert r.returncode == 1 and "exceeds the stable time step" in r.stderr
    # refused before any file is made: no output, log or checkpoint of a run that never started
    assert not any((tmp_path / f"u{x}").exists() for x in (".h5", ".log", ".ckpt.h5"))


def test_ctrl_c_writes_a_checkpoint_and_the_run_resumes_bitwise(tmp_path):
    case = tmp_path / "long.toml"
    case.write_text(
        TENSION.read_text()
        .replace("time = 1.5", "time = 5.0")
        .replace("every = 1000", "every = 100000")
    )
    out, ckpt = tmp_path / "o.h5", tmp_path / "o.ckpt.h5"
    p = subprocess.Popen(
        [sys.executable, "-m", "floes.cli", "run", str(case), "-o", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
    )
    try:
        first = readline_within(p.stdout, WAIT)
        assert first.startswith("progress:"), first
        p.send_signal(signal.SIGINT)
        stdout, stderr = p.communicate(timeout=WAIT)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate(timeout=WAIT)
    assert p.returncode == 130, stderr
    m = re.search(
        r"floes run: interrupted at step (\d+) \(t = [\d.e+-]+ s\); checkpoint written to (\S+); "
        r"output (\S+) closed\. Resume with: floes run (\S+) --restart (\S+)",
        stderr,
    )
    assert m, stderr
    step = int(m.group(1))
    assert 0 < step < 10000 and Path(m.group(2)) == ckpt and Path(m.group(5)) == ckpt
    assert "floes run: done" not in stdout
    with h5py.File(out, "r") as f:  # closed cleanly: opens without SWMR
        frames = f["particles/ice/position/step"][()]
    assert frames[-1] <= step
    assert floes.io.Checkpoint(ckpt).step == step
    r = floes_cmd("run", case, "-o", out, "--restart", ckpt, "--quiet")
    assert r.returncode == 0, r.stderr
    ref = tmp_path / "ref.h5"
    assert cli.main(["run", str(case), "-o", str(ref), "--quiet"]) == 0
    same_outputs(out, ref)
    assert list(floes.load(out).step) == list(range(0, 10001, 100))
    assert "restarted from" in (tmp_path / "o.log").read_text()


def test_restart_takes_the_case_from_the_checkpoint(tmp_path, tension_run):
    out, _ = tension_run
    case = floes.Case.from_toml(TENSION)
    sim = case.build()
    sim.add_output(tmp_path / "o.h5", every=100, stress="all")
    sim.run(steps=1300)  # during the bond failures
    sim.checkpoint(tmp_path / "ck.h5")
    sim.close_outputs()
    r = floes_cmd("run", "--restart", tmp_path / "ck.h5", "-o", tmp_path / "o.h5", "--quiet")
    assert r.returncode == 0, r.stderr
    same_outputs(tmp_path / "o.h5", out)
    other = tmp_path / "other.toml"
    other.write_text(
        TENSION.read_text().replace("tensile_strength = 1e5", "tensile_strength = 2e5")
    )
    r = floes_cmd("run", other, "--restart", tmp_path / "ck.h5", "-o", tmp_path / "x.h5")
    assert r.returncode == 2 and "the checkpoint was made from a different case" in r.stderr
    r = floes_cmd("run", TENSION.parent / "shear.toml", "--restart", out, "-o", tmp_path / "y.h5")
    assert r.returncode == 2 and "not a floes checkpoint" in r.stderr


# ----------------------------------------------------------------------------- info, plot, export
def test_info(tmp_path, tension_run):
    out, ckpt = tension_run
    r = floes_cmd("info", out)
    assert r.returncode == 0, r.stderr
    for text in (
        f"{out}: floes output",
        "grains 164; box unbounded",
        "frames 31: steps 0 .. 3000, t = 0 .. 1.5 s",
        "per-grain series: position, velocity, omega, tilt, stress",
        "bonds 340 made",
        "broken_fraction [1]: last",
        "reaction_force/top [N]: last",
        "case: TOML in parameters/case_toml",
    ):
        assert text in r.stdout, (text, r.stdout)
    r = floes_cmd("info", ckpt)
    assert (
        r.returncode == 0 and "floes checkpoint" in r.stdout and "step 3000, t = 1.5 s" in r.stdout
    )
    assert cli.main(["prepare", str(TENSION), "-o", str(tmp_path / "c.h5")]) == 0
    r = floes_cmd("info", tmp_path / "c.h5")
    assert r.returncode == 0 and "floes prepared-case" in r.stdout and "run 3000 steps" in r.stdout
    r = floes_cmd("info", tmp_path / "none.h5")
    assert r.returncode == 2 and "no such file" in r.stderr


@pytest.mark.parametrize("what", ["snapshot", "stress", "broken", "fsd"])
def test_plot(tmp_path, tension_run, what, monkeypatch):
    """Each kind of figure draws the output's data of the frame asked for: the figure that
    `floes plot` saves is caught and its artists compared with the output read back."""
    import matplotlib.figure
    import matplotlib.image
    from matplotlib.collections import EllipseCollection, LineCollection

    saved = []
    real_savefig = matplotlib.figure.Figure.savefig

    def catch(fig, *args, **kw):
        saved.append(fig)
        return real_savefig(fig, *args, **kw)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", catch)
    out, _ = tension_run
    fig = tmp_path / f"{what}.png"
    assert cli.main(["plot", str(out), "--what", what, "--time", "0.7", "-o", str(fig)]) == 0
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    img = matplotlib.image.imread(fig)
    assert img.shape[0] > 200 and img.shape[1] > 200
    assert img[..., :3].std() > 0.05, "the figure is not blank"
    assert len(saved) == 1
    axes = saved[0].axes
    traj = floes.load(out)
    k = int(np.argmin(np.abs(traj.time - 0.7)))
    assert traj.time[k] == pytest.approx(0.7, abs=0.03)  # frames every 0.05 s
    if what == "snapshot":
        ax = axes[0]
        disks = [c for c in ax.collections if isinstance(c, EllipseCollection)]
        lines = [c for c in ax.collections if isinstance(c, LineCollection)]
        assert len(disks) == 1 and len(lines) == 1
        np.testing.assert_allclose(disks[0].get_offsets(), traj.position[k])
        fl = traj.floes_at(k)
        np.testing.assert_array_equal(disks[0].get_array(), fl.sizes[fl.labels])
        assert len(lines[0].get_segments()) == len(traj.bonds_at(k)) > 0
        assert ax.get_title().startswith(f"t = {traj.time[k]:g} s: {fl.n_floes} floe")
    elif what == "stress":
        s = traj.observables["stress"]
        curves = {ln.get_label(): ln for ln in axes[0].get_lines()}
        for (i, j), name in (((0, 0), "xx"), ((1, 1), "yy"), ((0, 1), "xy")):
            np.testing.assert_allclose(curves[f"σ_{name}"].get_xdata(), traj.time)
            np.testing.assert_allclose(curves[f"σ_{name}"].get_ydata(), s[:, i, j] / 1e3)
        assert np.abs(s[:, 1, 1]).max() > 0  # the tension test loads the sample along y
        assert len(axes) >= 2  # the reaction force of the prescribed groups
        rf = traj.observables["reaction_force/top"]
        ys = [ln.get_ydata() for ln in axes[1].get_lines()]
        assert any(np.allclose(y, rf[:, 1] / 1e3) for y in ys)
    elif what == "broken":
        got = [ln.get_ydata() for ax in axes for ln in ax.get_lines()]
        bf = traj.observables["broken_fraction"]
        assert bf[-1] > 0  # bonds broke in the run
        assert any(np.allclose(y, bf) for y in got)
        assert any(np.allclose(y, traj.observables["breaking_rate"]) for y in got)
    else:  # fsd: rank-order of the floe areas at the frame
        (ln,) = axes[0].get_lines()
        areas = np.sort(traj.floes_at(k).areas)[::-1]
        np.testing.assert_allclose(ln.get_xdata(), areas)
        np.testing.assert_array_equal(ln.get_ydata(), np.arange(1, len(areas) + 1))
        assert axes[0].get_xscale() == "log" and axes[0].get_yscale() == "log"


def test_plot_and_export_errors(tmp_path, tension_run):
    out, _ = tension_run
    r = floes_cmd("plot", out, "--what", "pressure", "-o", tmp_path / "x.png")
    assert r.returncode == 2 and "invalid choice: 'pressure'" in r.stderr
    sim = floes.Case.from_toml(TENSION).build()
    sim.add_output(tmp_path / "noobs.h5", every=10, observables=False, fields=("velocity",))
    sim.run(steps=10)
    sim.close_outputs()
    assert (
        cli.main(
            ["plot", str(tmp_path / "noobs.h5"), "--what", "stress", "-o", str(tmp_path / "x.png")]
        )
        == 2
    )
    assert cli.main(["export", str(tmp_path / "noobs.h5"), "--vtk", str(tmp_path / "v")]) == 2


def test_export(tmp_path, tension_run):
    vtk = pytest.importorskip("vtk")
    out, _ = tension_run
    r = floes_cmd("export", out, "--vtk", tmp_path / "vtk")
    assert r.returncode == 0, r.stderr
    pvd = tmp_path / "vtk" / "t.pvd"
    assert pvd.exists() and len(list((tmp_path / "vtk").glob("t_*.vtp"))) == 31
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(tmp_path / "vtk" / "t_000030.vtp"))
    reader.Update()
    poly = reader.GetOutput()
    traj = floes.load(out)
    assert poly.GetNumberOfPoints() == 164 and poly.GetNumberOfLines() == len(traj.bonds_at(30))


# ----------------------------------------------------------------------------- floes-sim
FORCED = """
[simulation]
dt = 5e-4
seed = 2
contact = "hertz"
[materials.ice]
[materials.rock]
young = 2e10
[[walls]]
start = [-10.0, -50.0]
end = [-10.0, 300.0]
material = "rock"
velocity = [0.5, 0.0]
[[grains]]
material = "ice"
thickness = 1.5
velocity = [-0.2, 0.0]
[grains.dense_packing]
size = [300.0, 200.0]
radius = [8.0, 24.0]
seed = 5
[bond_types.ice]
tensile_strength = 5e4
thickness_spread = 0.3
relaxation_time = 0.2
[[bond_neighbours]]
max_gap = 1.0
bond_type = "ice"
[[schedule_bonding]]
max_gap = 0.5
bond_type = "ice"
every = 0.4
[[prescribe_motion]]
name = "held"
band = {axis = "y", below = 20.0}
omega = {start = 0.0, end = 0.02, t0 = 0.0, t1 = 1.0}
[forcing.drag]
skin_air = 1.7e-3
skin_water = 5.5e-3
form_air = 0.1
form_water = 0.1
[forcing]
wind = {grid = "wind.npz"}
current = [0.1, -0.05]
latitude = 75.0
[forcing.waves]
amplitude = [1.0, 0.3]
period = [8.0, 5.0]
direction = [0.3, -0.4]
ramp = 1.0
[run]
time = 1.5
[output]
interval = 0.07
fields = ["position", "velocity", "omega", "tilt", "angle", "force", "moment"]
stress = "contacts"
"""


@pytest.mark.parametrize("name", ["tension", "forced"])
def test_floes_sim_gives_the_same_run_as_floes_run(tmp_path, name, tension_run):
    exe = floes_sim()
    if exe is None:
        pytest.skip("floes-sim is not built here")
    if name == "tension":
        case, ref = TENSION, tension_run[0]
    else:
        x, y, t = np.linspace(-100, 500, 7), np.linspace(-100, 400, 6), np.array([0.0, 1.0, 2.0])
        u = 10 + np.sin(x)[None, None, :] + 0 * y[None, :, None] + t[:, None, None]
        np.savez(tmp_path / "wind.npz", x=x, y=y, t=t, u=u, v=-0.5 * u)
        case = tmp_path / "forced.toml"
        case.write_text(FORCED)
        ref = tmp_path / "py.h5"
        assert cli.main(["run", str(case), "-o", str(ref), "--quiet"]) == 0
    assert cli.main(["prepare", str(case), "-o", str(tmp_path / "case.h5")]) == 0
    r = subprocess.run(
        [exe, str(tmp_path / "case.h5"), "-o", str(tmp_path / "sim.h5"), "--threads", "1"],
        capture_output=True,
        text=True,
        env=ENV,
        timeout=WAIT,
    )
    if "built without the HDF5" in r.stderr:
        pytest.skip("floes-sim was built without HDF5")
    assert r.returncode == 0, r.stderr
    assert "floes-sim: done:" in r.stdout and re.search(r"^progress: step \d+/\d+", r.stdout, re.M)
    same_outputs(tmp_path / "sim.h5", ref)
    t = floes.load(tmp_path / "sim.h5")
    assert len(t.failures) > 0 and t.n_frames > 20
    with h5py.File(tmp_path / "sim.h5", "r") as f, h5py.File(ref, "r") as g:
        assert f["h5md/creator"].attrs["name"] == "floes-sim"
        assert f["parameters/case_toml"][()] == g["parameters/case_toml"][()]
        assert f["particles/ice/velocity/step"] == f["particles/ice/position/step"]
        assert f[f["connectivity/bonds"].attrs["particles_group"]].name == "/particles/ice"


def test_floes_sim_refuses_what_it_cannot_run(tmp_path):
    exe = floes_sim()
    if exe is None:
        pytest.skip("floes-sim is not built here")
    with h5py.File(tmp_path / "x.h5", "w") as f:
        f["a"] = 1
    r = subprocess.run(
        [exe, str(tmp_path / "x.h5"), "-o", str(tmp_path / "o.h5")], capture_output=True, text=True,
        timeout=WAIT,
    )
    assert r.returncode == 2
    assert ("not a prepared case of floes" in r.stderr) or ("built without the HDF5" in r.stderr)
    r = subprocess.run([exe, str(tmp_path / "x.h5")], capture_output=True, text=True, timeout=WAIT)
    assert r.returncode == 2
    r = subprocess.run(
        [exe, "--benchmark", "--grains", "500", "--steps", "5", "--threads", "1"],
        capture_output=True,
        text=True,
        timeout=WAIT,
    )
    assert r.returncode == 0 and "grain-steps/s" in r.stdout
    # a case floes-sim cannot run: a Python function as the wind
    sim = floes.Case.from_toml(TENSION).build()
    sim.set_drag(skin_air=1.7e-3, skin_water=5.5e-3, form_air=0.1, form_water=0.1)
    sim.set_wind(floes.fields.Function(lambda x, y, t: np.zeros((2, len(x)))))
    from floes.io.prepared import write_prepared

    with pytest.raises(floes.ParameterError, match="the wind is a Python function"):
        write_prepared(sim, floes.Case.from_toml(TENSION), tmp_path / "c.h5")
