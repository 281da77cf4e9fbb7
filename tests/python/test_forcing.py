"""Forcing (docs/model.md §5): drag, Coriolis, fields; checked against closed forms and root-finder
solutions of the force balance; bad input; thread-count independence with every term on."""

from __future__ import annotations

import math

import floes
import numpy as np
import pytest
from floes.fields import Function, Grid
from scipy.optimize import fsolve

OMEGA_EARTH = 7.2921e-5
DRAG = floes.forcing.EXAMPLE_DRAG  # docs/model.md §5 example coefficients
ICE = floes.Material(density=910.0)
R, H = 10.0, 1.0  # grain radius and thickness [m]


@pytest.fixture(autouse=True)
def one_thread(threads):
    threads.set(1)  # lone grains: a thread team costs more than the work


def lone(
    dt=1.0, position=(0.0, 0.0), velocity=(0.0, 0.0), omega=(0.0, 0.0, 0.0), r=R, h=H, material=ICE
):
    # A soft linear contact law: a lone grain has no contact, and stable_dt then reflects only
    # the forcing, so check_dt stays on.
    sim = floes.Simulation(dt=dt, contact=floes.Linear(stiffness=1e-6))
    sim.add_grains([position], [r], h, material, velocity=[velocity], omega=[omega])
    return sim


def coefficients(r=R, h=H, rho=910.0, d=DRAG):
    rw = d["water_density"]
    ca = d["skin_air"] + (h / r) * ((rw - rho) / rw) * d["form_air"]  # Eq. 28
    cw = d["skin_water"] + (h / r) * (rho / rw) * d["form_water"]  # Eq. 29
    area = math.pi * r * r
    return area * d["air_density"] * ca, area * rw * cw  # K_a, K_w [kg/m]


def test_free_drift_reaches_the_drag_balance():
    wind = 10.0 * np.array([math.cos(0.3), math.sin(0.3)])
    sim = lone(dt=1.0)
    sim.set_drag(**DRAG)
    sim.set_wind(tuple(wind))
    Ka, Kw = coefficients()
    U = 10.0 * math.sqrt(Ka / Kw)  # K_a |u_a|^2 = K_w |u|^2
    m = sim.grains.mass[0]
    tau = m / (Kw * U)  # m du/dt = K_w (U^2 - u^2): u = U tanh(t / tau)
    sim.run(time=round(tau))
    u = np.linalg.norm(sim.grains.velocity[0])
    assert u == pytest.approx(U * math.tanh(round(tau) / tau), rel=5e-3)
    sim.run(time=6000.0)
    vel = sim.grains.velocity[0]
    assert np.linalg.norm(vel) == pytest.approx(U, rel=1e-9)
    assert math.atan2(vel[1], vel[0]) == pytest.approx(0.3, abs=1e-9)  # downwind, no Coriolis
    assert np.abs(sim.grains.force[0]).max() < 1e-6 * Ka * 100.0


def test_current_carries_a_grain_towards_its_speed():
    uw = np.array([0.2, -0.1])
    sim = lone(dt=1.0)
    sim.set_drag(**DRAG)
    sim.set_current(tuple(uw))
    _, Kw = coefficients()
    m = sim.grains.mass[0]
    # m d(du)/dt = -K_w |du| du with du = u_w - u: du(t) = du0 / (1 + K_w |du0| t / m)
    for t in (100.0, 1000.0, 5000.0):
        sim.run(time=t - sim.time)
        du = uw / (1.0 + Kw * np.linalg.norm(uw) * t / m)
        np.testing.assert_allclose(uw - sim.grains.velocity[0], du, rtol=2e-3)


@pytest.mark.parametrize("latitude", [75.0, -60.0])
def test_inertial_oscillation(latitude):
    f = 2 * OMEGA_EARTH * math.sin(math.radians(latitude))
    U, dt = 0.3, 5.0
    sim = lone(dt=dt, velocity=(U, 0.0))
    sim.set_coriolis(latitude)
    period = 2 * math.pi / abs(f)
    quarter = round(period / 4 / dt)
    sim.run(steps=quarter)
    # clockwise in the north (f > 0), counter-clockwise in the south: u = U (cos ft, -sin ft)
    ft = f * quarter * dt
    np.testing.assert_allclose(
        sim.grains.velocity[0], [U * math.cos(ft), -U * math.sin(ft)], atol=3e-3 * U
    )
    radius = U / abs(f)
    centre = np.array([0.0, -U / f])
    dist = [np.linalg.norm(sim.grains.position[0] - centre)]
    for _ in range(3):
        sim.run(steps=quarter)
        dist.append(np.linalg.norm(sim.grains.position[0] - centre))
    np.testing.assert_allclose(dist, radius, rtol=3e-3)
    n = round(period / dt)
    sim.run(steps=n - 4 * quarter)
    np.testing.assert_allclose(
        sim.grains.velocity[0], [U * math.cos(f * n * dt), -U * math.sin(f * n * dt)], atol=3e-3 * U
    )
    np.testing.assert_allclose(sim.grains.position[0], [0.0, 0.0], atol=3e-3 * radius)


