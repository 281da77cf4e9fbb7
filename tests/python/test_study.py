"""Studies (docs/studies.md): a 2x2 sweep of a small bonded sample on a LocalCluster, its points
reproduced bit for bit by `floes run`, a second sweep that runs nothing, a bad value that fails
only its point, an external Dask cluster (scheduler and worker processes started here), and a
worker killed during a point (Dask reschedules it; it resumes from its checkpoint)."""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

pytest.importorskip("distributed")
pytest.importorskip("pandas")
xr = pytest.importorskip("xarray")

import floes
from cli_tools import ENV
from cli_tools import floes_cmd as cli_floes_cmd
from floes.study import Study, StudyError, set_key_path, split_key_path

# ~70 grains bonded in 300 m x 150 m, the top band pulled up: bonds break within 200 steps
TINY = """
[simulation]
dt = 5e-4
seed = 7
[materials.ice]
[[grains]]
material = "ice"
thickness = 1.5
[grains.dense_packing]
size = [300.0, 150.0]
radius = [6.0, 18.0]
seed = 3
[bond_types.ice]
tensile_strength = 1e5
compressive_strength = 1e6
shear_strength = 1e6
thickness_spread = 0.2
retention = 0.995
[[bond_neighbours]]
max_gap = 1.0
bond_type = "ice"
[[prescribe_motion]]
name = "bottom"
band = {axis = "y", below = 20.0}
[[prescribe_motion]]
name = "top"
band = {axis = "y", above = 130.0}
velocity = {start = [0.0, 0.0], end = [0.0, 0.4], t0 = 0.0, t1 = 0.2}
[run]
steps = 200
[output]
every = 50
"""

def floes_cmd(*args, timeout=300, **kw) -> subprocess.CompletedProcess:
    return cli_floes_cmd(*args, timeout=timeout, **kw)


def write_study(folder: Path, parameters: str, combine: str = "grid") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "tiny.toml").write_text(TINY)
    p = folder / "study.toml"
    p.write_text(
        f'[study]\nbase = "tiny.toml"\ncombine = "{combine}"\n[study.parameters]\n{parameters}\n'
    )
    return p


def read_csv(out: Path):
    from floes.study import read_results

    return read_results(out)


def same_bits(x, y) -> bool:
    x, y = np.asarray(x), np.asarray(y)
    return x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes()


def same_run(a: Path, b: Path) -> None:
    """Every frame, bond record, failure and observable of two outputs, and the state in their
    final checkpoints, bit for bit."""
    ta, tb = floes.load(a), floes.load(b)
    assert same_bits(ta.step, tb.step) and same_bits(ta.time, tb.time)
    assert ta.fields == tb.fields
    for name in ta.fields:
        assert same_bits(getattr(ta, name)[:], getattr(tb, name)[:]), name
    for name in ta.bonds:
        assert same_bits(ta.bonds[name], tb.bonds[name]), name
    for name in ta.failures:
        assert same_bits(ta.failures[name], tb.failures[name]), name
    assert ta.observables.keys() == tb.observables.keys()
    for name in ta.observables:
        assert same_bits(ta.observables[name], tb.observables[name]), name
    ca, cb = a.with_name(a.stem + ".ckpt.h5"), b.with_name(b.stem + ".ckpt.h5")
    with h5py.File(ca, "r") as fa, h5py.File(cb, "r") as fb:
        assert fa.attrs["step"] == fb.attrs["step"] == ta.step[-1]
        names = []
        fa["state"].visititems(
            lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None
        )
        assert names
        for n in names:
            assert same_bits(fa["state"][n][()], fb["state"][n][()]), n


def snapshot(folder: Path) -> dict:
    return {
        str(p.relative_to(folder)): (
            p.stat().st_mtime_ns,
            hashlib.sha256(p.read_bytes()).hexdigest(),
        )
        for p in sorted(folder.rglob("*"))
        if p.is_file()
    }


