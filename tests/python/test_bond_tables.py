"""``sim.bonds`` and ``sim.failures`` are read-only snapshots (docs/design.md, "Bond tables"): a
table taken earlier stays valid and unchanged while the simulation runs, makes bonds, breaks bonds
or is put back into another state, and a table taken now always shows the current state, however
the copies behind it are shared between reads."""

from __future__ import annotations

import floes
import numpy as np
import pytest

STRONG = floes.BondType(tensile_strength=1e9, compressive_strength=1e9, shear_strength=1e9)
WEAK = floes.BondType(tensile_strength=4e6, compressive_strength=1e9, shear_strength=1e9)


@pytest.fixture(autouse=True)
def one_thread(threads):
    threads.set(1)


def chain(n: int = 6) -> floes.Simulation:
    """n touching grains on the x axis, bonded in a chain, the last one pulled away along x."""
    sim = floes.Simulation(dt=1e-4, contact=floes.Linear(stiffness=1e6))
    x = 2.0 * np.arange(n)
    sim.add_grains(
        position=np.column_stack([x, np.zeros(n)]),
        radius=1.0,
        thickness=1.0,
        material=floes.Material(),
    )
    sim.add_bonds(np.arange(n - 2), np.arange(1, n - 1), STRONG)
    sim.add_bonds([n - 2], [n - 1], WEAK)
    sim.prescribe_motion([0], velocity=(0.0, 0.0))
    sim.prescribe_motion([n - 1], velocity=(0.5, 0.0))
    return sim


def copy_of(table) -> dict:
    return {k: np.array(v, copy=True) for k, v in table.items()}


def same(table, saved: dict) -> bool:
    return table.keys() == saved.keys() and all(
        np.array_equal(table[k], saved[k], equal_nan=True) for k in saved
    )


def fresh(sim) -> dict:
    """The table as the core has it now, copied without any cache."""
    return dict(sim._cpp.bonds())


def test_an_old_table_stays_valid_and_unchanged_and_a_new_one_is_current():
    sim = chain()
    t0 = sim.bonds
    saved = copy_of(t0)
    assert len(t0) == 5 and t0.intact.all() and not t0.normal_force.any()
    sim.run(steps=200)  # the weak bond breaks in tension
    t1 = sim.bonds
    assert not t1.intact[4] and t1.failure_mode[4] == 1 and np.isfinite(t1.failure_time[4])
    assert np.any(t1.normal_force[:4] != 0)  # the strong bonds carry the pull
    sim.add_bonds([0, 1], [2, 3], STRONG)  # new rows: the columns are reallocated in the core
    sim.bond_neighbours(max_gap=0.5, bond_type=STRONG)  # bonds the broken pair again
    sim.run(steps=50)
    t2 = sim.bonds
    assert len(t2) == 8 and (t2.i[7], t2.j[7]) == (4, 5) and t2.intact[7]
    # the old tables: still readable, unchanged by the steps, failures and new bonds
    assert same(t0, saved)
    assert t0.intact[4] and len(t0) == 5
    assert len(t1) == 5 and not t1.intact[4]
    # the new table is the core's state now
    assert same(t2, fresh(sim))


def test_tables_read_in_one_step_share_their_copies_and_are_read_only():
    sim = chain()
    sim.run(steps=3)
    a, b = sim.bonds, sim.bonds
    assert a is not b  # each read is its own table (a column may be added to it) ...
    for k in a:
        assert a[k] is b[k]  # ... on shared copies, made once in this step
        assert not a[k].flags.writeable
        with pytest.raises(ValueError):
            a[k][...] = 0
    a["mine"] = np.zeros(len(a))
    assert "mine" not in sim.bonds
    sim.run(steps=1)
    c = sim.bonds
    assert c.normal_force is not a.normal_force  # the state columns: copied again after a step
    assert c.i is a.i  # the identity columns are fixed while no bond is made
    assert same(c, fresh(sim))


def test_failures_table_follows_the_failures_and_old_ones_stay():
    sim = chain()
    f0 = sim.failures
    assert len(f0) == 0 and f0.columns[-1] == "mode_name"
    sim.run(steps=200)
    f1 = sim.failures
    assert len(f1) == 1 and f1.mode_name[0] == "tension" and f1.bond[0] == 4
    assert len(f0) == 0  # the old table is unchanged
    assert sim.failures.time is f1.time  # no new failure: the same copy
    assert not f1.time.flags.writeable


