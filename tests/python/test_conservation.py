"""Conservation laws: energy of an elastic, frictionless dense gas (error ~ dt^2, the integrator's
order), and linear and angular momentum with friction and damping (to round-off: pair forces are
equal and opposite and act at the lever-arm point of docs/model.md §2)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

import floes
from conftest import material_dict, reference

L = 40.0


def gas(contact, dt, material, n_side=12, speed=2.0, spin=0.0, seed=1, box=True):
    rng = np.random.default_rng(seed)
    spacing = L / n_side
    xy = (np.stack(np.meshgrid(np.arange(n_side), np.arange(n_side)), -1).reshape(-1, 2) + 0.5)
    pos = xy * spacing + rng.uniform(-0.3, 0.3, xy.shape)
    n = len(pos)
    radius = rng.uniform(0.8, 1.2, n)
    vel = rng.normal(0.0, speed, (n, 2))
    om = np.zeros((n, 3))
    om[:, 2] = rng.normal(0.0, spin, n)
    b = floes.Box(lo=(0.0, 0.0), hi=(L, L), periodic=(True, True)) if box else None
    sim = floes.Simulation(dt=dt, contact=contact, box=b)
    sim.add_grains(position=pos, radius=radius, thickness=0.5, material=material, velocity=vel,
                   omega=om)
    return sim


def potential_energy(sim, law, k, material):
    """Elastic energy of the touching pairs, by docs/model.md §3: int_0^delta k_n(s) s ds (mu = 0)."""
    md = material_dict(material)
    pm = reference.pair_material(md, md)
    g = sim.grains
    c = sim.contacts()
    energy = 0.0
    for i, j in zip(c["i"], c["j"]):
        d = g.position[j] - g.position[i]
        d -= L * np.round(d / L)
        ri, rj = g.radius[i], g.radius[j]
        delta = ri + rj - math.hypot(*d)
        rs = ri * rj / (ri + rj)
        hc = g.thickness[i] + g.thickness[j]

        def force(s):
            return reference.coefficients(law, k, s, rs, 1.0, hc, pm)["kn"] * s

        energy += quad(force, 0.0, delta, epsabs=0.0, epsrel=1e-12)[0]
    return energy


def total_energy(sim, law, k, material):
    ke = sim.kinetic_energy()
    return ke["translational"] + ke["rotational"] + potential_energy(sim, law, k, material)


@pytest.mark.parametrize("law", ["linear", "hertz-disk", "hertz"])
def test_energy_of_an_elastic_frictionless_gas(law):
    """e = 1, mu = 0: after ~ a thousand collisions the energy (kinetic + elastic) equals the
    initial within C (omega dt)^2, omega the fastest contact mode of the stable-dt rule, for two
    time steps; no rotation is ever induced. (Each collision leaves an error of random sign from
    the force's non-smooth onset, so the sum is a random walk: a bound, not a ratio, is tested.)"""
    mat = floes.Material(restitution=1.0, friction=0.0, young=6e7)
    k = 1e7
    contact = floes.Linear(stiffness=k) if law == "linear" else law
    dt_stable = gas(contact, 1e-5, mat).stable_dt()
    omega = 0.2 * 2 / dt_stable  # docs/model.md §8: dt_stable = s 2 / omega_max
    for dt in (dt_stable / 4, dt_stable / 8):
        sim = gas(contact, dt, mat)
        e0 = total_energy(sim, law, k, mat)
        v0 = sim.grains.velocity
        sim.run(time=4.0)
        dv = np.hypot(*(sim.grains.velocity - v0).T)
        assert np.mean(dv > 0.1 * np.hypot(*v0.T)) > 0.9  # a real gas: nearly every grain collided
        error = abs(total_energy(sim, law, k, mat) - e0) / e0
        assert error < 0.05 * (omega * dt) ** 2
        assert sim.kinetic_energy()["rotational"] == 0.0


@pytest.mark.parametrize("law", ["linear", "hertz-disk", "hertz"])
def test_momentum_and_angular_momentum_with_friction_and_damping(law):
    """Unbounded plane, a converging cloud of spinning grains, friction and damping: linear and
    angular momentum (orbital + spin, about any origin) are conserved to round-off."""
    mat = floes.Material(restitution=0.4, friction=0.5, young=6e7)
    contact = floes.Linear(stiffness=1e7) if law == "linear" else law
    sim = gas(contact, 1e-5, mat, speed=0.0, box=False)
    dt = sim.stable_dt() / 2
    sim = gas(contact, dt, mat, speed=0.0, box=False)
    g = sim.grains
    rng = np.random.default_rng(5)
    # converge on the centre with random components and spins, so that contacts slide
    # (a new simulation: velocities are set at creation)
    vel = -(g.position - L / 2) * 0.3 + rng.normal(0, 1.0, g.position.shape)
    om = np.zeros((len(vel), 3))
    om[:, 2] = rng.normal(0, 2.0, len(vel))
    sim = floes.Simulation(dt=dt, contact=contact)
    sim.add_grains(position=g.position, radius=g.radius, thickness=g.thickness, material=mat,
                   velocity=vel, omega=om)
    g0 = sim.grains
    p0 = sim.momentum()
    origins = [(0.0, 0.0), (L / 2, L / 2), (-300.0, 170.0)]
    l0 = [sim.angular_momentum(o) for o in origins]
    m = g0.mass
    p_scale = np.sum(m * np.hypot(*g0.velocity.T))
    sim.run(time=3.0)
    g = sim.grains
    dv = np.hypot(*(g.velocity - g0.velocity).T)
    assert np.mean(dv > 0.1 * np.hypot(*g0.velocity.T)) > 0.9  # nearly every grain collided
    assert np.max(np.abs(g.omega[:, 2] - g0.omega[:, 2])) > 0.5  # friction changed the spins
    assert sim.kinetic_energy()["translational"] < 0.9 * (0.5 * np.sum(m * np.sum(vel**2, 1)))
    np.testing.assert_allclose(sim.momentum(), p0, rtol=0, atol=1e-12 * p_scale)
    for o, l_start in zip(origins, l0):
        r = g.position - np.asarray(o)
        r0 = g0.position - np.asarray(o)
        l_scale = (np.sum(m * np.abs(r0[:, 0] * g0.velocity[:, 1] - r0[:, 1] * g0.velocity[:, 0]))
                   + np.sum(np.abs(g0.inertia[:, 2] * g0.omega[:, 2]))
                   + np.sum(m * np.abs(r[:, 0] * g.velocity[:, 1] - r[:, 1] * g.velocity[:, 0])))
        assert abs(sim.angular_momentum(o) - l_start) <= 1e-12 * l_scale
