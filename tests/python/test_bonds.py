"""Bond mechanics (docs/model.md §4): stiffness, break loads, objectivity, retention, beam theory,
conservation, determinism, bond creation and schedules, bad input."""

import numpy as np
import pytest

import floes

R = 50.0  # grain radius [m]
H = 1.5  # grain thickness [m]
ICE = floes.Material(density=910.0, young=6e9, poisson=0.33, friction=0.7, restitution=0.5)


def bond_type(**kw):
    base = dict(width_ratio=1.0, length_ratio=0.8, young=6e9, stiffness_ratio=2.5,
                tensile_strength=1e5, compressive_strength=1e6, shear_strength=1e6,
                thickness=1.0, thickness_spread=0.0, retention=1.0)
    base.update(kw)
    return floes.BondType(**base)


def pair(bt, gap=0.0, dt=5e-4):
    """Two touching grains along x, bonded; grain 0 held at rest."""
    sim = floes.Simulation(dt=dt)
    sim.add_grains(position=[[0.0, 0.0], [2 * R + gap, 0.0]], radius=[R, R], thickness=H,
                   material=ICE)
    assert sim.bond_neighbours(max_gap=gap + 1e-6, bond_type=bt) == 1
    sim.prescribe_motion([0], velocity=(0.0, 0.0), omega=0.0)
    return sim


def geometry(bt, r1=R, r2=R):
    Rb = bt.width_ratio * min(r1, r2)
    b = bt.length_ratio * (r1 + r2)
    h = bt.thickness
    S = 2 * Rb * h
    kn = bt.young / b
    kt = kn / bt.stiffness_ratio
    Ix = h**3 * Rb / 6
    Iz = 2 * h * Rb**3 / 3
    return dict(R=Rb, b=b, S=S, kn=kn, kt=kt, Ix=Ix, Iz=Iz, J=Ix + Iz)


def test_bond_geometry_table1_numbers():
    """Table 1's bond between two 50 m grains, as floes builds it: S = 2Rh = 100 m², k_n = E_b/b
    = 6e9/80 Pa/m, k_t = k_n/2.5, I_x = h³R/6 = 50/6 m⁴, I_z = 2hR³/3 = 2·50³/3 m⁴, J = I_x + I_z
    (Eqs. 11-13; numbers written out, not from a helper). One step of each prescribed relative
    motion gives the increment k·(section)·Δt·rate of Eqs. 14-17."""
    S, kn, Ix, Iz = 100.0, 6e9 / 80.0, 50.0 / 6.0, 2 * 50.0**3 / 3.0
    kt, J = kn / 2.5, Ix + Iz
    strong = dict(tensile_strength=1e12, compressive_strength=1e12, shear_strength=1e12)
    v, w, dt = 1e-3, 1e-5, 5e-4
    got = {}
    for name, vel, om in (("stretch", (v, 0.0), (0.0, 0.0, 0.0)),
                          ("slide", (0.0, v), (0.0, 0.0, 0.0)),
                          ("twist", (0.0, 0.0), (w, 0.0, 0.0)),
                          ("bend out", (0.0, 0.0), (0.0, w, 0.0)),
                          ("bend in", (0.0, 0.0), (0.0, 0.0, w))):
        sim = pair(bond_type(**strong), dt=dt)
        sim.prescribe_motion([1], velocity=vel, omega=om)
        sim.run(steps=1)
        got[name] = sim.bonds
    assert got["stretch"]["normal_force"][0] == pytest.approx(-kn * S * dt * v, rel=1e-12)
    assert got["slide"]["shear_force"][0] == pytest.approx(kt * S * dt * v, rel=1e-9)
    assert got["twist"]["twist"][0] == pytest.approx(kt * J * dt * w, rel=1e-12)
    assert got["bend out"]["bend_horizontal"][0] == pytest.approx(kn * Ix * dt * w, rel=1e-12)
    assert got["bend in"]["bend_vertical"][0] == pytest.approx(kn * Iz * dt * w, rel=1e-12)
    # the in-plane rotation of j also slides its bond point: f_t = k_t S Δt (−ℓ_j ω), ℓ_j = 50 m
    assert got["bend in"]["shear_force"][0] == pytest.approx(-kt * S * dt * 50.0 * w, rel=1e-9)


