"""floes-sim, the standalone executable, behaves as `floes run` (docs/cli.md "floes-sim",
docs/output.md "Kill safety and appending"): the same kill-safe output (the commit record, new
files under a temporary name), one message and a readable output after a failed write, paths
checked before anything, checkpoints and a log, Ctrl-C with a resume command that continues the
same output. Every test runs the real binary in a subprocess with a timeout."""

from __future__ import annotations

import re
import shlex
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import floes
import h5py
import numpy as np
import pytest
from cli_tools import ENV, WAIT, floes_sim, run_program
from floes import cli

ROOT = Path(__file__).resolve().parents[2]
TENSION = ROOT / "examples" / "tension.toml"


@pytest.fixture(scope="module")
def exe():
    path = floes_sim()
    if path is None:
        pytest.skip("floes-sim is not built here")
    r = subprocess.run(
        [path, "--version"], capture_output=True, text=True, timeout=WAIT, check=False
    )
    if (
        r.returncode != 0
        or "--restart"
        not in subprocess.run(
            [path, "--help"], capture_output=True, text=True, timeout=WAIT, check=False
        ).stdout
    ):
        pytest.skip("this floes-sim predates the behaviour tested here")
    probe = subprocess.run(
        [path, str(TENSION), "-o", "/nonexistent/x.h5"],
        capture_output=True,
        text=True,
        timeout=WAIT,
        check=False,
    )
    if "built without the HDF5" in probe.stderr:
        pytest.skip("floes-sim was built without HDF5")
    return path


def sim_cmd(exe, *args, cwd, limit_bytes=None, check=None, env=None):
    """Runs floes-sim in a subprocess (with a timeout; optionally under a file-size limit)."""
    return run_program([exe, *args], cwd=cwd, env=env, limit_bytes=limit_bytes, check=check)


def case_file(
    tmp_path: Path, name="tension.toml", time=None, every=None, checkpoint=None, **replace
):
    """A variant of examples/tension.toml: [run] time, [output] every, [checkpoint] body."""
    text = TENSION.read_text()
    if time is not None:
        text = text.replace("time = 1.5 ", f"time = {time} ")
    if every is not None:
        text = text.replace("every = 100 ", f"every = {every} ")
    if checkpoint is not None:
        text = text.replace("[checkpoint]\nevery = 1000", f"[checkpoint]\n{checkpoint}")
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new)
    path = tmp_path / name
    path.write_text(text)
    return path


def prepare(case: Path, out: Path) -> Path:
    assert cli.main(["prepare", str(case), "-o", str(out)]) == 0
    return out


def same_frames(a: Path, b: Path, n: int | None = None, exact: bool = True) -> None:
    """Two outputs hold the same frames (all of b's, or its first n), series and tables; the
    observables bitwise (`exact`), or to round-off (floes run sums the volume averages with
    NumPy, floes-sim in C++)."""
    ta, tb = floes.load(a), floes.load(b)
    n = tb.n_frames if n is None else n
    assert ta.n_frames == n
    assert np.array_equal(ta.step, tb.step[:n]) and np.array_equal(ta.time, tb.time[:n])
    assert ta.fields == tb.fields
    for name in ta.fields:
        assert np.array_equal(getattr(ta, name)[:], getattr(tb, name)[:n]), name
    assert ta.observables.keys() == tb.observables.keys()
    for name in ta.observables:
        x, y = ta.observables[name], tb.observables[name][:n]
        assert np.array_equal(x, y) if exact else np.allclose(x, y, rtol=1e-12, atol=1e-9), name
    if n == tb.n_frames:
        for name in tb.bonds:
            assert np.array_equal(ta.bonds[name], tb.bonds[name], equal_nan=True), name
        for name in tb.failures:
            assert np.array_equal(ta.failures[name], tb.failures[name]), name


@pytest.fixture(scope="module")
def tension(tmp_path_factory, exe):
    """The tension example prepared, run by floes-sim and by floes run."""
    d = tmp_path_factory.mktemp("tension")
    case = case_file(d)
    prepared = prepare(case, d / "case.h5")
    sim_cmd(exe, prepared, "-o", "sim.h5", "--threads", "1", cwd=d, check=0)
    assert cli.main(["run", str(case), "-o", str(d / "py.h5"), "--quiet"]) == 0
    return d, case, prepared


