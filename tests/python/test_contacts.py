"""Contact laws (docs/model.md §3): golden forces, binary-collision restitution and contact duration
(exact for `linear`; against an independent high-accuracy integration of the same law for
`hertz-disk` and `hertz`), and collisions across periodic boundaries."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import floes
from conftest import GOLDEN_DIR, LAWS, golden, material_dict, reference


# ---------------------------------------------------------------------------- golden forces
def _golden_cases():
    for law in LAWS:
        for k, case in enumerate(golden(law)["cases"]):
            yield pytest.param(law, k, id=f"{law}-{k}")


@pytest.mark.parametrize("law,k", list(_golden_cases()))
def test_golden_forces(law, k):
    doc = golden(law)
    case = doc["cases"][k]
    opt = doc["options"]
    contact = floes.Linear(stiffness=opt["linear_stiffness"]) if law == "linear" else law
    sim = floes.Simulation(dt=opt["dt"], contact=contact, check_dt=False,
                           limit_force=case.get("limit_force", False))
    mats = [floes.Material(**m) for m in doc["materials"]]
    gs = case["grains"]
    ids = sim.add_grains(position=[g["position"] for g in gs], radius=[g["radius"] for g in gs],
                         thickness=[g["thickness"] for g in gs],
                         material=[mats[g["material"]] for g in gs],
                         velocity=[g["velocity"] for g in gs], omega=[g["omega"] for g in gs])
    assert list(ids) == list(range(len(gs)))
    for w in case.get("walls", []):
        sim.add_wall(w["start"], w["end"], mats[w["material"]], velocity=w["velocity"],
                     infinite=w["infinite"])
    g = sim.grains
    rel = doc["tolerance"]["rel"]
    want_f = np.array([e["force"] for e in case["expected"]])
    want_m = np.array([e["moment_z"] for e in case["expected"]])
    np.testing.assert_allclose(g.force, want_f, rtol=0, atol=rel * case["scale"]["force"])
    np.testing.assert_allclose(g.moment[:, 2], want_m, rtol=0, atol=rel * case["scale"]["moment_z"])
    assert np.all(g.moment[:, :2] == 0.0)


@pytest.mark.parametrize("law,k", list(_golden_cases()))
def test_golden_forces_after_one_step(law, k):
    """The second evaluation, after one step: the spring history ξ = (v·t) Δt (or its Coulomb
    reset) and k_t ξ in the forces and moments (tests/golden/make_golden.py, by hand)."""
    doc = golden(law)
    case = doc["cases"][k]
    opt = doc["options"]
    contact = floes.Linear(stiffness=opt["linear_stiffness"]) if law == "linear" else law
    sim = floes.Simulation(dt=opt["second_dt"], contact=contact, check_dt=False,
                           limit_force=case.get("limit_force", False))
    mats = [floes.Material(**m) for m in doc["materials"]]
    gs = case["grains"]
    sim.add_grains(position=[g["position"] for g in gs], radius=[g["radius"] for g in gs],
                   thickness=[g["thickness"] for g in gs],
                   material=[mats[g["material"]] for g in gs],
                   velocity=[g["velocity"] for g in gs], omega=[g["omega"] for g in gs])
    for w in case.get("walls", []):
        sim.add_wall(w["start"], w["end"], mats[w["material"]], velocity=w["velocity"],
                     infinite=w["infinite"])
    sim.run(steps=1)
    after = case["after_one_step"]
    rel = doc["tolerance"]["rel"]
    g = sim.grains
    want_f = np.array([e["force"] for e in after["expected"]])
    want_m = np.array([e["moment_z"] for e in after["expected"]])
    np.testing.assert_allclose(g.force, want_f, rtol=0, atol=rel * after["scale"]["force"])
    np.testing.assert_allclose(g.moment[:, 2], want_m, rtol=0,
                               atol=rel * after["scale"]["moment_z"])
    c = sim.contacts()
    got = {(int(i), int(j)): xi for i, j, xi in zip(c["i"], c["j"], c["xi"])}
    want = {(h["i"], h["j"]): h["xi"] for h in after["xi"] if "j" in h}
    assert got.keys() == want.keys()
    for key, xi in want.items():
        assert got[key] == pytest.approx(xi, rel=1e-9), key
    if not case.get("limit_force", False):  # (there F_n = 0 caps F_t and ξ at 0)
        assert any(h["xi"] != 0.0 for h in after["xi"])  # the history is loaded


def test_regenerating_the_golden_files_reproduces_them(tmp_path):
    """tests/golden/make_golden.py writes exactly the committed files (no hand edits, no stale
    files)."""
    reference.main(tmp_path)
    for law in LAWS:
        name = f"{law}.json"
        assert (tmp_path / name).read_text() == (GOLDEN_DIR / name).read_text(), name


# ---------------------------------------------------------------------------- binary collisions
RADIUS, THICKNESS, SPEED = 1.0, 0.5, 1.0


def collide(contact, material, dt, speed=SPEED, radius=RADIUS, thickness=THICKNESS):
    """Head-on collision of two equal grains; returns (measured e, contact duration [s])."""
    sim = floes.Simulation(dt=dt, contact=contact)
    gap = 0.02 * radius
    sim.add_grains(position=[[-radius - gap / 2, 0.0], [radius + gap / 2, 0.0]],
                   radius=[radius, radius], thickness=thickness, material=material,
                   velocity=[[speed / 2, 0.0], [-speed / 2, 0.0]])
    sim.run(steps=int(0.9 * gap / speed / dt))  # not yet touching
    assert sim.contact_count() == 0
    on = 0
    started = False
    for _ in range(1_000_000):
        sim.run(steps=1)
        c = sim.contact_count()
        on += c
        started |= c > 0
        if started and c == 0:
            break
    v = sim.grains.velocity
    assert np.all(v[:, 1] == 0.0)  # head-on stays head-on
    return (v[1, 0] - v[0, 0]) / speed, on * dt


def linear_law(e, k=1e8):
    mat = floes.Material(restitution=e, friction=0.5)
    m = math.pi * mat.density * THICKNESS * RADIUS**2
    return floes.Linear(stiffness=k), mat, math.sqrt(k / (m / 2))


@pytest.mark.parametrize("e", [0.1, 0.5, 0.9, 1.0])
def test_linear_restitution_and_duration_exact(e):
    """A damped linear oscillator: e exactly, duration pi/omega_d, up to integration error. The
    attractive damping force ends abruptly when the disks separate (docs/model.md §3), a jump that
    costs O(|beta| omega dt); with e = 1 the force is continuous and the error is
    O((omega dt)^2)."""
    contact, mat, w0 = linear_law(e)
    beta = math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi**2)
    wd = w0 * math.sqrt(1 - beta**2)
    h = 0.002  # omega dt: ~1500 steps per contact
    e_meas, duration = collide(contact, mat, h / w0)
    assert abs(e_meas - e) <= abs(beta) * h + 2 * h**2
    assert abs(duration - math.pi / wd) <= 2 * h / w0


def test_linear_elastic_collision_error_is_second_order():
    contact, mat, w0 = linear_law(1.0)
    errs = [abs(collide(contact, mat, h / w0)[0] - 1.0) for h in (0.04, 0.01)]
    assert errs[0] < 0.04**2
    assert errs[1] < errs[0] / 8  # 16 for exactly second order


def ode_collision(law, mat, speed=SPEED, radius=RADIUS, thickness=THICKNESS):
    """e and duration of m* d''delta = -(k_n(delta) delta + c_n(delta) delta') (docs/model.md §3) by
    scipy's solve_ivp at high accuracy."""
    md = material_dict(mat)
    pm = reference.pair_material(md, md)
    m = math.pi * mat.density * thickness * radius**2
    mstar, rstar, hc = m / 2, radius / 2, 2 * thickness

    def rhs(t, y):
        delta, rate = y
        if delta <= 0.0:
            return [rate, 0.0]
        c = reference.coefficients(law, 0.0, delta, rstar, mstar, hc, pm)
        return [rate, -(c["kn"] * delta + c["cn"] * rate) / mstar]

    def leave(t, y):
        return y[0] if t > 0 else 1.0

    leave.terminal, leave.direction = True, -1
    sol = solve_ivp(rhs, (0.0, 1.0), [0.0, speed], method="DOP853", rtol=1e-12, atol=1e-15,
                    events=leave, max_step=1e-5)
    assert sol.status == 1, "the ODE collision did not end"
    return -sol.y_events[0][0][1] / speed, sol.t_events[0][0]


@pytest.mark.parametrize("law", ["hertz-disk", "hertz"])
@pytest.mark.parametrize("e", [0.3, 0.8])
def test_hertz_restitution_against_ode(law, e):
    mat = floes.Material(restitution=e, friction=0.5)
    e_ode, t_ode = ode_collision(law, mat)
    if law == "hertz-disk":
        # the damping varies with the overlap unlike k_n delta: e falls below the input
        assert e_ode < e - 0.01
    else:
        # LIGGGHTS' hertz damping, c_n ~ sqrt(S_n m*) ~ delta^(1/4), scales out of the equation:
        # e does not depend on the speed and equals the input (to the ODE's accuracy)
        assert e_ode == pytest.approx(e, abs=1e-8)
    h = math.pi / 1500  # ~ omega dt
    dt = t_ode / 1500
    e_meas, duration = collide(law, mat, dt)
    beta = math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi**2)
    assert abs(e_meas - e_ode) <= abs(beta) * h + 2 * h**2
    assert abs(duration - t_ode) <= 2 * dt


