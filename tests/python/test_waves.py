"""Waves (Sect. 6.3, docs/model.md §5): tilt of a lone grain against the surface slope, the averaging
factors sin(kr)/(kr) and 2 J1(kr)/(kr), the orbital current in the drag, finite depth, the ramp,
the heave rate, JONSWAP spectra, the tilt mode in stable_dt, bad input."""

from __future__ import annotations

import math

import floes
import numpy as np
import pytest
from scipy.special import j1

G = 9.81
RHO, RHO_W = 910.0, 1025.0
ICE = floes.Material(density=RHO)
DRAG = dict(
    air_density=1.3,
    water_density=RHO_W,
    skin_air=1.7e-3,
    skin_water=5.5e-3,
    form_air=0.1,
    form_water=0.1,
)


@pytest.fixture(autouse=True)
def one_thread(threads):
    threads.set(1)  # lone grains: a thread team costs more than the work


def lone(r, h=1.0, dt=0.02, position=(0.0, 0.0)):
    sim = floes.Simulation(dt=dt, contact=floes.Linear(stiffness=1e-6))
    sim.add_grains([position], [r], h, ICE)
    return sim


def tilt_mode(r, h=1.0):
    c = math.pi / 4 * (RHO + RHO_W) / 2 * G * r**4
    m = math.pi * RHO * h * r * r
    Ix = m * (3 * r * r + h * h) / 12
    return math.sqrt(c / Ix)


def factor(rule, kr):
    return math.sin(kr) / kr if rule == "diameter" else 2 * j1(kr) / kr


def record_tilt(sim, t_end, every):
    ts, th = [], []
    while sim.time < t_end - 1e-9:
        sim.run(time=every)
        ts.append(sim.time)
        th.append(np.array(sim.grains.tilt[0]))
    return np.array(ts), np.array(th)


def quasi_static_tilt(waves, x, y, r, t, rule="diameter"):
    """The tilt a grain follows: theta_s = (atan s2, -atan s1) of the averaged slope, times the
    quasi-static response w0^2 / (w0^2 - w^2) of the undamped tilt oscillator."""
    a, w, th, ph = waves.amplitude[0], waves.omega[0], waves.direction[0], waves.phase[0]
    k = waves.wavenumber[0]
    kx, ky = k * math.cos(th), k * math.sin(th)
    psi = kx * x + ky * y - w * t + ph
    S = waves.ramp_factor(t)
    if rule == "diameter":  # central difference across the diameter
        s1 = -S * a * np.sin(psi) * math.sin(kx * r) / r
        s2 = -S * a * np.sin(psi) * math.sin(ky * r) / r
    else:
        s1 = -S * a * kx * np.sin(psi) * factor("disk", k * r)
        s2 = -S * a * ky * np.sin(psi) * factor("disk", k * r)
    w0 = tilt_mode(r)
    gain = w0**2 / (w0**2 - w**2)
    return gain * np.c_[np.arctan(s2), -np.arctan(s1)]


def test_small_grain_follows_the_surface_slope():
    waves = floes.Waves(amplitude=[1.5], period=[25.0], direction=[0.4], phase=[0.3], ramp=50.0)
    r = 5.0
    sim = lone(r)
    sim.set_waves(waves)
    sim.run(time=60.0)  # past the ramp
    ts, th = record_tilt(sim, 110.0, 0.5)
    expected = quasi_static_tilt(waves, 0.0, 0.0, r, ts)
    amp = 1.5 * waves.wavenumber[0]
    assert np.abs(expected).max() == pytest.approx(amp * math.cos(0.4), rel=0.02)  # a k cos(dir)
    np.testing.assert_allclose(th, expected, atol=0.02 * amp)
    np.testing.assert_array_equal(sim.grains.position[0], [0.0, 0.0])  # no drag: torque only
    np.testing.assert_array_equal(sim.grains.velocity[0], [0.0, 0.0])