def test_axial_stiffness_from_small_stretch():
    bt = bond_type(tensile_strength=1e9)
    sim = pair(bt)
    v = 1e-3
    sim.prescribe_motion([1], velocity=(v, 0.0), omega=0.0)
    sim.run(steps=2000)
    g = geometry(bt)
    stretch = v * sim.time
    fn = sim.bonds["normal_force"][0]
    assert fn == pytest.approx(-g["kn"] * g["S"] * stretch, rel=1e-9)  # tension is negative
    # the reaction force on the pulled grain pulls it back
    f = sim.group_force([1])
    assert f[0] == pytest.approx(fn, rel=1e-9) and abs(f[1]) < 1e-6 * abs(fn)


def test_shear_stiffness_from_small_tangential_displacement():
    bt = bond_type(shear_strength=1e9, tensile_strength=1e9)
    sim = pair(bt)
    v = 1e-3
    sim.prescribe_motion([1], velocity=(0.0, v), omega=0.0)
    sim.run(steps=2000)
    g = geometry(bt)
    ft = sim.bonds["shear_force"][0]
    # the frame turns by v t / d (1e-5 rad): second-order in the result
    assert ft == pytest.approx(g["kt"] * g["S"] * v * sim.time, rel=1e-6)
    # equal and opposite moments l f_t on both grains about z (lever arms d/2 each)
    mz = sim.grains.moment[:, 2]
    assert mz[0] == pytest.approx(R * ft, rel=1e-6) and mz[1] == pytest.approx(R * ft, rel=1e-6)


def test_inplane_bending_stiffness_from_relative_rotation():
    bt = bond_type(shear_strength=1e9, tensile_strength=1e9, compressive_strength=1e9)
    sim = pair(bt)
    w = 1e-5
    sim.prescribe_motion([1], velocity=(0.0, 0.0), omega=w)
    sim.run(steps=2000)
    g = geometry(bt)
    assert sim.bonds["bend_vertical"][0] == pytest.approx(g["kn"] * g["Iz"] * w * sim.time, rel=1e-9)
    assert sim.bonds["bend_horizontal"][0] == 0.0 and sim.bonds["twist"][0] == 0.0


@pytest.mark.parametrize("mode,velocity,strength_key,state_key", [
    ("tension", (2e-3, 0.0), "tensile_strength", "normal_force"),
    ("compression", (-2e-2, 0.0), "compressive_strength", "normal_force"),
    ("shear", (0.0, 2e-2), "shear_strength", "shear_force"),
])
def test_break_loads_equal_strength_times_section(mode, velocity, strength_key, state_key):
    strengths = dict(tensile_strength=1e9, compressive_strength=1e9, shear_strength=1e9)
    strengths[strength_key] = 1e5
    bt = bond_type(**strengths)
    sim = pair(bt, gap=0.0)
    sim.prescribe_motion([1], velocity=velocity, omega=0.0)
    sim.run(time=20.0)
    fails = sim.failures
    assert len(fails) == 1
    assert floes.bonds.FAILURE_MODES[int(fails["mode"][0])] == mode
    assert fails["mode_name"][0] == mode
    b = sim.bonds
    assert not b["intact"][0]
    load = abs(b[state_key][0])
    assert load == pytest.approx(1e5 * geometry(bt)["S"], rel=0.01)
    # the failure is recorded at the bond point (midway between equal grains)
    t_f = fails["time"][0]
    x1 = 2 * R + velocity[0] * t_f
    y1 = velocity[1] * t_f
    assert fails["x"][0] == pytest.approx(0.5 * x1, rel=1e-6)
    assert fails["y"][0] == pytest.approx(0.5 * y1, abs=1e-6)
    # a broken bond no longer acts
    sim.run(steps=10)
    assert sim.bond_count() == 0