@pytest.mark.parametrize("law", ["hertz-disk", "hertz"])
def test_hertz_disk_restitution_depends_on_speed(law):
    """floes' collisions at two speeds: with `hertz-disk` the measured restitution changes with
    the speed as the contact ODE's does (its damping does not scale out); with `hertz` it does
    not. Both against the ODE of the same law (docs/model.md §3)."""
    mat = floes.Material(restitution=0.5)
    h = math.pi / 1500
    beta = math.log(0.5) / math.sqrt(math.log(0.5) ** 2 + math.pi**2)
    measured, ode = [], []
    for v in (0.1, 60.0):
        e_ode, t_ode = ode_collision(law, mat, speed=v)
        e_meas, _ = collide(law, mat, t_ode / 1500, speed=v)
        assert abs(e_meas - e_ode) <= abs(beta) * h + 2 * h**2
        measured.append(e_meas)
        ode.append(e_ode)
    if law == "hertz-disk":
        assert ode[0] < 0.5 and ode[1] < 0.5 and ode[1] - ode[0] > 3e-3
        # floes reproduces the change (the integration errors at equal ω Δt nearly cancel)
        assert measured[1] - measured[0] == pytest.approx(ode[1] - ode[0], rel=0.2)
    else:
        assert ode[1] == pytest.approx(ode[0], abs=1e-8)
        assert measured[1] == pytest.approx(measured[0], abs=2 * (abs(beta) * h + 2 * h**2))