@pytest.mark.parametrize("rule", ["diameter", "disk"])
def test_tilt_of_a_large_grain_carries_the_averaging_factor(rule):
    waves = floes.Waves(
        amplitude=[1.0], period=[20.0], direction=[0.0], phase=[0.0], average=rule, ramp=40.0
    )
    k = waves.wavenumber[0]
    r = 2.0 / k  # kr = 2: sin(2)/2 = 0.455, 2 J1(2)/2 = 0.577
    sim = lone(r)
    sim.set_waves(waves)
    sim.run(time=50.0)
    ts, th = record_tilt(sim, 90.0, 0.5)
    expected = quasi_static_tilt(waves, 0.0, 0.0, r, ts, rule)
    small = 1.0 * k  # a small grain's tilt amplitude, a k
    assert np.abs(expected[:, 1]).max() == pytest.approx(small * factor(rule, 2.0), rel=0.02)
    np.testing.assert_allclose(th, expected, atol=0.02 * small)
    np.testing.assert_allclose(th[:, 0], 0.0, atol=1e-12)  # a wave along x does not tilt theta_1


@pytest.mark.parametrize("rule, kr", [("diameter", math.pi), ("disk", 3.8317059702075125)])
def test_grain_at_a_zero_of_its_averaging_factor_barely_tilts(rule, kr):
    waves = floes.Waves(amplitude=[1.0], period=[20.0], average=rule)
    k = waves.wavenumber[0]
    sim = lone(kr / k)
    sim.set_waves(waves)
    sim.run(time=30.0)
    _, th = record_tilt(sim, 50.0, 1.0)
    assert np.abs(th).max() < 1e-6 * k  # against a k for a small grain


@pytest.mark.parametrize("rule", ["diameter", "disk"])
@pytest.mark.parametrize("depth", [None, 60.0])
def test_orbital_current_enters_the_water_drag(rule, depth):
    waves = floes.Waves(
        amplitude=[0.8], period=[12.0], direction=[0.4], phase=[0.3], average=rule, depth=depth
    )
    k, w = waves.wavenumber[0], waves.omega[0]
    for r in (3.0, 1.5 / k):
        sim = lone(r)
        sim.set_drag(**DRAG)
        sim.set_waves(waves)
        g = sim.grains  # at rest, t = 0, at the origin: psi = phase
        coth = 1.0 if depth is None else 1.0 / math.tanh(k * depth)
        u = w * 0.8 * coth * math.cos(0.3) * factor(rule, k * r)  # along the direction
        rw = DRAG["water_density"]
        cw = DRAG["skin_water"] + (1.0 / r) * (RHO / rw) * DRAG["form_water"]
        Kw = math.pi * r * r * rw * cw
        expected = Kw * abs(u) * u * np.array([math.cos(0.4), math.sin(0.4)])
        np.testing.assert_allclose(g.force[0], expected, rtol=1e-12)


def test_finite_depth_dispersion():
    for H in (5.0, 30.0, 400.0):
        w = floes.Waves(amplitude=[1.0], period=[10.0], depth=H)
        k, om = w.wavenumber[0], w.omega[0]
        assert G * k * math.tanh(k * H) == pytest.approx(om * om, rel=1e-14)
    deep = floes.Waves(amplitude=[1.0], period=[10.0])
    assert deep.wavenumber[0] == pytest.approx(deep.omega[0] ** 2 / G, rel=1e-15)


def test_ramp_and_surface_elevation():
    waves = floes.Waves(
        amplitude=[1.0, 0.5], period=[10.0, 7.0], direction=[0.0, 2.0], phase=[0.1, 0.2], ramp=20.0
    )
    sim = lone(5.0)
    sim.set_waves(waves)
    x, y = np.array([0.0, 30.0, -70.0]), np.array([5.0, -40.0, 12.0])
    full = floes.Waves(
        amplitude=[1.0, 0.5], period=[10.0, 7.0], direction=[0.0, 2.0], phase=[0.1, 0.2]
    )
    for t in (0.0, 5.0, 10.0, 19.0, 25.0):
        s = min(t / 20.0, 1.0)
        S = 3 * s * s - 2 * s**3
        np.testing.assert_allclose(
            sim.surface_elevation(x, y, t), S * full.elevation(x, y, t), rtol=1e-12, atol=1e-14
        )
    # by hand at one point: xi = sum a cos(k.x - w t + phi)
    k = full.wavenumber
    xi = sum(
        a * math.cos(kk * (math.cos(d) * 30.0 + math.sin(d) * -40.0) - 2 * math.pi / T * 25.0 + p)
        for a, kk, d, T, p in zip([1.0, 0.5], k, [0.0, 2.0], [10.0, 7.0], [0.1, 0.2])
    )
    assert sim.surface_elevation(30.0, -40.0, 25.0) == pytest.approx(xi, rel=1e-12)
    # with the ramp the surface starts flat: no torque at t = 0
    assert np.all(sim.grains.moment[0] == 0.0)
    assert sim.surface_elevation(0.0, 0.0) == 0.0  # t = None: the simulation's time (0)