# ----------------------------------------------------------------------------- 1. the layout
def test_the_output_has_the_commit_record_and_equals_floes_run(tension):
    d, _, _ = tension
    with h5py.File(d / "sim.h5", "r") as f, h5py.File(d / "py.h5", "r") as g:  # closed cleanly
        rec, ref = f["floes/committed"], g["floes/committed"]
        assert rec.dtype == np.int64 and rec.shape == (3,)
        assert list(rec.attrs["columns"].astype(str)) == ["frames", "bond_rows", "failure_rows"]
        frames = f["particles/ice/position/step"].shape[0]
        assert list(rec[()]) == [
            frames,
            f["connectivity/bonds"].shape[0],
            f["connectivity/failures/time"].shape[0],
        ]
        assert list(rec[()]) == list(ref[()])  # the Python writer's record of the same run
        assert f["h5md/creator"].attrs["name"] == "floes-sim"
    same_frames(d / "sim.h5", d / "py.h5", exact=False)
    assert not list(d.glob(".sim.h5.*.tmp"))  # made under a temporary name, then renamed


KILL_CASE = dict(
    time=0.3,
    every=200,
    checkpoint="",
    **{
        "tensile_strength = 1e5 ": "tensile_strength = 1.5e4 ",
        'stress = "all"': 'fields = ["position", "velocity"]',
    },
)


def test_a_stop_before_any_write_operation_leaves_complete_frames_only(tmp_path, exe):
    """floes-sim dies (as by SIGKILL) before its N-th write operation, for the N over four frames
    with failures between them (every one up to the second frame, then around each commit): the file holds 0..4 complete frames, each series the same
    ones, equal to the uninterrupted run's, and failures only up to its last frame."""
    prepared = prepare(case_file(tmp_path, **KILL_CASE), tmp_path / "case.h5")
    p = sim_cmd(
        exe,
        prepared,
        "-o",
        "ref.h5",
        "--quiet",
        cwd=tmp_path,
        check=0,
        env=dict(ENV, FLOES_SIM_TRACE_OPS="1"),
    )
    trace = [line.split()[2:] for line in p.stderr.splitlines() if line.startswith("op ")]
    ref = floes.load(tmp_path / "ref.h5")
    assert ref.n_frames == 4 and len(ref.failures) > 0
    assert 0 < np.rint(ref.failures["time"][0] / ref.dt) < ref.step[-1]
    commits = [i for i, op in enumerate(trace) if op[-1:] == ["/floes/committed"]]
    frame_commits = commits[1:]  # the record made with the file, then one per frame
    assert len(frame_commits) == 4
    assert all(trace[i - 1][0] == "flush" and trace[i + 1][0] == "flush" for i in frame_commits)
    # every operation of the file's creation and of the first two frames (each writes bond and
    # failure rows), then those around each later commit (the frames' middles are alike)
    stops = set(range(1, frame_commits[1] + 4))
    for i in frame_commits[2:]:
        stops |= set(range(i - 3, i + 5))
    fields = {name: getattr(ref, name)[:] for name in ref.fields}
    counts, missing = [], 0
    for n in sorted(x for x in stops if 1 <= x <= len(trace)):
        out = tmp_path / f"k{n}.h5"
        r = sim_cmd(
            exe,
            prepared,
            "-o",
            out,
            "--quiet",
            cwd=tmp_path,
            env=dict(ENV, FLOES_SIM_STOP_BEFORE_OP=str(n)),
        )
        assert r.returncode == 77, (n, r.stderr[-2000:])
        done = n - 1  # operations done before the stop
        sure = sum(1 for i in frame_commits if i + 1 < done)
        maybe = sum(1 for i in frame_commits if i - 1 < done)
        if not out.exists():
            missing += 1
            assert sure == 0, n
            continue
        traj = floes.load(out)
        k = traj.n_frames
        assert sure <= k <= maybe, (n, sure, k, maybe)
        assert np.array_equal(traj.step, ref.step[:k]) and traj.fields == ref.fields
        for name in traj.fields:
            assert np.array_equal(getattr(traj, name)[:], fields[name][:k]), (n, name)
        assert traj.observables.keys() == ref.observables.keys()
        for name, v in traj.observables.items():
            assert np.array_equal(v, ref.observables[name][:k]), (n, name)
        last = traj.step[-1] if k else -1
        keep = np.rint(ref.failures["time"] / ref.dt) <= last
        assert len(traj.failures) == keep.sum()
        for col in ref.failures.columns:
            assert np.array_equal(traj.failures[col], ref.failures[col][keep]), col
        counts.append(k)
        out.unlink()
    assert missing > 0 and sorted(set(counts)) == [0, 1, 2, 3, 4]


