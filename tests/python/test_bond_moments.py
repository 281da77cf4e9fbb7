"""Out-of-plane bond mechanics (docs/model.md §4, Eqs. 16-18): twist k_t J Δω_n, out-of-plane
bending k_n I_x Δω_t and the vertical shear f_z = k_t S Σ Δt (ℓ_i ω_i·t + ℓ_j ω_j·t) of a bonded
pair with prescribed tilt rates, the moments they put on the grains, and failure by out-of-plane
bending, in-plane bending and twist (Eqs. 19-22) at the predicted step with the right mode.

Every expectation is computed here from the equations (section constants of Eqs. 11-13 written
out), not from floes' helpers."""

from __future__ import annotations

import math

import numpy as np
import pytest

import floes

ICE = floes.Material(density=910.0, young=6e9, poisson=0.33, friction=0.7, restitution=0.5)
H_GRAIN = 1.5
DT = 5e-4


def bond_type(**kw):
    base = dict(width_ratio=1.0, length_ratio=0.8, young=6e9, stiffness_ratio=2.5,
                tensile_strength=1e12, compressive_strength=1e12, shear_strength=1e12,
                thickness=1.0, thickness_spread=0.0, retention=1.0)
    base.update(kw)
    return floes.BondType(**base)


def section(bt, ri, rj):
    """Eqs. 11-13 by hand."""
    R = bt.width_ratio * min(ri, rj)
    b = bt.length_ratio * (ri + rj)
    h = bt.thickness
    kn = bt.young / b
    Ix = h**3 * R / 6.0
    Iz = 2.0 * h * R**3 / 3.0
    return dict(R=R, h=h, S=2.0 * R * h, kn=kn, kt=kn / bt.stiffness_ratio, Ix=Ix, Iz=Iz,
                J=Ix + Iz)


def tilted_pair(bt, ri, rj, angle, omega_i, omega_j, quasi3d="planar"):
    """Two grains just touching on the line at `angle` from +x, bonded, both held in place with the
    prescribed angular velocities (ω1, ω2, ωz) [rad/s]."""
    n = np.array([math.cos(angle), math.sin(angle)])
    sim = floes.Simulation(dt=DT, quasi3d=quasi3d)
    # a hair apart (1 µm): no contact force from a round-off overlap
    sim.add_grains(position=[[0.0, 0.0], list((ri + rj + 1e-6) * n)], radius=[ri, rj],
                   thickness=H_GRAIN, material=ICE)
    d = float(np.linalg.norm(sim.grains.position[1]))
    assert sim.add_bonds([0], [1], bt) == 1
    sim.prescribe_motion([0], velocity=(0.0, 0.0), omega=tuple(omega_i))
    sim.prescribe_motion([1], velocity=(0.0, 0.0), omega=tuple(omega_j))
    return sim, n, np.array([-n[1], n[0]]), d


# a pair at 35° with unequal radii, both grains tilting at different rates
RI, RJ, ANGLE = 40.0, 60.0, math.radians(35.0)
W_I = np.array([2e-4, -1e-4, 0.0])
W_J = np.array([-3e-4, 5e-4, 0.0])
STEPS = 1000


