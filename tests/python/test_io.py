"""H5MD output: the file layout, frames at the right steps, reading back (floes.load), a run killed
with SIGKILL, and the ParaView export read back with the vtk package."""

from __future__ import annotations

import json
import os
import select
import signal
import subprocess
import sys
import textwrap
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest

import floes
from floes import sample
from floes.analysis import find_floes, volume_averaged_stress
from floes.io.h5md import open_for_reading


@pytest.fixture(autouse=True)
def one_thread(threads):
    """These tests compare files and states, not threads: one thread, restored afterwards."""
    threads.set(1)


def bonded_sim(seed: int = 4, wall: bool = True) -> floes.Simulation:
    """~34 grains bonded, the bottom band held, the top pulled: bonds break at steps ~50-250."""
    sim = floes.Simulation(dt=5e-4, seed=seed)
    ice = floes.Material()
    pos, rad = sample.dense_packing(size=(200.0, 120.0), radius=(6.0, 18.0), seed=2)
    sim.add_grains(position=pos, radius=rad, thickness=1.5, material=ice)
    sim.bond_neighbours(
        max_gap=1.0,
        bond_type=floes.BondType(tensile_strength=1e5, thickness_spread=0.3, retention=0.995),
    )
    y = sim.grains.position[:, 1]
    sim.prescribe_motion(np.flatnonzero(y < 15), velocity=(0.0, 0.0))
    sim.prescribe_motion(
        np.flatnonzero(y > 105), velocity=floes.Ramp((0.0, 0.0), (0.0, 0.3), 0.0, 0.5)
    )
    if wall:
        sim.add_wall((-20.0, -50.0), (-20.0, 200.0), ice)
    return sim


