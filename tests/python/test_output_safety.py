"""Outputs that survive what goes wrong (docs/output.md, docs/cli.md): a full disk or a file-size
limit stops a run with one message and a readable output; Ctrl-C and the printed resume command
continue the same output without a gap; run() returns with its frames on disk; outputs never
replace an input or an existing file unasked; a run that cannot start makes no file."""

from __future__ import annotations

import os
import shlex
import signal
import subprocess
import sys
from pathlib import Path

import floes
import h5py
import numpy as np
import pytest
from cli_tools import floes_cmd

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
TIMEOUT = 240  # [s] for the runs started here directly


def tension_case(tmp_path: Path, time: float = 1.5, every: int = 100, checkpoint: int = 1000):
    text = (EXAMPLES / "tension.toml").read_text()
    text = text.replace("time = 1.5 ", f"time = {time} ").replace(
        "every = 100 ", f"every = {every} "
    )
    text = text.replace("[checkpoint]\nevery = 1000", f"[checkpoint]\nevery = {checkpoint}")
    path = tmp_path / "tension.toml"
    path.write_text(text)
    return path


# ----------------------------------------------------------------------------- full disk
@pytest.mark.parametrize("limit_kib", [60, 600])
def test_a_full_disk_stops_the_run_with_one_message_and_a_readable_output(tmp_path, limit_kib):
    case = tension_case(tmp_path)
    p = floes_cmd("run", case, "-o", "out.h5", "--quiet", cwd=tmp_path, limit_bytes=limit_kib << 10)
    assert p.returncode == 1, (p.returncode, p.stderr[-3000:])  # the run failed, no crash
    err = p.stderr.strip().splitlines()
    assert len(err) == 1, p.stderr[-3000:]  # one message, no traceback flood
    msg = err[0]
    assert "out.h5" in msg and "failed" in msg and "File too large" in msg
    out = tmp_path / "out.h5"
    if limit_kib == 60:  # not even the header fits: no half-made file is left behind
        assert "holds no complete frame" in msg
        assert not out.exists() and not list(tmp_path.glob(".out.h5.*.tmp"))
        return
    assert "holds frames 0.." in msg and "the last checkpoint is" in msg
    traj = floes.load(out)
    k = traj.n_frames
    assert f"holds frames 0..{k - 1} " in msg and k >= 3
    assert list(traj.step) == list(range(0, 100 * k, 100))
    for name, v in traj.observables.items():
        assert len(v) == k, name
    info = floes_cmd("info", out, cwd=tmp_path, check=0)  # floes's own tools read it
    assert f"frames {k}" in info.stdout
    with h5py.File(out, "r", swmr=True) as f:
        assert f["particles/ice/position/value"].shape[0] >= k
    # once there is room: the resume command of the message continues the same file
    resume = msg.split("Resume, once there is room, with: ")[1]
    cmd = shlex.split(resume)
    assert cmd[:2] == ["floes", "run"]
    floes_cmd(*cmd[1:], "--quiet", cwd=tmp_path, check=0)
    floes_cmd("run", case, "-o", "ref.h5", "--quiet", cwd=tmp_path, check=0)
    a, b = floes.load(out), floes.load(tmp_path / "ref.h5")
    assert np.array_equal(a.step, b.step)
    assert np.array_equal(a.position[:], b.position[:])
    assert np.array_equal(a.observables["broken_fraction"], b.observables["broken_fraction"])
    assert np.array_equal(a.failures["time"], b.failures["time"])


def test_a_full_disk_in_the_python_api_raises_output_error(tmp_path):
    """run() raises floes.OutputError naming the file and frame; the frames before stay."""
    script = tmp_path / "api.py"
    script.write_text(
        f"""
import resource, floes
sim = floes.Case.from_toml({str(tension_case(tmp_path))!r}).build()
resource.setrlimit(resource.RLIMIT_FSIZE, (400 << 10, 400 << 10))
sim.add_output({str(tmp_path / "o.h5")!r}, every=100)
try:
    sim.run(steps=3000)
except floes.OutputError as e:
    print("OutputError:", e)
sim.close_outputs()  # already reported: quiet
print("step", sim.step)
"""
    )
    p = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, timeout=TIMEOUT
    )
    assert p.returncode == 0, p.stderr[-3000:]
    assert p.stderr == "", p.stderr[-3000:]  # nothing from h5py's destructors
    line = [x for x in p.stdout.splitlines() if x.startswith("OutputError:")][0]
    k = floes.load(tmp_path / "o.h5").n_frames
    assert f"writing frame {k} (step {100 * k}," in line
    assert f"holds frames 0..{k - 1}" in line and "no periodic checkpoint" in line


