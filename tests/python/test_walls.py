"""Grain-wall contacts (docs/model.md §1, §9.4): Coulomb sliding against walls (friction force = mu x
normal force, the analytic deceleration of a sliding and of a spinning grain, a moving wall
dragging a grain), restitution against a wall (m* = m), and segment ends."""

from __future__ import annotations

import math

import numpy as np
import pytest

import floes
from conftest import material_dict, reference

R, H = 1.0, 0.5
OVERLAP = 0.01


def channel(contact, mu, velocity=(0.0, 0.0), omega=0.0, wall_velocity=(0.0, 0.0), dt=1e-5):
    """A grain squeezed between two infinite walls y = +-(R - OVERLAP): pressed with the same
    normal force from both sides, free to slide along x."""
    ice = floes.Material(friction=mu, restitution=0.5)
    wall = floes.Material(young=9e9, poisson=0.3, friction=0.9, restitution=0.8)
    sim = floes.Simulation(dt=dt, contact=contact)
    sim.add_grains(position=[[0.0, 0.0]], radius=[R], thickness=H, material=ice,
                   velocity=[velocity], omega=[[0.0, 0.0, omega]])
    y = R - OVERLAP
    sim.add_wall((-1e3, -y), (1e3, -y), wall, velocity=wall_velocity, infinite=True)
    sim.add_wall((-1e3, y), (1e3, y), wall, velocity=wall_velocity, infinite=True)
    # normal force of one wall, by docs/model.md §3 with R* = r, m* = m, h_c = 2h (no normal motion)
    law = "linear" if isinstance(contact, floes.Linear) else contact
    k = contact.stiffness if law == "linear" else 0.0
    m = math.pi * ice.density * H * R**2
    c = reference.coefficients(law, k, OVERLAP, R, m, 2 * H,
                               reference.pair_material(material_dict(ice), material_dict(wall)))
    return sim, c["kn"] * OVERLAP, m


LAWS = [floes.Linear(stiffness=1e8), "hertz-disk", "hertz"]
IDS = ["linear", "hertz-disk", "hertz"]


def until(sim, reached, max_steps=5000):
    """Steps until `reached(grains)` (the tangential spring loads up before the contact slides)."""
    for _ in range(max_steps):
        if reached(sim.grains):
            return
        sim.run(steps=1)
    raise AssertionError("the contact never reached the Coulomb limit")


@pytest.mark.parametrize("contact", LAWS, ids=IDS)
def test_sliding_friction_is_mu_times_normal_force(contact):
    mu, v0 = 0.05, 10.0
    sim, fn, m = channel(contact, mu, velocity=(v0, 0.0))
    # both walls: friction mu F_n each against the motion, once sliding
    until(sim, lambda g: abs(g.force[0, 0] + 2 * mu * fn) <= 1e-9 * fn)
    assert sim._cpp.wall_contact_count() == 2
    g = sim.grains
    assert abs(g.force[0, 1]) <= 1e-9 * fn  # the normal forces cancel
    assert abs(g.moment[0, 2]) <= 1e-9 * fn * R  # and so do the two friction torques
    # constant deceleration 2 mu F_n / m while it slides: exact for velocity Verlet
    a = 2 * mu * fn / m
    t0, v1 = sim.time, g.velocity[0, 0]
    sim.run(time=0.5 * v1 / a)
    g = sim.grains
    assert g.velocity[0, 0] == pytest.approx(v1 - a * (sim.time - t0), rel=1e-9)
    assert g.force[0, 0] == pytest.approx(-2 * mu * fn, rel=1e-9)
    assert g.position[0, 1] == 0.0 and g.omega[0, 2] == 0.0
    sim.run(time=0.5 * v1 / a + 0.1)  # past the stop: the (damped) tangential springs hold it
    assert abs(sim.grains.velocity[0, 0]) < 1e-3 * v0