# ----------------------------------------------------------------------------- layout
def test_h5md_layout(tmp_path):
    sim = bonded_sim()
    path = tmp_path / "out.h5"
    w = sim.add_output(path, every=25, stress="all")
    sim.run(steps=100)
    sim.close_outputs()
    n, t = sim.n_grains, 5
    assert w.frames_written == t
    with h5py.File(path, "r") as f:
        assert list(f["h5md"].attrs["version"]) == [1, 1]
        assert f["h5md/author"].attrs["name"]
        cr = f["h5md/creator"].attrs
        assert cr["name"] == "floes" and cr["version"] == floes.__version__
        assert cr["git_revision"]
        info = json.loads(cr["build_info"])
        assert info["version"] == floes.build_info()["version"] and "openmp" in info
        p = f["parameters"]
        assert p.attrs["dt"] == 5e-4 and p.attrs["seed"] == 4
        calls = [c["method"] for c in json.loads(p["recipe"][()])]
        assert calls == [
            "Simulation",
            "add_grains",
            "bond_neighbours",
            "prescribe_motion",
            "prescribe_motion",
            "add_wall",
        ]
        assert "case_toml" not in p
        assert json.loads(p.attrs["materials"])[0]["young"] == 6e9
        ice = f["particles/ice"]
        assert np.array_equal(ice["id"][()], np.arange(n))
        for name, unit in (("radius", "m"), ("thickness", "m"), ("mass", "kg")):
            assert ice[name].shape == (n,) and ice[name].attrs["unit"] == unit
        assert ice["material"].dtype == np.int32
        assert ice["box"].attrs["dimension"] == 2
        assert [
            b.decode() if isinstance(b, bytes) else b for b in ice["box"].attrs["boundary"]
        ] == ["none", "none"]
        for name, shape, unit in (
            ("position", (t, n, 2), "m"),
            ("velocity", (t, n, 2), "m s-1"),
            ("omega", (t, n, 3), "rad s-1"),
            ("tilt", (t, n, 2), "rad"),
            ("stress", (t, n, 2, 2), "Pa"),
        ):
            g = ice[name]
            assert g["value"].shape == shape and g["value"].attrs["unit"] == unit, name
            assert g["value"].compression == "gzip" and g["value"].chunks[0] == 1, name
            assert list(g["step"][()]) == [0, 25, 50, 75, 100]
            assert np.allclose(g["time"][()], np.array([0, 25, 50, 75, 100]) * 5e-4)
            assert g["time"].attrs["unit"] == "s"
            assert g["step"] == ice["position/step"], "step is shared by a hard link"
        con = f["connectivity"]
        b = len(sim.bonds)
        assert con["bonds"].shape == (b, 2)
        assert f[con["bonds"].attrs["particles_group"]].name == "/particles/ice"
        for name, unit in (
            ("bond_type", None),
            ("bond_thickness", "m"),
            ("bond_created", "s"),
            ("bond_failure_time", "s"),
            ("bond_failure_mode", None),
        ):
            assert con[name].shape == (b,)
            assert con[name].attrs.get("unit") == unit
        assert set(con["failures"]) == {"time", "i", "j", "x", "y", "mode", "bond"}
        assert con["failures/time"].shape == (len(sim.failures),) and len(sim.failures) > 0
        obs = f["observables"]
        for name, unit, shape in (
            ("kinetic_energy_translational", "J", (t,)),
            ("kinetic_energy_rotational", "J", (t,)),
            ("contact_count", "1", (t,)),
            ("bond_count", "1", (t,)),
            ("failure_count", "1", (t,)),
            ("broken_fraction", "1", (t,)),
            ("breaking_rate", "s-1", (t,)),
            ("stress", "Pa", (t, 2, 2)),
            ("stress_bonds", "Pa", (t, 2, 2)),
            ("stress_contacts", "Pa", (t, 2, 2)),
            ("reaction_force/group0", "N", (t, 2)),
            ("reaction_force/group1", "N", (t, 2)),
        ):
            assert obs[name]["value"].shape == shape and obs[name]["value"].attrs["unit"] == unit, (
                name
            )
            assert obs[name]["step"] == ice["position/step"]
    # bitwise: the last frame is the simulation's state
    traj = floes.load(path)
    g = sim.grains
    for name in ("position", "velocity", "omega", "tilt"):
        assert np.array_equal(getattr(traj, name)[-1], g[name]), name
    assert np.array_equal(traj.stress[-1], sim.grain_stress("all"))


def test_case_parameters_are_stored(tmp_path):
    root = Path(__file__).resolve().parents[2]
    case = floes.Case.from_toml(root / "examples" / "tension.toml")
    sim = case.build()
    sim.add_output(tmp_path / "t.h5", every=50)
    sim.run(steps=50)
    sim.close_outputs()
    with h5py.File(tmp_path / "t.h5", "r") as f:
        text = f["parameters/case_toml"][()].decode()
        assert floes.Case.from_toml_string(text, base_dir=case.base_dir) == case
        assert f["parameters/case/simulation"].attrs["dt"] == 5e-4
        assert f["parameters/case/bond_types/ice"].attrs["tensile_strength"] == 1e5
        assert f["parameters/case/prescribe_motion/1"].attrs["name"] == "top"
        assert set(f["observables/reaction_force"]) == {"bottom", "top"}
    assert floes.load(tmp_path / "t.h5").case_toml == case.to_toml()


# ----------------------------------------------------------------------------- frames
def reference_states(steps: list) -> dict:
    """Positions of an output-free run at each of `steps` (bitwise reference)."""
    sim = bonded_sim()
    out = {}
    for s in sorted(set(steps)):
        sim.run(steps=s - sim.step)
        out[s] = sim.grains.position.copy()
    return out