@pytest.mark.parametrize("rule", ["diameter", "disk"])
def test_heave_rate_is_the_time_derivative_of_the_averaged_surface(rule):
    waves = floes.Waves(
        amplitude=[1.5], period=[25.0], direction=[0.7], phase=[0.4], ramp=30.0, average=rule
    )
    k = waves.wavenumber[0]
    r = 40.0
    sim = lone(r, dt=0.05, position=(120.0, -35.0))
    sim.set_waves(waves)
    for t_check in (10.0, 20.0, 40.0):
        sim.run(time=t_check - sim.time)
        x, y = sim.grains.position[0]
        h = 1e-3
        avg = factor(rule, k * r)  # the grain average of cos(psi) for either rule
        fd = (
            sim.surface_elevation(x, y, sim.time + h) - sim.surface_elevation(x, y, sim.time - h)
        ) / (2 * h)
        assert sim.heave_rate()[0] == pytest.approx(avg * fd, rel=1e-6, abs=1e-10)
    no = lone(5.0)
    np.testing.assert_array_equal(no.heave_rate(), [0.0])


def test_stable_dt_includes_the_tilt_mode():
    r = 5.0
    sim = lone(r, dt=0.02)
    before = sim.stable_dt()
    sim.set_waves(floes.Waves(amplitude=[1.0], period=[10.0]))
    assert sim.stable_dt() == pytest.approx(0.2 * 2 / tilt_mode(r), rel=1e-12)
    assert sim.stable_dt() < before
    slow = lone(r, dt=0.2)
    slow.set_waves(floes.Waves(amplitude=[1.0], period=[10.0]))
    with pytest.raises(floes.StabilityError):
        slow.run(steps=1)


def test_jonswap_spectrum():
    a = floes.Waves.jonswap(hs=2.0, tp=12.0, direction=0.5, n_frequencies=8, n_directions=6, seed=4)
    b = floes.Waves.jonswap(hs=2.0, tp=12.0, direction=0.5, n_frequencies=8, n_directions=6, seed=4)
    c = floes.Waves.jonswap(hs=2.0, tp=12.0, direction=0.5, n_frequencies=8, n_directions=6, seed=5)
    assert a.n_components == 48
    np.testing.assert_array_equal(a.phase, b.phase)  # reproducible
    np.testing.assert_array_equal(
        a.phase, np.random.default_rng(4).uniform(0, 2 * np.pi, (8, 6)).ravel()
    )
    assert not np.array_equal(a.phase, c.phase)
    assert 4 * math.sqrt(np.sum(a.amplitude**2) / 2) == pytest.approx(2.0, rel=1e-12)  # H_s
    # uniform in wavenumber (the fast path), the peak near T_p, directions symmetric about 0.5
    k = a.wavenumber.reshape(8, 6)[:, 0]
    np.testing.assert_allclose(np.diff(k), np.diff(k)[0], rtol=1e-9)
    e = (a.amplitude**2).reshape(8, 6)
    assert 9.0 < a.period.reshape(8, 6)[np.argmax(e.sum(axis=1)), 0] < 15.0
    d = a.direction[:6]
    np.testing.assert_allclose(d - 0.5, -(d - 0.5)[::-1], atol=1e-12)
    np.testing.assert_allclose(e[:, :3], e[:, ::-1][:, :3], rtol=1e-12)
    uni = floes.Waves.jonswap(hs=1.0, tp=8.0, spreading=None, n_frequencies=5, spacing="frequency")
    assert uni.n_components == 5 and np.all(uni.direction == 0.0)
    np.testing.assert_allclose(np.diff(uni.omega), np.diff(uni.omega)[0], rtol=1e-12)
    cos = floes.Waves.jonswap(
        hs=1.0, tp=8.0, spreading=4.0, spreading_form="cosine", n_directions=7
    )
    assert np.all(np.abs(cos.direction[:7]) < math.pi / 2)


