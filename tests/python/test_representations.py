"""One configuration, four representations (docs/design.md, "One configuration, four
representations"): the configuration calls made in Python (the record, ``sim.recipe``), the TOML
case (``floes.Case``: from_toml_string, to_toml, build), the checkpoint (record + state, restored by
replaying the record) and the prepared case of floes-sim (translated from the record). A case that
uses every configuration call goes through each, and all give the same simulation: the same calls
with the same arguments, and bitwise the same state after steps with bonds breaking and forming,
prescribed ramps, walls and every forcing. A call that one representation forgets changes the
state, so this fails."""

from __future__ import annotations

import dataclasses
import inspect
from pathlib import Path

import floes
import h5py
import numpy as np
import pytest
from cli_tools import floes_sim, run_program
from floes import cli
from floes._record import bound_calls, is_recorded
from floes.io.prepared import write_prepared

STEPS = 100  # dt = 1e-3 s: 0.1 s, through the ramps, the scheduled bonding and the failures

CASE = """\
[simulation]
dt = 1e-3
contact = "hertz"
seed = 7
quasi3d = "heave"
skin = 2.0
sort_every = 5
dt_safety = 0.5
limit_force = true

[box]
lo = [-200.0, -200.0]
hi = [400.0, 300.0]
periodic = [true, false]

[materials.ice]
density = 910.0
young = 6e9
friction = 0.6

[materials.brash]
density = 880.0
young = 3e9
poisson = 0.3
restitution = 0.3

[[walls]]
start = [-10.0, -21.2]
end = [110.0, -21.2]
material = "brash"
velocity = [0.0, 5.0]

[[walls]]
start = [100.2, 0.0]
end = [100.2, 1.0]
material = "ice"
velocity = [-5.0, 0.0]
infinite = true

[[grains]]
material = "ice"
thickness = 1.0
triangular_lattice = {size = [100.0, 60.0], radius = 10.0}

[[grains]]
material = "brash"
thickness = 0.8
velocity = [0.1, 0.0]
omega = [0.0, 0.0, 0.01]
position = [[10.0, -11.0], [30.0, -11.0], [50.0, -11.0], [70.0, -11.0], [90.0, -11.0]]
radius = [10.0, 10.0, 10.0, 10.0, 10.0]

[bond_types.strong]
young = 6e9
tensile_strength = 2e7
compressive_strength = 1e8
shear_strength = 2e7
retention = 0.995
thickness = 1.0
thickness_spread = 0.2

[bond_types.weak]
young = 3e9
length_ratio = 0.6
tensile_strength = 1e3
shear_strength = 1e3
thickness = 0.8
relaxation_time = 0.5

[[add_bonds]]
i = [LAST0, LAST1]
j = [LAST1, LAST2]
bond_type = "weak"

[[bond_neighbours]]
max_gap = 0.01
bond_type = "strong"

[[schedule_bonding]]
max_gap = 1.5
bond_type = "weak"
at = [0.03]

[[schedule_bonding]]
max_gap = 0.01
bond_type = "strong"
every = 0.05

[[prescribe_motion]]
name = "left"
band = {axis = "x", below = 15.0}
velocity = {start = [0.0, 0.0], end = [-0.5, 0.0], t0 = 0.01, t1 = 0.06}

[[prescribe_motion]]
name = "top"
band = {axis = "y", above = 30.0}
velocity = [0.0, 0.2]
omega = {start = 0.0, end = 0.1, t0 = 0.0, t1 = 0.05}

[[prescribe_motion]]
ids = [LAST4]
velocity = [0.05, 0.0]
omega = "free"

[forcing.drag]
skin_air = 1.7e-3
skin_water = 5.5e-3
form_air = 0.1
form_water = 0.1

[forcing]
wind = {grid = "wind.npz"}
current = [0.1, 0.05]
latitude = 75.0

[forcing.waves]
amplitude = [0.5, 0.2]
period = [8.0, 5.0]
direction = [0.0, 0.5]
phase = [0.0, 1.0]
ramp = 0.05

[run]
steps = STEPS

[output]
every = 25
fields = ["position", "velocity", "omega", "tilt", "force"]
stress = "all"

[checkpoint]
every = 50
at_end = true
path = "case.ckpt.h5"
"""