def test_frames_at_the_right_steps_and_states(tmp_path):
    sim = bonded_sim()
    a = sim.add_output(tmp_path / "a.h5", every=7)
    with pytest.raises(floes.ParameterError, match="24.6 time steps"):  # not a whole number
        sim.add_output(tmp_path / "b.h5", interval=0.0123, fields=("position",))
    b = sim.add_output(tmp_path / "b.h5", interval=0.0125, fields=("position",))  # 25 steps
    sim.run(steps=30)
    sim.run(time=0.0065)  # 13 steps
    sim.run(steps=8)
    sim.close_outputs()
    assert sim.step == 51
    ta, tb = floes.load(tmp_path / "a.h5"), floes.load(tmp_path / "b.h5")
    assert list(ta.step) == [0, 7, 14, 21, 28, 35, 42, 49]
    assert list(tb.step) == [0, 25, 50]
    assert np.array_equal(tb.time, np.array([0, 25, 50]) * 5e-4)
    assert a.frames_written == 8 and b.frames_written == 3
    ref = reference_states(list(ta.step) + list(tb.step))
    for t in (ta, tb):
        for k, s in enumerate(t.step):
            assert np.array_equal(t.position[k], ref[s]), (t.path.name, s)
    # attached after a run: the first frame is the first due step from there on
    sim2 = bonded_sim()
    sim2.run(steps=5)
    sim2.add_output(tmp_path / "c.h5", every=7)
    sim2.run(steps=10)
    sim2.close_outputs()
    assert list(floes.load(tmp_path / "c.h5").step) == [7, 14]


def test_output_argument_errors(tmp_path):
    sim = bonded_sim()
    with pytest.raises(floes.ParameterError, match="give exactly one of every"):
        sim.add_output(tmp_path / "x.h5")
    with pytest.raises(floes.ParameterError, match="give exactly one of every"):
        sim.add_output(tmp_path / "x.h5", every=3, interval=1.0)
    with pytest.raises(
        floes.ParameterError, match=r"every = 0 is not allowed; it must be an integer >= 1"
    ):
        sim.add_output(tmp_path / "x.h5", every=0)
    with pytest.raises(floes.ParameterError, match=r"interval = -1 s is not allowed"):
        sim.add_output(tmp_path / "x.h5", interval=-1.0)
    with pytest.raises(floes.ParameterError, match="fields: 'pressure' is not allowed"):
        sim.add_output(tmp_path / "x.h5", every=3, fields=("position", "pressure"))
    with pytest.raises(floes.ParameterError, match="stress = 'walls' is not allowed"):
        sim.add_output(tmp_path / "x.h5", every=3, stress="walls")
    sim.add_output(tmp_path / "x.h5", every=3)
    with pytest.raises(floes.ParameterError, match="is already used by this simulation's output"):
        sim.add_output(tmp_path / "x.h5", every=5)
    sim.run(steps=3)
    sim.add_grains(
        position=[[500.0, 500.0]], radius=[5.0], thickness=1.0, material=floes.Material()
    )
    with pytest.raises(floes.ParameterError, match="grains were added after the output started"):
        sim.run(steps=3)
    sim.close_outputs()
    with h5py.File(tmp_path / "plain.h5", "w") as f:
        f["x"] = 1
    with pytest.raises(floes.ParameterError, match="not an H5MD output of floes"):
        floes.load(tmp_path / "plain.h5")
    with pytest.raises(FileNotFoundError):
        floes.load(tmp_path / "missing.h5")
    traj = floes.load(tmp_path / "x.h5")
    with pytest.raises(IndexError, match="frame 5 is out of range; the file holds 2 frames"):
        traj.position[5]
    other = bonded_sim()
    other.add_output(tmp_path / "x.h5", every=3, fields=("position",), append=True)
    with pytest.raises(floes.ParameterError, match="append with the same fields, stress and observables"):
        other.run(steps=3)


