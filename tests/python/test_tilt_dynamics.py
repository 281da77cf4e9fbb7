"""Tilt dynamics under the wave torque (Eq. 34 in rotation angles, docs/model.md §5; Eqs. 5, 7):
I_x θ'' = −c tan(θ − θ_s), c = (π/4) ((ρ + ρ_w)/2) g r⁴.

- a grain released from a small tilt on a flat sea oscillates with the period 2π √(I_x / c);
- forced by a wave near resonance (ω = 0.9 ω_0, dynamic gain ω_0²/(ω_0² − ω²) = 5.3) it follows
  the exact solution of the linear oscillator started from rest: the forced and the free parts.

c and I_x (Eq. 9) are written out here. A torque constant off by 2 or a tilt drifted twice per
step (DESIgn's `fix nve/disk`, docs/model.md §2) moves ω_0 by √2 and fails both."""

from __future__ import annotations

import math

import numpy as np
import pytest

import floes

G, RHO, RHO_W = 9.81, 910.0, 1025.0
ICE = floes.Material(density=RHO)
R, H = 1.0, 2.0  # small, thick grain: slow tilt mode (T_0 = 4.2 s), long resonant wave (kr 0.18)
DT = 0.01


def tilt_frequency(r=R, h=H):
    c = math.pi / 4 * (RHO + RHO_W) / 2 * G * r**4
    m = math.pi * RHO * h * r * r
    Ix = m * (3 * r * r + h * h) / 12  # Eq. 9
    return math.sqrt(c / Ix)


def lone(waves):
    sim = floes.Simulation(dt=DT, contact=floes.Linear(stiffness=1e-6))
    sim.add_grains([[0.0, 0.0]], [R], H, ICE)
    sim.set_waves(waves)
    return sim


def tilt_series(sim, steps, axis):
    th = np.empty(steps)
    for k in range(steps):
        sim.run(steps=1)
        th[k] = sim.grains.tilt[0, axis]
    return (np.arange(steps) + 1) * DT, th


def test_free_tilt_oscillation_period_on_a_flat_sea():
    w0 = tilt_frequency()
    flat = floes.Waves(amplitude=[0.0], period=[10.0])  # the torque acts, the surface is flat
    sim = lone(flat)
    # tilt the grain about x1 to θ0 at a prescribed rate, stop it, release it
    theta0, n_tilt = 1e-4, 50
    sim.prescribe_motion([0], velocity=(0.0, 0.0), omega=(theta0 / (n_tilt * DT), 0.0, 0.0))
    sim.run(steps=n_tilt)
    sim.prescribe_motion([0], velocity=(0.0, 0.0), omega=(0.0, 0.0, 0.0))
    sim.run(steps=1)
    sim.release_motion([0])
    start = sim.grains.tilt[0].copy()
    assert start[0] == pytest.approx(theta0, rel=1e-12) and start[1] == 0.0
    assert sim.grains.omega[0].tolist() == [0.0, 0.0, 0.0]
    T0 = 2 * math.pi / w0
    t, th = tilt_series(sim, int(5 * T0 / DT), axis=0)
    # period from the upward and downward zero crossings (linear interpolation)
    k = np.flatnonzero(np.sign(th[1:]) != np.sign(th[:-1]))
    tz = t[k] - th[k] * DT / (th[k + 1] - th[k])
    assert len(tz) == 10
    period = 2 * np.mean(np.diff(tz))
    assert period == pytest.approx(T0, rel=2e-4)
    # the whole series: θ0 cos(Ω t) with velocity Verlet's Ω = (2/Δt) asin(ω0 Δt/2)
    Om = 2 / DT * math.asin(w0 * DT / 2)
    np.testing.assert_allclose(th, theta0 * np.cos(Om * t), rtol=0, atol=1e-6 * theta0)
    # undamped: the amplitude stays
    assert np.abs(th[-int(T0 / DT):]).max() == pytest.approx(theta0, rel=1e-3)
    np.testing.assert_array_equal(sim.grains.tilt[:, 1], [0.0])


@pytest.mark.parametrize("ratio", [0.9, 1.15])
def test_forced_tilt_near_resonance(ratio):
    """A wave along x at ω = ratio·ω0, switched on at t = 0 with the grain level and at rest:
    θ_2'' = −ω0² (θ_2 − θ_s2), θ_s2 = −atan s_1 ≈ A sin(φ − ω t) with the diameter rule's slope
    s_1 = −a sin ψ sin(kr)/r. Exact solution θ_2 = G A [sin(φ − ω t) − sin φ cos ω0 t
    + (ω/ω0) cos φ sin ω0 t], G = ω0² / (ω0² − ω²)."""
    w0 = tilt_frequency()
    w = ratio * w0
    k = w * w / G
    assert k * R < 0.35
    phase = 0.7
    a = 1e-4 / k  # slope amplitude 1e-4: tan and atan linear to 1e-8
    sim = lone(floes.Waves(amplitude=[a], period=[2 * math.pi / w], direction=[0.0],
                           phase=[phase]))
    A = a * math.sin(k * R) / R
    gain = w0**2 / (w0**2 - w**2)
    t, th = tilt_series(sim, int(60.0 / DT), axis=1)
    exact = gain * A * (np.sin(phase - w * t) - math.sin(phase) * np.cos(w0 * t)
                        + (w / w0) * math.cos(phase) * np.sin(w0 * t))
    amp = np.abs(exact).max()
    assert amp > 1.5 * abs(gain) * A  # free and forced parts beat: more than the forced amplitude
    np.testing.assert_allclose(th, exact, rtol=0, atol=0.01 * amp)
    np.testing.assert_array_equal(sim.grains.tilt[:, 0], [0.0])  # a wave along x tilts θ_2 only