def test_objectivity_rigid_rotation_and_translation_build_no_bond_forces():
    """A bonded triangle moved rigidly (prescribed exact rigid motion) keeps zero bond state
    but for the second-order secular term of docs/model.md §9.5."""
    bt = bond_type()
    sim = floes.Simulation(dt=5e-4)
    c = np.array([0.0, 0.0])
    pos = np.array([[-R, -R / np.sqrt(3)], [R, -R / np.sqrt(3)], [0.0, 2 * R / np.sqrt(3)]])
    sim.add_grains(position=pos, radius=[R] * 3, thickness=H, material=ICE)
    assert sim.bond_neighbours(max_gap=1e-3, bond_type=bt) == 3
    omega, U = 0.01, np.array([0.3, -0.2])
    for k in range(3):
        r0 = pos[k] - c

        def vel(t, r0=r0):
            a = omega * t
            rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
            r = rot @ r0
            return U + omega * np.array([-r[1], r[0]])

        sim.prescribe_motion([k], velocity=vel, omega=omega)
    sim.run(steps=4000)
    g = geometry(bt)
    naive = g["kt"] * g["S"] * omega * 2 * R * sim.time  # shear of a non-objective update
    b = sim.bonds
    assert np.all(np.abs(b["shear_force"]) < 1e-6 * naive)
    assert np.all(np.abs(b["bend_vertical"]) < 1e-6 * g["kn"] * g["Iz"] * omega * sim.time)
    assert np.all(np.abs(b["normal_force"]) < 1e-4 * naive)


def test_retention_relaxes_a_held_force_geometrically():
    gamma = 0.995
    bt = bond_type(retention=gamma, tensile_strength=1e9)
    sim = pair(bt)
    sim.prescribe_motion([1], velocity=(1e-3, 0.0), omega=0.0)
    sim.run(steps=100)
    sim.prescribe_motion([1], velocity=(0.0, 0.0), omega=0.0)
    f0 = sim.bonds["normal_force"][0]
    sim.run(steps=300)
    assert sim.bonds["normal_force"][0] == pytest.approx(f0 * gamma**300, rel=1e-12)


def test_relaxation_time_gives_the_same_result_at_two_time_steps():
    tau = 0.1
    out = []
    for dt in (5e-4, 2.5e-4):
        bt = bond_type(relaxation_time=tau, retention=None, tensile_strength=1e9)
        sim = pair(bt, dt=dt)
        sim.prescribe_motion([1], velocity=(1e-3, 0.0), omega=0.0)
        sim.run(time=0.05)
        sim.prescribe_motion([1], velocity=(0.0, 0.0), omega=0.0)
        f0 = sim.bonds["normal_force"][0]
        sim.run(time=0.3)
        out.append(sim.bonds["normal_force"][0] / f0)
    assert out[0] == pytest.approx(np.exp(-0.3 / tau), rel=1e-9)
    assert out[1] == pytest.approx(out[0], rel=1e-9)


def test_maxwell_steady_force_under_steady_stretching():
    """gamma_d < 1 makes a Maxwell element: under steady relative motion the force tends to
    k S du tau_b (docs/model.md §1)."""
    dt, gamma = 5e-4, 0.995
    tau = -dt / np.log(gamma)
    bt = bond_type(retention=gamma, tensile_strength=1e9)
    sim = pair(bt, dt=dt)
    v = 1e-3
    sim.prescribe_motion([1], velocity=(v, 0.0), omega=0.0)
    sim.run(time=3.0)
    g = geometry(bt)
    f = -sim.bonds["normal_force"][0]
    assert f == pytest.approx(g["kn"] * g["S"] * v * dt / (1 - gamma), rel=1e-9)  # discrete
    assert f == pytest.approx(g["kn"] * g["S"] * v * tau, rel=3e-3)  # continuous Maxwell


