"""The Python API's contract: every bad input raises floes.ParameterError (a ValueError) whose
message names the parameter; StabilityError and NonFiniteError; build_info; thread control."""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np
import pytest

import floes

ICE = floes.Material()


def sim_with(**kw):
    return floes.Simulation(dt=1e-5, contact=floes.Linear(stiffness=1e6), **kw)


def add(sim, **over):
    args = dict(position=[[0.0, 0.0], [5.0, 0.0]], radius=[1.0, 1.0], thickness=1.0,
                material=ICE, velocity=[[0.0, 0.0], [0.0, 0.0]], omega=[[0, 0, 0], [0, 0, 0]])
    args.update(over)
    return sim.add_grains(**args)


def test_parameter_error_is_a_value_error():
    assert issubclass(floes.ParameterError, ValueError)


# ---------------------------------------------------------------------------- materials
@pytest.mark.parametrize("name,value", [
    ("density", 0.0), ("density", -910.0), ("density", math.nan), ("density", math.inf),
    ("young", 0.0), ("young", -1e9), ("young", math.nan),
    ("poisson", -1.0), ("poisson", 0.5), ("poisson", 0.7), ("poisson", -1.5), ("poisson", math.nan),
    ("restitution", 0.0), ("restitution", -0.1), ("restitution", 1.0 + 1e-12),
    ("restitution", math.nan),
    ("friction", -0.1), ("friction", -1e-300), ("friction", math.inf), ("friction", "high"),
])
def test_bad_material(name, value):
    with pytest.raises(floes.ParameterError, match=name):
        floes.Material(**{name: value})


@pytest.mark.parametrize("name,value", [("poisson", -0.999), ("poisson", 0.499),
                                        ("restitution", 1.0), ("restitution", 1e-6),
                                        ("friction", 0.0)])
def test_material_edges_allowed(name, value):
    assert getattr(floes.Material(**{name: value}), name) == value


