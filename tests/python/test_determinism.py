"""Determinism (docs/model.md §8, §9.1): bitwise-identical results for 1 and 2 threads (every loop
threaded: the parallel threshold lowered to 0), and run(a); run(b) bitwise equal to run(a + b)."""

from __future__ import annotations

import numpy as np
import pytest

import floes

FIELDS = ("position", "velocity", "omega", "force", "moment")


def squeezed_pack(n_side=30, dt=2e-4, seed=3, contact="hertz-disk"):
    """A squeezed periodic triangular lattice of polydisperse grains (radii 1.0-1.1 of half the
    spacing: nearly six overlapping contacts per grain), stirred with random velocities and
    spins."""
    a = 2.0
    rows = cols = n_side
    rng = np.random.default_rng(seed)
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    x = (c + 0.5 * (r % 2)) * a
    y = r * a * np.sqrt(3) / 2
    box = floes.Box(lo=(0.0, 0.0), hi=(cols * a, rows * a * np.sqrt(3) / 2), periodic=(True, True))
    pos = np.stack([x.ravel() % box.hi[0], y.ravel()], 1)
    n = len(pos)
    radius = 0.5 * a * rng.uniform(1.0, 1.1, n)
    vel = rng.normal(0, 0.5, (n, 2))
    om = np.zeros((n, 3))
    om[:, 2] = rng.normal(0, 0.2, n)
    sim = floes.Simulation(dt=dt, contact=contact, box=box, skin=0.02)
    sim.add_grains(position=pos, radius=radius, thickness=0.5,
                   material=floes.Material(young=6e7, friction=0.5, restitution=0.5),
                   velocity=vel, omega=om)
    return sim


def state(sim):
    g = sim.grains
    return {k: np.array(g[k]) for k in FIELDS}


def assert_bitwise(a, b):
    for k in FIELDS:
        assert a[k].tobytes() == b[k].tobytes(), k


@pytest.mark.parametrize("contact", ["hertz-disk", floes.Linear(stiffness=1e7)],
                         ids=["hertz-disk", "linear"])
def test_one_and_two_threads_bitwise(threads, contact):
    threads.parallel()  # 900 grains: below the default threshold every loop would be serial
    runs = []
    for n in (1, 2):
        threads.set(n)
        assert floes.get_num_threads() == n
        sim = squeezed_pack(contact=contact)
        sim.run(steps=300)
        assert sim.contact_count() > 2 * sim.n_grains
        assert sim._cpp.list_builds() > 2  # rebuilt (and re-sorted) along the way
        runs.append((state(sim), sim.contacts()))
    assert_bitwise(runs[0][0], runs[1][0])
    for k in ("i", "j", "fx", "fy", "xi"):
        assert runs[0][1][k].tobytes() == runs[1][1][k].tobytes(), k


def test_run_a_then_b_equals_run_a_plus_b():
    whole = squeezed_pack(n_side=20)
    whole.run(steps=250)
    parts = squeezed_pack(n_side=20)
    parts.run(steps=0)
    parts.run(steps=97)
    _ = parts.grains.force  # reading the state in between changes nothing
    _ = parts.contacts()
    parts.run(steps=1)
    parts.run(time=152 * parts.dt)
    assert parts.step == whole.step == 250
    assert parts.time == whole.time
    assert_bitwise(state(whole), state(parts))


def test_same_inputs_same_results():
    a, b = squeezed_pack(n_side=20), squeezed_pack(n_side=20)
    a.run(steps=200)
    b.run(steps=200)
    assert_bitwise(state(a), state(b))


def sheared_layer(skin, sort_every):
    """Grains between two infinite walls moving in opposite directions, periodic along x: contacts
    and wall contacts stick, slide, open and close across many list rebuilds."""
    rng = np.random.default_rng(11)
    L, rows, cols = 40.0, 8, 20
    box = floes.Box(lo=(0.0, 0.0), hi=(L, 100.0), periodic=(True, False))
    sim = floes.Simulation(dt=5e-5, contact="hertz-disk", box=box, skin=skin,
                           sort_every=sort_every)
    ice = floes.Material(young=6e7, friction=0.6, restitution=0.4)
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    pos = np.stack([(c * 2.0 + (r % 2)).ravel() % L, 1.05 + 1.75 * r.ravel()], 1)
    pos += rng.uniform(-0.05, 0.05, pos.shape)
    pos[:, 0] %= L
    sim.add_grains(position=pos, radius=rng.uniform(1.0, 1.1, len(pos)), thickness=0.5,
                   material=ice, velocity=rng.normal(0, 0.3, pos.shape))
    top = 1.05 + 1.75 * (rows - 1) + 1.0
    sim.add_wall((0.0, 0.0), (1.0, 0.0), ice, velocity=(-1.0, 0.0), infinite=True)
    sim.add_wall((0.0, top), (1.0, top), ice, velocity=(1.0, -0.05), infinite=True)
    return sim


def test_results_do_not_depend_on_skin_or_sorting_with_walls():
    """Histories of grain-grain and grain-wall contacts survive rebuilds and re-sorting: the
    trajectory of a sheared, compressed layer is bitwise the same for any skin and sort period."""
    a = sheared_layer(skin=0.01, sort_every=1)
    b = sheared_layer(skin=0.5, sort_every=1000)
    for _ in range(5):
        a.run(steps=400)
        b.run(steps=400)
    assert a._cpp.list_builds() > 10 * b._cpp.list_builds()
    assert a._cpp.wall_contact_count() > 10
    c = a.contacts()
    assert np.count_nonzero(c["xi"]) > 50  # sticking contacts with a loaded spring
    assert_bitwise(state(a), state(b))


def test_adding_a_grain_mid_run_keeps_the_histories():
    """A far-away grain added in the middle of a run triggers a rebuild (and re-sort) but keeps
    every contact history: the others' trajectories stay within round-off-like distance of the
    undisturbed run. (Not bitwise: adding invalidates the forces, which are then re-evaluated
    from the stored full-step velocities (docs/model.md §9.1's first-evaluation rule), while the
    undisturbed run uses those of the half-step velocities in its damping terms. Lost histories
    would show as O(mu F_n dt / m) jumps at the sticking contacts, ~1e-2 m/s here.)"""
    a = sheared_layer(skin=0.2, sort_every=1)
    b = sheared_layer(skin=0.2, sort_every=1)
    a.run(steps=600)
    b.run(steps=600)
    sticking = np.count_nonzero(b.contacts()["xi"])
    assert sticking > 50
    b.add_grains(position=[[20.0, 90.0]], radius=[1.0], thickness=0.5, material=floes.Material())
    a.run(steps=600)
    b.run(steps=600)
    va, vb = a.grains.velocity, b.grains.velocity[:-1]
    assert np.max(np.abs(va - vb)) < 1e-4
    np.testing.assert_allclose(b.grains.position[:-1], a.grains.position, rtol=0, atol=1e-6)