def test_sigkill_at_any_instant_leaves_a_readable_output(tmp_path, exe):
    prepared = prepare(case_file(tmp_path, time=10.0, every=2, checkpoint=""), tmp_path / "case.h5")
    frames = []
    for q in range(12):
        out = tmp_path / f"kill{q}.h5"
        p = subprocess.Popen([exe, str(prepared), "-o", str(out), "--quiet"], env=ENV, cwd=tmp_path)
        try:
            deadline = time.monotonic() + WAIT
            while not out.exists():  # the file is made: kill it while it writes frames
                assert time.monotonic() < deadline and p.poll() is None
                time.sleep(0.002)
            time.sleep(0.01 + 0.03 * q)
            p.send_signal(signal.SIGKILL)
            p.wait(timeout=WAIT)
        finally:
            if p.poll() is None:
                p.kill()
                p.wait(timeout=WAIT)
        traj = floes.load(out)  # also opened by floes's readers after a kill
        n = traj.n_frames
        assert list(traj.step) == list(range(0, 2 * n, 2))
        for name in traj.fields:
            assert len(getattr(traj, name)) == n
        for name, v in traj.observables.items():
            assert len(v) == n, name
        if n:
            assert np.all(np.rint(traj.failures["time"] / traj.dt) <= traj.step[-1])
        frames.append(n)
    assert len(set(frames)) >= 3, frames


# ----------------------------------------------------------------------------- 2. failed writes
@pytest.mark.parametrize("limit_kib", [60, 600])
def test_a_failed_write_stops_with_one_message_and_a_readable_output(tmp_path, exe, limit_kib):
    prepared = prepare(case_file(tmp_path), tmp_path / "case.h5")
    p = sim_cmd(exe, prepared, "-o", "out.h5", "--quiet", cwd=tmp_path, limit_bytes=limit_kib << 10)
    assert p.returncode == 1, (p.returncode, p.stderr[-3000:])  # failed, no crash
    err = p.stderr.strip().splitlines()
    assert len(err) == 1, p.stderr[-3000:]  # one message, no HDF5 error stack
    msg = err[0]
    assert msg.startswith("floes-sim: writing failed: out.h5: writing ")
    assert "failed: File too large [Errno 27]. The output stopped there: " in msg
    out = tmp_path / "out.h5"
    if limit_kib == 60:  # not even the header fits: no half-made file is left
        assert "out.h5 holds no complete frame" in msg
        assert not out.exists() and not list(tmp_path.glob(".out.h5.*.tmp"))
        return
    traj = floes.load(out)
    k = traj.n_frames
    assert k >= 3
    assert (
        f"writing frame {k} (step {100 * k}, t = {100 * k * 5e-4:g} s) failed" in msg
        and f"out.h5 holds frames 0..{k - 1} (the last at step {100 * (k - 1)}, "
        f"t = {100 * (k - 1) * 5e-4:g} s), readable with floes.load"
        in msg
    )
    assert "the last checkpoint is out.ckpt.h5 (step 1000)" in msg
    for name, v in traj.observables.items():
        assert len(v) == k, name
    info = subprocess.run(
        [sys.executable, "-m", "floes.cli", "info", str(out)],
        check=False,
        capture_output=True,
        text=True,
        timeout=WAIT,
    )
    assert info.returncode == 0 and f"frames {k}" in info.stdout
    with h5py.File(out, "r", swmr=True) as f:
        assert f["floes/committed"][0] == k
    assert "OutputError" in (tmp_path / "out.log").read_text()
    # once there is room, the printed command continues the same file
    cmd = shlex.split(msg.split("Resume, once there is room, with: ")[1])
    assert cmd[0] == "floes-sim" and cmd[1:] == ["out.ckpt.h5", "-o", "out.h5", "--restart"]
    sim_cmd(exe, *cmd[1:], "--quiet", cwd=tmp_path, check=0)
    sim_cmd(exe, prepared, "-o", "ref.h5", "--quiet", cwd=tmp_path, check=0)
    same_frames(out, tmp_path / "ref.h5")
    with h5py.File(out, "r") as f:  # closed cleanly this time
        assert f["floes/committed"][0] == 31