@pytest.mark.parametrize("quasi3d", ["planar", "design", "heave"])
def test_twist_bending_and_vertical_shear_of_a_tilting_pair(quasi3d):
    bt = bond_type()
    sim, n, t, d = tilted_pair(bt, RI, RJ, ANGLE, W_I, W_J, quasi3d)
    sim.run(steps=STEPS)
    q = section(bt, RI, RJ)
    T = STEPS * DT
    dw = W_J - W_I
    li, lj = d * RI / (RI + RJ), d * RJ / (RI + RJ)  # lever arms (docs/model.md §2)
    m_tw = q["kt"] * q["J"] * (dw[:2] @ n) * T  # Eq. 16: twist about n
    m_bt = q["kn"] * q["Ix"] * (dw[:2] @ t) * T  # Eq. 17: out-of-plane bending about t
    # the vertical shear of co-tilting ends (no heave rate without waves): not in `planar`
    f_z = q["kt"] * q["S"] * (li * (W_I[:2] @ t) + lj * (W_J[:2] @ t)) * T
    if quasi3d == "planar":
        f_z = 0.0
    b = sim.bonds
    assert b["twist"][0] == pytest.approx(m_tw, rel=1e-9)
    assert b["bend_horizontal"][0] == pytest.approx(m_bt, rel=1e-9)
    if quasi3d == "planar":
        assert b["vertical_shear"][0] == 0.0
    else:
        assert b["vertical_shear"][0] == pytest.approx(f_z, rel=1e-9)
    # nothing in the plane: no normal or horizontal shear force, no in-plane bending
    assert b["normal_force"][0] == 0.0 and b["shear_force"][0] == 0.0
    assert b["bend_vertical"][0] == 0.0
    # Eq. 18: on i  -l_i f_z t + m_tw n + m_bt t; on j  -l_j f_z t - (m_tw n + m_bt t)
    t3, n3 = np.r_[t, 0.0], np.r_[n, 0.0]
    want_i = -li * f_z * t3 + m_tw * n3 + m_bt * t3
    want_j = -lj * f_z * t3 - (m_tw * n3 + m_bt * t3)
    scale = abs(m_tw) + abs(m_bt) + d * abs(f_z)
    g = sim.grains
    np.testing.assert_allclose(g.moment[0], want_i, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(g.moment[1], want_j, rtol=0, atol=1e-9 * scale)
    np.testing.assert_array_equal(g.force, np.zeros((2, 2)))


def test_moments_resist_the_relative_rotation():
    """Signs: with grain j tilting about t (and about n) and i held, the moments on j oppose
    j's angular velocity and those on i drag i along (the bond resists Δω)."""
    bt = bond_type()
    sim, n, t, d = tilted_pair(bt, 50.0, 50.0, 0.0, (0.0, 0.0, 0.0), (1e-4, 2e-4, 0.0))
    sim.run(steps=200)
    m = sim.grains.moment
    w_j = np.array([1e-4, 2e-4, 0.0])
    assert m[1] @ w_j < 0 and m[0] @ w_j > 0
    assert m[1][0] < 0 and m[1][1] < 0  # both components: twist about n = x, bending about t = y


def test_retention_relaxes_the_twist_and_bending_geometrically():
    gamma = 0.99
    bt = bond_type(retention=gamma)
    sim, n, t, d = tilted_pair(bt, 50.0, 50.0, 0.3, (0.0, 0.0, 0.0), (2e-4, -1e-4, 0.0),
                               quasi3d="design")
    k = 300
    sim.run(steps=k)
    q = section(bt, 50.0, 50.0)
    dw = np.array([2e-4, -1e-4])
    geo = (1 - gamma**k) / (1 - gamma)  # sum of gamma^m, m < k
    b = sim.bonds
    assert b["twist"][0] == pytest.approx(q["kt"] * q["J"] * (dw @ n) * DT * geo, rel=1e-9)
    assert b["bend_horizontal"][0] == pytest.approx(q["kn"] * q["Ix"] * (dw @ t) * DT * geo,
                                                    rel=1e-9)
    assert b["vertical_shear"][0] == pytest.approx(q["kt"] * q["S"] * (d / 2) * (dw @ t) * DT * geo,
                                                   rel=1e-9)


# ---------------------------------------------------------------------------- failure
R = 50.0


def first_step_over(rate, strength):
    """The first step N at which the stress rate·N·Δt exceeds the strength (the test of Eq. 22
    after each force update)."""
    n_exact = strength / (rate * DT)
    assert abs(n_exact - round(n_exact)) > 0.05, "choose a rate that does not break on a step edge"
    return math.floor(n_exact) + 1


# mode, prescribed ω of grain j (the pair lies along x: n = x, t = y), which strengths are weak,
# expected failure mode, the stress rate dσ/dt of the governing term (per unit ω) and the state
# column with its expected growth rate (per unit ω)
CASES = {
    # Eqs. 20-21: |m_bt| h / I_x = k_n I_x ω t h / I_x = k_n h ω t (lever h as printed)
    "out-of-plane bending, tension": ((0.0, 1.0, 0.0), dict(tensile_strength=1e5), "tension",
                                      lambda q: q["kn"] * q["h"], "bend_horizontal",
                                      lambda q: q["kn"] * q["Ix"]),
    "out-of-plane bending, compression": ((0.0, -1.0, 0.0), dict(compressive_strength=1e5),
                                          "compression", lambda q: q["kn"] * q["h"],
                                          "bend_horizontal", lambda q: -q["kn"] * q["Ix"]),
    # Eqs. 20-21, in-plane: |m_bz| R / I_z = k_n R ω t (the shear f_t = k_t l_j ω t also grows:
    # its stress k_t l_j ω t stays below τ_max here)
    "in-plane bending": ((0.0, 0.0, 1.0), dict(tensile_strength=1e5), "tension",
                         lambda q: q["kn"] * q["R"], "bend_vertical", lambda q: q["kn"] * q["Iz"]),
    # Eq. 19: |m_tw| R / J = k_t J ω t R / J = k_t R ω t
    "twist": ((1.0, 0.0, 0.0), dict(shear_strength=1e5), "shear", lambda q: q["kt"] * q["R"],
              "twist", lambda q: q["kt"] * q["J"]),
}


@pytest.mark.parametrize("case", list(CASES))
def test_failure_by_bending_and_twist_at_the_predicted_step(case):
    direction, weak, mode, stress_rate, column, state_rate = CASES[case]
    bt = bond_type(**weak)
    q = section(bt, R, R)
    strength = next(iter(weak.values()))
    w = strength / (stress_rate(q) * 1000.37 * DT)  # breaks in step 1001
    n_break = first_step_over(stress_rate(q) * w, strength)
    assert n_break == 1001
    omega = tuple(w * c for c in direction)
    sim, n, t, d = tilted_pair(bt, R, R, 0.0, (0.0, 0.0, 0.0), omega)
    sim.run(steps=n_break - 1)
    assert sim.bond_count() == 1 and len(sim.failures) == 0  # not one step early
    sim.run(steps=1)
    f = sim.failures
    assert len(f) == 1 and sim.bond_count() == 0
    assert f["mode_name"][0] == mode
    assert f["time"][0] == pytest.approx(n_break * DT, rel=1e-12)
    b = sim.bonds
    assert not b["intact"][0]
    # the last state is that of the failing step
    assert b[column][0] == pytest.approx(state_rate(q) * w * n_break * DT, rel=1e-9)
    # the stress at failure is just over the strength: within one step's increment
    assert strength < stress_rate(q) * w * n_break * DT < strength * (1 + 1.5 / n_break)
