"""In-plane runs (docs/design.md, "In-plane runs"): where nothing tilts (no waves, no bond with
an out-of-plane state f_z, m_tw, m_bt, no prescribed ω_1 or ω_2, every grain's ω_1, ω_2, θ_1,
θ_2, M_1, M_2 at +0), run() integrates the in-plane motion alone. Eq. 7 then leaves ω_h at +0, Eq. 5
θ at +0, Eqs. 14-18 the bonds' out-of-plane state and moments at ±0, so the run must give the bits
of the full integration, and wherever something does tilt the full integration must run.

- a granular pack with spin, drag, wind, current, Coriolis and a prescribed band, and the same
  pack bonded and breaking (with a bonding schedule): bitwise the same state, bonds and failures
  with the in-plane path allowed and forbidden, one and two threads;
- each thing that tilts (waves, a bond's twist, an initial ω_1, a tilt, a −0, a prescribed ω_1)
  turns the path off, and the tilt then evolves as the full equations say."""

from __future__ import annotations

import numpy as np
import pytest

import floes

ICE = floes.Material(density=910.0, young=6e9, poisson=0.33, friction=0.7, restitution=0.5)
FIELDS = ("position", "velocity", "omega", "tilt", "angle", "force", "moment")


def pack(seed=5, omega=None, **sim_kw):
    """A squeezed periodic triangular lattice of 12 x 12 disks (r = 10 m, 19.8 m apart) with
    random velocities and spins, drag, wind, current and Coriolis."""
    a, cols, rows = 19.8, 12, 12
    box = floes.Box(lo=(0.0, 0.0), hi=(cols * a, rows * a * np.sqrt(3) / 2), periodic=(True, True))
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    pos = np.c_[((c + 0.5 * (r % 2)) * a).ravel(), (r * a * np.sqrt(3) / 2).ravel()]
    rng = np.random.default_rng(seed)
    n = len(pos)
    if omega is None:
        omega = np.c_[np.zeros((n, 2)), rng.normal(0.0, 0.02, n)]
    sim = floes.Simulation(dt=1e-3, box=box, **sim_kw)
    sim.add_grains(position=pos, radius=10.0, thickness=1.0, material=ICE,
                   velocity=rng.normal(0.0, 0.2, pos.shape), omega=omega, allow_overlap=True)
    sim.set_drag(skin_air=1.7e-3, skin_water=5.5e-3, form_air=0.5, form_water=0.5)
    sim.set_wind((12.0, -3.0))
    sim.set_current((0.1, 0.05))
    sim.set_coriolis(75.0)
    return sim


def bond_type(**kw):
    base = dict(width_ratio=1.0, length_ratio=0.8, young=6e9, stiffness_ratio=2.5,
                tensile_strength=1e5, compressive_strength=1e6, shear_strength=1e5,
                thickness=1.0, thickness_spread=0.3, retention=1.0)
    base.update(kw)
    return floes.BondType(**base)


def state(sim):
    out = {k: np.array(sim.grains[k]) for k in FIELDS}
    st = sim._cpp.get_state()
    for k in ("bond_fn", "bond_ft", "bond_fz", "bond_mtw", "bond_mbt", "bond_mbz", "bond_intact",
              "failure_time", "failure_bond", "failure_mode"):
        out[k] = np.asarray(st[k])
    return out


def assert_same_bits(a, b):
    assert a.keys() == b.keys()
    for k in a:
        assert a[k].tobytes() == b[k].tobytes(), k