# ----------------------------------------------------------------------------- 3. paths
def test_paths_and_input_are_checked_before_anything(tmp_path, exe):
    case = case_file(tmp_path, time=0.05)
    prepared = prepare(case, tmp_path / "c2.h5")
    before = prepared.read_bytes()
    p = sim_cmd(exe, "c2.h5", "-o", "c2.h5", cwd=tmp_path, check=2)
    assert "output (-o) = 'c2.h5' is the prepared case; writing it would destroy it" in p.stderr
    p = sim_cmd(exe, "c2.h5", "-o", "./sub/../c2.h5", cwd=tmp_path, check=2)
    assert prepared.read_bytes() == before
    # a folder, a path under a file
    (tmp_path / "d").mkdir()
    p = sim_cmd(exe, "c2.h5", "-o", "d", cwd=tmp_path, check=2)
    assert "output (-o) = 'd' is a folder" in p.stderr
    p = sim_cmd(exe, "c2.h5", "-o", "c2.h5/x.h5", cwd=tmp_path, check=2)
    assert "'c2.h5' is a file, not a folder" in p.stderr
    # a missing folder is made, as floes run does
    sim_cmd(exe, "c2.h5", "-o", "new/dir/x.h5", "--quiet", cwd=tmp_path, check=0)
    assert floes.load(tmp_path / "new/dir/x.h5").n_frames == 2
    assert (tmp_path / "new/dir/x.log").exists()
    # an existing output: refused unless --overwrite
    out = tmp_path / "new/dir/x.h5"
    kept = out.read_bytes()
    p = sim_cmd(exe, "c2.h5", "-o", out, cwd=tmp_path, check=2)
    assert "exists; give --overwrite to replace it" in p.stderr
    assert out.read_bytes() == kept
    sim_cmd(exe, "c2.h5", "-o", out, "--overwrite", "--quiet", cwd=tmp_path, check=0)
    assert floes.load(out).n_frames == 2
    # bad input: exit status 2 with one line, nothing made
    p = sim_cmd(exe, "missing.h5", "-o", "m.h5", cwd=tmp_path, check=2)
    assert "missing.h5: no such file" in p.stderr
    p = sim_cmd(exe, case, "-o", "m.h5", cwd=tmp_path, check=2)
    assert (
        "is a TOML case file (text), not a prepared case: prepare it first: floes prepare"
        in p.stderr
    )
    (tmp_path / "junk.h5").write_bytes(b"\x00\x01" * 100)
    p = sim_cmd(exe, "junk.h5", "-o", "m.h5", cwd=tmp_path, check=2)
    assert "junk.h5 is not an HDF5 file" in p.stderr
    p = sim_cmd(exe, "new/dir/x.h5", "-o", "m.h5", cwd=tmp_path, check=2)
    assert "is a floes output" in p.stderr and "not a prepared case" in p.stderr
    with h5py.File(tmp_path / "foreign.h5", "w") as f:
        f["a"] = 1
    p = sim_cmd(exe, "foreign.h5", "-o", "m.h5", cwd=tmp_path, check=2)
    assert "not a prepared case of floes" in p.stderr
    p = sim_cmd(exe, "c2.h5", cwd=tmp_path, check=2)
    assert "give the output file: floes-sim c2.h5 -o out.h5" in p.stderr
    for args, words in (
        (
            ("c2.h5", "-o", "m.h5", "--threads", "0"),
            "--threads: '0' is not allowed; it must be an integer >= 1",
        ),
        (("c2.h5", "-o", "m.h5", "--threads", "two"), "--threads: 'two' is not allowed"),
        (("c2.h5", "-o", "m.h5", "--bogus"), "unknown argument '--bogus'"),
        (("c2.h5", "-o"), "argument -o needs a value"),
        (("c2.h5", "-o", "m.h5", "--restart"), "is a prepared case, not a checkpoint of floes-sim"),
    ):
        p = sim_cmd(exe, *args, cwd=tmp_path, check=2)
        assert words in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert sim_cmd(exe, cwd=tmp_path).returncode == 2
    assert not (tmp_path / "m.h5").exists() and not (tmp_path / "m.log").exists()
    # a run that cannot start (dt above the stable estimate) makes no file: exit status 1
    unstable = prepare(case_file(tmp_path, name="u.toml", time=0.5), tmp_path / "u.h5")
    with h5py.File(unstable, "r+") as f:  # floes prepare refuses such a case: make one by hand
        f["config"].attrs["dt"] = 5e-2
    p = sim_cmd(exe, unstable, "-o", "uo.h5", cwd=tmp_path, check=1)
    assert "stable time step" in p.stderr
    assert not (tmp_path / "uo.h5").exists() and not (tmp_path / "uo.log").exists()
    # an output interval between steps is refused, as the Python writer refuses it
    odd = prepare(
        case_file(tmp_path, name="odd.toml", time=0.05, **{"every = 100 ": "interval = 0.0007 "}),
        tmp_path / "odd.h5",
    )
    p = sim_cmd(exe, odd, "-o", "oo.h5", cwd=tmp_path, check=2)
    assert "output.interval = 0.0007 s is not allowed: it is 1.4 time steps" in p.stderr
    # --version: the version and the build, as floes --version
    p = sim_cmd(exe, "--version", cwd=tmp_path, check=0)
    import json

    name, version, build = p.stdout.strip().split(" ", 2)
    info = json.loads(build)
    assert name == "floes-sim" and version == floes.__version__ == info["version"]
    assert info["compiler"] == floes.build_info()["compiler"] and "openmp" in info


