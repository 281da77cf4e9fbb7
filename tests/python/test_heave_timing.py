"""The `heave` variant takes the heave rate at the time of the velocities it is combined with.

In a step from t to t + Δt the bond increment (Eq. 17 with the heave term, docs/model.md §4) uses
the half-step velocities and tilt rates, of time t + Δt/2, so ż must be taken at t + Δt/2 too.
Two bonded grains held still (velocity and all three rotation rates prescribed to zero) under a
single wave component: the only vertical shear rate is ż_j − ż_i, so after n steps

    f_z = k_t S Δt Σ_{s=1..n} (ż_j − ż_i)((s − 1/2) Δt)

with ż = a ω sin(k·x − ω t + φ) sin(kr)/(kr) (diameter rule, no ramp), written here from the
wave's formula, independently of the core.
"""

from __future__ import annotations

import math

import floes
import numpy as np


def _held_pair(dt: float, waves: floes.Waves):
    sim = floes.Simulation(dt=dt, quasi3d="heave", check_dt=False)
    r, h = 5.0, 1.0
    sim.add_grains(
        position=[[0.0, 0.0], [2 * r, 0.0]],
        radius=[r, r],
        thickness=[h, h],
        material=floes.Material(),
    )
    bt = floes.BondType(
        retention=1.0,
        tensile_strength=1e30,
        compressive_strength=1e30,
        shear_strength=1e30,
        thickness=h,
    )
    assert sim.bond_neighbours(max_gap=1e-6, bond_type=bt) == 1
    sim.prescribe_motion([0, 1], velocity=(0.0, 0.0), omega=(0.0, 0.0, 0.0))
    sim.set_waves(waves)
    return sim, r, h, bt


def test_heave_rate_is_taken_at_the_half_step():
    dt, steps = 0.02, 7
    a, period, phase = 0.8, 6.0, 0.3
    w = 2 * math.pi / period
    k = w * w / 9.81  # deep water
    sim, r, h, bt = _held_pair(dt, floes.Waves(a, period, 0.0, phase))
    sim.run(steps=steps)

    x = np.array([0.0, 2 * r])
    avg = math.sin(k * r) / (k * r)

    def zdot(t):
        return a * w * np.sin(k * x - w * t + phase) * avg

    R = bt.width_ratio * r
    b = bt.length_ratio * 2 * r
    kSt = (bt.young / b / bt.stiffness_ratio) * (2 * R * h)
    t_half = (np.arange(1, steps + 1) - 0.5) * dt
    expected = kSt * dt * sum(zdot(t)[1] - zdot(t)[0] for t in t_half)
    late = kSt * dt * sum(zdot(t + 0.5 * dt)[1] - zdot(t + 0.5 * dt)[0] for t in t_half)
    fz = float(sim.bonds["vertical_shear"][0])
    assert abs(expected - late) > 1e-3 * abs(expected), "the case separates the two times"
    assert math.isclose(fz, expected, rel_tol=1e-9), (fz, expected, late)
