"""Setting a forcing to what it already is between runs changes nothing: the core re-evaluates
the next step's forces only when the forcing really changes (docs/forcing.md), so
``run(a); set_wind(same); run(b)`` is ``run(a + b)`` bit for bit (issue: 3e-11 m before)."""

from __future__ import annotations

import numpy as np

import floes
from floes.forcing import EXAMPLE_DRAG


def drifting_sheet() -> floes.Simulation:
    sim = floes.Simulation(dt=5e-4, seed=3)
    pos, rad = floes.sample.dense_packing(size=(300.0, 200.0), radius=(8.0, 16.0), seed=5)
    sim.add_grains(position=pos, radius=rad, thickness=1.0, material=floes.Material())
    sim.bond_neighbours(max_gap=0.5, bond_type=floes.BondType(retention=0.995))
    sim.set_drag(**EXAMPLE_DRAG)
    sim.set_wind((15.0, 5.0))
    sim.set_current((0.1, -0.2))
    sim.set_coriolis(75.0)
    sim.set_waves(floes.Waves(amplitude=0.5, period=8.0, direction=0.3))
    return sim


def state(sim):
    g = sim.grains
    return [np.array(g[k]) for k in ("position", "velocity", "omega", "tilt")]


def test_setting_the_same_forcing_between_runs_is_bitwise_a_single_run():
    ref = drifting_sheet()
    ref.run(steps=60)
    sim = drifting_sheet()
    sim.run(steps=20)
    sim.set_wind((15.0, 5.0))
    sim.set_current([0.1, -0.2])
    sim.set_coriolis(75.0)
    sim.set_drag(**EXAMPLE_DRAG)
    sim.run(steps=20)
    sim.set_waves(floes.Waves(amplitude=0.5, period=8.0, direction=0.3))  # equal, not the same
    sim.run(steps=20)
    for a, b in zip(state(sim), state(ref)):
        assert np.array_equal(a, b)


def test_a_changed_forcing_does_change_the_run():
    ref = drifting_sheet()
    ref.run(steps=40)
    sim = drifting_sheet()
    sim.run(steps=20)
    sim.set_wind((15.0, 5.000001))
    sim.run(steps=20)
    assert not np.array_equal(state(sim)[1], state(ref)[1])
    assert sim.forcing["wind"] == (15.0, 5.000001)