def test_cantilever_chain_against_beam_theory():
    """A chain of bonded grains clamped at one end, with a slowly imposed tip deflection and a
    free tip rotation: the tip reaction F = 3 EI delta / L^3 with EI = E_b I_z d / b (each bond
    a beam segment of length d = 2r with rotational stiffness E_b I_z / b), plus Timoshenko
    shear compliance L / (k_t S d). Tolerance 3 % (discreteness of a 16-grain chain)."""
    n = 16
    bt = bond_type(tensile_strength=1e12, compressive_strength=1e12, shear_strength=1e12)
    sim = floes.Simulation(dt=2e-3)
    x = np.arange(n) * 2 * R
    sim.add_grains(position=np.c_[x, np.zeros(n)], radius=np.full(n, R), thickness=H, material=ICE)
    assert sim.bond_neighbours(max_gap=1e-3, bond_type=bt) == n - 1
    sim.prescribe_motion([0], velocity=(0.0, 0.0), omega=0.0)
    delta, T = 0.05, 400.0
    sim.prescribe_motion([n - 1], velocity=floes.Ramp((0.0, 2 * delta / T), (0.0, 0.0), 0.0, T),
                         omega=None)
    sim.run(time=T)
    # average the residual oscillation over a while, tip held
    f = []
    for _ in range(200):
        sim.run(time=0.5)
        f.append(sim.group_force([n - 1])[1])
    tip = sim.grains.position[n - 1, 1]
    assert tip == pytest.approx(delta, rel=1e-3)
    g = geometry(bt)
    L = x[-1] - x[0]
    EI = bt.young * g["Iz"] * (2 * R) / g["b"]
    compliance = L**3 / (3 * EI) + L / (g["kt"] * g["S"] * 2 * R)
    assert -np.mean(f) == pytest.approx(tip / compliance, rel=0.03)


def _bonded_cluster(seed=2, n_side=6, threads=None, steps=300, quasi3d="planar"):
    rng = np.random.default_rng(seed)
    pos, rad = floes.sample.triangular_lattice(size=(n_side * 2 * R, n_side * 2 * R), radius=R,
                                               gap=0.0)
    sim = floes.Simulation(dt=5e-4, seed=seed, quasi3d=quasi3d)
    n = len(rad)
    vel = rng.normal(0, 0.05, (n, 2))
    omega = np.c_[np.zeros(n), np.zeros(n), rng.normal(0, 1e-3, n)]
    sim.add_grains(position=pos, radius=rad, thickness=H, material=ICE, velocity=vel, omega=omega)
    bt = bond_type(tensile_strength=2e4, thickness_spread=0.5, retention=0.995)
    sim.bond_neighbours(max_gap=1e-3, bond_type=bt)
    return sim


def test_momentum_conserved_with_bonds_and_contacts():
    sim = _bonded_cluster()
    p0 = sim.momentum()
    L0 = sim.angular_momentum(origin=(100.0, 50.0))
    scale_p = np.sum(sim.grains.mass * np.linalg.norm(sim.grains.velocity, axis=1))
    sim.run(steps=3000)
    assert len(sim.failures) > 0  # bonds broke: contacts and bonds both acted
    assert sim.contact_count() > 0
    assert np.all(np.abs(sim.momentum() - p0) < 1e-12 * scale_p)
    scale_L = scale_p * 600.0
    assert abs(sim.angular_momentum(origin=(100.0, 50.0)) - L0) < 1e-11 * scale_L


def test_bitwise_determinism_one_and_two_threads_with_bonds(threads):
    threads.parallel()  # thread even these small loops
    res = []
    for n in (1, 2):
        threads.set(n)
        sim = _bonded_cluster()
        sim.run(steps=1500)
        res.append((sim.grains.position.copy(), sim.grains.omega.copy(), sim.bonds["normal_force"].copy(),
                    sim.failures["time"].copy()))
    assert len(res[0][3]) > 0  # bonds broke: the failure path ran threaded too
    for a, b in zip(res[0], res[1]):
        assert np.array_equal(a, b)