def test_coriolis_with_drag_steady_state_matches_root_finder():
    lat, wind = 75.0, np.array([10.0, 0.0])
    f = 2 * OMEGA_EARTH * math.sin(math.radians(lat))
    sim = lone(dt=2.0)
    sim.set_drag(**DRAG)
    sim.set_wind(tuple(wind))
    sim.set_coriolis(lat)
    m = sim.grains.mass[0]
    Ka, Kw = coefficients()

    def balance(u):
        Fa = Ka * np.linalg.norm(wind) * wind
        Fw = -Kw * np.linalg.norm(u) * u
        Fc = m * f * np.array([u[1], -u[0]])
        return Fa + Fw + Fc

    u_star = fsolve(balance, [0.1, 0.0], xtol=1e-14)
    sim.run(time=8000.0)
    vel = sim.grains.velocity[0]
    np.testing.assert_allclose(vel, u_star, rtol=1e-7, atol=1e-9)
    turning = math.degrees(math.atan2(vel[1], vel[0]))
    assert turning < -1.0  # to the right of the wind in the northern hemisphere
    assert turning == pytest.approx(math.degrees(math.atan2(u_star[1], u_star[0])), abs=1e-5)


def test_spin_down_follows_eq30():
    w0 = 0.05
    sim = lone(dt=0.01, omega=(0.0, 0.0, w0))
    sim.set_drag(**DRAG)
    _, Kw = coefficients()
    Iz = sim.grains.inertia[0, 2]
    rate = 0.5 * Kw * R * R / Iz  # I_z dw/dt = -(pi r^4 / 2) rho_w C_w w = -(K_w r^2 / 2) w
    sim.run(time=100.0)
    assert sim.grains.omega[0, 2] == pytest.approx(w0 * math.exp(-rate * 100.0), rel=1e-3)
    assert sim.grains.omega[0, 2] < 0.5 * w0  # it did spin down
    np.testing.assert_array_equal(sim.grains.velocity[0], [0.0, 0.0])  # no force from spinning


def test_spin_down_against_the_ode_solution():
    from scipy.integrate import solve_ivp

    w0 = 0.02
    sim = lone(dt=0.01, omega=(0.0, 0.0, w0), r=15.0, h=2.0)
    sim.set_drag(**DRAG)
    _, Kw = coefficients(r=15.0, h=2.0)
    Iz = sim.grains.inertia[0, 2]
    sol = solve_ivp(
        lambda t, w: -0.5 * Kw * 15.0**2 * w / Iz, (0.0, 60.0), [w0], rtol=1e-12, atol=1e-15
    )
    sim.run(time=60.0)
    assert sim.grains.omega[0, 2] == pytest.approx(sol.y[0, -1], rel=1e-3)


def test_wind_without_drag_is_refused_at_run():
    sim = lone()
    sim.set_wind((5.0, 0.0))
    with pytest.raises(floes.ParameterError, match="no drag"):
        sim.run(steps=1)
    assert sim.step == 0
    sim.set_wind(None)
    sim.set_current((0.1, 0.0))
    with pytest.raises(floes.ParameterError, match="current is set but there is no drag"):
        sim.run(steps=1)
    sim.set_drag(**DRAG)
    sim.run(steps=1)
    sim.clear_drag()
    with pytest.raises(floes.ParameterError):
        sim.run(steps=1)


def test_sinking_grain_with_drag_is_refused():
    sim = lone(material=floes.Material(density=1100.0))
    sim.set_drag(**DRAG)
    with pytest.raises(floes.ParameterError, match="would not float"):
        sim.run(steps=1)


# ---------------------------------------------------------------------- fields


