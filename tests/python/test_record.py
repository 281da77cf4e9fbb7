"""The construction record of floes.Simulation: explicit declarations, never name prefixes.

Every public method of floes.Simulation is marked either ``recorded`` (a configuration call that a
restore must replay) or ``not_recorded`` (queries, runs, outputs); an undeclared method fails here,
so that a new configuration method cannot silently fall out of the record (docs/design.md, "The
Python package: layers")."""

import inspect
import types

import numpy as np
import pytest

import floes
from floes._record import is_recorded, not_recorded, recorded

#: The configuration calls a restore replays (docs/model.md §8: restarts).
CONFIG = {
    "__init__", "add_grains", "add_wall", "add_bonds", "bond_neighbours", "schedule_bonding",
    "prescribe_motion", "release_motion", "set_drag", "clear_drag", "set_wind", "set_current",
    "set_coriolis", "set_waves",
}


def public_methods(cls) -> dict:
    out = {}
    for name in dir(cls):
        if name.startswith("_") and name != "__init__":
            continue
        attr = inspect.getattr_static(cls, name)
        if isinstance(attr, types.FunctionType):
            out[name] = attr
    return out


def undeclared(cls) -> list:
    return sorted(n for n, f in public_methods(cls).items() if is_recorded(f) is None)


def test_every_public_method_is_declared():
    assert undeclared(floes.Simulation) == []
    recorded_names = {n for n, f in public_methods(floes.Simulation).items() if is_recorded(f)}
    assert recorded_names == CONFIG


def test_an_undeclared_method_is_caught():
    class Extended(floes.Simulation):
        def freeze_bonds(self, rate):  # a configuration method without a declaration
            pass

        @recorded
        def set_albedo(self, albedo):
            pass

        @not_recorded
        def albedo(self):
            return 0.0

    assert undeclared(Extended) == ["freeze_bonds"]


def test_only_case_and_group_labels_are_settable():
    settable = {
        name for name in dir(floes.Simulation)
        if isinstance(inspect.getattr_static(floes.Simulation, name), property)
        and inspect.getattr_static(floes.Simulation, name).fset is not None
    }
    assert settable == {"case", "group_labels"}


def test_top_level_configuration_calls_are_recorded_with_copies():
    ice = floes.Material()
    sim = floes.Simulation(dt=1e-3, contact=floes.Linear(stiffness=1e6))
    pos = np.array([[0.0, 0.0], [2.0, 0.0]])
    sim.add_grains(pos, radius=1.0, thickness=1.0, material=ice)
    version = sim.config_version
    sim.set_coriolis(80.0)
    sim.kinetic_energy()
    sim.surface_elevation(0.0, 0.0)
    sim.run(steps=2)
    pos[0, 0] = 99.0  # a later change by the caller does not alter the record
    names = [n for n, _, _ in sim.recipe]
    assert names == ["__init__", "add_grains", "set_coriolis"]
    assert sim.recipe[1][2]["position"][0, 0] == 0.0
    assert sim.config_version == version + 1
    with pytest.raises(floes.ParameterError):
        sim.set_coriolis(100.0)
    assert [n for n, _, _ in sim.recipe] == names  # a refused call is not recorded


def test_the_components_own_their_configuration():
    sim = floes.Simulation(dt=1e-3)
    bt = floes.BondType()
    sim.add_grains([[0.0, 0.0], [1.9, 0.0]], radius=1.0, thickness=1.0, material=floes.Material())
    sim.add_bonds([0], [1], bt)
    sim.set_coriolis(80.0)
    assert sim.bond_types == [bt] and sim.forcing["latitude"] == 80.0
    assert not any(k.startswith(("_forcing_cfg", "_bond_types", "_events")) for k in vars(sim))
    assert sim.group_labels == {} and sim.case is None
    sim.group_labels = {0: "left"}
    assert sim.group_labels == {0: "left"}
