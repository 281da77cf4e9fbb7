"""Case files (floes.Case): round trips, building, sample sources and every class of bad input with
its message (key path, value, allowed range, unit)."""

from __future__ import annotations

import doctest
import re
from pathlib import Path

import h5py
import numpy as np
import pytest

import floes
import floes.config
from floes.config import Case, CaseError

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples").glob("*.toml"))

@pytest.fixture(autouse=True)
def one_thread(threads):
    threads.set(1)  # small systems: a thread team costs more than the work

BASE = """
[simulation]
dt = 1e-3
contact = {law = "linear", stiffness = 1e6}
[materials.ice]
[[grains]]
material = "ice"
thickness = 1.0
position = [[0.0, 0.0], [3.0, 0.0], [6.0, 0.0]]
radius = [1.0, 1.0, 1.0]
[run]
steps = 10
"""

FULL = """
[simulation]
dt = 5e-4
contact = "hertz"
check_dt = true
dt_safety = 0.3
limit_force = true
skin = 2.0
sort_every = 10
seed = 11
quasi3d = "design"

[box]
lo = [-100.0, -100.0]
hi = [400.0, 300.0]
periodic = [false, false]

[materials.ice]
density = 900.0
friction = 0.6
[materials.rock]
young = 3e10

[[walls]]
start = [-50.0, -60.0]
end = [350.0, -60.0]
material = "rock"
velocity = [0.0, 0.01]

[[grains]]
material = "ice"
thickness = 1.2
velocity = [0.1, 0.0]
omega = [0.0, 0.0, 0.001]
[grains.dense_packing]
size = [200.0, 100.0]
radius = [6.0, 18.0]
seed = 4

[[grains]]
material = "ice"
thickness = 1.0
[grains.triangular_lattice]
size = [80.0, 40.0]
radius = 8.0
gap = 0.01
origin = [250.0, 0.0]

[bond_types.old]
young = 9e9
tensile_strength = 5e4
thickness = 0.5
thickness_spread = 0.2
relaxation_time = 0.1
[bond_types.new]
retention = 0.99

[[bond_neighbours]]
max_gap = 0.5
bond_type = "old"

[[add_bonds]]
i = [0, 1]
j = [2, 3]
bond_type = "new"

[[schedule_bonding]]
max_gap = 0.1
bond_type = "new"
every = 0.5

[[schedule_bonding]]
max_gap = 0.2
bond_type = "new"
at = [0.25, 0.75]

[[prescribe_motion]]
name = "bottom"
band = {axis = "y", below = 15.0}

[[prescribe_motion]]
name = "top"
band = {axis = "y", above = 85.0, below = 200.0}
velocity = {start = [0.0, 0.0], end = [0.0, 0.1], t0 = 0.0, t1 = 1.0}
omega = {start = 0.0, end = 0.01, t0 = 0.0, t1 = 2.0}

[[prescribe_motion]]
ids = [0]
omega = "free"

[forcing.drag]
skin_air = 1.7e-3
skin_water = 5.5e-3
form_air = 0.1
form_water = 0.1
[forcing]
wind = [10.0, 2.0]
current = [0.1, 0.0]
latitude = 75.0
[forcing.waves]
amplitude = [0.5, 0.2]
period = [10.0, 6.0]
direction = [0.0, 0.5]
ramp = 2.0

[run]
time = 1.0
threads = 1

[output]
path = "out/full.h5"
interval = 0.1
fields = ["position", "velocity", "angle", "force"]
stress = "bonds"

[checkpoint]
path = "out/full.ckpt.h5"
every = 500
at_end = true
"""


def error(text: str, base_dir=None) -> str:
    with pytest.raises(CaseError) as e:
        Case.from_toml_string(text, base_dir=base_dir).build()
    return str(e.value)


# ----------------------------------------------------------------------------- round trips
@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_examples_round_trip(path):
    case = Case.from_toml(path)
    again = Case.from_toml_string(case.to_toml(), base_dir=case.base_dir)
    assert again == case
    assert again.to_toml() == case.to_toml()
    assert again.full_dict() == case.full_dict()