def _grains_on_a_line(sim, xs, ys):
    sim.add_grains(np.c_[xs, ys], np.full(len(xs), 5.0), 1.0, ICE)


def _air_only():
    d = dict(DRAG)
    d["skin_water"] = d["form_water"] = 0.0  # the force is then the air drag alone
    return d


def _air_coefficient(r=5.0, h=1.0):
    return coefficients(r=r, h=h, d=_air_only())[0]


def test_gridded_wind_reproduces_a_linear_field_in_space_and_time():
    x = np.linspace(-1000.0, 1000.0, 9)
    y = np.linspace(-500.0, 1500.0, 5)
    t = np.array([0.0, 50.0, 100.0])
    T, Y, X = np.meshgrid(t, y, x, indexing="ij")
    u = 5.0 + 2e-3 * X - 1e-3 * Y + 0.02 * T
    v = -3.0 + 1e-3 * X + 4e-3 * Y - 0.01 * T
    sim = floes.Simulation(dt=0.5, contact=floes.Linear(stiffness=1e-6))
    xs = np.array([-990.0, -333.3, 0.0, 517.0, 999.0])
    ys = np.array([-499.0, 1200.0, 0.0, 333.0, 1499.0])
    _grains_on_a_line(sim, xs, ys)
    sim.set_drag(**_air_only())
    sim.set_wind(Grid(x=x, y=y, t=t, u=u, v=v))
    Ka = _air_coefficient()
    for t_check in (0.0, 37.5, 75.25):
        sim.run(time=t_check - sim.time)
        g = sim.grains
        p = g.position
        ua = np.c_[
            5.0 + 2e-3 * p[:, 0] - 1e-3 * p[:, 1] + 0.02 * sim.time,
            -3.0 + 1e-3 * p[:, 0] + 4e-3 * p[:, 1] - 0.01 * sim.time,
        ]
        expected = Ka * np.linalg.norm(ua, axis=1)[:, None] * ua
        np.testing.assert_allclose(g.force, expected, rtol=1e-12)


def test_one_time_record_is_constant_in_time():
    x = np.array([0.0, 100.0])
    y = np.array([0.0, 100.0])
    sim = floes.Simulation(dt=1.0, contact=floes.Linear(stiffness=1e-6))
    _grains_on_a_line(sim, [50.0], [50.0])
    sim.set_drag(**_air_only())
    sim.set_wind(Grid(x=x, y=y, t=[3.0], u=np.full((1, 2, 2), 2.0), v=np.zeros((1, 2, 2))))
    sim.run(time=10.0)  # well past the only record: no error
    assert sim.grains.force[0, 0] == pytest.approx(_air_coefficient() * 4.0, rel=1e-12)


def test_grid_refuses_positions_and_times_outside_its_cover():
    x = np.linspace(0.0, 100.0, 3)
    y = np.linspace(0.0, 100.0, 3)
    grid = Grid(x=x, y=y, t=[0.0, 10.0], u=np.ones((2, 3, 3)), v=np.zeros((2, 3, 3)))
    sim = floes.Simulation(dt=1.0, contact=floes.Linear(stiffness=1e-6))
    _grains_on_a_line(sim, [50.0, 150.0], [50.0, 20.0])
    sim.set_drag(**DRAG)
    sim.set_current(grid)
    with pytest.raises(floes.ParameterError) as e:
        sim.run(steps=1)
    msg = str(e.value)
    assert "grain id 1" in msg and "(150, 20)" in msg and "x in [0, 100] m" in msg
    # times: refused before the first step
    sim2 = floes.Simulation(dt=1.0, contact=floes.Linear(stiffness=1e-6))
    _grains_on_a_line(sim2, [50.0], [50.0])
    sim2.set_drag(**DRAG)
    sim2.set_current(grid)
    sim2.run(steps=10)  # exactly to the last record
    with pytest.raises(floes.ParameterError, match=r"t in \[0, 10\] s"):
        sim2.run(steps=1)
    assert sim2.step == 10
    # a grain that drifts out of the cover during a run is caught at that step
    sim3 = floes.Simulation(dt=1.0, contact=floes.Linear(stiffness=1e-6))
    sim3.add_grains([[95.0, 50.0]], [5.0], 1.0, ICE, velocity=[[1.0, 0.0]])
    sim3.set_drag(**DRAG)
    sim3.set_current(Grid(x=x, y=y, u=np.ones((3, 3)), v=np.zeros((3, 3))))
    with pytest.raises(floes.ParameterError, match="grain id 0"):
        sim3.run(steps=20)
    assert 0 < sim3.step < 20


