"""The contact laws are defined once in the core (cpp/floes/contact/Registry.h) and exposed to
Python by floes._core.contact_laws(): names, descriptions and parameters (each parameter is its
entry of the parameter table, floes._core.parameter_ranges(); tests/python/test_parameter_table.py)."""

from __future__ import annotations

import floes
import pytest
from floes import _core


def test_the_core_lists_every_law_it_accepts():
    laws = _core.contact_laws()
    names = [law["name"] for law in laws]
    assert names == ["hertz-disk", "hertz", "linear"]
    table = _core.parameter_ranges()
    for law in laws:
        assert law["description"]
        for p in law["parameters"]:
            assert p["group"] == law["name"] and p in table
    linear = {law["name"]: law for law in laws}["linear"]
    assert [(p["name"], p["unit"], p["range"]) for p in linear["parameters"]] == [
        ("stiffness", "N/m", "(0, inf)")]
    # each listed name builds a simulation; an unlisted one is refused by the core
    for name in names:
        kw = {"linear_stiffness": 1e7} if name == "linear" else {}
        _core.Simulation(dt=1e-4, contact=name, **kw)
    with pytest.raises(floes.ParameterError, match="allowed: 'hertz-disk', 'hertz', 'linear'"):
        _core.Simulation(dt=1e-4, contact="hooke")


def test_python_and_case_files_take_the_laws_from_the_core():
    assert floes.simulation.CONTACT_LAWS == tuple(law["name"] for law in _core.contact_laws())
    # the Python class of a law with parameters is named after it, and its table too
    assert floes.config.LAW_MODELS.keys() == {"linear"}
    assert set(floes.config.LinearContact.model_fields) == {"law", "stiffness"}
    with pytest.raises(floes.ParameterError, match="needs a stiffness"):
        floes.Simulation(dt=1e-4, contact="linear")
    sim = floes.Simulation(dt=1e-4, contact=floes.Linear(stiffness=2e6))
    assert sim.contact.stiffness == 2e6