def test_full_case_round_trips_and_builds(tmp_path):
    case = Case.from_toml_string(FULL, base_dir=tmp_path)
    assert Case.from_toml_string(case.to_toml(), base_dir=tmp_path) == case
    # changing any value breaks equality
    other = Case.from_toml_string(FULL.replace("seed = 11", "seed = 12"), base_dir=tmp_path)
    assert other != case
    sim = case.build()
    assert sim.dt == 5e-4 and sim.seed == 11 and sim.quasi3d == "design"
    assert sim.box.lo == (-100.0, -100.0) and sim.box.hi == (400.0, 300.0)
    assert [m.density for m in sim.materials] == [910.0, 900.0]  # rock (the wall) first, then ice
    assert len(sim.bond_types) == 2
    blocks = [k for n, a, k in sim.recipe if n == "add_grains"]
    assert np.all(blocks[0]["velocity"] == [0.1, 0.0]) and np.all(
        blocks[0]["omega"] == [0, 0, 0.001]
    )
    assert np.all(blocks[0]["thickness"] == 1.2) and blocks[1]["thickness"] == 1.0
    labels = sim.__dict__["_group_labels"]
    assert labels == {0: "bottom", 1: "top", 2: "group2"}
    assert sim.forcing["wind"] == (10.0, 2.0) and sim.forcing["latitude"] == 75.0
    assert sim.forcing["waves"].n_components == 2
    assert case.output_path() == tmp_path / "out/full.h5"
    assert case.checkpoint_path(case.output_path()) == tmp_path / "out/full.ckpt.h5"
    assert case.steps() == 2000
    # the recorded construction mirrors the tables, in the documented order
    names = [n for n, _, _ in sim.recipe]
    assert names[:2] == ["__init__", "add_wall"]
    assert names.count("add_grains") == 2 and names.count("schedule_bonding") == 2
    assert (
        names.index("add_bonds") < names.index("bond_neighbours") < names.index("schedule_bonding")
    )
    assert names[-5:] == ["set_drag", "set_wind", "set_current", "set_coriolis", "set_waves"]


def test_band_rule_selects_by_centre():
    case = Case.from_toml_string(FULL)
    sim = case.build()
    y = sim.grains.position[:, 1]
    groups = [k for n, a, k in sim.recipe if n == "prescribe_motion"]
    assert np.array_equal(np.sort(groups[0]["ids"]), np.flatnonzero(y < 15.0))
    assert np.array_equal(np.sort(groups[1]["ids"]), np.flatnonzero((y > 85.0) & (y < 200.0)))
    assert isinstance(groups[1]["velocity"], floes.Ramp) and groups[1]["velocity"].end == (0.0, 0.1)
    assert groups[2]["omega"] is None


def test_case_defaults_mirror_the_api():
    """Every default of the case tables is the Python API's default."""
    import inspect

    c = floes.config
    init = inspect.signature(inspect.unwrap(floes.Simulation.__init__))
    for name, f in c.SimulationTable.model_fields.items():
        if name in ("dt",):
            continue
        default = init.parameters[name].default
        assert f.default == default, name
    for name, f in c.MaterialTable.model_fields.items():
        assert f.default == getattr(floes.Material(), name), name
    for name, f in c.BondTypeTable.model_fields.items():
        assert f.default == getattr(floes.BondType(), name), name
    dp = inspect.signature(floes.sample.dense_packing)
    for name, f in c.DensePacking.model_fields.items():
        if dp.parameters[name].default is not inspect.Parameter.empty:
            d = dp.parameters[name].default
            assert f.default == (list(d) if isinstance(d, tuple) else d), name


def test_docstring_example_runs():
    failures, tests = doctest.testmod(floes.config, optionflags=doctest.ELLIPSIS)
    assert tests > 0 and failures == 0


# ----------------------------------------------------------------------------- sample sources
def test_grains_from_npz_csv_and_h5(tmp_path):
    pos = np.array([[0.0, 0.0], [2.5, 0.0], [5.0, 0.5]])
    rad = np.array([1.0, 1.2, 1.1])
    thk = np.array([1.0, 1.5, 2.0])
    np.savez(tmp_path / "s.npz", position=pos, radius=rad, thickness=thk)
    np.savetxt(
        tmp_path / "s.csv",
        np.column_stack([pos, rad]),
        delimiter=",",
        header="x,y,radius",
        comments="",
    )
    with h5py.File(tmp_path / "s.h5", "w") as f:
        f["position"] = pos
        f["radius"] = rad
    base = BASE.replace(
        "position = [[0.0, 0.0], [3.0, 0.0], [6.0, 0.0]]\nradius = [1.0, 1.0, 1.0]\n", ""
    )
    for name, thick in (("s.npz", None), ("s.csv", 1.0), ("s.h5", 1.0)):
        text = base.replace("thickness = 1.0\n", f"thickness = {thick}\n" if thick else "")
        text = text.replace("[run]", f'[grains.file]\npath = "{name}"\n[run]')
        sim = Case.from_toml_string(text, base_dir=tmp_path).build()
        assert np.array_equal(sim.grains.position, pos), name
        assert np.array_equal(sim.grains.radius, rad), name
        assert np.array_equal(sim.grains.thickness, thk if thick is None else np.ones(3)), name
    # thickness both in the case and in the file
    text = base.replace("[run]", '[grains.file]\npath = "s.npz"\n[run]')
    msg = error(text, tmp_path)
    assert "grains[0].thickness is given both in the case and in the file 's.npz'" in msg