def test_function_field_slow_path():
    calls = []

    def wind(x, y, t):
        calls.append(t)
        return 4.0 + 1e-3 * x, -2.0 + 0.0 * y

    sim = floes.Simulation(dt=1.0, contact=floes.Linear(stiffness=1e-6))
    _grains_on_a_line(sim, [0.0, 300.0], [0.0, 10.0])
    sim.set_drag(**_air_only())
    sim.set_wind(Function(wind))
    sim.run(steps=3)
    assert len(calls) >= 3
    p = sim.grains.position
    ua = np.c_[4.0 + 1e-3 * p[:, 0], np.full(2, -2.0)]
    np.testing.assert_allclose(
        sim.grains.force, _air_coefficient() * np.linalg.norm(ua, axis=1)[:, None] * ua, rtol=1e-12
    )
    # errors inside the function surface as they are; bad results as ParameterError
    sim.set_wind(Function(lambda x, y, t: 1 / 0))
    with pytest.raises(ZeroDivisionError):
        sim.run(steps=1)
    sim.set_wind(Function(lambda x, y, t: (np.zeros(7), 0.0)))
    with pytest.raises(floes.ParameterError, match="shape"):
        sim.run(steps=1)
    sim.set_wind(Function(lambda x, y, t: (np.full_like(x, np.nan), 0.0)))
    with pytest.raises(floes.ParameterError, match="non-finite"):
        sim.run(steps=1)
    with pytest.raises(floes.ParameterError, match="Function"):
        sim.set_wind(lambda x, y, t: (0.0, 0.0))


def test_latitude_grid_and_function():
    x = np.linspace(0.0, 1000.0, 3)
    y = np.linspace(0.0, 2000.0, 3)
    lat = np.array([[60.0, 60.0, 60.0], [70.0, 70.0, 70.0], [80.0, 80.0, 80.0]])  # by y
    vel = np.array([[0.2, 0.1], [-0.3, 0.05]])
    for field in (Grid(x=x, y=y, value=lat), Function(lambda x, y, t: 60.0 + 0.01 * y)):
        sim = floes.Simulation(dt=1.0, contact=floes.Linear(stiffness=1e-6))
        sim.add_grains([[100.0, 500.0], [900.0, 1750.0]], [5.0, 5.0], 1.0, ICE, velocity=vel)
        sim.set_coriolis(field)
        g = sim.grains  # forces from the stored state (t = 0, initial velocities)
        f = 2 * OMEGA_EARTH * np.sin(np.radians(60.0 + 0.01 * g.position[:, 1]))
        expected = g.mass[:, None] * f[:, None] * np.c_[vel[:, 1], -vel[:, 0]]
        np.testing.assert_allclose(g.force, expected, rtol=1e-12)
    sim.set_coriolis(Function(lambda x, y, t: 95.0 + 0 * x))
    with pytest.raises(floes.ParameterError, match="-90, 90"):
        sim.run(steps=1)


@pytest.mark.parametrize(
    "bad, match",
    [
        (dict(air_density=-1.0), "air_density"),
        (dict(water_density=0.0), "water_density"),
        (dict(skin_air=-1e-3), "skin_air"),
        (dict(form_water=float("nan")), "form_water"),
    ],
)
def test_bad_drag(bad, match):
    sim = lone()
    with pytest.raises(floes.ParameterError, match=match):
        sim.set_drag(**{**DRAG, **bad})


def test_drag_coefficients_have_no_default():
    sim = lone()
    with pytest.raises(TypeError):
        sim.set_drag(air_density=1.3, water_density=1025.0)


@pytest.mark.parametrize("lat", [91.0, -90.5, float("nan"), "north"])
def test_bad_latitude(lat):
    with pytest.raises(floes.ParameterError, match="latitude"):
        lone().set_coriolis(lat)


def test_bad_constant_fields():
    sim = lone()
    with pytest.raises(floes.ParameterError, match="wind"):
        sim.set_wind((1.0, 2.0, 3.0))
    with pytest.raises(floes.ParameterError, match="current"):
        sim.set_current((float("inf"), 0.0))
    grid1 = Grid(x=[0, 1], y=[0, 1], value=np.zeros((2, 2)))
    with pytest.raises(floes.ParameterError, match="needs u and v"):
        sim.set_wind(grid1)
    with pytest.raises(floes.ParameterError, match="latitude grid = 120"):
        sim.set_coriolis(Grid(x=[0, 1], y=[0, 1], value=np.full((2, 2), 120.0)))


