"""Kill safety of the H5MD output (docs/output.md, "Kill safety"): whatever instant a run dies at,
the file holds complete frames only, every series the same frames, and they are the frames of
the uninterrupted run.

Two ways of dying, both in forked children of one helper process (so each costs milliseconds):
- a hook stops the writer dead (``os._exit``, no clean-up, as SIGKILL would) before its N-th
  HDF5 operation (dataset write, resize, flush), for every N over the writing of several frames;
- SIGKILL from outside at 30 instants spread over a run that writes frames continuously.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import h5py
import numpy as np
import floes
from floes import cli
from cli_tools import ENV, floes_sim, run_program
from test_io import bonded_sim

HERE = Path(__file__).resolve().parent

SCRIPT = textwrap.dedent(
    r"""
    import json, os, random, signal, sys, time
    sys.path.insert(0, {here!r})
    import h5py
    import numpy as np
    import floes
    from test_io import bonded_sim

    out = {out!r}
    EVERY, FRAMES = 40, 4  # frames at steps 0, 40, 80, 120; bonds break at steps ~97-116

    ops = []          # the HDF5 operations of a run, in order: (kind, dataset name, value)
    target = [None]   # stop before this operation


    def hook(kind, name, value=None):
        if target[0] is not None and len(ops) + 1 == target[0]:
            os._exit(77)  # dead at once: no flush, no close, nothing after this instant
        ops.append((kind, name, value))


    set_item, resize, flush = h5py.Dataset.__setitem__, h5py.Dataset.resize, h5py.File.flush

    def h_set(self, key, val):
        hook("write", self.name, np.asarray(val).tolist() if self.name.endswith("committed") else None)
        return set_item(self, key, val)

    def h_resize(self, *a, **k):
        hook("resize", self.name)
        return resize(self, *a, **k)

    def h_flush(self):
        hook("flush", "")
        return flush(self)

    h5py.Dataset.__setitem__, h5py.Dataset.resize, h5py.File.flush = h_set, h_resize, h_flush


    def run(path, steps):
        sim = bonded_sim()
        sim.add_output(path, every=EVERY, stress="all")
        sim.run(steps=steps)
        sim.close_outputs()


    # the uninterrupted run, traced
    run(os.path.join(out, "ref.h5"), EVERY * (FRAMES - 1))
    trace = list(ops)
    n_ops = len(trace)
    # stop before every operation of the run
    for n in range(1, n_ops + 1):
        pid = os.fork()
        if pid == 0:
            ops.clear()
            target[0] = n
            run(os.path.join(out, f"hook_{{n}}.h5"), EVERY * (FRAMES - 1))
            os._exit(0)
        _, status = os.waitpid(pid, 0)
        assert os.WEXITSTATUS(status) == 77, (n, status)
    # SIGKILL at instants spread over a run that writes a frame every 2 steps (no hook)
    h5py.Dataset.__setitem__, h5py.Dataset.resize, h5py.File.flush = set_item, resize, flush
    rng = random.Random(1)
    kills = []
    for q in range(30):
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:
            os.close(r)
            sim = bonded_sim()
            sim.add_output(os.path.join(out, f"kill_{{q}}.h5"), every=2, stress="all")
            sim.run(steps=2)  # the file exists: tell the parent, then write frames until killed
            os.write(w, b"x")
            while True:
                sim.run(steps=2)
        os.close(w)
        os.read(r, 1)
        os.close(r)
        delay = 0.002 + 0.15 * (q + rng.random()) / 30
        time.sleep(delay)
        os.kill(pid, signal.SIGKILL)
        _, status = os.waitpid(pid, 0)
        assert os.WIFSIGNALED(status), status
        kills.append(delay)
    print(json.dumps({{"trace": trace, "kills": kills}}))
    """
)


def _check_against(path: Path, ref: "floes.Trajectory", lo: int, hi: int) -> int:
    """floes.load(path) holds between lo and hi complete frames, each series the same frames, and
    they are the reference frames; the tables are the reference's up to the last frame."""
    traj = floes.load(path)
    n = traj.n_frames
    assert lo <= n <= hi, (path.name, lo, n, hi)
    assert np.array_equal(traj.step, ref.step[:n]) and np.array_equal(traj.time, ref.time[:n])
    for name in traj.fields:
        assert len(getattr(traj, name)) == n
        assert np.array_equal(getattr(traj, name)[:], getattr(ref, name)[:n]), name
    assert set(traj.observables) == set(ref.observables)
    for name, v in traj.observables.items():
        assert np.array_equal(v, ref.observables[name][:n]), name
    # the bond table: rows made by the last frame, failures only up to it
    last = traj.step[-1] if n else -1
    made = np.rint(ref.bonds["created"] / ref.dt) <= last
    assert len(traj.bonds) >= made.sum()
    ft = ref.bonds["failure_time"][: len(traj.bonds)]
    failed = np.isfinite(ft) & (np.rint(np.nan_to_num(ft) / ref.dt) <= last)
    expect_ft = np.where(failed, ft, np.nan)
    assert np.array_equal(traj.bonds["failure_time"], expect_ft, equal_nan=True)
    keep = np.rint(ref.failures["time"] / ref.dt) <= last
    assert len(traj.failures) == keep.sum()
    for col, v in traj.failures.items():
        assert np.array_equal(v, ref.failures[col][keep]), col
    if n:
        for k in range(n):  # the bonds intact at each frame, rebuilt from the table
            assert np.array_equal(traj.bonds_at(k)["index"], ref.bonds_at(k)["index"])
    return n


