"""Per-grain contact stress (docs/model.md §6): the Love-Weber sum
σ_i = −(1/(π r_i² h_i)) Σ_j sym(ℓ_i n ⊗ F_ij), compression positive, for a grain squeezed between
two unequal neighbours and for a grain pressed on a wall (ℓ_i = d, the distance to the contact
point, docs/model.md §9.4), with the forces of the `linear` law (normal spring and damping,
tangential damping) computed by hand at the first evaluation (t = 0, springs unloaded)."""

from __future__ import annotations

import math

import numpy as np

import floes

K = 1e6  # linear normal stiffness [N/m]
MAT = floes.Material(density=910.0, young=6e9, poisson=0.3, friction=0.7, restitution=0.5)
NU, E_REST, MU = 0.3, 0.5, 0.7
BETA = abs(math.log(E_REST)) / math.sqrt(math.log(E_REST) ** 2 + math.pi**2)
H = 0.8


def mass(r, h=H):
    return math.pi * MAT.density * h * r * r


def pair_force(xi, xj, ri, rj, ui, uj):
    """Linear-law force on i from j at t = 0 (docs/model.md §3), by hand: (F, n, ℓ_i, ℓ_j)."""
    dx = np.asarray(xj, float) - np.asarray(xi, float)
    d = float(np.linalg.norm(dx))
    n = dx / d
    t = np.array([-n[1], n[0]])
    delta = ri + rj - d
    assert delta > 0
    mi, mj = mass(ri), mass(rj)
    ms = mi * mj / (mi + mj)
    kt = K * 2 * (1 - NU) / (2 - NU)
    cn, ct = 2 * BETA * math.sqrt(K * ms), 2 * BETA * math.sqrt(kt * ms)
    v = np.asarray(uj, float) - np.asarray(ui, float)  # no spins
    fn = -(K * delta - cn * (v @ n)) * n
    ft = ct * (v @ t) * t
    assert np.linalg.norm(ft) < MU * np.linalg.norm(fn)  # no sliding
    return fn + ft, n, d * ri / (ri + rj), d * rj / (ri + rj)


def love_weber(r, lever, n, F, h=H):
    outer = lever * np.outer(n, F)
    return -(outer + outer.T) / 2 / (math.pi * r * r * h)


def test_contact_stress_of_a_grain_squeezed_by_two_unequal_neighbours():
    r = np.array([1.0, 0.6, 0.8])
    a1, a2 = 0.6, 2.5
    d1, d2 = r[0] + r[1] - 0.01, r[0] + r[2] - 0.02
    pos = np.array([[0.0, 0.0], [d1 * math.cos(a1), d1 * math.sin(a1)],
                    [d2 * math.cos(a2), d2 * math.sin(a2)]])
    # approaching (normal damping) and sliding past (tangential damping, below Coulomb's limit)
    def tangent(a):
        return np.array([-math.sin(a), math.cos(a)])

    vel = np.array([[0.0, 0.0], 0.05 * tangent(a1) - 1e-3 * tangent(a1 - math.pi / 2),
                    -0.03 * tangent(a2) + 1e-3 * tangent(a2 + math.pi / 2)])
    sim = floes.Simulation(dt=1e-4, contact=floes.Linear(stiffness=K))
    sim.add_grains(position=pos, radius=r, thickness=H, material=MAT, velocity=vel)
    F01, n01, l0a, l1 = pair_force(pos[0], pos[1], r[0], r[1], vel[0], vel[1])
    F02, n02, l0b, l2 = pair_force(pos[0], pos[2], r[0], r[2], vel[0], vel[2])
    # the forces floes uses are those of the law (golden files test the law in detail)
    c = sim.contacts()
    assert sim.contact_count() == 2
    got = {(int(i), int(j)): np.array([fx, fy])
           for i, j, fx, fy in zip(c["i"], c["j"], c["fx"], c["fy"])}
    np.testing.assert_allclose(got[(0, 1)], F01, rtol=1e-10)
    np.testing.assert_allclose(got[(0, 2)], F02, rtol=1e-10)
    want = np.array([
        love_weber(r[0], l0a, n01, F01) + love_weber(r[0], l0b, n02, F02),
        love_weber(r[1], l1, -n01, -F01),
        love_weber(r[2], l2, -n02, -F02),
    ])
    s = sim.grain_stress(source="contacts")
    assert s.shape == (3, 2, 2)
    scale = np.abs(want).max()
    np.testing.assert_allclose(s, want, rtol=0, atol=1e-10 * scale)
    # compression positive: the squeezed grain's mean stress is positive
    assert np.trace(s[0]) > 0 and np.trace(s[1]) > 0 and np.trace(s[2]) > 0
    # the tangential damping makes sym() matter: the off-diagonal is not that of n ⊗ F
    unsym = -l1 * np.outer(-n01, -F01) / (math.pi * r[1] ** 2 * H)
    assert abs(unsym[0, 1] - unsym[1, 0]) > 1e-3 * np.abs(want[1]).max()
    np.testing.assert_array_equal(sim.grain_stress(source="bonds"), np.zeros((3, 2, 2)))
    np.testing.assert_allclose(sim.grain_stress(source="all"), s, rtol=0, atol=0)


def test_wall_contact_stress_of_a_grain_pressed_on_a_wall():
    """The wall as a grain of infinite radius and mass: R* = r, m* = m, ℓ = d."""
    r, gap_angle = 1.2, 0.35
    d = r - 0.015
    # a wall line through the origin along the direction gap_angle; the grain on its left side
    e = np.array([math.cos(gap_angle), math.sin(gap_angle)])
    normal_out = np.array([-e[1], e[0]])  # from the wall to the grain
    centre = d * normal_out + 0.3 * e
    u = 0.05 * e - 1e-3 * normal_out  # sliding along and moving into the wall
    sim = floes.Simulation(dt=1e-4, contact=floes.Linear(stiffness=K))
    sim.add_grains(position=[centre], radius=[r], thickness=H, material=MAT, velocity=[u])
    sim.add_wall(start=(0.0, 0.0), end=tuple(5 * e), material=MAT, infinite=True)
    n = -normal_out  # from the grain's centre to the contact point
    t = np.array([-n[1], n[0]])
    m = mass(r)
    kt = K * 2 * (1 - NU) / (2 - NU)
    cn, ct = 2 * BETA * math.sqrt(K * m), 2 * BETA * math.sqrt(kt * m)
    v = -u  # the wall is at rest
    F = -(K * (r - d) - cn * (v @ n)) * n + ct * (v @ t) * t
    assert np.linalg.norm(F) > 0 and abs(F @ t) > 0.02 * abs(F @ n)
    np.testing.assert_allclose(sim.grains.force[0], F, rtol=1e-10)
    want = love_weber(r, d, n, F)
    s = sim.grain_stress(source="contacts")
    np.testing.assert_allclose(s[0], want, rtol=0, atol=1e-10 * np.abs(want).max())
    assert np.trace(s[0]) > 0