# ----------------------------------------------------------------------------- reading back
def test_load_frames_bonds_floes_and_observables(tmp_path):
    sim = bonded_sim()
    sim.add_output(tmp_path / "o.h5", every=50)
    ref = bonded_sim()
    expect = []
    for s in range(0, 301, 50):
        ref.run(steps=s - ref.step)
        b = ref.bonds
        expect.append(
            dict(
                step=s,
                position=ref.grains.position.copy(),
                intact=np.flatnonzero(b["intact"]),
                floes=find_floes(ref),
                ke=ref.kinetic_energy(),
                broken=(len(b) - ref.bond_count()) / len(b),
                force=ref.group_force(np.flatnonzero(bonded_sim().grains.position[:, 1] > 105)),
                stress=volume_averaged_stress(
                    ref.grain_stress("all"), ref.grains.radius, ref.grains.thickness
                ),
                contacts=ref.contact_count(),
                failures=len(ref.failures),
            )
        )
    sim.run(steps=300)
    sim.close_outputs()
    traj = floes.load(tmp_path / "o.h5")
    assert len(traj) == traj.n_frames == 7 and traj.n_grains == sim.n_grains
    assert traj.index(0.051) == 2 and traj.index(1e9) == 6
    obs = traj.observables
    prev = None
    for k, e in enumerate(expect):
        assert traj.step[k] == e["step"]
        assert np.array_equal(traj.position[k], e["position"])
        assert np.array_equal(traj.snapshot(k)["position"], e["position"])
        b = traj.bonds_at(k)
        assert np.array_equal(b["index"], e["intact"]), k
        fl = traj.floes_at(k)
        assert fl.n_floes == e["floes"].n_floes and np.array_equal(
            np.sort(fl.sizes), np.sort(e["floes"].sizes)
        )
        assert obs["kinetic_energy_translational"][k] == e["ke"]["translational"]
        assert obs["broken_fraction"][k] == e["broken"]
        assert obs["contact_count"][k] == e["contacts"] and obs["failure_count"][k] == e["failures"]
        assert np.array_equal(obs["reaction_force/group1"][k], e["force"])
        assert np.allclose(
            obs["stress"][k], e["stress"], rtol=1e-12, atol=1e-9 * np.abs(e["stress"]).max()
        )
        if prev is not None:
            rate = (e["failures"] - prev["failures"]) / (traj.time[k] - traj.time[k - 1])
            assert obs["breaking_rate"][k] == pytest.approx(rate)
        prev = e
    assert expect[-1]["broken"] > 0.1, "bonds broke during the run"
    # bonds by their records: a failed bond's time is the failure table's
    fl = traj.failures
    assert np.array_equal(traj.bonds["failure_time"][fl["bond"]], fl["time"])
    assert np.all(np.isnan(traj.bonds["failure_time"][traj.bonds_at(-1)["index"]]))
    assert traj.bonds_at(time=0.0)["i"].size == len(traj.bonds)


def test_load_during_a_run_sees_every_frame_written(tmp_path):
    sim = bonded_sim()
    sim.add_output(tmp_path / "o.h5", every=10)
    sim.run(steps=50)
    mid = floes.load(tmp_path / "o.h5")  # the writer is still open (SWMR)
    assert list(mid.step) == [0, 10, 20, 30, 40, 50]
    assert np.array_equal(mid.position[-1], sim.grains.position)
    sim.run(steps=20)
    sim.close_outputs()
    assert list(floes.load(tmp_path / "o.h5").step) == list(range(0, 71, 10))


# ----------------------------------------------------------------------------- SIGKILL
KILLED_RUN = textwrap.dedent("""
    import sys
    sys.path.insert(0, {here!r})
    import floes
    from test_io import bonded_sim
    floes.set_num_threads(1)
    sim = bonded_sim()
    sim.add_output({path!r}, every=3)
    sim.run(steps=60)
    sim.outputs[0].flush()  # the 21 frames so far are on disk
    print("written", flush=True)
    while True:
        sim.run(steps=3)
""")