@pytest.mark.parametrize("rule", ["diameter", "disk"])
def test_lattice_and_direct_paths_agree(rule):
    spec = floes.Waves.jonswap(
        hs=2.0, tp=10.0, n_frequencies=7, n_directions=5, seed=2, average=rule, depth=80.0
    )
    plain = floes.Waves(
        amplitude=spec.amplitude,
        period=spec.period,
        direction=spec.direction,
        phase=spec.phase,
        average=rule,
        depth=80.0,
    )
    assert spec._lattice is not None and plain._lattice is None
    forces = []
    for w in (spec, plain):
        sim = floes.Simulation(dt=0.02, contact=floes.Linear(stiffness=1e-6))
        sim.add_grains(
            [[0.0, 0.0], [130.0, -40.0], [-500.0, 900.0]],
            [4.0, 25.0, 60.0],
            1.0,
            ICE,
            velocity=[[0.1, 0.0], [0.0, 0.2], [-0.1, 0.1]],
        )
        sim.set_drag(**DRAG)
        sim.set_waves(w)
        sim.run(steps=5)
        forces.append((np.array(sim.grains.force), np.array(sim.grains.moment)))
    np.testing.assert_allclose(forces[0][0], forces[1][0], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(forces[0][1], forces[1][1], rtol=1e-9, atol=1e-6)


@pytest.mark.parametrize(
    "kw, match",
    [
        (dict(amplitude=[1.0], period=[0.0]), "period"),
        (dict(amplitude=[1.0], period=[-3.0]), "period"),
        (dict(amplitude=[-1.0], period=[5.0]), "amplitude"),
        (dict(amplitude=[1.0, 2.0], period=[5.0]), "period"),
        (dict(amplitude=[1.0], period=[5.0], average="mean"), "average"),
        (dict(amplitude=[1.0], period=[5.0], ramp=-1.0), "ramp"),
        (dict(amplitude=[1.0], period=[5.0], depth=0.0), "depth"),
        (dict(amplitude=[float("nan")], period=[5.0]), "amplitude"),
        (dict(amplitude=[1.0], period=[5.0], direction=[float("inf")]), "direction"),
    ],
)
def test_bad_waves(kw, match):
    with pytest.raises(floes.ParameterError, match=match):
        floes.Waves(**kw)


@pytest.mark.parametrize(
    "kw, match",
    [
        (dict(hs=-1.0, tp=10.0), "hs"),
        (dict(hs=1.0, tp=0.0), "tp"),
        (dict(hs=1.0, tp=10.0, gamma=0.5), "gamma"),
        (dict(hs=1.0, tp=10.0, n_frequencies=0), "n_frequencies"),
        (dict(hs=1.0, tp=10.0, spreading=-2.0), "spreading"),
        (dict(hs=1.0, tp=10.0, frequency_range=(2.0, 1.0)), "frequency_range"),
    ],
)
def test_bad_jonswap(kw, match):
    with pytest.raises(floes.ParameterError, match=match):
        floes.Waves.jonswap(**kw)


def test_set_waves_type_and_removal():
    sim = lone(5.0)
    with pytest.raises(floes.ParameterError, match="floes.Waves"):
        sim.set_waves({"amplitude": 1.0})
    sim.set_waves(floes.Waves(amplitude=[1.0], period=[10.0]))
    assert sim.forcing["waves"] is not None
    sim.set_waves(None)
    assert sim.surface_elevation(0.0, 0.0, 3.0) == 0.0
    sim.run(steps=3)
    np.testing.assert_array_equal(sim.grains.tilt[0], [0.0, 0.0])
