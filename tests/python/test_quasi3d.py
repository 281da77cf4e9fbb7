"""The quasi-3-D variants of the bond (docs/model.md §4) on a bonded pair that follows a long
wave rigidly: its tilt rate is the rate of the surface's rotation angles θ_s = (s_2, −s_1)
(linearised) at the bond's midpoint, and its centres heave with the grain-averaged surface.

- ``planar``: f_z ≡ 0;
- ``design``: f_z = k_t S Σ Δt (ℓ_i ω_i·t + ℓ_j ω_j·t), the artifact of z ≡ 0, computed here;
- ``heave``: ż_j − ż_i cancels ℓ_i ω_i·t + ℓ_j ω_j·t, so f_z vanishes up to O((kr)², (kd)²)
  (here ~1e-8 of the design value), provided ż is taken at the time of the half-step tilt
  rates it is combined with (t + Δt/2).

Everything is evaluated from the wave by hand (the diameter rule of docs/model.md §5: slope by
central differences across the diameter, heave rate × sin(kr)/(kr)); the grains' motion is
prescribed, so no integration error enters."""

from __future__ import annotations

import math

import numpy as np
import pytest

import floes

G = 9.81
ICE = floes.Material(density=910.0)
R = 1.0  # grain radius [m]
DT, STEPS = 0.1, 600
A, PERIOD, DIRECTION, PHASE = 1.0, 90.0, 0.5, 0.3  # a long wave: k r = 5e-4
BOND_ANGLE = -0.8  # the bond's direction, oblique to the wave's


def bond_type():
    return floes.BondType(width_ratio=1.0, length_ratio=0.8, young=6e9, stiffness_ratio=2.5,
                          tensile_strength=1e12, compressive_strength=1e12, shear_strength=1e12,
                          thickness=0.5, retention=1.0)


class Wave:
    """The regular wave and its ramp, by hand."""

    def __init__(self, ramp):
        self.w = 2 * math.pi / PERIOD
        self.k = self.w**2 / G  # deep water
        self.kx, self.ky = self.k * math.cos(DIRECTION), self.k * math.sin(DIRECTION)
        self.ramp = ramp

    def S(self, t):  # the smooth step and its rate
        if self.ramp == 0:
            return np.ones_like(t), np.zeros_like(t)
        s = np.clip(t / self.ramp, 0.0, 1.0)
        inside = (t > 0) & (t < self.ramp)
        return 3 * s**2 - 2 * s**3, np.where(inside, (6 * s - 6 * s**2) / self.ramp, 0.0)

    def psi(self, x, y, t):
        return self.kx * x + self.ky * y - self.w * t + PHASE

    def slope_rate(self, x, y, t):
        """d/dt of the diameter-rule slope s_k = (ξ(x + r e_k) − ξ(x − r e_k)) / (2r)
        = −S a sin ψ sin(k_k r) / r."""
        S, dS = self.S(t)
        p = self.psi(x, y, t)
        rate = dS * np.sin(p) - S * self.w * np.cos(p)  # d/dt (S sin ψ)
        return (-A * rate * math.sin(self.kx * R) / R, -A * rate * math.sin(self.ky * R) / R)

    def heave_rate(self, x, y, t):
        """d/dt of the grain-averaged elevation: S a cos ψ × sin(kr)/(kr), differentiated."""
        S, dS = self.S(t)
        p = self.psi(x, y, t)
        return A * (dS * np.cos(p) + S * self.w * np.sin(p)) * math.sin(self.k * R) / (self.k * R)


def rigid_pair(quasi3d, wave):
    """Two bonded grains centred on the origin, moved rigidly with the surface: at rest in the
    plane, tilting at ω_h = (ṡ_2, −ṡ_1) of the slope at the origin (the bond's midpoint)."""
    n = np.array([math.cos(BOND_ANGLE), math.sin(BOND_ANGLE)])
    half = R + 1e-6  # a hair apart: no contact
    sim = floes.Simulation(dt=DT, quasi3d=quasi3d, check_dt=False)
    sim.add_grains(position=[list(-half * n), list(half * n)], radius=[R, R], thickness=0.5,
                   material=ICE)
    assert sim.add_bonds([0], [1], bond_type()) == 1
    sim.set_waves(floes.Waves(amplitude=[A], period=[PERIOD], direction=[DIRECTION],
                              phase=[PHASE], ramp=wave.ramp))

    def omega(t):
        s1, s2 = wave.slope_rate(0.0, 0.0, np.float64(t))
        return (float(s2), float(-s1), 0.0)

    sim.prescribe_motion([0, 1], velocity=(0.0, 0.0), omega=omega)
    return sim, n


def hand_fz(wave, n, d, with_heave):
    """f_z after STEPS steps: Σ k_t S Δt (ℓ_i ω·t + ℓ_j ω·t [+ ż_j − ż_i]), all at the
    half-step times t_k + Δt/2 of the velocities the increment uses."""
    bt = bond_type()
    b = bt.length_ratio * 2 * R
    kt = bt.young / b / bt.stiffness_ratio
    S = 2 * bt.width_ratio * R * bt.thickness
    t = np.array([-n[1], n[0]])
    th = (np.arange(STEPS) + 0.5) * DT
    s1, s2 = wave.slope_rate(0.0, 0.0, th)
    w_t = s2 * t[0] - s1 * t[1]  # ω_h·t with ω_h = (ṡ_2, −ṡ_1)
    du_z = d * w_t  # (ℓ_i + ℓ_j) ω·t, both grains tilting at ω_h
    if with_heave:
        xi, xj = -0.5 * d * n, 0.5 * d * n
        du_z = du_z + wave.heave_rate(xj[0], xj[1], th) - wave.heave_rate(xi[0], xi[1], th)
    return kt * S * DT * np.sum(du_z), kt * S * DT * np.sum(np.abs(d * w_t))


@pytest.mark.parametrize("ramp", [0.0, 40.0], ids=["no-ramp", "ramp"])
def test_rigid_raft_on_a_long_wave(ramp):
    wave = Wave(ramp)
    assert wave.k * R < 1e-3  # long wave
    out = {}
    for q in ("planar", "design", "heave"):
        sim, n = rigid_pair(q, wave)
        sim.run(steps=STEPS)
        assert sim.step == STEPS
        p = sim.grains.position
        d = float(np.linalg.norm(p[1] - p[0]))
        out[q] = (sim.bonds["vertical_shear"][0], d, n)
        assert np.abs(sim.grains.tilt).max() > 1e-4  # it did tilt with the wave
    d, n = out["design"][1], out["design"][2]
    design, scale = hand_fz(wave, n, d, with_heave=False)
    heave, _ = hand_fz(wave, n, d, with_heave=True)
    assert abs(design) > 0.05 * scale  # the design artifact is a sizeable share of Σ|ω·t| d
    assert out["planar"][0] == 0.0
    assert out["design"][0] == pytest.approx(design, rel=1e-9)
    # heave: at round-off of the cancelling terms, and what the hand sum gives
    assert abs(heave) < 1e-6 * abs(design)
    assert abs(out["heave"][0] - heave) < 1e-9 * abs(design), (out["heave"][0], heave, design)
    assert abs(out["heave"][0]) < 1e-6 * abs(design)