def test_a_table_after_set_state_is_the_put_back_state():
    """set_state replaces the bonds in place, possibly at the same step with the same bond and
    failure counts: a copy taken before it must not be handed out again."""
    sim = chain()
    sim.run(steps=20)
    early = sim.state()
    early_table = copy_of(sim.bonds)
    sim.run(steps=20)
    late = sim.bonds
    late_saved = copy_of(late)
    sim.set_state(early)  # back to step 20
    assert same(sim.bonds, early_table)
    assert same(late, late_saved)
    taken = sim.bonds
    other = dict(early, bond_fn=early["bond_fn"] + 1.0, bond_mbz=early["bond_mbz"] - 2.0)
    sim.set_state(other)  # the same step, bond count and failure count, another state
    now = sim.bonds
    assert np.array_equal(now.normal_force, other["bond_fn"])
    assert np.array_equal(now.bend_vertical, other["bond_mbz"])
    assert same(now, fresh(sim))
    assert same(taken, early_table)  # the table taken before is unchanged


def stirred_pack(order: str, sort_every: int = 1):
    """A bonded dense pack, stirred hard enough to rebuild its lists often (re-sorting the grains
    at every `sort_every`-th build) and to break a part of its bonds; the bonds are made in the
    given order of the pairs ('sorted' by grain ids, or 'shuffled')."""
    from scipy.spatial import cKDTree

    pos, rad = floes.sample.dense_packing(size=(60.0, 40.0), radius=(1.0, 2.0), seed=4)
    n = len(rad)
    tree = cKDTree(pos)
    pairs = np.array(sorted(tree.query_pairs(2 * rad.max() + 0.2)))
    gap = np.hypot(*(pos[pairs[:, 1]] - pos[pairs[:, 0]]).T) - rad[pairs].sum(1)
    pairs = pairs[gap < 0.2]
    shuffle = np.random.default_rng(5).permutation(len(pairs))
    if order == "shuffled":
        pairs = pairs[shuffle][:, ::-1]  # and each pair given as (j, i)
    rng = np.random.default_rng(6)
    sim = floes.Simulation(dt=2e-4, sort_every=sort_every, skin=0.05)
    sim.add_grains(position=pos, radius=rad, thickness=1.0,
                   material=floes.Material(young=1e8, restitution=0.5),
                   velocity=rng.normal(0.0, 0.6, (n, 2)))
    weak = floes.BondType(young=1e8, tensile_strength=2e5, compressive_strength=1e6,
                          shear_strength=3e5, retention=0.999)
    sim.add_bonds(pairs[:, 0], pairs[:, 1], weak)
    return sim, pairs, shuffle


def test_bonds_made_in_any_order_give_the_same_physics_and_keep_their_rows():
    """The core stores the bonds in the order of their grains' storage, renewed at every re-sort
    (docs/design.md); the bond table keeps the order in which they were made, and a failure's
    `bond` is its row there. The reference `c` re-sorts its grains only once, before the first
    step (its bonds are stored anew only then, with no state to carry)."""
    a, pairs_a, shuffle = stirred_pack("shuffled")
    b, pairs_b, _ = stirred_pack("sorted")
    c, _, _ = stirred_pack("sorted", sort_every=10**6)
    for s in (a, b, c):
        s.run(steps=2000)
    assert a._cpp.list_builds() > 5  # re-sorted several times along the way
    ta, tb = a.bonds, b.bonds
    nb = len(tb)
    assert 0.1 * nb < np.count_nonzero(~tb.intact) < 0.9 * nb  # a part of the bonds broke
    # the rows: in the order made
    assert np.array_equal(ta.i, pairs_a.min(1)) and np.array_equal(ta.j, pairs_a.max(1))
    assert np.array_equal(tb.i, pairs_b[:, 0]) and np.array_equal(tb.j, pairs_b[:, 1])
    # the same physics, bit for bit
    for s in (b, c):
        for k in ("position", "velocity", "omega", "force", "moment"):
            assert np.asarray(a.grains[k]).tobytes() == np.asarray(s.grains[k]).tobytes(), k
        for k in tb:
            assert np.array_equal(ta[k], s.bonds[k][shuffle], equal_nan=True), k
    # the failures: the same records, each naming its bond's row
    fa, fb = a.failures, b.failures
    assert len(fa) == len(fb) > 0
    for f, t in ((fa, ta), (fb, tb)):
        assert np.array_equal(t.i[f.bond], f.i) and np.array_equal(t.j[f.bond], f.j)
        assert np.array_equal(t.failure_time[f.bond], f.time)
        for s in np.unique(f.time):  # within a step in the order of the rows
            assert np.all(np.diff(f.bond[f.time == s]) > 0)
    key = lambda f: sorted(zip(f.time, f.i, f.j, f.x, f.y, f.mode))  # noqa: E731
    assert key(fa) == key(fb)