def test_a_kill_at_any_instant_leaves_complete_frames_only(tmp_path):
    script = tmp_path / "kills.py"
    script.write_text(SCRIPT.format(here=str(HERE), out=str(tmp_path)))
    env = dict(os.environ, OMP_NUM_THREADS="1")  # no OpenMP threads: the children may fork
    p = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, env=env, timeout=240
    )
    assert p.returncode == 0, p.stderr[-3000:]
    res = json.loads(p.stdout.strip().splitlines()[-1])
    trace = res["trace"]
    ref = floes.load(tmp_path / "ref.h5")
    assert ref.n_frames == 4 and len(ref.failures) > 0  # frames with failures between them
    # For a stop before operation N (1-based): frame k is surely counted once the flush after
    # its commit record was done (ops < N), and may be counted once the flush before it was.
    commits = [i for i, (kind, name, v) in enumerate(trace) if name.endswith("committed")]
    values = [trace[i][2][0] for i in commits]
    assert values == list(range(0, 5)), values  # the record at creation, then one per frame
    frame_commits = commits[1:]
    assert all(trace[i - 1][0] == "flush" and trace[i + 1][0] == "flush" for i in frame_commits)
    seen_missing = seen = 0
    counts = []
    for n in range(1, len(trace) + 1):
        path = tmp_path / f"hook_{n}.h5"
        before = n - 1  # operations done (0-based indices < n - 1)
        sure = sum(1 for i in frame_commits if i + 1 < before)
        maybe = sum(1 for i in frame_commits if i - 1 < before)
        if not path.exists():
            seen_missing += 1
            assert sure == 0, (n, "no file although a frame was committed")
            continue
        seen += 1
        counts.append(_check_against(path, ref, sure, maybe))
    assert seen > 150 and seen_missing > 0  # stops in the file's creation and in every frame
    assert sorted(set(counts)) == list(range(0, 5))
    # SIGKILL from outside
    frames = []
    for q in range(len(res["kills"])):
        path = tmp_path / f"kill_{q}.h5"
        assert path.exists()
        traj = floes.load(path)
        n = traj.n_frames
        assert n >= 2
        assert list(traj.step) == list(range(0, 2 * n, 2))
        for name in traj.fields:
            assert len(getattr(traj, name)) == n
        for name, v in traj.observables.items():
            assert len(v) == n, name
        assert np.all(np.rint(traj.failures["time"] / traj.dt) <= traj.step[-1])
        with h5py.File(path, "r", swmr=True) as f:  # a plain SWMR reader sees at least as much
            assert f["particles/ice/position/value"].shape[0] >= n
        frames.append(n)
    assert len(set(frames)) >= 5, frames  # the kills hit at different frames