# ----------------------------------------------------------------------------- the study file
def test_key_paths():
    assert split_key_path("bond_types.ice.thickness") == ["bond_types", "ice", "thickness"]
    assert split_key_path("grains[0].thickness") == ["grains", 0, "thickness"]
    assert split_key_path("grains.1.dense_packing.seed") == ["grains", 1, "dense_packing", "seed"]
    d = {"grains": [{"thickness": 1.0}], "simulation": {"dt": 1e-3}}
    set_key_path(d, "grains[0].thickness", 2.0)
    set_key_path(d, "simulation.seed", 4)
    set_key_path(d, "checkpoint.every", 10)  # a missing table is created
    assert d == {
        "grains": [{"thickness": 2.0}],
        "simulation": {"dt": 1e-3, "seed": 4},
        "checkpoint": {"every": 10},
    }
    with pytest.raises(StudyError, match=r"grains\[3\].*out of range"):
        set_key_path(d, "grains[3].thickness", 1.0)
    with pytest.raises(StudyError, match="give an index"):
        set_key_path(d, "grains.thickness", 1.0)


def test_study_file_errors(tmp_path):
    p = write_study(tmp_path, '"simulation.seed" = [1, 2]\n"run.steps" = [10]', combine="zip")
    with pytest.raises(StudyError, match=r"zip.*simulation.seed: 2, run.steps: 1"):
        Study.from_toml(p)
    p.write_text('[study]\nbase = "tiny.toml"\ncombine = "all"\n')
    with pytest.raises(StudyError, match=r"study.combine = 'all'"):
        Study.from_toml(p)
    p.write_text('[study]\nbase = "missing.toml"\n')
    with pytest.raises(StudyError, match=r"study.base = 'missing.toml': no such file"):
        Study.from_toml(p)
    p.write_text('[study]\nbase = "tiny.toml"\n[study.cluster]\nkind = "slurm"\njobs = 0\n')
    with pytest.raises(StudyError, match=r"study.cluster.jobs = 0"):
        Study.from_toml(p)
    p.write_text('[study]\nbase = "tiny.toml"\n[study.cluster]\nkind = "k8s"\n')
    with pytest.raises(StudyError, match=r"study.cluster.kind = 'k8s' is not allowed.*slurm"):
        Study.from_toml(p)
    p.write_text('[study]\nbase = "tiny.toml"\nworkers = 3\n')
    with pytest.raises(StudyError, match=r"unknown key.*workers"):
        Study.from_toml(p)
    # nested tables are key paths too; arrays of tables by index
    p.write_text(
        '[study]\nbase = "tiny.toml"\n[study.parameters]\nsimulation.seed = [1, 2]\n'
        '"grains[0].thickness" = [1.0, 2.0]\n'
    )
    s = Study.from_toml(p)
    assert s.parameters == {"simulation.seed": [1, 2], "grains[0].thickness": [1.0, 2.0]}
    pts = s.points(tmp_path / "out")
    assert [pt.values for pt in pts] == [
        {"simulation.seed": a, "grains[0].thickness": b} for a in (1, 2) for b in (1.0, 2.0)
    ]
    assert len({pt.key for pt in pts}) == 4
    # the key is the resolved case's: the same values give the same key, written out differently
    again = Study.from_toml(p).points(tmp_path / "out")
    assert [pt.key for pt in again] == [pt.key for pt in pts]
    case = floes.Case.from_toml_string(pts[3].case_toml)
    assert case.simulation.seed == 2 and case.grains[0].thickness == 2.0
    assert case.output.path == "out.h5" and case.checkpoint.at_end