WIND_X = np.array([-250.0, 0.0, 450.0])
WIND_Y = np.array([-250.0, 350.0])
WIND_T = np.array([0.0, 1.0])


def wind_arrays() -> dict:
    """The wind of wind.npz: u, v (t, y, x) changing in x, y and t [m/s]."""
    tt, yy, xx = np.meshgrid(WIND_T, WIND_Y, WIND_X, indexing="ij")
    return {
        "x": WIND_X,
        "y": WIND_Y,
        "t": WIND_T,
        "u": 5.0 + 0.01 * xx + 2.0 * tt,
        "v": -2.0 + 0.005 * yy,
    }


def wind_grid() -> floes.fields.Grid:
    return floes.fields.Grid(**wind_arrays())


def n_lattice() -> int:
    return len(floes.sample.triangular_lattice(size=(100.0, 60.0), radius=10.0)[1])


def case_text() -> str:
    n = n_lattice()
    text = CASE.replace("STEPS", str(STEPS))
    for k in range(5):
        text = text.replace(f"LAST{k}", str(n + k))
    return text


@pytest.fixture(autouse=True)
def one_thread(threads):
    threads.set(1)


@pytest.fixture
def folder(tmp_path) -> Path:
    np.savez(tmp_path / "wind.npz", **wind_arrays())
    (tmp_path / "case.toml").write_text(case_text())
    return tmp_path


# ----------------------------------------------------------------------------- the record
def by_calls(extra: bool = False) -> floes.Simulation:
    """The case made by the Python calls that Case.build makes for it, in its order (walls, grains,
    bonds, schedules, prescribed groups, forcing). `extra`: also the calls a TOML case cannot
    make (release_motion, clear_drag), so that every configuration call is in the record."""
    sim = floes.Simulation(
        dt=1e-3,
        contact="hertz",
        box=floes.Box(lo=(-200.0, -200.0), hi=(400.0, 300.0), periodic=(True, False)),
        check_dt=True,
        dt_safety=0.5,
        limit_force=True,
        skin=2.0,
        sort_every=5,
        seed=7,
        quasi3d="heave",
    )
    ice = floes.Material(density=910.0, young=6e9, friction=0.6)
    brash = floes.Material(density=880.0, young=3e9, poisson=0.3, restitution=0.3)
    sim.add_wall(start=(-10.0, -21.2), end=(110.0, -21.2), material=brash, velocity=(0.0, 5.0))
    sim.add_wall(
        start=(100.2, 0.0), end=(100.2, 1.0), material=ice, velocity=(-5.0, 0.0), infinite=True
    )
    pos, rad = floes.sample.triangular_lattice(size=(100.0, 60.0), radius=10.0)
    sim.add_grains(position=pos, radius=rad, thickness=1.0, material=ice)
    n = len(rad)
    x = np.arange(10.0, 100.0, 20.0)
    sim.add_grains(
        position=np.column_stack([x, np.full(5, -11.0)]),
        radius=np.full(5, 10.0),
        thickness=0.8,
        material=brash,
        velocity=np.tile([0.1, 0.0], (5, 1)),
        omega=np.tile([0.0, 0.0, 0.01], (5, 1)),
    )
    strong = floes.BondType(
        young=6e9,
        tensile_strength=2e7,
        compressive_strength=1e8,
        shear_strength=2e7,
        retention=0.995,
        thickness=1.0,
        thickness_spread=0.2,
    )
    weak = floes.BondType(
        young=3e9,
        length_ratio=0.6,
        tensile_strength=1e3,
        shear_strength=1e3,
        thickness=0.8,
        relaxation_time=0.5,
    )
    sim.add_bonds([n, n + 1], [n + 1, n + 2], bond_type=weak)
    sim.bond_neighbours(max_gap=0.01, bond_type=strong)
    sim.schedule_bonding(max_gap=1.5, bond_type=weak, at=[0.03])
    sim.schedule_bonding(max_gap=0.01, bond_type=strong, every=0.05)
    p = sim.grains.position
    sim.prescribe_motion(
        np.flatnonzero(p[:, 0] < 15.0),
        velocity=floes.Ramp((0.0, 0.0), (-0.5, 0.0), 0.01, 0.06),
        omega=0.0,
    )
    sim.prescribe_motion(
        np.flatnonzero(p[:, 1] > 30.0), velocity=(0.0, 0.2), omega=floes.Ramp(0.0, 0.1, 0.0, 0.05)
    )
    sim.prescribe_motion(np.array([n + 4]), velocity=(0.05, 0.0), omega=None)
    if extra:
        sim.prescribe_motion(np.array([n + 3]), velocity=(0.3, 0.0))
        sim.release_motion([n + 3])  # back to integrated motion
    drag = {"skin_air": 1.7e-3, "skin_water": 5.5e-3, "form_air": 0.1, "form_water": 0.1}
    sim.set_drag(air_density=1.3, water_density=1025.0, **drag)
    if extra:
        sim.clear_drag()
        sim.set_drag(air_density=1.2, water_density=1025.0, **drag)
    sim.set_wind(wind_grid())
    sim.set_current((0.1, 0.05))
    sim.set_coriolis(75.0)
    sim.set_waves(
        floes.Waves(
            amplitude=[0.5, 0.2],
            period=[8.0, 5.0],
            direction=[0.0, 0.5],
            phase=[0.0, 1.0],
            ramp=0.05,
        )
    )
    sim.group_labels = {0: "left", 1: "top", 2: "group2"}
    return sim