@pytest.mark.parametrize("contact", LAWS, ids=IDS)
def test_spinning_grain_decelerates_at_the_analytic_rate(contact):
    """u = 0, spin w0: both contact points slip the other way; the frictions' torques add,
    I_z dw/dt = -2 mu F_n d with d = r - overlap (the lever arm to the wall, docs/model.md §9.4), and
    the forces cancel. Once stopped, the grain stays (static friction)."""
    mu, w0 = 0.1, 30.0
    sim, fn, m = channel(contact, mu, omega=w0)
    iz = 0.5 * m * R**2
    torque = -2 * mu * fn * (R - OVERLAP)
    until(sim, lambda g: abs(g.moment[0, 2] - torque) <= 1e-9 * abs(torque))
    rate = -torque / iz
    t0, w1 = sim.time, sim.grains.omega[0, 2]
    sim.run(time=0.5 * w1 / rate)
    g = sim.grains
    assert g.omega[0, 2] == pytest.approx(w1 - rate * (sim.time - t0), rel=1e-9)
    assert g.moment[0, 2] == pytest.approx(torque, rel=1e-9)
    assert abs(g.force[0, 0]) <= 1e-9 * fn and abs(g.velocity[0, 0]) <= 1e-12
    sim.run(time=0.5 * w1 / rate + 0.1)  # past the stop
    assert abs(sim.grains.omega[0, 2]) < 1e-3 * w0


@pytest.mark.parametrize("contact", LAWS, ids=IDS)
def test_moving_walls_drag_the_grain_up_to_their_speed(contact):
    """Walls sliding along themselves at V: friction accelerates the grain at 2 mu F_n / m until
    it moves with the walls (the wall's velocity enters the relative velocity)."""
    mu, V = 0.05, 20.0
    sim, fn, m = channel(contact, mu, wall_velocity=(V, 0.0))
    a = 2 * mu * fn / m
    until(sim, lambda g: abs(g.force[0, 0] - 2 * mu * fn) <= 1e-9 * fn)
    t0, v0 = sim.time, sim.grains.velocity[0, 0]
    sim.run(time=0.5 * (V - v0) / a)
    assert sim.grains.velocity[0, 0] == pytest.approx(v0 + a * (sim.time - t0), rel=1e-9)
    sim.run(time=0.5 * (V - v0) / a + 0.1)
    assert sim.grains.velocity[0, 0] == pytest.approx(V, rel=1e-3)
    assert sim.grains.omega[0, 2] == 0.0


@pytest.mark.parametrize("contact", LAWS, ids=IDS)
def test_tangential_spring_stiffness(contact):
    """e = 1 (no damping), high friction: the grain sticks to walls that start sliding at V and
    oscillates about them on the two tangential springs, u(t) = V (1 - cos w t) with
    w = sqrt(2 k_t / m): k_t of docs/model.md §3 (linear 4 G*/E* k_n, hertz-disk 6 G*/E* k_n, hertz S_t)."""
    V = 1e-3
    ice = floes.Material(friction=0.9, restitution=1.0)
    wall = floes.Material(young=9e9, poisson=0.3, friction=0.9, restitution=1.0)
    law = "linear" if isinstance(contact, floes.Linear) else contact
    k = contact.stiffness if law == "linear" else 0.0
    m = math.pi * ice.density * H * R**2
    c = reference.coefficients(law, k, OVERLAP, R, m, 2 * H,
                               reference.pair_material(material_dict(ice), material_dict(wall)))
    w = math.sqrt(2 * c["kt"] / m)
    dt = 2 * math.pi / w / 400
    sim = floes.Simulation(dt=dt, contact=contact)
    sim.add_grains(position=[[0.0, 0.0]], radius=[R], thickness=H, material=ice)
    y = R - OVERLAP
    for side in (-y, y):
        sim.add_wall((-1e3, side), (1e3, side), wall, velocity=(V, 0.0), infinite=True)
    u = []
    for _ in range(1000):  # 2.5 periods
        sim.run(steps=1)
        u.append(sim.grains.velocity[0, 0])
    u = np.array(u) - V
    t = dt * np.arange(1, len(u) + 1)
    up = np.flatnonzero((u[:-1] < 0) & (u[1:] >= 0))  # upward crossings of u = V
    assert len(up) >= 2
    # crossing times by linear interpolation
    tc = t[up] + (t[up + 1] - t[up]) * (-u[up]) / (u[up + 1] - u[up])
    assert np.diff(tc).mean() == pytest.approx(2 * math.pi / w, rel=2e-3)
    assert np.max(u) == pytest.approx(V, rel=1e-2)  # amplitude V: it sticks, no slip