def test_thickness_draws_are_seeded_and_within_range():
    bt = bond_type(thickness=1.0, thickness_spread=0.6)
    h = []
    for seed in (5, 5, 6):
        sim = floes.Simulation(dt=5e-4, seed=seed)
        pos, rad = floes.sample.triangular_lattice(size=(1200.0, 1200.0), radius=R)
        sim.add_grains(position=pos, radius=rad, thickness=H, material=ICE)
        sim.bond_neighbours(max_gap=1e-3, bond_type=bt)
        h.append(sim.bonds["thickness"])
    assert np.array_equal(h[0], h[1]) and not np.array_equal(h[0], h[2])
    assert h[0].min() >= 0.7 and h[0].max() <= 1.3
    assert np.mean(h[0]) == pytest.approx(1.0, abs=0.05)


def test_bond_neighbours_gap_threshold_and_no_duplicates():
    sim = floes.Simulation(dt=5e-4)
    sim.add_grains(position=[[0, 0], [101.0, 0], [203.0, 0]], radius=[R, R, R], thickness=H,
                   material=ICE)
    bt = bond_type()
    assert sim.bond_neighbours(max_gap=1.5, bond_type=bt) == 1  # gaps 1 and 2 m
    assert sim.bond_neighbours(max_gap=1.5, bond_type=bt) == 0  # already bonded
    assert sim.bond_neighbours(max_gap=2.5, bond_type=bt) == 1
    b = sim.bonds
    assert list(zip(b["i"], b["j"])) == [(0, 1), (1, 2)]


def test_rebond_after_break_and_schedule():
    """A broken pair re-bonds at the next scheduled refreezing (Sect. 3.1)."""
    bt = bond_type(tensile_strength=1e4)
    sim = pair(bt)
    sim.prescribe_motion([1], velocity=(0.01, 0.0), omega=0.0)
    sim.schedule_bonding(max_gap=1.0, bond_type=bt, at=[2.0])
    sim.run(time=1.0)
    assert sim.bond_count() == 0 and len(sim.failures) == 1
    sim.prescribe_motion([1], velocity=(-0.01, 0.0), omega=0.0)  # come back
    sim.run(time=0.9)
    assert sim.bond_count() == 0
    sim.prescribe_motion([1], velocity=(0.0, 0.0), omega=0.0)
    sim.run(time=0.2)  # passes t = 2.0
    assert sim.bond_count() == 1
    b = sim.bonds
    assert len(b["i"]) == 2 and b["created"][1] == pytest.approx(2.0, abs=1e-3)
    assert b["normal_force"][1] == 0.0  # new bonds start unloaded


def test_schedule_every_interval():
    bt = bond_type()
    sim = floes.Simulation(dt=5e-3)
    sim.add_grains(position=[[0, 0], [100.5, 0]], radius=[R, R], thickness=H, material=ICE,
                   velocity=[[0, 0], [-0.1, 0]])
    sim.prescribe_motion([0, 1], velocity=(0.0, 0.0))
    sim.schedule_bonding(max_gap=1.0, bond_type=bt, every=0.5)
    sim.run(time=0.4)
    assert sim.bond_count() == 0
    sim.run(time=0.2)
    assert sim.bond_count() == 1


def test_grain_stress_of_a_stretched_pair():
    """Love-Weber stress of two grains pulled apart by a bond: sigma_xx = -l F / V (tension
    negative), other components zero."""
    bt = bond_type(tensile_strength=1e9)
    sim = pair(bt)
    sim.prescribe_motion([1], velocity=(1e-3, 0.0), omega=0.0)
    sim.run(steps=1000)
    s = sim.grain_stress(source="bonds")
    fn = sim.bonds["normal_force"][0]
    V = np.pi * R**2 * H
    d = sim.grains.position[1, 0] - sim.grains.position[0, 0]
    expected = fn * (d / 2) / V  # f_n < 0 in tension -> negative (tensile) stress
    assert s[0, 0, 0] == pytest.approx(expected, rel=1e-9)
    assert s[1, 0, 0] == pytest.approx(expected, rel=1e-9)
    assert abs(s[0, 1, 1]) < 1e-9 * abs(expected) and abs(s[0, 0, 1]) < 1e-9 * abs(expected)
    assert np.allclose(sim.grain_stress(source="contacts"), 0.0)