def test_builtin_metrics_definitions():
    """The built-in metrics of a hand-made trajectory: 3 frames (the last at step 20), 5 bonds (one
    made at step 20, one after the last frame), two broken by step 20 (tension, shear), one more
    after; floes of 11, 10, 3 and 1 grains."""
    from types import SimpleNamespace

    from floes.io import Table
    from floes.study.metrics import builtin_metrics

    bonds = Table(
        i=np.arange(5),
        j=np.arange(5) + 1,
        created=np.array([0.0, 0.0, 0.0, 0.02, 0.03]),
        failure_time=np.array([0.01, 0.02, np.nan, 0.05, np.nan]),
    )
    traj = SimpleNamespace(
        path="fake.h5",
        n_frames=3,
        dt=1e-3,
        step=np.array([0, 10, 20]),
        time=np.array([0.0, 0.01, 0.02]),
        bonds=bonds,
        fields=["position"],
        failures=Table(time=np.array([0.01, 0.02, 0.05]), mode=np.array([1, 3, 2], dtype=np.int8)),
        bonds_at=lambda k: Table(i=np.array([2, 3])),  # intact at the last frame: bonds 2 and 3
        floes_at=lambda k: SimpleNamespace(n_floes=4, sizes=np.array([11, 10, 3, 1])),
        observables={
            "reaction_force/top": np.array([[3.0, 4.0], [0.0, -6.0], [1.0, 1.0]]),
            "stress": np.array([np.diag([1.0, -2.0]), np.diag([-5.0, 1.0]), [[0, 3.0], [3.0, 0]]]),
            "bond_count": np.array([3, 2, 2]),
        },
    )
    m = builtin_metrics(traj)
    assert (m["steps"], m["time"]) == (20, 0.02)
    assert (m["bonds_made"], m["bonds_intact"], m["broken_fraction"]) == (4, 2, 0.5)
    # failures up to the last frame (t = 0.02 s) by mode: 1 tension, 3 shear
    assert (m["failures_tension"], m["failures_compression"], m["failures_shear"]) == (1, 0, 1)
    assert (m["floe_count"], m["largest_floe"], m["floes_over_10"]) == (4, 11, 1)
    assert (m["reaction_force_top_peak"], m["reaction_force_top_peak_time"]) == (6.0, 0.01)
    assert (m["stress_xx_peak"], m["stress_xx_peak_time"]) == (5.0, 0.01)
    assert (m["stress_yy_peak"], m["stress_yy_peak_time"]) == (2.0, 0.0)
    assert (m["stress_xy_peak"], m["stress_xy_peak_time"]) == (3.0, 0.02)
    assert (m["bond_count_peak"], m["bond_count_peak_time"]) == (3.0, 0.0)
    assert "stress_yx_peak" not in m  # the tensor is symmetric: xx, xy, yy


# ----------------------------------------------------------------------------- a 2 x 2 study
@pytest.fixture(scope="module")
def grid_study(tmp_path_factory):
    """The 2 x 2 study, run while Dask's default HTTP port (8787) is taken, as by another Dask
    cluster on the machine: the sweep's own cluster must not need it (a warning is an error)."""
    import socket

    d = tmp_path_factory.mktemp("grid")
    p = write_study(d, '"bond_types.ice.thickness" = [0.8, 1.2]\n"simulation.seed" = [1, 2]')
    holder = socket.socket()
    try:
        holder.bind(("", 8787))
        holder.listen()
    except OSError:
        pass  # taken already: the same test
    try:
        table = floes.Study.from_toml(p).run(out=d / "out", workers=2, progress=False)
    finally:
        holder.close()
    return p, d / "out", table


def test_grid_study(grid_study):
    _, out, table = grid_study
    assert len(table) == 4 and list(table["status"]) == ["done"] * 4, table["error"].tolist()
    combos = list(zip(table["bond_types.ice.thickness"], table["simulation.seed"]))
    assert combos == [(0.8, 1), (0.8, 2), (1.2, 1), (1.2, 2)]
    assert read_csv(out)["key"].tolist() == table["key"].tolist()
    assert all(w.startswith("tcp://") for w in table["worker"])
    assert (table["wall_s"] > 0).all()
    for row in table.itertuples():
        run = out / "runs" / row.key
        case = floes.Case.from_toml(run / "case.toml")
        assert case.bond_types["ice"].thickness == row[1] and case.simulation.seed == row[2]
        traj = floes.load(run / "out.h5")
        # the metrics against the trajectory, computed here independently
        assert row.steps == 200 and row.time == pytest.approx(200 * 5e-4, rel=1e-12)
        intact = np.isnan(traj.bonds["failure_time"])
        assert row.bonds_made == len(traj.bonds) and row.bonds_intact == intact.sum()
        assert row.broken_fraction == (len(intact) - intact.sum()) / len(intact)
        assert row.failures_tension + row.failures_compression + row.failures_shear == len(
            traj.failures
        )
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components

        idx = {g: k for k, g in enumerate(traj.id)}
        i = [idx[g] for g in traj.bonds["i"][intact]]
        j = [idx[g] for g in traj.bonds["j"][intact]]
        n = traj.n_grains
        _, labels = connected_components(coo_matrix((np.ones(len(i)), (i, j)), shape=(n, n)))
        sizes = np.bincount(labels)
        assert (row.floe_count, row.largest_floe, row.floes_over_10) == (
            len(sizes),
            sizes.max(),
            (sizes > 10).sum(),
        )
        f = np.linalg.norm(traj.observables["reaction_force/top"], axis=1)
        assert row.reaction_force_top_peak == f.max()
        assert row.reaction_force_top_peak_time == traj.time[np.argmax(f)]
        syy = np.abs(traj.observables["stress"][:, 1, 1])
        assert row.stress_yy_peak == syy.max()
    # the grid as a Dataset: the parameters are its dimensions
    ds = xr.load_dataset(out / "results.nc")
    assert ds["broken_fraction"].dims == ("bond_types.ice.thickness", "simulation.seed")
    for row in table.itertuples():
        sel = {"bond_types.ice.thickness": row[1], "simulation.seed": row[2]}
        assert ds["key"].sel(sel).item() == row.key
        for col in table.columns[table.columns.get_loc("wall_s") :]:  # every metric, and wall_s
            assert same_bits(ds[col].sel(sel).item(), float(getattr(row, col))), col