# ---------------------------------------------------------------------------- grains
@pytest.mark.parametrize("over,name", [
    (dict(radius=[1.0, 0.0]), "radius"),
    (dict(radius=[-1.0, 1.0]), "radius"),
    (dict(radius=[1.0, math.nan]), "radius"),
    (dict(radius=[1.0, math.inf]), "radius"),
    (dict(radius=[1.0]), "radius"),
    (dict(radius=[[1.0, 1.0]]), "radius"),
    (dict(thickness=0.0), "thickness"),
    (dict(thickness=-1.5), "thickness"),
    (dict(thickness=math.nan), "thickness"),
    (dict(thickness=[1.0, 0.0]), "thickness"),
    (dict(thickness=[1.0, 1.0, 1.0]), "thickness"),
    (dict(position=[[0.0, 0.0, 0.0], [5.0, 0.0, 0.0]]), "position"),
    (dict(position=[0.0, 0.0]), "position"),
    (dict(position=[[0.0, math.nan], [5.0, 0.0]]), "position"),
    (dict(position=[[0.0, 0.0], [math.inf, 0.0]]), "position"),
    (dict(position=[["a", 0.0], [5.0, 0.0]]), "position"),
    (dict(velocity=[[0.0, 0.0]]), "velocity"),
    (dict(velocity=[[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]), "velocity"),
    (dict(velocity=[[0.0, math.nan], [0.0, 0.0]]), "velocity"),
    (dict(omega=[[0.0, 0.0], [0.0, 0.0]]), "omega"),
    (dict(omega=[[0.0, 0.0, math.inf], [0.0, 0.0, 0.0]]), "omega"),
    (dict(material=[ICE]), "material"),
    (dict(material="ice"), "material"),
])
def test_bad_grains(over, name):
    sim = sim_with()
    with pytest.raises(floes.ParameterError, match=name):
        add(sim, **over)
    assert sim.n_grains == 0  # nothing half-added


def test_bad_density_through_material_of_grains():
    with pytest.raises(floes.ParameterError, match="density"):
        add(sim_with(), material=floes.Material(density=-1.0))


@pytest.mark.parametrize("pos", [[[-0.1, 5.0]], [[10.0, 5.0]], [[5.0, 10.0]], [[5.0, -1e-9]],
                                 [[5.0, 20.0]]])
def test_grain_outside_a_periodic_box(pos):
    box = floes.Box(lo=(0.0, 0.0), hi=(10.0, 10.0), periodic=(True, True))
    sim = floes.Simulation(dt=1e-5, contact="hertz", box=box)
    with pytest.raises(floes.ParameterError, match="position"):
        sim.add_grains(position=pos, radius=[0.5], thickness=1.0, material=ICE)


def test_grain_outside_a_non_periodic_axis_is_allowed():
    box = floes.Box(lo=(0.0, 0.0), hi=(10.0, 10.0), periodic=(True, False))
    sim = floes.Simulation(dt=1e-5, contact="hertz", box=box)
    sim.add_grains(position=[[5.0, 15.0]], radius=[0.5], thickness=1.0, material=ICE)
    assert sim.n_grains == 1


def test_periodic_box_too_small_for_the_grains():
    box = floes.Box(lo=(0.0, 0.0), hi=(3.0, 30.0), periodic=(True, True))
    sim = floes.Simulation(dt=1e-5, contact="hertz", box=box)
    sim.add_grains(position=[[1.0, 1.0]], radius=[1.0], thickness=1.0, material=ICE)
    with pytest.raises(floes.ParameterError, match="box length"):
        sim.run(steps=1)


# ---------------------------------------------------------------------------- simulation
@pytest.mark.parametrize("kw,name", [
    (dict(dt=0.0), "dt"), (dict(dt=-1e-3), "dt"), (dict(dt=math.nan), "dt"), (dict(dt="x"), "dt"),
    (dict(dt=1e-3, contact="hooke"), "contact"),
    (dict(dt=1e-3, contact="linear"), "stiffness"),
    (dict(dt=1e-3, dt_safety=0.0), "dt_safety"), (dict(dt=1e-3, dt_safety=1.5), "dt_safety"),
    (dict(dt=1e-3, skin=0.0), "skin"), (dict(dt=1e-3, skin=-1.0), "skin"),
    (dict(dt=1e-3, sort_every=0), "sort_every"),
    (dict(dt=1e-3, seed=-1), "seed"),
    (dict(dt=1e-3, box=(0, 1)), "box"),
])
def test_bad_simulation_options(kw, name):
    with pytest.raises(floes.ParameterError, match=name):
        floes.Simulation(**kw)


@pytest.mark.parametrize("k", [0.0, -1e6, math.nan, math.inf])
def test_bad_linear_stiffness(k):
    with pytest.raises(floes.ParameterError, match="stiffness"):
        floes.Linear(stiffness=k)


@pytest.mark.parametrize("kw,name", [
    (dict(lo=(0.0, 0.0), hi=(0.0, 1.0)), r"box\.hi"),
    (dict(lo=(0.0, 0.0), hi=(1.0, -1.0)), r"box\.hi"),
    (dict(lo=(0.0, math.nan), hi=(1.0, 1.0)), r"box\.lo"),
    (dict(lo=(0.0,), hi=(1.0, 1.0)), r"box\.lo"),
    (dict(lo=(0.0, 0.0), hi=(1.0, 1.0), periodic=(1, 0)), r"box\.periodic"),
    (dict(lo=(0.0, 0.0), hi=(1.0, 1.0), periodic=True), r"box\.periodic"),
])
def test_bad_box(kw, name):
    with pytest.raises(floes.ParameterError, match=name):
        floes.Box(**kw)


@pytest.mark.parametrize("kw,name", [
    (dict(steps=-1), "steps"), (dict(steps=1.5), "steps"), (dict(steps=True), "steps"),
    (dict(time=-1.0), "time"), (dict(time=math.nan), "time"),
    (dict(steps=2**70), "steps"), (dict(time=1e300), "time"),  # beyond int64 steps
    (dict(), "steps"), (dict(steps=1, time=1.0), "steps"),
])
def test_bad_run_arguments(kw, name):
    sim = sim_with()
    add(sim)
    with pytest.raises(floes.ParameterError, match=name):
        sim.run(**kw)


@pytest.mark.parametrize("kw,name", [
    (dict(start=(0.0, 0.0), end=(0.0, 0.0)), "end"),
    (dict(start=(0.0, math.nan), end=(1.0, 0.0)), "start"),
    (dict(start=(0.0, 0.0), end=(1.0, math.inf)), "end"),
    (dict(start=(0.0, 0.0, 0.0), end=(1.0, 0.0)), "start"),
    (dict(start=(0.0, 0.0), end=(1.0, 0.0), velocity=(math.nan, 0.0)), "velocity"),
    (dict(start=(0.0, 0.0), end=(1.0, 0.0), material="ice"), "material"),
])
def test_bad_wall(kw, name):
    kw = dict(kw)
    kw.setdefault("material", ICE)
    with pytest.raises(floes.ParameterError, match=name):
        sim_with().add_wall(**kw)


@pytest.mark.parametrize("n", [0, -2, 1.5, True, "2"])
def test_bad_thread_count(n, restore_threads):
    with pytest.raises(floes.ParameterError, match="threads"):
        floes.set_num_threads(n)


def test_run_time_rounds_to_steps():
    sim = sim_with()
    add(sim)
    sim.run(time=3.4e-5)  # 3.4 steps
    assert sim.step == 3 and sim.time == 3 * sim.dt
    sim.run(time=2.6e-5)
    assert sim.step == 6


# ---------------------------------------------------------------------------- stability
def overlapping_pair(dt, check_dt=True, contact="hertz-disk"):
    sim = floes.Simulation(dt=dt, contact=contact, check_dt=check_dt)
    sim.add_grains(position=[[0.0, 0.0], [1.99, 0.0]], radius=[1.0, 1.0], thickness=0.5,
                   material=ICE)
    return sim


@pytest.mark.parametrize("contact", ["hertz-disk", "hertz", floes.Linear(stiffness=1e9)],
                         ids=["hertz-disk", "hertz", "linear"])
def test_stability_error_above_stable_dt(contact):
    sdt = overlapping_pair(1e-6, contact=contact).stable_dt()
    assert 0 < sdt < 1e-2
    if isinstance(contact, floes.Linear):
        # docs/model.md §8: s · 2/ω of the fastest mode of a grain against an equal grain at a
        # 1 % overlap: translation √(k_n/m*), rotation √(k_t ℓ²/I_z*), m* = m/2, I_z* = I_z/2
        k, nu = contact.stiffness, ICE.poisson
        m = math.pi * ICE.density * 0.5 * 1.0**2
        lever = (2.0 - 0.01) / 2
        kt = k * 2 * (1 - nu) / (2 - nu)
        w = max(math.sqrt(k / (m / 2)), math.sqrt(kt * lever**2 / (m * 1.0**2 / 4)))
        assert sdt == pytest.approx(0.2 * 2 / w, rel=1e-9)
    sim = overlapping_pair(1.001 * sdt, contact=contact)
    with pytest.raises(floes.StabilityError, match="stable"):
        sim.run(steps=1)
    assert sim.step == 0
    ok = overlapping_pair(0.999 * sdt, contact=contact)
    ok.run(steps=5)  # just below the limit: accepted
    assert ok.step == 5 and np.all(np.isfinite(ok.grains.position))
    forced = overlapping_pair(1.5 * sdt, check_dt=False, contact=contact)
    forced.run(steps=5)  # no error when the check is off
    assert forced.step == 5


def test_stable_dt_scales_with_the_safety_factor():
    a = overlapping_pair(1e-6).stable_dt()
    b = floes.Simulation(dt=1e-6, dt_safety=0.1)
    b.add_grains(position=[[0.0, 0.0]], radius=[1.0], thickness=0.5, material=ICE)
    assert b.stable_dt() == pytest.approx(a / 2, rel=1e-12)
    assert math.isinf(floes.Simulation(dt=1.0).stable_dt())  # no grains, no limit


def test_non_finite_error_names_the_grain():
    """Two coincident grains (ids 1 and 2) have no contact normal: NaN forces, stopped with the
    lowest affected id named."""
    sim = floes.Simulation(dt=1e-5, contact="hertz", check_dt=False)
    sim.add_grains(position=[[50.0, 0.0], [0.0, 0.0], [0.0, 0.0]], radius=[1.0, 1.0, 1.0],
                   thickness=0.5, material=ICE)
    with pytest.raises(floes.NonFiniteError, match="grain id 1"):
        sim.run(steps=3)


def test_non_finite_error_from_an_absurd_time_step():
    """A squeezed periodic pack run at 5000 x the stable time step blows up to inf/NaN."""
    n, a = 8, 1.9
    r, c = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    box = floes.Box(lo=(0.0, 0.0), hi=(n * a, n * a * np.sqrt(3) / 2), periodic=(True, True))
    pos = np.stack([((c + 0.5 * (r % 2)) * a).ravel() % box.hi[0],
                    (r * a * np.sqrt(3) / 2).ravel()], 1)
    probe = floes.Simulation(dt=1.0, box=box)
    probe.add_grains(position=pos, radius=np.ones(len(pos)), thickness=0.5, material=ICE)
    sim = floes.Simulation(dt=5000 * probe.stable_dt(), box=box, check_dt=False)
    sim.add_grains(position=pos, radius=np.ones(len(pos)), thickness=0.5, material=ICE)
    with pytest.raises(floes.NonFiniteError, match=r"grain id \d+ at step \d+"):
        sim.run(steps=1000)


# ---------------------------------------------------------------------------- info, state
def test_build_info(threads):
    """build_info describes this build: its version, whether threads work, the compiler, the
    instruction-set variant in use and the best this CPU supports."""
    info = floes.build_info()
    assert {"version", "openmp", "max_threads", "compiler", "simd", "simd_supported"} <= set(info)
    assert info["version"] == floes.__version__
    assert isinstance(info["openmp"], bool)
    assert isinstance(info["max_threads"], int) and info["max_threads"] >= 1
    assert re.match(r"(GNU|Clang|AppleClang|IntelLLVM|MSVC) \d+\.\d+", info["compiler"]), info
    # OpenMP: the thread count is what set_num_threads asked for; without it, always 1
    threads.set(3)
    assert floes.build_info()["max_threads"] == (3 if info["openmp"] else 1)
    assert floes.get_num_threads() == floes.build_info()["max_threads"]
    # the variant in use is at most the best the CPU supports (FLOES_SIMD may lower it)
    levels = ("generic", "avx2", "avx512")
    assert info["simd"] in levels and info["simd_supported"] in levels
    assert levels.index(info["simd"]) <= levels.index(info["simd_supported"])
    cpuinfo = Path("/proc/cpuinfo")
    flags = re.search(r"^flags\s*:(.*)$", cpuinfo.read_text(), re.M) if cpuinfo.exists() else None
    if flags and info["compiler"].startswith("GNU"):  # x86-64 Linux, variants built (GCC only)
        f = set(flags.group(1).split())
        best = ("avx512" if {"avx2", "fma", "avx512f", "avx512dq"} <= f
                else "avx2" if {"avx2", "fma"} <= f else "generic")
        assert info["simd_supported"] == best
        if os.environ.get("FLOES_SIMD", "") == "":
            assert info["simd"] == best


@pytest.mark.parametrize("v", [1, 0, "yes", None])
def test_bad_adaptive_threads(v, threads):
    with pytest.raises(floes.ParameterError, match=r"adaptive_threads = .* True or False"):
        floes.set_adaptive_threads(v)


def test_run_chooses_its_thread_count_by_timing(threads):
    """With two threads and the choice on (docs/design.md, "Threads on a loaded machine"), a run
    times windows of steps on one thread and on two, takes the faster, gives the same bits as
    two threads on every step, and leaves the caller's thread count as it was."""
    if not floes.build_info()["openmp"]:
        pytest.skip("built without OpenMP: one thread only, nothing to choose")
    threads.parallel()  # every loop threaded, so that the two counts differ in cost

    def lattice_run(adaptive):
        threads.set(2)
        floes.set_adaptive_threads(adaptive)
        # a squeezed periodic triangular lattice, 40 x 40 disks of r = 10 m 19.8 m apart
        a, cols, rows = 19.8, 40, 40
        box = floes.Box(lo=(0.0, 0.0), hi=(cols * a, rows * a * np.sqrt(3) / 2),
                        periodic=(True, True))
        r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
        pos = np.c_[((c + 0.5 * (r % 2)) * a).ravel(), (r * a * np.sqrt(3) / 2).ravel()]
        sim = floes.Simulation(dt=1e-3, contact=floes.Linear(stiffness=1e7), box=box)
        rng = np.random.default_rng(3)
        sim.add_grains(position=pos, radius=10.0, thickness=1.0, material=ICE,
                       velocity=rng.normal(0.0, 0.1, pos.shape), allow_overlap=True)
        for _ in range(4):  # several run() calls: the choice carries over
            sim.run(steps=150)
            assert floes.get_num_threads() == 2
        return sim

    fixed, chosen = lattice_run(False), lattice_run(True)
    c = chosen._cpp.thread_choice()
    assert c["chosen"] in (1, 2)
    assert c["seconds_per_step_one"] > 0 and c["seconds_per_step_all"] > 0  # both measured
    assert fixed._cpp.thread_choice()["chosen"] == 0  # off: never chose
    for k in ("position", "velocity", "omega", "force"):
        np.testing.assert_array_equal(np.array(chosen.grains[k]), np.array(fixed.grains[k]))


def test_thread_count_round_trip(restore_threads):
    floes.set_num_threads(1)
    assert floes.get_num_threads() == 1
    assert floes.build_info()["max_threads"] == 1


def test_a_state_outside_the_periodic_box_is_refused():
    """Positions along a periodic axis lie in [lo, hi) (add_grains refuses others, the drift wraps
    them); a state that puts one outside is refused with the position and the box (the pair loops
    take the minimum image of two positions inside the box)."""
    sim = floes.Simulation(dt=1e-5, contact=floes.Linear(stiffness=1e6),
                           box=floes.Box(lo=(0.0, 0.0), hi=(100.0, 50.0), periodic=(True, False)))
    add(sim, position=[[10.0, 5.0], [90.0, 5.0]])
    sim.run(steps=2)
    st = sim.state()
    x = np.array(st["x"])
    x[1] = 100.0  # hi itself is outside [lo, hi)
    with pytest.raises(floes.ParameterError,
                       match=r"state: x\[1\] = 100 m lies outside the periodic box \[0, 100\)"):
        sim.set_state(dict(st, x=x))
    y = np.array(st["y"])
    y[0] = -30.0  # the open axis: any position
    sim.set_state(dict(st, y=y))
    assert sim.grains.position[0, 1] == -30.0


def test_state_is_read_only_and_by_id():
    sim = sim_with()
    ids = add(sim, position=[[5.0, 0.0], [0.0, 0.0]], radius=[2.0, 1.0])
    assert list(ids) == [0, 1]
    g = sim.grains
    assert g.radius.tolist() == [2.0, 1.0]
    assert g.position.shape == (2, 2) and g.omega.shape == (2, 3)
    with pytest.raises(ValueError):
        g.position[0, 0] = 1.0
    m = math.pi * ICE.density * 1.0 * 4.0
    assert g.mass[0] == pytest.approx(m, rel=1e-15)
    i_x = m * (3 * 4.0 + 1.0) / 12  # Eq. 9 with r = 2, h = 1
    assert g.inertia[0].tolist() == pytest.approx([i_x, i_x, m * 2], rel=1e-15)


def test_forces_are_available_before_the_first_step():
    sim = sim_with()
    add(sim, position=[[0.0, 0.0], [1.9, 0.0]])
    f = sim.grains.force
    assert f[0, 0] == pytest.approx(-1e6 * 0.1, rel=1e-12)
    assert f[1, 0] == -f[0, 0]
    assert sim.step == 0
