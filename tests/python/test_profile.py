"""The step profile (Simulation.set_profiling / profile, docs/benchmarks.md "Where a step goes"):
the timers count the profiled steps and list builds, charge each phase only what ran, and do not
change the results."""

from __future__ import annotations

import time

import numpy as np

from test_determinism import FIELDS, squeezed_pack


def test_profile_counts_and_leaves_results_unchanged():
    plain, timed = squeezed_pack(n_side=12), squeezed_pack(n_side=12)
    core = timed._cpp
    plain.run(steps=1)
    timed.run(steps=1)  # the first list build (before the first step) is not a step's
    core.set_profiling(True, cpu=True)
    builds0 = core.list_builds()
    t0 = time.perf_counter()
    timed.run(steps=200)
    wall = time.perf_counter() - t0
    plain.run(steps=200)
    for k in FIELDS:  # the timers do not touch the state
        assert np.array_equal(np.asarray(plain.grains[k]), np.asarray(timed.grains[k])), k
    p = core.profile()
    assert p["steps"] == 200
    assert p["rebuilds"] == core.list_builds() - builds0 and p["rebuilds"] >= 1
    s = p["seconds"]
    assert set(s) == {"kick1", "drift", "neighbours", "contacts", "walls", "bonds", "other",
                      "gather", "kick2", "end_of_step"}
    assert all(v >= 0.0 for v in s.values()) and all(v >= 0.0 for v in p["cpu_seconds"].values())
    assert 0.0 < sum(s.values()) <= wall
    assert s["contacts"] > 0.0 and p["cpu_seconds"]["contacts"] > 0.0
    # off: nothing more is charged; reset clears
    core.set_profiling(False)
    timed.run(steps=5)
    assert core.profile()["steps"] == 200 and core.profile()["seconds"] == s
    core.reset_profile()
    assert core.profile()["steps"] == 0 and sum(core.profile()["seconds"].values()) == 0.0