@pytest.mark.parametrize("bonded", [False, True], ids=["granular", "bonded"])
@pytest.mark.parametrize("nthreads", [1, 2])
def test_in_plane_run_gives_the_bits_of_the_full_integration(nthreads, bonded, threads):
    threads.set(nthreads)
    threads.parallel()
    runs = {}
    for allowed in (True, False):
        sim = pack()
        sim.prescribe_motion(list(range(12)), velocity=(0.05, 0.0), omega=0.01)  # ω_z only
        if bonded:  # weak bonds between the touching disks: they break under the random motion
            assert sim.bond_neighbours(max_gap=0.5, bond_type=bond_type()) > 300
            sim.schedule_bonding(max_gap=0.5, bond_type=bond_type(), at=[0.1])
        sim._cpp.set_in_plane_allowed(allowed)
        assert sim._cpp.in_plane()  # nothing tilts
        for steps in (1, 37, 200):  # the first and last steps of a run are separate passes
            sim.run(steps=steps)
            assert sim._cpp.last_run_in_plane() == allowed
        assert sim.contact_count() > 100
        if bonded:
            assert 20 < len(sim.failures) and sim.bond_count() > 50
        runs[allowed] = state(sim)
    assert_same_bits(runs[True], runs[False])
    assert np.all(runs[True]["tilt"] == 0.0) and np.all(runs[True]["omega"][:, :2] == 0.0)
    assert np.any(runs[True]["omega"][:, 2] != 0.0)


def _waves(sim):
    sim.set_waves(floes.Waves(amplitude=[0.5], period=[8.0]))


def _bond_twist(sim):
    """A bond twisted about its axis (m_tw) twists its grains about a horizontal axis."""
    assert sim.add_bonds([0], [1], bond_type(tensile_strength=1e9, compressive_strength=1e9,
                                             shear_strength=1e9)) == 1
    sim.run(steps=1)
    assert sim._cpp.last_run_in_plane()  # a bond alone tilts nothing
    st = sim._cpp.get_state()
    st["bond_mtw"] = np.array(st["bond_mtw"])
    st["bond_mtw"][0] = 1e3
    sim._cpp.set_state(st)


def _prescribed_tilt(sim):
    sim.prescribe_motion([3], velocity=(0.0, 0.0), omega=(1e-3, 0.0, 0.0))


@pytest.mark.parametrize("make,omega1", [
    (_waves, None), (_bond_twist, None), (_prescribed_tilt, None),
    (None, 1e-3), (None, -0.0)])
def test_anything_that_tilts_turns_the_in_plane_path_off(make, omega1):
    """The full integration runs, and gives the same bits with the path allowed and forbidden."""
    runs = {}
    for allowed in (True, False):
        omega = None
        if omega1 is not None:
            omega = np.zeros((144, 3))
            omega[7, 0] = omega1
        sim = pack(omega=omega)
        if make is not None:
            make(sim)
        sim._cpp.set_in_plane_allowed(allowed)
        assert not sim._cpp.in_plane()
        sim.run(steps=50)
        assert not sim._cpp.last_run_in_plane()
        runs[allowed] = state(sim)
    assert_same_bits(runs[True], runs[False])
    if make is _bond_twist:  # Eq. 18: m_tw n on grain 0, -m_tw n on grain 1
        assert np.all(runs[True]["tilt"][:2] != 0.0)
    if omega1 is not None and omega1 != 0.0:
        # Eq. 5 drifted the tilt of grain 7; nothing else tilts it (no waves, no bonds), so
        # θ_1 = Σ ω_1 dt over the steps with ω_1 from Eq. 7 (the gyroscopic term alone)
        assert runs[True]["tilt"][7, 0] != 0.0
        assert abs(runs[True]["tilt"][7, 0]) <= 50 * 1e-3 * 1e-3 * 1.5


def test_an_initial_tilt_turns_it_off_and_waves_then_tilt_the_grains():
    sim = pack()
    sim.run(steps=5)
    assert sim._cpp.last_run_in_plane()
    tilt = np.zeros((144, 2))
    tilt[0, 1] = 1e-3
    st = sim._cpp.get_state()
    st["tx"], st["ty"] = np.array(st["tx"]), np.array(st["ty"])
    st["ty"][0] = 1e-3
    sim._cpp.set_state(st)
    assert not sim._cpp.in_plane()
    st["ty"][0] = 0.0
    sim._cpp.set_state(st)
    assert sim._cpp.in_plane()
    _waves(sim)  # the wave torque tilts every grain (docs/model.md §5)
    assert not sim._cpp.in_plane()
    sim.run(steps=20)
    assert not sim._cpp.last_run_in_plane()
    assert np.count_nonzero(np.array(sim.grains["tilt"])) > 100
    assert np.count_nonzero(np.array(sim.grains["moment"])[:, :2]) > 100