# ----------------------------------------------------------------------------- torn writes
def metadata_blocks(path: Path) -> tuple:
    """(object headers, those of one chunk that cross a 4 096-byte page boundary) of an HDF5 file:
    a kill in the middle of writing such a header can leave it half old, half new."""
    crossing, seen = [], set()

    def visit(name, obj):
        info = h5py.h5o.get_info(obj.id)
        if info.addr not in seen:
            seen.add(info.addr)
            if info.hdr.nchunks == 1 and info.addr % 4096 + info.hdr.space.total > 4096:
                crossing.append(name)

    with floes.io.open_for_reading(path) as f:
        f.visititems(visit)
    return len(seen), crossing


def _paged(path: Path) -> tuple:
    with floes.io.open_for_reading(path) as f:
        plist = f.id.get_create_plist()
        return plist.get_file_space_strategy()[0], plist.get_file_space_page_size()


def test_no_metadata_block_of_an_output_crosses_a_page(tmp_path):
    """Outputs are made with paged file space, so that a write cut short at a page boundary by a
    kill cannot tear a block (docs/output.md, "Kill safety"): checked on every object header of a
    Python writer's output and of floes-sim's, which hold ~100 objects; without paging some 10 %
    of them cross a page boundary."""
    sim = bonded_sim()
    out = tmp_path / "py.h5"
    sim.add_output(out, every=25, stress="all")
    sim.run(steps=100)
    sim.close_outputs()
    paths = [out]
    exe = floes_sim()
    if exe is not None:
        case = tmp_path / "case.h5"
        tension = HERE.parents[1] / "examples" / "tension.toml"
        assert cli.main(["prepare", str(tension), "-o", str(case)]) == 0
        run_program([exe, str(case), "-o", str(tmp_path / "sim.h5"), "--quiet"], env=ENV, check=0)
        paths.append(tmp_path / "sim.h5")
    for path in paths:
        n, crossing = metadata_blocks(path)
        assert n > 60, (path.name, n)
        assert crossing == [], (path.name, crossing)
        assert _paged(path) == (h5py.h5f.FSPACE_STRATEGY_PAGE, 4096), path.name


KILLED = textwrap.dedent(
    r"""
    import os, sys
    sys.path.insert(0, {here!r})
    from test_io import bonded_sim
    sim = bonded_sim()
    sim.add_output({out!r}, every=20, stress="all")
    sim.run(steps=100)  # returns with its frames on disk
    os._exit(0)  # dead without closing: the file keeps its open-for-write flags (SWMR read)
    """
)


def test_a_torn_metadata_block_gives_an_error_naming_it_and_never_a_hang(tmp_path):
    """A block that fails its checksum in an output whose writer died (so read in SWMR mode, where
    HDF5 retries with ever longer sleeps, 100 times by default): `floes.load` raises
    DamagedFileError naming the file and the object within seconds."""
    out = tmp_path / "killed.h5"
    script = tmp_path / "killed.py"
    script.write_text(KILLED.format(here=str(HERE), out=str(out)))
    env = dict(os.environ, OMP_NUM_THREADS="1")
    subprocess.run([sys.executable, str(script)], env=env, timeout=240, check=True)
    with floes.io.open_for_reading(out) as f:
        assert f.swmr_mode  # the flags are set: the SWMR path is what is tested
        addr = h5py.h5o.get_info(f["observables/breaking_rate/value"].id).addr
    assert floes.load(out).n_frames == 6
    with open(out, "r+b") as fh:  # the second half of the header as before a rewrite: torn
        fh.seek(addr + 60)
        b = fh.read(1)
        fh.seek(addr + 60)
        fh.write(bytes([b[0] ^ 0xFF]))
    reader = "import floes, sys; floes.load(sys.argv[1])"
    p = subprocess.run(
        [sys.executable, "-c", reader, str(out)], env=env, capture_output=True, text=True, timeout=60
    )
    assert p.returncode == 1
    last = p.stderr.strip().splitlines()[-1]
    assert last.startswith("floes.errors.DamagedFileError: "), p.stderr[-2000:]
    assert f"{out}: observables/breaking_rate/value cannot be read" in last
