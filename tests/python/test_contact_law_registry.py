"""The contact laws are defined once in the core (cpp/floes/contact/Registry.h) and exposed to
Python by floes._core.contact_laws(): names, descriptions and parameters."""

from __future__ import annotations

import floes
import pytest
from floes import _core


def test_the_core_lists_every_law_it_accepts():
    laws = _core.contact_laws()
    names = [law["name"] for law in laws]
    assert names == ["hertz-disk", "hertz", "linear"]
    for law in laws:
        assert law["description"]
        for p in law["parameters"]:
            assert set(p) == {"name", "unit", "description", "range"}
    linear = {law["name"]: law for law in laws}["linear"]
    assert [(p["name"], p["unit"]) for p in linear["parameters"]] == [("stiffness", "N/m")]
    # each listed name builds a simulation; an unlisted one is refused by the core
    for name in names:
        kw = {"linear_stiffness": 1e7} if name == "linear" else {}
        _core.Simulation(dt=1e-4, contact=name, **kw)
    with pytest.raises(floes.ParameterError, match="allowed: 'hertz-disk', 'hertz', 'linear'"):
        _core.Simulation(dt=1e-4, contact="hooke")