def test_frictionless_wall_exerts_no_tangential_force():
    sim, fn, m = channel(floes.Linear(stiffness=1e8), 0.0, velocity=(2.0, 0.0), omega=1.0)
    sim.run(steps=100)
    g = sim.grains
    # (only the round-off of the closest point on a long line tilts the normal, by ~1e-16)
    assert g.velocity[0, 0] == pytest.approx(2.0, abs=1e-12)
    assert g.omega[0, 2] == 1.0
    assert abs(g.force[0, 0]) <= 1e-12 * fn


@pytest.mark.parametrize("e", [0.3, 0.9])
def test_linear_restitution_against_a_wall(e):
    """A grain hitting a wall head-on: the wall is a grain of infinite mass, m* = m."""
    k = 1e8
    mat = floes.Material(restitution=e)
    m = math.pi * mat.density * H * R**2
    w0 = math.sqrt(k / m)
    dt = 0.002 / w0
    sim = floes.Simulation(dt=dt, contact=floes.Linear(stiffness=k))
    sim.add_grains(position=[[0.0, R + 0.001]], radius=[R], thickness=H, material=mat,
                   velocity=[[0.0, -1.0]])
    sim.add_wall((-10.0, 0.0), (10.0, 0.0), mat)
    on, started = 0, False
    while True:
        sim.run(steps=1)
        c = sim._cpp.wall_contact_count()
        on += c
        started |= c > 0
        if started and c == 0:
            break
    beta = math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi**2)
    assert sim.grains.velocity[0, 1] == pytest.approx(e, abs=abs(beta) * 0.002 + 1e-5)
    assert sim.grains.velocity[0, 0] == 0.0
    assert abs(on * dt - math.pi / (w0 * math.sqrt(1 - beta**2))) <= 2 * dt


def test_segment_end_pushes_along_the_line_to_the_end_point():
    """Past the end of a segment the contact normal points at the end point."""
    sim = floes.Simulation(dt=1e-5, contact=floes.Linear(stiffness=1e8))
    mat = floes.Material()
    s = 1.0 / math.sqrt(2.0)
    d = R - OVERLAP
    sim.add_grains(position=[[10.0 + d * s, d * s], [-20.0, 5.0]], radius=[R, R], thickness=H,
                   material=mat)
    sim.add_wall((-10.0, 0.0), (10.0, 0.0), mat)  # a segment ending at (10, 0)
    f = sim.grains.force[0]
    assert np.hypot(*f) == pytest.approx(1e8 * OVERLAP, rel=1e-9)
    assert f[0] == pytest.approx(f[1], rel=1e-12)  # along (1, 1)/sqrt 2, away from the end
    assert f[0] > 0
    # an infinite line through the same points pushes straight up
    sim2 = floes.Simulation(dt=1e-5, contact=floes.Linear(stiffness=1e8))
    sim2.add_grains(position=[[10.0 + d * s, d]], radius=[R], thickness=H, material=mat)
    sim2.add_wall((-10.0, 0.0), (10.0, 0.0), mat, infinite=True)
    f2 = sim2.grains.force[0]
    assert f2[0] == 0.0 and f2[1] == pytest.approx(1e8 * OVERLAP, rel=1e-9)


def test_wall_added_after_reading_forces_is_felt():
    """Reading sim.grains, then adding a wall that touches a grain: the forces read next include
    the wall's (the cached snapshot must not outlive a change of the system)."""
    mat = floes.Material()
    sim = floes.Simulation(dt=1e-5, contact=floes.Linear(stiffness=1e8))
    sim.add_grains(position=[[0.0, 0.0]], radius=[R], thickness=H, material=mat)
    assert np.all(sim.grains.force == 0.0)
    sim.add_wall((-5.0, -R + OVERLAP), (5.0, -R + OVERLAP), mat)
    assert sim.grains.force[0, 1] == pytest.approx(1e8 * OVERLAP, rel=1e-9)