def test_floes_of_a_broken_sample():
    sim = _bonded_cluster()
    sim.run(steps=3000)
    fl = floes.analysis.find_floes(sim)
    assert fl.n_floes > 1
    assert fl.sizes.sum() == sim.n_grains
    # every intact bond joins grains of the same floe
    b = sim.bonds
    ok = b["intact"]
    assert np.all(fl.labels[b["i"][ok]] == fl.labels[b["j"][ok]])


@pytest.mark.parametrize("kw,name", [
    (dict(width_ratio=0.0), "width_ratio"), (dict(width_ratio=1.5), "width_ratio"),
    (dict(length_ratio=-0.1), "length_ratio"), (dict(young=0.0), "young"),
    (dict(stiffness_ratio=-1.0), "stiffness_ratio"), (dict(tensile_strength=0.0), "tensile_strength"),
    (dict(compressive_strength=-1.0), "compressive_strength"),
    (dict(shear_strength=float("nan")), "shear_strength"), (dict(thickness=0.0), "thickness"),
    (dict(thickness=1.0, thickness_spread=2.0), "thickness_spread"),
    (dict(retention=0.0), "retention"), (dict(retention=1.1), "retention"),
    (dict(retention=None, relaxation_time=-1.0), "relaxation_time"),
])
def test_bad_bond_parameters(kw, name):
    with pytest.raises(floes.ParameterError, match=name):
        bond_type(**kw)


def test_bad_bonds_and_groups():
    sim = floes.Simulation(dt=5e-4)
    sim.add_grains(position=[[0, 0], [100.0, 0]], radius=[R, R], thickness=H, material=ICE)
    bt = bond_type()
    with pytest.raises(floes.ParameterError, match="unknown"):
        sim.add_bonds(i=[0], j=[7], bond_type=bt)
    with pytest.raises(floes.ParameterError, match="itself"):
        sim.add_bonds(i=[1], j=[1], bond_type=bt)
    assert sim.add_bonds(i=[0], j=[1], bond_type=bt) == 1
    with pytest.raises(floes.ParameterError, match="already bonded"):
        sim.add_bonds(i=[1], j=[0], bond_type=bt)
    with pytest.raises(floes.ParameterError, match="unknown"):
        sim.prescribe_motion([0, 5], velocity=(0.0, 0.0))
    with pytest.raises(floes.ParameterError, match="max_gap"):
        sim.bond_neighbours(max_gap=-1.0, bond_type=bt)
    with pytest.raises(floes.ParameterError, match="bond_type"):
        sim.bond_neighbours(max_gap=1.0, bond_type="ice")
    with pytest.raises(floes.ParameterError, match="every"):
        sim.schedule_bonding(max_gap=1.0, bond_type=bt)
    with pytest.raises(floes.ParameterError, match="quasi3d"):
        floes.Simulation(dt=1e-3, quasi3d="full3d")


def test_broken_fraction_and_breaking_rate():
    from floes.analysis import breaking_rate, broken_fraction

    assert broken_fraction([True, False, False, True]) == 0.5
    assert broken_fraction([True, False, True], created=[0.0, 0.0, 5.0], time=1.0) == 0.5
    centres, rate = breaking_rate([0.1, 0.2, 0.3, 1.5], 0.0, 2.0, 1.0)
    assert np.allclose(centres, [0.5, 1.5]) and np.allclose(rate, [3.0, 1.0])
    with pytest.raises(floes.ParameterError, match="bin_width"):
        breaking_rate([0.1], 0.0, 1.0, 0.0)