# ----------------------------------------------------------------------------- 4. checkpoints, log
def test_checkpoints_are_prepared_cases_at_their_step_and_the_log_says_what_ran(tmp_path, exe):
    case = case_file(
        tmp_path, time=0.6, checkpoint='every = 500\nat_end = true\npath = "ck/state.h5"'
    )
    prepared = prepare(case, tmp_path / "case.h5")
    p = sim_cmd(exe, prepared, "-o", "out.h5", "--threads", "1", cwd=tmp_path, check=0)
    ck = tmp_path / "ck/state.h5"  # checkpoint.path, relative to the case file's folder
    assert ck.exists() and not (tmp_path / "out.ckpt.h5").exists()
    with h5py.File(ck, "r") as f:
        assert f.attrs["floes_kind"] == "prepared-case" and f.attrs["floes_sim_checkpoint"] == 1
        assert f.attrs["checkpoint_step"] == 1200 and f.attrs["checkpoint_time"] == 1200 * 5e-4
        assert f.attrs["checkpoint_output"] == str((tmp_path / "out.h5").resolve())
        assert f.attrs["checkpoint_path"] == str(ck.resolve())
        sim_state = {k: f["state"][k][()] for k in f["state"]}
        sim_attrs = dict(f["state"].attrs)
        with h5py.File(prepared, "r") as g:  # the rest is the prepared case
            assert set(f) == set(g)
            assert f["run"].attrs["steps"] == g["run"].attrs["steps"] == 1200
    log = (tmp_path / "out.log").read_text()  # the log beside the output
    assert f"floes-sim {floes.__version__} run: case {prepared}" in log
    assert "threads 1" in log and "build {" in log
    assert re.search(r"INFO progress: step 1200/1200 \(100 %\)", log)
    assert "INFO floes-sim: done: 1200 steps" in log and "output out.h5: 13 frames; log" in log
    assert re.search(r"checkpoint written to \S*ck/state.h5 \(step 1000\)", log)
    assert "floes-sim: done: 1200 steps (0.6 s simulated, t = 0.6 s)" in p.stdout
    # the state is floes run's at the same step (floes run's checkpoint at the end, same path)
    assert cli.main(["run", str(case), "-o", str(tmp_path / "py.h5"), "--quiet"]) == 0
    with h5py.File(ck, "r") as g:
        assert g.attrs["floes_kind"] == "checkpoint" and g.attrs["step"] == 1200
        assert set(g["state"]) == set(sim_state)
        for k, v in sim_state.items():
            assert np.array_equal(v, g["state"][k][()], equal_nan=True), k
        assert int(sim_attrs["rng_state"]) == int(g["state"].attrs["rng_state"])
        assert int(sim_attrs["step"]) == int(g["state"].attrs["step"]) == 1200