def test_grains_from_a_floes_output(tmp_path):
    sim = Case.from_toml_string(BASE).build()
    sim.add_output(tmp_path / "o.h5", every=5)
    sim.run(steps=10)
    sim.close_outputs()
    base = BASE.replace(
        "position = [[0.0, 0.0], [3.0, 0.0], [6.0, 0.0]]\nradius = [1.0, 1.0, 1.0]\n", ""
    )
    base = base.replace("thickness = 1.0\n", "")
    text = base.replace("[run]", '[grains.file]\npath = "o.h5"\nframe = 1\n[run]')
    again = Case.from_toml_string(text, base_dir=tmp_path).build()
    assert np.array_equal(again.grains.position, floes.load(tmp_path / "o.h5").position[1])


# ----------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "text, expected",
    [
        # missing keys
        ("[run]\nsteps = 1", "simulation is missing; give a [simulation] table"),
        (
            "[simulation]\n[run]\nsteps = 1",
            "simulation.dt is missing; give time step Δt: a number in (0, inf) s",
        ),
        (
            BASE.replace('material = "ice"\nthickness = 1.0\n', "thickness = 1.0\n"),
            "grains[0].material is missing",
        ),
        (
            BASE.replace("thickness = 1.0\n", ""),
            "grains[0].thickness is missing; give the grain thickness h [m], > 0",
        ),
        (
            BASE.replace("[run]\nsteps = 10", "[run]"),
            "run: give exactly one of steps (an integer >= 0) or time [s]",
        ),
        # unknown keys (with a suggestion)
        (
            "[simulation]\ndtt = 1e-3\n[run]\nsteps=1",
            "simulation.dtt: unknown key 'dtt' in simulation; did you mean 'dt'?",
        ),
        (
            BASE + "[materials.ice2]\nyoungs = 1e9\n",
            "materials.ice2.youngs: unknown key 'youngs' in materials.ice2; did you mean 'young'?",
        ),
        (BASE + "[bogus]\nx = 1\n", "bogus: unknown key 'bogus' in the case"),
        # wrong types
        (
            BASE.replace("dt = 1e-3", 'dt = "1e-3"'),
            "simulation.dt = '1e-3' is not allowed; it must be a number in (0, inf) s",
        ),
        (
            BASE.replace("steps = 10", "steps = 1.5"),
            "run.steps = 1.5 is not allowed; it must be an integer in [0, inf)",
        ),
        (
            BASE + "[materials.b]\nyoung = true\n",
            "materials.b.young = true is not allowed; it must be a number in (0, inf) Pa",
        ),
        (
            BASE.replace("[simulation]", "[simulation]\ncheck_dt = 1"),
            "simulation.check_dt = 1 is not allowed; it must be true or false",
        ),
        ("simulation = 3\n[run]\nsteps = 1", "simulation = 3 is not allowed; it must be a table"),
        (
            BASE
            + '[[walls]]\nstart = [0, 0]\nend = [1, 0]\nmaterial = "ice"\nvelocity = [0, "a"]\n',
            "walls[0].velocity[1] = 'a' is not allowed; it must be a number [m/s]",
        ),
        # out of range, with unit and range
        (
            BASE.replace("dt = 1e-3", "dt = -1e-3"),
            "simulation.dt = -0.001 s is not allowed; it must lie in (0, inf) s",
        ),
        (
            BASE + "[bond_types.ice]\ntensile_strength = -5.0\n",
            "bond_types.ice.tensile_strength = -5 Pa is not allowed; it must lie in (0, inf) Pa",
        ),
        (
            BASE + "[materials.b]\npoisson = 0.7\n",
            "materials.b.poisson = 0.7 is not allowed; it must lie in (-1, 0.5)",
        ),
        (
            BASE + "[materials.b]\nrestitution = 0.0\n",
            "materials.b.restitution = 0 is not allowed; it must lie in (0, 1]",
        ),
        (
            BASE.replace("stiffness = 1e6", "stiffness = 0"),
            "simulation.contact.stiffness = 0 N/m is not allowed; it must lie in (0, inf) N/m",
        ),
        (
            BASE.replace("[simulation]", "[simulation]\nskin = inf"),
            "simulation.skin = inf is not allowed; it must be a finite number",
        ),
        (
            BASE + "[output]\nevery = 0\n",
            "output.every = 0 is not allowed; it must lie in [1, inf)",
        ),
        (
            BASE + "[bond_types.b]\nthickness = 1.0\nthickness_spread = 2.0\n",
            "bond_types.b.thickness_spread = 2 m is not allowed; it must lie in [0, 2) m",
        ),
        (
            BASE + "[forcing]\nlatitude = 95.0\n",
            "forcing.latitude = 95 degrees is not allowed; it must be a number in [-90, 90]",
        ),
        (
            BASE
            + "[forcing.drag]\nskin_air = -1.0\nskin_water = 0.0\nform_air = 0.0\nform_water = 0.0\n",
            "forcing.drag.skin_air = -1 is not allowed; it must lie in [0, inf)",
        ),
        # choices and shapes
        (
            BASE.replace('contact = {law = "linear", stiffness = 1e6}', 'contact = "linear"'),
            'simulation.contact = \'linear\' is not allowed; choose one of "hertz-disk", "hertz" or {law = "linear"',
        ),
        (
            BASE.replace("[simulation]", '[simulation]\nquasi3d = "flat"'),
            "simulation.quasi3d = 'flat' is not allowed; choose one of 'planar', 'design' or 'heave'",
        ),
        (
            BASE + '[output]\nfields = ["position", "pressure"]\n',
            "output.fields[1] = 'pressure' is not allowed; choose one of",
        ),
        (
            BASE + "[box]\nhi = [1.0]\n",
            "box.hi = [1] m is not allowed; list should have at least 2 items",
        ),
        # cross checks and references
        (
            BASE + "[box]\nlo = [2.0, 0.0]\nhi = [1.0, 1.0]\n",
            "box.hi[0] = 1 m is not allowed; it must lie in (2, inf) m (above box.lo[0])",
        ),
        (
            BASE.replace('material = "ice"', 'material = "snow"'),
            "grains[0].material = 'snow' is not allowed; it must name a [materials] table (defined: 'ice')",
        ),
        (
            BASE + '[[bond_neighbours]]\nmax_gap = 1.0\nbond_type = "x"\n',
            "bond_neighbours[0].bond_type = 'x' is not allowed; it must name a [bond_types] table (none is defined)",
        ),
        (
            BASE + "[[prescribe_motion]]\nids = [7]\n",
            "prescribe_motion[0].ids: grain id 7 is unknown; ids run from 0 to 2",
        ),
        (
            BASE + '[[prescribe_motion]]\nids = [0]\nband = {axis = "y", below = 1.0}\n',
            "prescribe_motion[0]: give exactly one of ids (grain ids) or band (a region rule)",
        ),
        (
            BASE + '[[prescribe_motion]]\nband = {axis = "y", below = -5.0}\n',
            "prescribe_motion[0].band = {axis = 'y', ...} selects no grain (y < -5 m; centres span 0 .. 0 m)",
        ),
        (
            BASE
            + "[[prescribe_motion]]\nids = [0]\nvelocity = {start = [0, 0], end = [1, 1], t0 = 2.0, t1 = 1.0}\n",
            "prescribe_motion[0].velocity.t1 = 1 s is not allowed; it must be > t0 = 2 s",
        ),
        (
            BASE
            + "[[prescribe_motion]]\nids = [0]\nvelocity = {start = [0, 0], end = [1, 1], t2 = 3}\n",
            "prescribe_motion[0].velocity.t2: unknown key 't2'",
        ),
        (
            BASE + '[[schedule_bonding]]\nmax_gap = 1.0\nbond_type = "b"\n[bond_types.b]\n',
            "schedule_bonding[0]: give exactly one of every [s] or at (times [s])",
        ),
        (
            BASE + '[[add_bonds]]\ni = [0, 1]\nj = [1]\nbond_type = "b"\n[bond_types.b]\n',
            "add_bonds[0]: i has 2 ids but j has 1",
        ),
        (
            BASE.replace(
                "position = [[0.0, 0.0], [3.0, 0.0], [6.0, 0.0]]\nradius = [1.0, 1.0, 1.0]\n",
                "[grains.triangular_lattice]\nsize = [1.0, 10.0]\nradius = 1.0\n",
            ),
            "grains[0].triangular_lattice: size: Lx = 1 m is not allowed; need Lx >= 2 radius = 2 m",
        ),
        (
            BASE.replace("radius = [1.0, 1.0, 1.0]", "radius = [1.0, 1.0]"),
            "grains[0].radius has 2 values for 3 positions",
        ),
        (
            BASE.replace(
                "[run]", "[grains.dense_packing]\nsize = [10.0, 10.0]\nradius = [1.0, 2.0]\n[run]"
            ),
            "grains[0]: give exactly one source of grains: position (with radius), dense_packing, triangular_lattice or file (given: position, dense_packing)",
        ),
        (
            BASE + "[forcing.waves]\namplitude = [1.0]\n",
            "forcing.waves: give amplitude [m] and period [s]",
        ),
        # files and TOML
        (
            BASE.replace(
                "position = [[0.0, 0.0], [3.0, 0.0], [6.0, 0.0]]\nradius = [1.0, 1.0, 1.0]\n",
                '[grains.file]\npath = "nope.npz"\n',
            ),
            "grains[0].file.path = ",
        ),
        ("[simulation\n", "the case is not valid TOML"),
    ],
)
def test_bad_input_names_the_key(text, expected):
    msg = error(text)
    assert expected in msg, msg