# ---------------------------------------------------------------------- determinism


def _all_forcing_sim(waves):
    n_side = 26  # 676 grains (the test lowers the parallel threshold to thread every loop)
    r = 10.0
    i, j = np.meshgrid(np.arange(n_side), np.arange(n_side))
    pos = np.c_[
        ((i + 0.5 * (j % 2)) * 2 * r * 0.999).ravel(), (j * r * math.sqrt(3) * 0.999).ravel()
    ]
    rng = np.random.default_rng(3)
    sim = floes.Simulation(dt=0.01, contact=floes.Linear(stiffness=1e7))
    sim.add_grains(
        pos,
        r * (1 + 0.05 * rng.random(len(pos))),
        1.0,
        ICE,
        velocity=0.1 * rng.standard_normal((len(pos), 2)),
        omega=np.c_[np.zeros((len(pos), 2)), 0.01 * rng.standard_normal(len(pos))],
    )
    sim.set_drag(**DRAG)
    xg = np.linspace(-200.0, 800.0, 11)
    yg = np.linspace(-200.0, 800.0, 6)
    T, Y, X = np.meshgrid([0.0, 10.0], yg, xg, indexing="ij")
    sim.set_wind(Grid(x=xg, y=yg, t=[0.0, 10.0], u=8 + 1e-3 * X + 0.1 * T, v=2 - 1e-3 * Y))
    sim.set_current(Function(lambda x, y, t: (0.1 + 1e-4 * y, -0.05 + 1e-4 * x)))
    sim.set_coriolis(Grid(x=xg, y=yg, value=70.0 + 0.001 * Y[0]))
    sim.set_waves(waves)
    return sim


@pytest.mark.parametrize("kind", ["jonswap", "regular-disk"])
def test_bitwise_identical_for_1_and_2_threads_with_all_forcing(kind, threads):
    threads.parallel()  # 676 grains: below the default threshold every loop would be serial
    if kind == "jonswap":
        waves = floes.Waves.jonswap(hs=2.0, tp=8.0, n_frequencies=6, n_directions=4, seed=5)
    else:
        waves = floes.Waves(
            amplitude=[0.5, 0.3],
            period=[8.0, 5.0],
            direction=[0.2, 1.0],
            phase=[0.0, 1.0],
            average="disk",
            ramp=1.0,
            depth=50.0,
        )
    out = []
    for n in (1, 2):
        threads.set(n)
        sim = _all_forcing_sim(waves)
        sim.run(steps=30)
        g = sim.grains
        out.append(
            {
                k: np.array(g[k])
                for k in ("position", "velocity", "omega", "tilt", "force", "moment")
            }
        )
    for k in out[0]:
        np.testing.assert_array_equal(out[0][k], out[1][k], err_msg=k)
    assert np.abs(out[0]["tilt"]).max() > 0  # the waves did act