@pytest.mark.parametrize("law", ["hertz-disk", "hertz"])
def test_hertz_elastic_collision(law):
    """e = 1: no damping, the collision returns the approach speed."""
    mat = floes.Material(restitution=1.0)
    e_ode, t_ode = ode_collision(law, mat)
    assert e_ode == pytest.approx(1.0, abs=1e-9)
    dt = t_ode / 1500
    e_meas, duration = collide(law, mat, dt)
    assert e_meas == pytest.approx(1.0, abs=1e-5)
    assert duration == pytest.approx(t_ode, abs=2 * dt)  # the ODE's contact time


def test_hertz_contact_time_scales_with_speed():
    """Hertz: contact time ~ v^(-1/5), in the ODE and in the simulation."""
    mat = floes.Material(restitution=1.0)
    t1 = ode_collision("hertz", mat, speed=1.0)[1]
    t2 = ode_collision("hertz", mat, speed=32.0)[1]
    assert t1 / t2 == pytest.approx(2.0, rel=1e-6)  # 32^(1/5) = 2
    dt = t2 / 800
    assert collide("hertz", mat, dt, speed=32.0)[1] == pytest.approx(t2, abs=2 * dt)


# ---------------------------------------------------------------------------- periodic boundaries
def periodic_box(L=40.0):
    return floes.Box(lo=(0.0, 0.0), hi=(L, L), periodic=(True, True))


def test_grain_crossing_the_boundary_reenters():
    box = periodic_box(40.0)
    sim = floes.Simulation(dt=1e-3, contact=floes.Linear(stiffness=1e6), box=box)
    sim.add_grains(position=[[39.5, 0.2], [20.0, 20.0]], radius=[1.0, 1.0], thickness=1.0,
                   material=floes.Material(), velocity=[[3.0, -2.0], [0.0, 0.0]])
    for _ in range(10):
        sim.run(time=1.0)
        p = sim.grains.position[0]
        assert 0.0 <= p[0] < 40.0 and 0.0 <= p[1] < 40.0
    p = sim.grains.position[0]
    assert p[0] == pytest.approx((39.5 + 30.0) % 40.0, abs=1e-9)
    assert p[1] == pytest.approx((0.2 - 20.0) % 40.0, abs=1e-9)


@pytest.mark.parametrize("law", LAWS)
def test_collision_across_the_boundary_equals_collision_inside(law):
    """An oblique, frictional collision with spins straddling the periodic corner gives the same
    velocities, spins and relative positions as the same collision in the middle of the box."""
    L = 40.0
    contact = floes.Linear(stiffness=1e8) if law == "linear" else law
    mat = floes.Material(friction=0.4, restitution=0.6)
    rel = np.array([2.3, 1.1])  # j - i at the start: |rel| = 2.55 > r_i + r_j = 2.4
    vel = [[0.8, 0.3], [-0.9, -0.2]]
    om = [[0, 0, 0.5], [0, 0, -1.0]]

    def run(centre):
        sim = floes.Simulation(dt=2e-5, contact=contact, box=periodic_box(L))
        pos = np.array([centre - rel / 2, centre + rel / 2]) % L
        sim.add_grains(position=pos, radius=[1.3, 1.1], thickness=[1.0, 0.8], material=mat,
                       velocity=vel, omega=om)
        touched = 0
        for _ in range(200):  # 0.2 s: approach, contact, separation
            sim.run(steps=50)
            touched += sim.contact_count()
        assert sim.contact_count() == 0
        return sim.grains, touched

    inside, t_in = run(np.array([20.0, 20.0]))
    across, t_ac = run(np.array([0.0, 0.0]))  # the pair straddles both periodic edges
    assert t_in > 0 and t_ac == t_in
    assert not np.allclose(inside.velocity, vel)  # they did collide
    # round-off of the positions (ulp 20 m vs ulp 0 m) is amplified by the stiff contact
    np.testing.assert_allclose(across.velocity, inside.velocity, rtol=0, atol=1e-7)
    np.testing.assert_allclose(across.omega, inside.omega, rtol=0, atol=1e-7)
    d_in = inside.position[1] - inside.position[0]
    d_ac = across.position[1] - across.position[0]
    d_ac -= L * np.round(d_ac / L)
    np.testing.assert_allclose(d_ac, d_in, rtol=0, atol=1e-9)