def test_every_error_of_a_case_is_reported_at_once():
    text = BASE.replace("dt = 1e-3", "dt = -1.0") + "[materials.b]\npoisson = 2.0\nfoo = 1\n"
    msg = error(text)
    lines = msg.splitlines()
    assert any(line.startswith("simulation.dt = -1 s") for line in lines)
    assert any(line.startswith("materials.b.poisson = 2") for line in lines)
    assert any(line.startswith("materials.b.foo: unknown key") for line in lines)


def test_errors_from_a_file_name_the_file(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text(BASE.replace("dt = 1e-3", "dt = 0.0"))
    with pytest.raises(CaseError, match=re.escape(f"{p}: simulation.dt = 0 s is not allowed")):
        Case.from_toml(p)
    with pytest.raises(CaseError, match="cannot read the case file"):
        Case.from_toml(tmp_path / "missing.toml")
    assert issubclass(CaseError, floes.ParameterError)


# ----------------------------------------------------------------------------- the reference
def test_reference_lists_every_key_with_unit_and_range():
    ref = floes.config.reference_markdown()
    c = floes.config
    for model in (
        c.SimulationTable,
        c.BoxTable,
        c.MaterialTable,
        c.WallTable,
        c.GrainsTable,
        c.DensePacking,
        c.TriangularLattice,
        c.SampleFile,
        c.BondTypeTable,
        c.AddBonds,
        c.BondNeighbours,
        c.ScheduleBonding,
        c.PrescribeMotion,
        c.Band,
        c.RampVec2,
        c.RampOmega,
        c.ForcingTable,
        c.DragTable,
        c.GridFile,
        c.WavesTable,
        c.JonswapTable,
        c.RunTable,
        c.OutputTable,
        c.CheckpointTable,
    ):
        for name in model.model_fields:
            assert f"| `{name}` |" in ref, (model.__name__, name)
    assert "| `tensile_strength` | Pa | (0, inf) | 100000 |" in ref
    assert "| `dt` | s | (0, inf) | required |" in ref


def test_docs_hold_the_generated_reference():
    doc = (ROOT / "docs" / "case-files.md").read_text(encoding="utf-8")
    start, end = "<!-- reference:start -->", "<!-- reference:end -->"
    assert start in doc and end in doc
    body = doc.split(start, 1)[1].split(end, 1)[0].strip()
    assert body == floes.config.reference_markdown().strip(), (
        "docs/case-files.md is out of date: regenerate the reference with floes.config.reference_markdown()"
    )


def test_a_case_made_directly_is_checked_when_built():
    c = floes.config
    case = Case(simulation=c.SimulationTable(dt=1e-3), run=c.RunTable())
    with pytest.raises(CaseError, match=r"run: give exactly one of steps"):
        case.build()
    ok = Case(
        simulation=c.SimulationTable(dt=1e-4),  # below the stable estimate (build checks it)
        run=c.RunTable(steps=3),
        materials={"ice": c.MaterialTable()},
        grains=[c.GrainsTable(material="ice", thickness=1.0, position=[[0.0, 0.0]], radius=[1.0])],
    )
    assert ok.build().n_grains == 1
    assert Case.from_toml_string(ok.to_toml()) == ok