def test_point_is_floes_run_bit_for_bit(grid_study, tmp_path):
    _, out, table = grid_study
    run = out / "runs" / table["key"][2]
    r = floes_cmd("run", run / "case.toml", "-o", tmp_path / "again.h5", "--quiet")
    assert r.returncode == 0, r.stderr
    same_run(run / "out.h5", tmp_path / "again.h5")


def test_second_sweep_runs_nothing(grid_study):
    study, out, _ = grid_study
    before = snapshot(out)
    r = floes_cmd("sweep", study, "-o", out)
    assert r.returncode == 0, r.stderr
    assert "4 done, 0 failed (0 run now, 4 finished before)" in r.stdout
    assert snapshot(out) == before


# ----------------------------------------------------------------------------- a running cluster
@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A Dask scheduler and one worker (with its nanny, one thread) as separate processes, killed
    (with the worker processes the nanny started) at the end."""
    d = tmp_path_factory.mktemp("cluster")
    sf = d / "scheduler.json"
    procs, workers = [], {}

    def start(*args):
        procs.append(
            subprocess.Popen(
                [sys.executable, "-m", *args], env=ENV, cwd=d,
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            )
        )  # fmt: skip

    try:
        start("distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
              "--no-dashboard", "--scheduler-file", str(sf))  # fmt: skip
        t0 = time.monotonic()
        while not sf.exists() and time.monotonic() - t0 < 120:
            time.sleep(0.1)
        address = json.loads(sf.read_text())["address"]
        start("distributed.cli.dask_worker", address, "--nthreads", "1", "--nworkers", "1",
              "--no-dashboard", "--name", "floes-test-worker")  # fmt: skip
        from distributed import Client

        with Client(address, timeout="60s") as c:
            c.wait_for_workers(1, timeout=120)
        yield address
        try:
            workers = _workers(address)  # the worker processes, to kill with their nanny
        except (OSError, TimeoutError):
            pass
    finally:
        for pid in [p.pid for p in procs] + list(workers.values()):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for p in procs:
            p.wait(timeout=30)


def _workers(address) -> dict:
    """address -> pid of the cluster's workers."""
    from distributed import Client

    with Client(address, timeout="30s") as c:
        return c.run(os.getpid)