def test_a_restart_from_a_periodic_checkpoint_appends_and_continues_bitwise(tmp_path, exe):
    case = case_file(tmp_path, time=1.0, checkpoint="every = 800")
    prepared = prepare(case, tmp_path / "case.h5")
    # the run stopped (a kill) after its checkpoint at step 800: frames up to 1600 stay in the file
    sim_cmd(exe, prepared, "-o", "out.h5", "--quiet", cwd=tmp_path, check=0)
    sim_cmd(exe, prepared, "-o", "ref.h5", "--quiet", cwd=tmp_path, check=0)
    with h5py.File(tmp_path / "out.ckpt.h5", "r") as f:
        assert f.attrs["checkpoint_step"] == 1600
    # a checkpoint at 800: run a copy of the case 800 steps with at_end
    short = case_file(tmp_path, name="short.toml", time=0.4, checkpoint="at_end = true")
    sp = prepare(short, tmp_path / "short.h5")
    sim_cmd(exe, sp, "-o", "part.h5", "--quiet", cwd=tmp_path, check=0)
    ck = tmp_path / "part.ckpt.h5"
    with h5py.File(ck, "r+") as f:  # the same run, 2000 steps long (its [run] from the long case)
        assert f.attrs["checkpoint_step"] == 800
        f["run"].attrs["steps"] = 2000
    # the output holds frames past the checkpoint: they are dropped, then the run appends
    shutil.copy(tmp_path / "out.h5", tmp_path / "cont.h5")
    p = sim_cmd(exe, ck, "-o", "cont.h5", "--quiet", cwd=tmp_path, check=0)
    assert p.stderr == ""
    same_frames(tmp_path / "cont.h5", tmp_path / "ref.h5")
    assert "restarted from" in (tmp_path / "cont.log").read_text()
    # without -o the checkpoint's own output is continued (part.h5)
    sim_cmd(exe, ck, "--quiet", cwd=tmp_path, check=0)
    same_frames(tmp_path / "part.h5", tmp_path / "ref.h5")


def test_prepared_cases_without_checkpoint_settings_still_run(tmp_path, exe):
    """Prepared cases written before run/checkpoint_* existed: no checkpoints, same output."""
    prepared = prepare(case_file(tmp_path, time=0.6), tmp_path / "case.h5")
    with h5py.File(prepared, "r+") as f:
        for k in (
            "checkpoint_every",
            "checkpoint_interval",
            "checkpoint_at_end",
            "checkpoint_path",
        ):
            del f["run"].attrs[k]
    sim_cmd(exe, prepared, "-o", "out.h5", "--quiet", cwd=tmp_path, check=0)
    assert floes.load(tmp_path / "out.h5").n_frames == 13
    assert not (tmp_path / "out.ckpt.h5").exists()


# ----------------------------------------------------------------------------- 5. Ctrl-C
def test_ctrl_c_then_the_printed_command_continues_the_same_output(tmp_path, exe):
    case = case_file(tmp_path, time=10.0, every=50, checkpoint="every = 100000")
    prepared = prepare(case, tmp_path / "case.h5")
    p = subprocess.Popen(
        [exe, str(prepared), "-o", "sub/out.h5"],
        cwd=tmp_path,
        env=ENV,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        import select

        ready, _, _ = select.select([p.stdout], [], [], WAIT)
        assert ready
        assert p.stdout.readline().startswith("floes-sim: ")
        assert p.stdout.readline().startswith("progress:")  # running; interrupt it
        p.send_signal(signal.SIGINT)
        out, err = p.communicate(timeout=WAIT)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait(timeout=WAIT)
    assert p.returncode == 130, err
    m = re.fullmatch(
        r"floes-sim: interrupted at step (\d+) \(t = ([\d.e+-]+) s\); checkpoint written to "
        r"(\S+); output (\S+) closed\. Resume with: (.+)",
        err.strip(),
    )
    assert m, err
    step = int(m.group(1))
    assert 0 < step < 20000 and float(m.group(2)) == pytest.approx(step * 5e-4)
    assert m.group(3) == "sub/out.ckpt.h5" and m.group(4) == "sub/out.h5"
    assert "floes-sim: done" not in out
    with h5py.File(tmp_path / "sub/out.h5", "r") as f:  # closed cleanly: a plain open works
        steps = f["particles/ice/position/step"][()]
        assert steps[-1] <= step and f["floes/committed"][0] == len(steps)
    with h5py.File(tmp_path / "sub/out.ckpt.h5", "r") as f:
        assert f.attrs["checkpoint_step"] == step
    assert "interrupted at step" in (tmp_path / "sub/out.log").read_text()
    cmd = shlex.split(m.group(5))
    assert cmd[0] == "floes-sim"
    sim_cmd(exe, *cmd[1:], "--quiet", cwd=tmp_path, check=0)
    sim_cmd(exe, prepared, "-o", "ref.h5", "--quiet", cwd=tmp_path, check=0)
    a = floes.load(tmp_path / "sub/out.h5")
    assert list(a.step) == list(range(0, 20001, 50))  # no gap, no duplicate
    same_frames(tmp_path / "sub/out.h5", tmp_path / "ref.h5")