def recorded_methods() -> set:
    return {
        name
        for name in dir(floes.Simulation)
        if is_recorded(inspect.getattr_static(floes.Simulation, name)) is True
    }


def same_value(a, b) -> bool:
    """Equal configuration values: numbers and arrays by value (a list and an array of the same
    numbers are the same argument), value objects field by field."""
    if isinstance(a, floes.fields.Grid) or isinstance(b, floes.fields.Grid):
        return type(a) is type(b) and all(
            same_value(getattr(a, k), getattr(b, k)) for k in ("x", "y", "t", "data")
        )
    if isinstance(a, floes.Waves) or isinstance(b, floes.Waves):
        return type(a) is type(b) and same_value(list(a._args()), list(b._args()))
    if dataclasses.is_dataclass(a) or dataclasses.is_dataclass(b):
        return type(a) is type(b) and all(
            same_value(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a)
        )
    if isinstance(a, (list, tuple, np.ndarray)) or isinstance(b, (list, tuple, np.ndarray)):
        try:
            x, y = np.asarray(a), np.asarray(b)
        except ValueError:  # ragged: element by element
            x = y = np.asarray(None)
        if x.dtype.kind in "biuf" and y.dtype.kind in "biuf":
            return (
                x.shape == y.shape
                and (x.dtype.kind == "b") == (y.dtype.kind == "b")
                and np.array_equal(x, y)
            )
        return len(a) == len(b) and all(same_value(p, q) for p, q in zip(a, b))
    if isinstance(a, (bool, np.bool_)) or isinstance(b, (bool, np.bool_)):
        return isinstance(a, (bool, np.bool_)) and isinstance(b, (bool, np.bool_)) and a == b
    return a == b


def same_calls(a: floes.Simulation, b: floes.Simulation) -> None:
    """The two records hold the same calls with the same arguments (by name, defaults
    included), however they were spelled."""
    ca, cb = bound_calls(a.recipe, floes.Simulation), bound_calls(b.recipe, floes.Simulation)
    assert [n for n, _ in ca] == [n for n, _ in cb]
    for (name, x), (_, y) in zip(ca, cb):
        assert x.keys() == y.keys(), name
        for k in x:
            assert same_value(x[k], y[k]), (name, k, x[k], y[k])


