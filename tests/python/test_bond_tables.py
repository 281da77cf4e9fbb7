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