# ----------------------------------------------------------------------------- Ctrl-C and resume
def test_ctrl_c_then_the_printed_command_continues_the_same_output(tmp_path):
    case = tension_case(tmp_path, time=3.0, every=50, checkpoint=100000)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    p = subprocess.Popen(
        [sys.executable, "-m", "floes.cli", "run", str(case), "-o", "sub/out.h5"],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        import select

        ready, _, _ = select.select([p.stdout], [], [], TIMEOUT)
        assert ready
        assert p.stdout.readline().startswith("progress:")  # running; interrupt it
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=TIMEOUT)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait(timeout=30)
    assert p.returncode == 130, err
    resume = err.strip().splitlines()[-1].split("Resume with: ")[1]
    cmd = shlex.split(resume)
    assert cmd[:2] == ["floes", "run"] and "-o" not in cmd
    part = floes.load(tmp_path / "sub/out.h5")
    assert 0 < part.step[-1] < 6000
    floes_cmd(*cmd[1:], "--quiet", cwd=tmp_path, check=0)
    assert not (tmp_path / "tension.h5").exists()  # no new file beside the case
    floes_cmd("run", case, "-o", "ref.h5", "--quiet", cwd=tmp_path, check=0)
    a, b = floes.load(tmp_path / "sub/out.h5"), floes.load(tmp_path / "ref.h5")
    assert list(a.step) == list(range(0, 6001, 50))  # no gap, no duplicate
    assert np.array_equal(a.position[:], b.position[:])
    assert np.array_equal(a.velocity[-1], b.velocity[-1])
    for name in b.observables:
        assert np.array_equal(a.observables[name], b.observables[name]), name


# ----------------------------------------------------------------------------- run() and readers
def test_run_returns_with_every_frame_complete_for_another_reader(tmp_path):
    sim = floes.Case.from_toml(tension_case(tmp_path)).build()
    path = tmp_path / "o.h5"
    sim.add_output(path, every=200)
    sim.run(steps=2000)
    with h5py.File(path, "r", swmr=True) as f:  # another reader, the writer still open
        lengths = set()

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and name.rsplit("/", 1)[-1] in (
                "value",
                "step",
                "time",
            ):
                lengths.add(obj.shape[0])

        f["particles"].visititems(visit)
        f["observables"].visititems(visit)
        assert lengths == {11}
        assert list(f["particles/ice/position/step"][()]) == list(range(0, 2001, 200))
        assert list(f["floes/committed"][()])[0] == 11
    sim.close_outputs()


# ----------------------------------------------------------------------------- inputs and paths
def test_an_output_never_replaces_its_input_or_an_existing_file(tmp_path):
    case = tension_case(tmp_path, time=0.05, checkpoint=50)
    text = case.read_text()
    for args in (
        ("run", case, "-o", case),
        ("prepare", case, "-o", case),
    ):
        p = floes_cmd(*args, cwd=tmp_path, check=2)
        assert "is the case file" in p.stderr
        assert case.read_text() == text
    floes_cmd("run", case, "-o", "o.h5", "--quiet", cwd=tmp_path, check=0)
    before = (tmp_path / "o.h5").read_bytes()
    p = floes_cmd("run", case, "-o", "o.h5", cwd=tmp_path, check=2)
    assert "exists" in p.stderr and "--overwrite" in p.stderr
    assert (tmp_path / "o.h5").read_bytes() == before
    floes_cmd("run", case, "-o", "o.h5", "--overwrite", "--quiet", cwd=tmp_path, check=0)
    p = floes_cmd("export", "o.h5", "--vtk", "o.h5", cwd=tmp_path, check=2)
    assert "would destroy it" in p.stderr
    # a restart never writes over the checkpoint's output unasked with -o pointing at it
    ck = tmp_path / "o.ckpt.h5"
    assert ck.exists()
    p = floes_cmd("run", case, "--restart", ck, "-o", ck, cwd=tmp_path, check=2)
    assert "the checkpoint to restart from" in p.stderr
    # the API
    sim = floes.Case.from_toml(case).build()
    with pytest.raises(floes.ParameterError, match="exists; give overwrite=True"):
        sim.add_output(tmp_path / "o.h5", every=10)
    sim.add_output(tmp_path / "o.h5", every=10, overwrite=True)


def test_folders_as_paths_are_refused_before_running(tmp_path):
    case = tension_case(tmp_path, time=0.05)
    (tmp_path / "d").mkdir()
    p = floes_cmd("run", case, "-o", "d", cwd=tmp_path, check=2)
    assert "output (-o or output.path) = 'd' is a folder" in p.stderr
    text = case.read_text().replace("[checkpoint]\n", '[checkpoint]\npath = "d"\n')
    case.write_text(text)
    p = floes_cmd("run", case, "-o", "x.h5", cwd=tmp_path, check=2)
    assert "checkpoint.path" in p.stderr and "is a folder" in p.stderr
    assert not (tmp_path / "x.h5").exists() and not (tmp_path / "x.log").exists()
    sim = floes.Case.from_toml(case).build()
    with pytest.raises(floes.ParameterError, match="is a folder"):
        sim.add_checkpoint(tmp_path / "d", every=10)
    with pytest.raises(floes.ParameterError, match="is a folder"):
        sim.add_output(tmp_path / "d", every=10)