def test_grains_added_after_a_run_with_bonds():
    """Adding grains between runs (the bond gather lists grow with them): a grain added beside a
    bonded pair and bonded to it pulls on it through the new bond, and the middle grain's force
    is the sum of its two bonds' (Eq. 18: −f_n n on i, +f_n n on j)."""
    bt = bond_type(tensile_strength=1e9)
    sim = pair(bt)
    sim.run(steps=5)
    assert sim.bonds["normal_force"][0] == 0.0  # nothing moved yet
    sim.add_grains(position=[[4 * R + 1e-6, 0.0]], radius=[R], thickness=H, material=ICE)
    assert sim.add_bonds(i=[1], j=[2], bond_type=bt) == 1
    v = 1e-3
    sim.prescribe_motion([2], velocity=(v, 0.0), omega=0.0)
    sim.run(steps=200)
    b = sim.bonds
    assert sim.bond_count() == 2 and list(zip(b["i"], b["j"])) == [(0, 1), (1, 2)]
    f01, f12 = b["normal_force"]
    assert f12 < 0 and f01 < 0  # both stretched: the new grain pulls the pair through grain 1
    g = geometry(bt)
    # the new bond's stretch rate is at most v: |f_12| <= k_n S v t
    assert -f12 <= g["kn"] * g["S"] * v * 200 * 5e-4 * (1 + 1e-12)
    # the middle grain (j of bond 0-1, i of bond 1-2) feels both bonds along x
    assert sim.grains.force[1, 0] == pytest.approx(f01 - f12, rel=1e-9, abs=1e-9 * abs(f12))
    assert sim.group_force([2])[0] == pytest.approx(f12, rel=1e-9)
    assert np.all(np.isfinite(sim.grains.position))


def test_broken_bonds_leave_the_loop_and_change_no_bit(threads):
    """Once an eighth of the bonds in the loop's range has broken, the next evaluation stores the
    broken bonds after the intact ones and the bond loop and the gather skip them (docs/design.md,
    "Broken bonds"). A pulled sample whose bonds break and re-bond over and over (a scheduled
    refreezing: the same grain pairs bonded again, half the table broken at the end) gives the
    same state bit for bit as the same run on two threads with the bonds re-stored at other
    moments (a state round trip every 30 steps)."""

    def make():
        sim = floes.Simulation(dt=5e-4, seed=4)
        pos, rad = floes.sample.dense_packing(size=(200.0, 120.0), radius=(6.0, 18.0), seed=2)
        sim.add_grains(position=pos, radius=rad, thickness=1.5, material=floes.Material())
        bt = floes.BondType(tensile_strength=3e4, shear_strength=3e4, thickness_spread=0.3,
                            retention=0.995)
        sim.bond_neighbours(max_gap=1.0, bond_type=bt)
        sim.schedule_bonding(max_gap=0.05, bond_type=bt, every=0.05)
        y = sim.grains.position[:, 1]
        sim.prescribe_motion(np.flatnonzero(y < 15), velocity=(0.0, 0.0))
        sim.prescribe_motion(np.flatnonzero(y > 105),
                             velocity=floes.Ramp((0.0, 0.0), (0.3, 0.6), 0.0, 0.2))
        return sim

    threads.parallel()  # thread even these small loops
    threads.set(1)
    a = make()
    a.run(steps=600)
    threads.set(2)
    b = make()
    for _ in range(20):
        b.run(steps=30)
        b.set_state(b.state())  # the bonds refreshed now (broken ones stored last)
    rows = len(a.bonds["i"])
    assert len(a.failures) >= 40 and rows > 90  # re-bonded pairs: the table grew
    assert rows - a.bond_count() > rows / 3  # many broken rows
    sa, sb = a.state(), b.state()
    assert sa.keys() == sb.keys()
    for k in sa:
        if isinstance(sa[k], np.ndarray):
            assert np.array_equal(sa[k], sb[k], equal_nan=sa[k].dtype.kind == "f"), k
        else:
            assert sa[k] == sb[k], k
    for name in ("position", "velocity", "omega", "force", "moment"):
        assert np.array_equal(a.grains[name], b.grains[name]), name
