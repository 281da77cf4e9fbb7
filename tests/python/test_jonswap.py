"""JONSWAP spectra (``floes.Waves.jonswap``, docs/forcing.md): the discrete amplitudes against the
spectrum written out here in frequency f [Hz],

    S(f) = α g² (2π)⁻⁴ f⁻⁵ exp(−(5/4)(f_p/f)⁴) γ^exp(−(f − f_p)² / (2 σ² f_p²)),
    σ = 0.07 for f ≤ f_p, 0.09 above,

times the bin width and the directional weight D(θ) (Longuet-Higgins cos^(2s)((θ − θ0)/2), or
cos^(2s)(θ − θ0) on |θ − θ0| < π/2), normalised to the variance (H_s/4)². Ratios between
components do not depend on α, so they pin γ, σ, the exponents and the bin widths: a σ swapped
between the two sides, a wrong γ or a wrong spreading exponent fails at the 1e-9 tolerance."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

import floes

G = 9.81


def jonswap_f(f, fp, gamma):
    """S(f) with α = 1 [m² s]."""
    sigma = np.where(f <= fp, 0.07, 0.09)
    r = np.exp(-((f - fp) ** 2) / (2 * sigma**2 * fp**2))
    return G**2 * (2 * np.pi) ** -4 * f**-5.0 * np.exp(-1.25 * (fp / f) ** 4) * gamma**r


def spreading(u, s, form):
    if form == "half-angle":
        return np.cos(u / 2) ** (2 * s)
    return np.where(np.abs(u) < np.pi / 2, np.cos(u) ** (2 * s), 0.0)


def half_width(s, form):
    """W with ∫_{−W}^{W} D = 0.99 ∫ D (the central interval that holds 99 % of D)."""
    top = np.pi if form == "half-angle" else np.pi / 2
    total = quad(lambda u: spreading(u, s, form), -top, top, limit=200)[0]
    return brentq(lambda W: quad(lambda u: spreading(u, s, form), -W, W, limit=200)[0]
                  - 0.99 * total, 1e-6, top)


def group_velocity(k, w, depth):
    """dω/dk from ω² = g k tanh(kH)."""
    if depth is None:
        return G / (2 * w)
    kh = k * depth
    return G / (2 * w) * (np.tanh(kh) + kh / np.cosh(kh) ** 2)


@pytest.mark.parametrize("gamma", [1.0, 3.3, 7.0])
@pytest.mark.parametrize("depth", [None, 40.0], ids=["deep", "depth40"])
def test_discrete_amplitudes_follow_the_spectrum(gamma, depth):
    hs, tp, nf = 2.5, 10.0, 40
    w = floes.Waves.jonswap(hs=hs, tp=tp, gamma=gamma, spreading=None, n_frequencies=nf,
                            depth=depth, frequency_range=(0.7, 2.5))
    assert w.n_components == nf and np.all(w.direction == 0.0)
    k, om = w.wavenumber, w.omega
    H = math.inf if depth is None else depth
    np.testing.assert_allclose(om**2, G * k * np.tanh(k * H), rtol=1e-13)
    # uniform in k over [k(0.7 ω_p), k(2.5 ω_p)] (shifted by less than half a bin)
    wp = 2 * math.pi / tp
    k_lo, k_hi = (floes._core.wave_number(q * wp, H, G) for q in (0.7, 2.5))
    dk = (k_hi - k_lo) / nf
    np.testing.assert_allclose(np.diff(k), dk, rtol=1e-9)
    assert abs(k[0] - (k_lo + dk / 2)) <= dk / 2 * (1 + 1e-9)
    # energy per component: S(ω) dω = S(f) df, df = c_g dk / (2π)
    f = om / (2 * np.pi)
    E = jonswap_f(f, 1 / tp, gamma) * group_velocity(k, om, depth) * dk / (2 * np.pi)
    E *= (hs / 4) ** 2 / E.sum()
    np.testing.assert_allclose(w.amplitude, np.sqrt(2 * E), rtol=1e-9)
    assert 4 * math.sqrt(np.sum(w.amplitude**2) / 2) == pytest.approx(hs, rel=1e-12)


def test_sigma_differs_on_the_two_sides_of_the_peak():
    """Frequencies uniform in ω, symmetric about ω_p: the peak enhancement decays faster below
    (σ = 0.07) than above (σ = 0.09). Checked on the ratio of the enhancement factors, which is
    free of the Pierson-Moskowitz shape."""
    tp, gamma = 8.0, 3.3
    wp = 2 * math.pi / tp
    # range (0.8, 1.2) ω_p in 8 bins: centres 0.825 ... 1.175 ω_p, pairs symmetric about ω_p
    a = floes.Waves.jonswap(hs=1.0, tp=tp, gamma=gamma, spreading=None, n_frequencies=8,
                            spacing="frequency", frequency_range=(0.8, 1.2))
    b = floes.Waves.jonswap(hs=1.0, tp=tp, gamma=1.0, spreading=None, n_frequencies=8,
                            spacing="frequency", frequency_range=(0.8, 1.2))
    np.testing.assert_allclose(a.omega, wp * (0.825 + 0.05 * np.arange(8)), rtol=1e-13)
    enh = a.amplitude**2 / b.amplitude**2  # γ^r(ω) up to one constant
    x = a.omega / wp - 1
    r = np.exp(-(x**2) / (2 * np.where(x <= 0, 0.07, 0.09) ** 2))
    np.testing.assert_allclose(enh / enh[3], gamma ** (r - r[3]), rtol=1e-9)
    # the mirror pairs differ: below the peak the enhancement is smaller
    assert np.all(enh[:4] < enh[::-1][:4])


@pytest.mark.parametrize("form,s", [("half-angle", 10.0), ("half-angle", 2.0), ("cosine", 4.0)])
def test_directional_spreading_follows_its_definition(form, s):
    nd, th0 = 9, 0.4
    w = floes.Waves.jonswap(hs=1.0, tp=9.0, direction=th0, spreading=s, spreading_form=form,
                            n_frequencies=3, n_directions=nd, spacing="frequency")
    assert w.n_components == 3 * nd
    th = w.direction.reshape(3, nd)
    np.testing.assert_array_equal(th, np.broadcast_to(th[0], (3, nd)))  # frequency-major
    u = th[0] - th0
    # nd midpoints of [−W, W], W holding 99 % of D (to the half-width's grid of 2π/20000)
    W = half_width(s, form)
    du = np.diff(u)
    np.testing.assert_allclose(du, du[0], rtol=1e-9)
    assert nd * du[0] / 2 == pytest.approx(W, abs=5e-4)
    np.testing.assert_allclose(u, -u[::-1], atol=1e-12)
    # the weights: D(θ_d) normalised over the directions, the same at every frequency
    e = (w.amplitude**2).reshape(3, nd)
    D = spreading(u, s, form)
    np.testing.assert_allclose(e / e.sum(axis=1, keepdims=True),
                               np.broadcast_to(D / D.sum(), (3, nd)), rtol=1e-9)