def same_state(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for k, x in a.items():
        if isinstance(x, np.ndarray):
            assert x.dtype == b[k].dtype, k
            assert np.array_equal(x, b[k], equal_nan=x.dtype.kind == "f"), k
        else:
            assert int(x) == int(b[k]), k


def test_the_case_uses_every_configuration_call():
    """The record of this test makes every configuration call floes.Simulation has: a new one
    must be added here (and to the representations that should carry it)."""
    assert {n for n, _, _ in by_calls(extra=True).recipe} == recorded_methods()
    sim = by_calls()
    sim.run(steps=STEPS)
    b = sim.bonds
    # the run goes through what the comparison should see: failures, scheduled bonds, contacts
    assert len(sim.failures) > 0 and len(b) > int(np.sum(b.created == 0.0)) > 0
    assert np.any(b.created > 0.0)


# ----------------------------------------------------------------------------- TOML, Case
def test_record_toml_case_and_simulation_agree(folder):
    case = floes.Case.from_toml(folder / "case.toml")
    again = floes.Case.from_toml_string(case.to_toml(), base_dir=folder)  # TOML -> Case -> TOML
    assert again == case
    sims = [by_calls(), case.build(), again.build()]
    for s in sims[1:]:
        same_calls(sims[0], s)
        assert s.group_labels == sims[0].group_labels
    for s in sims:
        s.run(steps=STEPS)
    for s in sims[1:]:
        same_state(sims[0].state(), s.state())


# ----------------------------------------------------------------------------- checkpoints
def test_record_checkpoint_and_restore_agree(tmp_path):
    a = by_calls(extra=True)
    a.add_output(tmp_path / "a.h5", every=20, fields=("position", "tilt"), stress="bonds")
    a.add_checkpoint(tmp_path / "periodic.ckpt.h5", every=30)
    a.run(steps=40)
    a.checkpoint(tmp_path / "a.ckpt.h5")
    b = floes.Simulation.restore(tmp_path / "a.ckpt.h5")
    assert [n for n, _, _ in b.recipe] == [n for n, _, _ in a.recipe]
    same_calls(a, b)
    assert b.group_labels == a.group_labels
    assert [o.describe() for o in b.outputs] == [o.describe() for o in a.outputs]
    same_state(a.state(), b.state())
    b.close_outputs()  # the restored one goes on without files; `a` keeps writing its own
    a.run(steps=STEPS - 40)
    b.run(steps=STEPS - 40)
    same_state(a.state(), b.state())


# ----------------------------------------------------------------------------- floes-sim
@pytest.fixture
def exe():
    path = floes_sim()
    if path is None:
        pytest.skip("floes-sim is not built here")
    return path


def floes_sim_end_state(exe, prepared: Path, folder: Path) -> dict:
    """floes-sim runs the prepared case; the state of its checkpoint at the end."""
    run_program([exe, prepared, "-o", folder / "sim.h5", "--threads", "1"], cwd=folder, check=0)
    with h5py.File(folder / "case.ckpt.h5", "r") as f:
        assert f.attrs["checkpoint_step"] == STEPS
        st = f["state"]
        state = {k: st[k][()] for k in st}
        state.update({k: int(v) for k, v in st.attrs.items()})
    (folder / "case.ckpt.h5").unlink()
    return state


def test_toml_case_prepared_for_floes_sim_agrees(folder, exe):
    assert cli.main(["prepare", str(folder / "case.toml"), "-o", str(folder / "prepared.h5")]) == 0
    got = floes_sim_end_state(exe, folder / "prepared.h5", folder)
    ref = floes.Case.from_toml(folder / "case.toml").build()
    ref.run(steps=STEPS)
    same_state(ref.state(), got)
    with h5py.File(folder / "prepared.h5", "r") as f:  # the record as a checkpoint holds it
        from floes.io.checkpoint import read_record

        prepared_record = read_record(f)
    assert [n for n, _, _ in prepared_record] == [n for n, _, _ in ref.recipe]


def test_record_prepared_for_floes_sim_agrees(folder, exe):
    """The prepared case written from the record (every configuration call, including those a
    TOML case cannot make), run by floes-sim, is the Python run."""
    case = floes.Case.from_toml(folder / "case.toml")  # the run: [run], [output], [checkpoint]
    sim = by_calls(extra=True)
    write_prepared(sim, case, folder / "prepared.h5")
    got = floes_sim_end_state(exe, folder / "prepared.h5", folder)
    sim.run(steps=STEPS)
    same_state(sim.state(), got)


def test_a_state_after_some_steps_is_prepared_and_continued(folder, exe):
    """A prepared case of a simulation that has run (its state at step 40) continues in floes-sim
    to the same end as the uninterrupted Python run."""
    case = floes.Case.from_toml(folder / "case.toml")
    sim = case.build()
    sim.run(steps=40)
    write_prepared(sim, case, folder / "prepared.h5")
    got = floes_sim_end_state(exe, folder / "prepared.h5", folder)
    sim.run(steps=STEPS - 40)
    same_state(sim.state(), got)