def test_sigkill_leaves_a_readable_file(tmp_path):
    path = tmp_path / "killed.h5"
    script = tmp_path / "run.py"
    script.write_text(KILLED_RUN.format(here=str(Path(__file__).parent), path=str(path)))
    env = dict(os.environ, OMP_NUM_THREADS="1")
    p = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True, env=env)
    try:
        ready, _, _ = select.select([p.stdout], [], [], 120)  # no read without a timeout
        assert ready, "the run did not report its first frames within 120 s"
        line = p.stdout.readline()
        assert line.strip() == "written", line
        time.sleep(0.2)  # frames go on being written; the kill lands anywhere among them
    finally:
        p.send_signal(signal.SIGKILL)
        p.wait(timeout=30)
        p.stdout.close()
    assert p.returncode == -signal.SIGKILL
    traj = floes.load(path)  # the writer never closed the file
    assert traj.n_frames >= 21
    assert list(traj.step) == list(range(0, 3 * traj.n_frames, 3))
    for name, v in traj.observables.items():
        assert len(v) == traj.n_frames, name
    ref = bonded_sim()
    ref.run(steps=int(traj.step[-1]))
    assert np.array_equal(traj.position[-1], ref.grains.position)
    assert np.array_equal(traj.velocity[-1], ref.grains.velocity)
    # appending to the killed file: frames after the simulation's step go, later ones follow
    again = bonded_sim()
    again.run(steps=30)
    again.add_output(path, every=3, append=True)
    again.run(steps=9)
    again.close_outputs()
    t2 = floes.load(path)
    assert list(t2.step) == list(range(0, 40, 3))
    with h5py.File(path, "r") as f:  # a clean close: the file opens without SWMR
        assert f["particles/ice/position/value"].shape[0] == 14


# ----------------------------------------------------------------------------- ParaView
def test_vtk_export_reads_back(tmp_path):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    sim = bonded_sim()
    sim.add_output(tmp_path / "o.h5", every=100)
    sim.run(steps=300)
    sim.close_outputs()
    pvd = floes.io.export_vtk(tmp_path / "o.h5", tmp_path / "vtk")
    traj = floes.load(tmp_path / "o.h5")
    sets = ET.parse(pvd).getroot().find("Collection").findall("DataSet")
    assert [float(d.get("timestep")) for d in sets] == list(traj.time)
    for k, d in enumerate(sets):
        r = vtk.vtkXMLPolyDataReader()
        r.SetFileName(str(pvd.parent / d.get("file")))
        r.Update()
        poly = r.GetOutput()
        assert poly.GetNumberOfPoints() == traj.n_grains
        pts = vtk_to_numpy(poly.GetPoints().GetData())
        assert np.array_equal(pts[:, :2], traj.position[k]) and np.all(pts[:, 2] == 0)
        pd = poly.GetPointData()
        assert np.array_equal(vtk_to_numpy(pd.GetArray("radius")), traj.radius)
        assert np.array_equal(vtk_to_numpy(pd.GetArray("id")), traj.id)
        vel = vtk_to_numpy(pd.GetArray("velocity"))
        assert np.array_equal(vel[:, :2], traj.velocity[k]) and vel.shape[1] == 3
        assert vtk_to_numpy(pd.GetArray("omega")).shape == (traj.n_grains, 3)
        b = traj.bonds_at(k)
        lines = poly.GetLines()
        assert (
            lines.GetNumberOfCells() == len(b)
            and poly.GetVerts().GetNumberOfCells() == traj.n_grains
        )
        conn = vtk_to_numpy(lines.GetConnectivityArray()).reshape(-1, 2)
        assert np.array_equal(conn, np.column_stack([b["i"], b["j"]]))
    assert len(traj.bonds_at(0)) > len(traj.bonds_at(-1)), "the export shows broken bonds gone"


def test_open_for_reading_plain_file(tmp_path):
    with h5py.File(tmp_path / "x.h5", "w") as f:
        f["a"] = 1
    with open_for_reading(tmp_path / "x.h5") as f:
        assert f["a"][()] == 1
