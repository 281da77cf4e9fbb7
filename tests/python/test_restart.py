"""Checkpoint and restart: a restored simulation continues bitwise as the uninterrupted run (bonds
breaking around the restart point, contacts, walls, schedules, forcing), appends to its output
without duplicating frames, and refuses what a checkpoint cannot hold (Python callables)."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

import floes
from floes.io import CheckpointError
from test_io import bonded_sim

@pytest.fixture(autouse=True)
def one_thread(threads):
    threads.set(1)  # small systems: a thread team costs more than the work


def assert_same_state(a: floes.Simulation, b: floes.Simulation) -> None:
    sa, sb = a._cpp.get_state(), b._cpp.get_state()
    assert sa.keys() == sb.keys()
    for k in sa:
        if isinstance(sa[k], np.ndarray):
            assert sa[k].dtype == sb[k].dtype, k
            assert np.array_equal(sa[k], sb[k], equal_nan=sa[k].dtype.kind == "f"), k
        else:
            assert sa[k] == sb[k], k


def test_restart_is_bitwise_with_bonds_breaking(tmp_path):
    a = bonded_sim()
    a.run(steps=150)
    at_restart = len(a.failures)
    a.checkpoint(tmp_path / "ck.h5")
    a.run(steps=350)
    b = floes.Simulation.restore(tmp_path / "ck.h5")
    assert b.step == 150 and len(b.failures) == at_restart
    b.run(steps=350)
    c = bonded_sim()
    c.run(steps=500)
    assert 0 < at_restart < len(c.failures), "bonds break before and after the restart point"
    assert c.contact_count() > 0
    assert_same_state(a, b)
    assert_same_state(c, b)
    for name in ("position", "velocity", "omega", "tilt", "force", "moment"):
        assert np.array_equal(b.grains[name], c.grains[name]), name
    assert b.recipe[0][0] == "__init__" and [n for n, _, _ in b.recipe] == [
        n for n, _, _ in a.recipe
    ]


def test_restart_appends_to_the_output_without_duplicates(tmp_path):
    ref = bonded_sim()
    ref.add_output(tmp_path / "ref.h5", every=20, stress="bonds")
    ref.run(steps=500)
    ref.close_outputs()

    a = bonded_sim()
    a.add_output(tmp_path / "out.h5", every=20, stress="bonds")
    a.run(steps=150)
    a.checkpoint(tmp_path / "ck.h5")
    a.run(steps=100)  # frames 160 .. 240 are written, then the run "dies"
    a.close_outputs()
    assert list(floes.load(tmp_path / "out.h5").step)[-1] == 240
    b = floes.Simulation.restore(tmp_path / "ck.h5")  # reattaches out.h5 in append mode
    assert [o.kind for o in b.outputs] == ["output"]
    b.run(steps=350)
    b.close_outputs()
    r, o = floes.load(tmp_path / "ref.h5"), floes.load(tmp_path / "out.h5")
    assert list(o.step) == list(r.step) == list(range(0, 501, 20))
    for name in ("position", "velocity", "omega", "tilt", "stress"):
        assert np.array_equal(getattr(o, name)[:], getattr(r, name)[:]), name
    for name in r.observables:
        assert np.array_equal(o.observables[name], r.observables[name]), name
    for name in r.bonds:
        assert np.array_equal(o.bonds[name], r.bonds[name], equal_nan=True), name
    for name in r.failures:
        assert np.array_equal(o.failures[name], r.failures[name]), name


def test_periodic_checkpoints_and_restore_without_outputs(tmp_path):
    a = bonded_sim()
    ck = a.add_checkpoint(tmp_path / "p.h5", every=100)
    a.add_output(tmp_path / "o.h5", every=50)
    a.run(steps=250)
    assert ck.written == 2
    assert floes.io.Checkpoint(tmp_path / "p.h5").step == 200
    a.run(steps=100)
    a.close_outputs()
    assert ck.written == 3 and floes.io.Checkpoint(tmp_path / "p.h5").step == 300
    b = floes.Simulation.restore(tmp_path / "p.h5", outputs=False)
    assert b.outputs == []
    b.run(steps=50)
    a2 = bonded_sim()
    a2.run(steps=350)
    assert_same_state(a2, b)
    assert not list(tmp_path.glob(".*.tmp")), "no temporary files are left"


def test_restart_with_walls_schedules_forcing_and_a_periodic_box(tmp_path):
    def build():
        box = floes.Box(lo=(0.0, 0.0), hi=(300.0, 200.0), periodic=(True, False))
        sim = floes.Simulation(dt=5e-4, contact="hertz", box=box, seed=9, quasi3d="heave")
        ice = floes.Material(friction=0.5)
        pos, rad = floes.sample.dense_packing(
            size=(300.0, 150.0), radius=(8.0, 20.0), seed=3, periodic=(True, False)
        )
        sim.add_grains(
            position=pos,
            radius=rad,
            thickness=1.0,
            material=ice,
            velocity=np.tile([0.2, 0.0], (len(rad), 1)),
        )
        bt = floes.BondType(tensile_strength=3e4, thickness_spread=0.4, relaxation_time=0.1)
        sim.bond_neighbours(max_gap=0.5, bond_type=bt)
        sim.schedule_bonding(max_gap=0.5, bond_type=floes.BondType(retention=0.99), every=0.05)
        sim.schedule_bonding(max_gap=1.0, bond_type=bt, at=[0.07, 0.12])
        sim.add_wall((0.0, 190.0), (300.0, 190.0), ice, velocity=(0.0, -2.0))
        sim.set_drag(skin_air=1.7e-3, skin_water=5.5e-3, form_air=0.1, form_water=0.1)
        sim.set_wind((20.0, -5.0))
        sim.set_coriolis(80.0)
        sim.set_waves(
            floes.Waves.jonswap(hs=2.0, tp=8.0, n_frequencies=4, n_directions=3, ramp=0.05)
        )
        ids = np.flatnonzero(sim.grains.position[:, 1] < 20)
        sim.prescribe_motion(ids, velocity=(0.0, 0.0), omega=floes.Ramp(0.0, 0.1, 0.0, 0.1))
        sim.release_motion(ids[:2])
        return sim

    a = build()
    a.run(steps=160)
    a.checkpoint(tmp_path / "ck.h5")
    a.run(steps=140)
    b = floes.Simulation.restore(tmp_path / "ck.h5")
    b.run(steps=140)
    c = build()
    c.run(steps=300)
    assert_same_state(a, b)
    assert_same_state(c, b)
    st = b._cpp.get_state()
    assert list(st["schedule_done"]) == [3, 2], (
        "scheduled bondings happened on both sides of the restart"
    )
    assert list(a.__dict__["_recipe"][-1][2]["ids"]) == list(b.recipe[-1][2]["ids"])
    assert isinstance(b.forcing["waves"], floes.Waves) and b.forcing["latitude"] == 80.0


def test_checkpoint_of_a_case_keeps_the_case(tmp_path):
    root = Path(__file__).resolve().parents[2]
    case = floes.Case.from_toml(root / "examples" / "tension.toml")
    sim = case.build()
    sim.run(steps=20)
    sim.checkpoint(tmp_path / "ck.h5")
    ck = floes.io.Checkpoint(tmp_path / "ck.h5")
    assert ck.case() == case and ck.step == 20 and ck.group_labels == {0: "bottom", 1: "top"}
    b = floes.Simulation.restore(tmp_path / "ck.h5")
    assert b.__dict__["_case"] == case
    b.run(steps=30)
    sim.run(steps=30)
    assert_same_state(sim, b)


def test_callables_cannot_be_checkpointed(tmp_path):
    sim = bonded_sim()
    sim.prescribe_motion([0], velocity=lambda t: (0.0, 0.1 * t))
    with pytest.raises(
        CheckpointError,
        match=r"sim\.prescribe_motion\(velocity=\.\.\.\) is a Python callable "
        r"\(.*<lambda>\); a checkpoint cannot hold code",
    ):
        sim.checkpoint(tmp_path / "ck.h5")
    assert not (tmp_path / "ck.h5").exists()
    sim2 = bonded_sim()
    sim2.set_drag(skin_air=1.7e-3, skin_water=5.5e-3, form_air=0.1, form_water=0.1)
    sim2.set_wind(floes.fields.Function(lambda x, y, t: (np.ones_like(x), np.zeros_like(x))))
    with pytest.raises(
        CheckpointError, match=r"sim\.set_wind\(wind=\.\.\.\)\..* is a Python callable"
    ):
        sim2.checkpoint(tmp_path / "ck2.h5")
    assert issubclass(CheckpointError, floes.ParameterError)


def test_recipe_records_what_was_passed(tmp_path):
    sim = floes.Simulation(dt=1e-3, contact=floes.Linear(stiffness=1e6))
    pos = np.array([[0.0, 0.0], [3.0, 0.0]])
    sim.add_grains(position=pos, radius=[1.0, 1.0], thickness=1.0, material=floes.Material())
    pos[:] = 99.0  # changing the caller's array later does not change the record
    sim.run(steps=5)
    with pytest.raises(floes.ParameterError):
        sim.add_grains(position=[[0.0]], radius=[1.0], thickness=1.0, material=floes.Material())
    names = [n for n, _, _ in sim.recipe]
    assert names == ["__init__", "add_grains"], "failed calls and runs are not recorded"
    assert np.array_equal(sim.recipe[1][2]["position"], [[0.0, 0.0], [3.0, 0.0]])
    sim.checkpoint(tmp_path / "ck.h5")
    b = floes.Simulation.restore(tmp_path / "ck.h5")
    assert b.contact == floes.Linear(stiffness=1e6)
    assert_same_state(sim, b)


def test_bad_checkpoint_files(tmp_path):
    with h5py.File(tmp_path / "x.h5", "w") as f:
        f.attrs["floes_kind"] = "output"
    with pytest.raises(CheckpointError, match="not a floes checkpoint"):
        floes.Simulation.restore(tmp_path / "x.h5")
    with pytest.raises(FileNotFoundError):
        floes.Simulation.restore(tmp_path / "missing.h5")


def test_restore_in_the_same_process_and_closed_outputs(tmp_path):
    a = bonded_sim()
    w = a.add_output(tmp_path / "o.h5", every=10)
    a.run(steps=50)
    a.checkpoint(tmp_path / "ck.h5")
    b = floes.Simulation.restore(tmp_path / "ck.h5")
    with pytest.raises(floes.ParameterError, match="is open in this process by another output"):
        b.run(steps=10)
    w.close()  # a closed output stays closed: a's runs no longer write (and never truncate) it
    a.run(steps=30)
    assert w.closed and list(floes.load(tmp_path / "o.h5").step) == [0, 10, 20, 30, 40, 50]
    b.run(steps=30)
    b.close_outputs()
    assert list(floes.load(tmp_path / "o.h5").step) == [0, 10, 20, 30, 40, 50, 60, 70, 80]
    with pytest.raises(floes.ParameterError, match="the output is closed"):
        w.write(a)