_VARIANT_SCRIPT = r"""
import sys
import numpy as np
import floes
sys.path.insert(0, sys.argv[2])
from test_forcing import _all_forcing_sim, ICE

floes.set_num_threads(1)
waves = floes.Waves.jonswap(hs=2.0, tp=8.0, n_frequencies=6, n_directions=4, seed=5, ramp=0.2)
sim = _all_forcing_sim(waves)
disk = floes.Waves(amplitude=[0.5], period=[6.0], direction=[0.4], phase=[0.3], average="disk")
# a bonded cluster beside it, under a disk-averaged wave and the heave variant's vertical shear
bonded = floes.Simulation(dt=0.0015, quasi3d="heave", contact=floes.Linear(stiffness=1e7))
pos, rad = floes.sample.triangular_lattice(size=(200.0, 200.0), radius=10.0, gap=0.0)
bonded.add_grains(position=pos, radius=rad, thickness=1.0, material=ICE)
bonded.bond_neighbours(max_gap=1e-3, bond_type=floes.BondType(
    width_ratio=1.0, length_ratio=0.8, young=6e9, stiffness_ratio=2.5, tensile_strength=2e4,
    compressive_strength=1e6, shear_strength=1e6, thickness=1.0, retention=1.0))
bonded.set_drag(**floes.forcing.EXAMPLE_DRAG)
bonded.set_waves(disk)
# dense periodic packs (the contact loop's variants): hertz-disk with two materials and the
# tensile-force limit, and the sphere-like Hertz law with one material
packs = []
# (a loose one too: about one candidate in eight touches, the contact loop's sparse path)
for law, limit, n_mat, a in (("hertz-disk", True, 2, 19.8), ("hertz", False, 1, 19.8),
                             ("hertz-disk", False, 1, 20.45)):
    cols, rows = 20, 20  # a (squeezed) triangular lattice, periodic both ways
    box = floes.Box(lo=(0.0, 0.0), hi=(cols * a, rows * a * np.sqrt(3) / 2), periodic=(True, True))
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    pos = np.c_[((c + 0.5 * (r % 2)) * a).ravel(), (r * a * np.sqrt(3) / 2).ravel()]
    rng = np.random.default_rng(7)
    rad = 10.0 * (1 + 0.03 * rng.random(len(pos)))
    pack = floes.Simulation(dt=2e-3, contact=law, box=box, limit_force=limit, check_dt=False)
    mats = [ICE, floes.Material(young=3e9, poisson=0.25, friction=0.5, restitution=0.3,
                                density=900.0)][:n_mat]
    for k, mat in enumerate(mats):
        sel = np.arange(len(pos)) % n_mat == k
        pack.add_grains(position=pos[sel], radius=rad[sel], thickness=1.0, material=mat,
                        velocity=rng.normal(0, 0.5, (sel.sum(), 2)), allow_overlap=True)
    packs.append(pack)
out = {}
for name, s, steps in (("all", sim, 25), ("bonded", bonded, 200), ("pack2", packs[0], 60),
                       ("hertz", packs[1], 60), ("loose", packs[2], 60)):
    s.run(steps=steps)
    g = s.grains
    for k in ("position", "velocity", "omega", "tilt", "force", "moment"):
        out[f"{name}_{k}"] = np.array(g[k])
out["broken"] = np.array([len(bonded.failures)])
out["simd"] = np.array([floes.build_info()["simd"]])
np.savez(sys.argv[1], **out)
"""


LEVELS = ("generic", "avx2", "avx512")


def _variant_run(directory, variant):
    """The run of _VARIANT_SCRIPT in a fresh process with FLOES_SIMD=variant (the choice is made
    once per process)."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    script = directory / "variant.py"
    script.write_text(_VARIANT_SCRIPT)
    out = directory / f"{variant}.npz"
    subprocess.run(
        [sys.executable, str(script), str(out), str(Path(__file__).parent)],
        env=dict(os.environ, FLOES_SIMD=variant),
        check=True,
        timeout=300,
    )
    return dict(np.load(out))


@pytest.fixture(scope="module")
def generic_run(tmp_path_factory):
    return _variant_run(tmp_path_factory.mktemp("generic"), "generic")


@pytest.mark.parametrize("variant", LEVELS[1:])
def test_bitwise_identical_for_every_instruction_set_variant(tmp_path, variant, generic_run):
    """The forcing kernels, the bond loop and the contact loop exist per instruction set
    (docs/design.md); a whole
    run gives the same bits with each as with the baseline. A variant this CPU lacks is reported
    as skipped (it would compare the baseline, or a lower variant, with itself)."""
    supported = floes.build_info()["simd_supported"]
    if LEVELS.index(variant) > LEVELS.index(supported):
        pytest.skip(f"hardware: this CPU lacks {variant} (it runs at most {supported}): "
                    f"{variant} not compared with the baseline")
    ref = generic_run
    assert ref["simd"][0] == "generic"
    assert np.abs(ref["all_tilt"]).max() > 0 and np.abs(ref["bonded_tilt"]).max() > 0
    assert ref["broken"][0] > 0
    assert np.abs(ref["pack2_force"]).max() > 0 and np.abs(ref["hertz_moment"]).max() > 0
    assert 0.2 < np.mean(np.abs(ref["loose_force"]).max(axis=1) > 0) < 0.9  # partly touching
    got = _variant_run(tmp_path, variant)
    assert got["simd"][0] == variant  # FLOES_SIMD took effect
    for k in ref:
        if k == "simd":
            continue
        np.testing.assert_array_equal(got[k], ref[k], err_msg=f"{variant}: {k}")