def test_external_cluster_and_a_bad_value(cluster, tmp_path):
    """Through the running cluster: the rows name its worker; a bad value fails only its point.
    Point 1 has a negative bond thickness (refused by the case's validation, so it never runs),
    point 2 a time step far above the stable one (refused when its run starts); point 0 runs."""
    p = write_study(
        tmp_path,
        '"bond_types.ice.thickness" = [1.0, -1.0, 1.0]\n"simulation.dt" = [5e-4, 5e-4, 0.05]',
        combine="zip",
    )
    r = floes_cmd("sweep", p, "-o", tmp_path / "out", "--scheduler", cluster, "--quiet")
    assert r.returncode == 1, r.stderr
    t = read_csv(tmp_path / "out")
    assert list(t["status"]) == ["done", "failed", "failed"]
    (worker,) = _workers(cluster)
    assert t["worker"][0] == worker and t["worker"][2] == worker and t["worker"].isna()[1]
    assert "bond_types.ice.thickness = -1" in t["error"][1] and "point 1" in t["error"][1]
    assert "simulation.dt = 0.05 s exceeds the stable time step" in t["error"][2]
    assert not (tmp_path / "out" / "runs" / t["key"][1] / "out.h5").exists()
    assert not (tmp_path / "out" / "results.nc").exists()  # zip studies have no grid
    assert t["error"].isna()[0] and t["broken_fraction"].notna()[0]
    assert t["broken_fraction"].isna()[1:].all()
    # --retry-failed runs the failed point again (and fails it again); the done one is kept
    runs = tmp_path / "out" / "runs"
    r = floes_cmd("sweep", p, "-o", tmp_path / "out", "--scheduler", cluster, "--retry-failed")
    assert r.returncode == 1 and "1 run now, 2 finished before" in r.stdout, r.stdout + r.stderr
    assert (runs / t["key"][2] / "run.txt").read_text().count("=== ") == 2
    assert (runs / t["key"][0] / "run.txt").read_text().count("=== ") == 1
    assert list(read_csv(tmp_path / "out")["status"]) == ["done", "failed", "failed"]


def test_worker_killed_during_a_point(cluster, tmp_path):
    from distributed import Client

    # a longer run, with a checkpoint every 200 steps: the worker is killed once one is written
    p = write_study(tmp_path, '"simulation.seed" = [1, 2]\n"run.steps" = [2000]')
    out = tmp_path / "out"
    result: dict = {}

    def sweep():
        try:
            with Client(cluster, timeout="30s") as c:
                result["table"] = Study.from_toml(p).run(out=out, client=c, progress=False)
        except BaseException as e:  # reported by the test
            result["error"] = e

    th = threading.Thread(target=sweep)
    th.start()
    killed = None
    t0 = time.monotonic()
    while killed is None and th.is_alive() and time.monotonic() - t0 < 200:
        for run in (out / "runs").glob("*") if (out / "runs").exists() else []:
            if (run / "out.ckpt.h5").exists() and not (run / "status.json").exists():
                (pid,) = _workers(cluster).values()
                os.kill(pid, signal.SIGKILL)
                killed = run
                break
        time.sleep(0.02)
    th.join(timeout=300)
    assert not th.is_alive()
    assert "error" not in result, result.get("error")
    assert killed is not None, "no point was caught running"
    t = result["table"]
    assert list(t["status"]) == ["done", "done"], t["error"].tolist()
    # the killed point ran again on the restarted worker, from its checkpoint ...
    log = (killed / "run.txt").read_text()
    assert log.count("=== ") == 2 and "--restart" in log.split("=== ")[2], log
    # ... and its output is bitwise that of an uninterrupted floes run
    r = floes_cmd("run", killed / "case.toml", "-o", tmp_path / "fresh.h5", "--quiet")
    assert r.returncode == 0, r.stderr
    same_run(killed / "out.h5", tmp_path / "fresh.h5")


# ----------------------------------------------------------------------------- plots
def test_plot_study(grid_study, tmp_path):
    import matplotlib.image
    from floes.study import plot_study

    _, out, _ = grid_study
    fig = tmp_path / "fig.png"
    r = floes_cmd(
        "plot",
        out,
        "--x",
        "bond_types.ice.thickness",
        "--y",
        "stress_yy_peak",
        "--hue",
        "simulation.seed",
        "-o",
        fig,
    )
    assert r.returncode == 0, r.stderr
    assert matplotlib.image.imread(fig).shape[0] > 100
    with pytest.raises(floes.ParameterError, match="--y 'pressure' is not a metric"):
        plot_study(out, x="bond_types.ice.thickness", y="pressure")
    with pytest.raises(floes.ParameterError, match="--x 'simulation.dt' is not a parameter"):
        plot_study(out, x="simulation.dt", y="time")
    ax = plot_study(out, x="simulation.seed", y="broken_fraction")
    assert len(ax.lines) == 2  # one line per value of the other parameter, the thickness
    assert sorted(ax.lines[0].get_xdata()) == [1, 2]