def test_a_run_that_cannot_start_makes_no_file(tmp_path):
    case = tension_case(tmp_path, time=0.05)
    text = case.read_text().replace("dt = 5e-4 ", "dt = 5e-2 ")
    case.write_text(text)
    p = floes_cmd("run", case, "-o", "o.h5", cwd=tmp_path, check=1)
    assert "stable time step" in p.stderr
    assert sorted(x.name for x in tmp_path.iterdir()) == ["tension.toml"]
    # the API: the output is not made when run() refuses to start
    sim = floes.Simulation(dt=1.0)
    sim.add_grains(position=[[0.0, 0.0], [30.0, 0.0]], radius=10.0, thickness=1.0, material=floes.Material())
    sim.add_output(tmp_path / "api.h5", every=1)
    with pytest.raises(floes.StabilityError):
        sim.run(steps=5)
    assert not (tmp_path / "api.h5").exists()


# ----------------------------------------------------------------------------- run lengths
def test_a_run_time_shorter_than_half_a_step_is_refused(tmp_path):
    sim = floes.Simulation(dt=1e-3)
    sim.add_grains(position=[[0.0, 0.0]], radius=10.0, thickness=1.0, material=floes.Material())
    with pytest.raises(floes.ParameterError, match=r"time = 0.0003 s .*dt = 0.001 s"):
        sim.run(time=0.0003)
    assert sim.step == 0
    sim.run(time=0.0)  # nothing to do, said exactly
    sim.run(time=0.0006)  # round(0.6) = 1 step
    assert sim.step == 1


def test_an_interval_between_steps_is_refused_and_a_whole_one_is_regular(tmp_path):
    sim = floes.Simulation(dt=1e-3)
    sim.add_grains(position=[[0.0, 0.0]], radius=10.0, thickness=1.0, material=floes.Material())
    with pytest.raises(floes.ParameterError, match=r"interval = 0.0015 s .* 0.001 or 0.002 s"):
        sim.add_output(tmp_path / "a.h5", interval=0.0015)
    w = sim.add_output(tmp_path / "b.h5", interval=0.003)
    sim.run(steps=20)
    sim.close_outputs()
    assert w.frames_written == 7
    assert list(floes.load(tmp_path / "b.h5").step) == list(range(0, 19, 3))


def test_a_failed_checkpoint_write_keeps_the_previous_checkpoint(tmp_path, monkeypatch):
    import floes.io.checkpoint as ckmod

    sim = floes.Case.from_toml(tension_case(tmp_path)).build()
    path = tmp_path / "c.h5"
    sim.run(steps=10)
    sim.checkpoint(path)
    before = path.read_bytes()
    sim.run(steps=10)
    real = ckmod.h5py.File

    def full_disk(name, mode="r", **kw):
        f = real(name, mode, **kw)
        if mode == "w":
            f.close()
            raise OSError(28, "No space left on device")
        return f

    monkeypatch.setattr(ckmod.h5py, "File", full_disk)
    with pytest.raises(floes.OutputError, match=r"c.h5: writing the state at step 20 .* No space"):
        sim.checkpoint(path)
    monkeypatch.undo()
    assert path.read_bytes() == before and not list(tmp_path.glob(".c.h5.*.tmp"))
    assert floes.Simulation.restore(path).step == 10


def test_tables_read_by_attribute_and_key_one_class_everywhere(tmp_path):
    from test_io import bonded_sim

    sim = bonded_sim()
    sim.add_output(tmp_path / "o.h5", every=50)
    sim.run(steps=200)
    sim.close_outputs()
    assert len(sim.failures) > 0
    traj = floes.load(tmp_path / "o.h5")
    tables = [sim.bonds, sim.failures, sim.contacts(), traj.bonds, traj.failures, traj.bonds_at(-1)]
    assert all(type(t) is floes.Table for t in tables)
    b = sim.bonds
    assert b.normal_force is b["normal_force"] and len(b.normal_force) == len(b)
    assert np.array_equal(sim.failures.time, traj.failures.time)
    assert np.array_equal(traj.bonds.failure_mode, traj.bonds["failure_mode"])
    with pytest.raises(AttributeError, match="no column 'nonsense'; its columns are i, j"):
        b.nonsense
    pd = pytest.importorskip("pandas")
    df = sim.failures.to_pandas()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == sim.failures.columns
    assert np.array_equal(df["time"].to_numpy(), sim.failures.time)
