"""Tests of floes.analysis: floe detection, solidity, FSD statistics and stress helpers."""

from __future__ import annotations

import types

import numpy as np
import pytest

from floes.analysis import (
    Floes,
    PowerLawFit,
    disk_hull_area,
    find_floes,
    find_floes_from_arrays,
    histogram,
    power_law_fit,
    principal_stresses,
    rank_order,
    volume_averaged_stress,
)
from floes.errors import ParameterError


def fake_sim(ids, position, radius, bond_i=(), bond_j=(), intact=None, box=None):
    """A duck-typed stand-in for floes.Simulation."""
    bi = np.asarray(bond_i, dtype=np.int64)
    bj = np.asarray(bond_j, dtype=np.int64)
    ok = np.ones(len(bi), dtype=bool) if intact is None else np.asarray(intact, dtype=bool)
    grains = types.SimpleNamespace(
        id=np.asarray(ids, dtype=np.int64),
        position=np.asarray(position, dtype=float),
        radius=np.asarray(radius, dtype=float),
    )
    return types.SimpleNamespace(
        grains=grains, bonds=types.SimpleNamespace(i=bi, j=bj, intact=ok), box=box
    )


def hex_cluster(rings: int, r: float = 1.0) -> np.ndarray:
    """Centres of a compact hexagonal patch of touching disks of radius r (1 + 3k(k+1) disks)."""
    pts = []
    for q in range(-rings, rings + 1):
        for s in range(max(-rings, -q - rings), min(rings, -q + rings) + 1):
            pts.append((2 * r * (q + 0.5 * s), 2 * r * (np.sqrt(3) / 2) * s))
    return np.array(pts)


def touching_bonds(pos: np.ndarray, r: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    d = np.linalg.norm(pos[:, None] - pos[None], axis=-1)
    i, j = np.nonzero(np.triu(np.isclose(d, 2 * r), 1))
    return i, j


# --------------------------------------------------------------------------------------------------
# floe detection
# --------------------------------------------------------------------------------------------------


def test_chain_ring_clusters_and_isolated_grains():
    # floe A: chain 10-11-12-13 along x; floe B: ring 20..25 (hexagon of touching disks, r = 1);
    # floe C: 30-31 pair whose second bond to 32 is broken; 32, 40 isolated.
    chain = [(10 + k, (2.0 * k, 0.0)) for k in range(4)]
    ring = [(20 + k, (50 + 2 * np.cos(k * np.pi / 3), 2 * np.sin(k * np.pi / 3))) for k in range(6)]
    rest = [(30, (100.0, 0.0)), (31, (102.0, 0.0)), (32, (104.0, 0.0)), (40, (-50.0, 7.0))]
    ids = [g for g, _ in chain + ring + rest]
    pos = [p for _, p in chain + ring + rest]
    bi = [10, 11, 12, 20, 21, 22, 23, 24, 25, 30, 31]
    bj = [11, 12, 13, 21, 22, 23, 24, 25, 20, 31, 32]
    intact = [True] * 10 + [False]
    fl = find_floes(fake_sim(ids, pos, np.ones(len(ids)), bi, bj, intact))
    assert isinstance(fl, Floes)
    assert fl.n_floes == 5
    np.testing.assert_array_equal(fl.sizes, [6, 4, 2, 1, 1])
    np.testing.assert_allclose(fl.areas, np.pi * np.array([6, 4, 2, 1, 1]))
    np.testing.assert_array_equal(fl.members(0), [20, 21, 22, 23, 24, 25])
    np.testing.assert_array_equal(fl.members(1), [10, 11, 12, 13])
    np.testing.assert_array_equal(fl.members(2), [30, 31])
    np.testing.assert_array_equal(fl.members(3), [32])  # tie of size 1 broken by smallest id
    np.testing.assert_array_equal(fl.members(4), [40])
    np.testing.assert_allclose(fl.centroids[0], [50.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(fl.centroids[1], [3.0, 0.0])
    np.testing.assert_allclose(fl.centroids[2], [101.0, 0.0])
    np.testing.assert_allclose(fl.centroids[4], [-50.0, 7.0])
    expected = [1] * 4 + [0] * 6 + [2, 2, 3, 4]
    np.testing.assert_array_equal(fl.labels, expected)


def test_area_weighted_centroid_with_unequal_radii():
    fl = find_floes_from_arrays([1, 2], [[0.0, 0.0], [3.0, 0.0]], [1.0, 2.0], [1], [2])
    assert fl.n_floes == 1
    np.testing.assert_allclose(fl.areas, [5 * np.pi])
    np.testing.assert_allclose(fl.centroids[0], [3.0 * 4 / 5, 0.0])


def test_no_bonds_every_grain_is_a_floe():
    sim = fake_sim([5, 3, 9], [[0, 0], [10, 0], [20, 0]], [1.0, 2.0, 1.0])
    fl = find_floes(sim)
    assert fl.n_floes == 3
    np.testing.assert_array_equal(fl.solidity, [1.0, 1.0, 1.0])
    np.testing.assert_array_equal(fl.sizes, [1, 1, 1])
    # ordered by grain id: 3, 5, 9 -> labels 0, 1, 2 (equal sizes, smallest id first)
    np.testing.assert_array_equal(fl.ids, [3, 5, 9])
    np.testing.assert_array_equal(fl.labels, [0, 1, 2])
    # bonds given as None or mappings work too
    sim2 = types.SimpleNamespace(
        grains={"id": [1, 2], "position": [[0, 0], [2, 0]], "radius": [1, 1]}, bonds=None
    )
    assert find_floes(sim2).n_floes == 2
    sim3 = {
        "grains": {"id": [1, 2], "position": [[0, 0], [2, 0]], "radius": [1, 1]},
        "bonds": {"i": [1], "j": [2], "intact": [True]},
    }
    assert find_floes(sim3).n_floes == 1


def test_labelling_is_deterministic_under_permutation():
    rng = np.random.default_rng(3)
    n = 60
    ids = np.arange(100, 100 + n)
    pos = rng.uniform(0, 100, (n, 2))
    bi = rng.choice(ids, 40)
    bj = rng.choice(ids, 40)
    ref = find_floes_from_arrays(ids, pos, np.ones(n), bi, bj)
    perm = rng.permutation(n)
    bperm = rng.permutation(40)
    other = find_floes_from_arrays(ids[perm], pos[perm], np.ones(n), bj[bperm], bi[bperm])
    np.testing.assert_array_equal(other.labels, ref.labels[perm])
    np.testing.assert_array_equal(other.sizes, ref.sizes)
    assert np.all(np.diff(ref.sizes) <= 0)
    for k in range(ref.n_floes):
        np.testing.assert_array_equal(other.members(k), ref.members(k))
    # within a run of equal sizes the smallest member ids increase
    first = np.array([ref.members(k)[0] for k in range(ref.n_floes)])
    same = ref.sizes[1:] == ref.sizes[:-1]
    assert np.all(first[1:][same] > first[:-1][same])


def test_sim_grains_are_read_in_id_order():
    sim = fake_sim([7, 2, 5], [[20, 0], [0, 0], [2, 0]], [1, 1, 1], [2], [5])
    fl = find_floes(sim)
    np.testing.assert_array_equal(fl.ids, [2, 5, 7])
    np.testing.assert_array_equal(fl.labels, [0, 0, 1])


# --------------------------------------------------------------------------------------------------
# solidity and hull areas
# --------------------------------------------------------------------------------------------------


def test_solidity_of_one_disk_is_exactly_one():
    fl = find_floes_from_arrays([0], [[3.0, 4.0]], [0.7], [], [])
    assert fl.solidity[0] == 1.0


def test_solidity_of_two_touching_equal_disks():
    r = 0.8
    fl = find_floes_from_arrays([0, 1], [[0.0, 0.0], [2 * r, 0.0]], [r, r], [0], [1])
    exact = 2 * np.pi * r**2 / (4 * r**2 + np.pi * r**2)
    assert fl.solidity[0] == pytest.approx(exact, rel=1e-12)


def test_hull_area_matches_equal_radius_formula_and_brackets():
    # equal radii: hull area = polygon area + perimeter * r + pi r^2 (Steiner)
    pos = hex_cluster(3)
    r = 1.0
    from scipy.spatial import ConvexHull

    h = ConvexHull(pos)
    v = pos[h.vertices]
    perimeter = np.sum(np.linalg.norm(v - np.roll(v, 1, axis=0), axis=1))
    assert disk_hull_area(pos, np.full(len(pos), r)) == pytest.approx(
        h.volume + perimeter * r + np.pi * r**2, rel=1e-12
    )
    # radii perturbed by 1e-9 take the general (arc-and-tangent wrapping) path: same area
    rng = np.random.default_rng(7)
    wobbly = r * (1 + 1e-9 * rng.random(len(pos)))
    assert disk_hull_area(pos, wobbly) == pytest.approx(
        h.volume + perimeter * r + np.pi * r**2, rel=1e-8
    )
    # unequal radii: the exact area lies between the hulls of inscribed and circumscribed k-gons
    k = 2048
    t = (np.arange(k) + 0.5) * 2 * np.pi / k
    u = np.stack([np.cos(t), np.sin(t)], axis=1)
    grid = np.stack(np.meshgrid(np.arange(5.0), np.arange(4.0)), axis=-1).reshape(-1, 2) * 3
    cases = [(grid, np.where(np.arange(20) % 2 == 0, 1.0, 1.5))]  # exact ties in the wrapping
    for _ in range(20):
        n = int(rng.integers(3, 40))
        cases.append((rng.normal(size=(n, 2)) * 5, rng.uniform(0.2, 3.0, n)))
    for c, rad in cases:
        a = disk_hull_area(c, rad)
        inner = ConvexHull((c[:, None] + rad[:, None, None] * u).reshape(-1, 2)).volume
        outer = ConvexHull(
            (c[:, None] + rad[:, None, None] * u / np.cos(np.pi / k)).reshape(-1, 2)
        ).volume
        assert inner * (1 - 1e-12) <= a <= outer * (1 + 1e-12)
        assert (outer - inner) / a < 1e-5


def test_hull_area_two_unequal_disks_and_contained_disk():
    # two disks r1 = 2, r2 = 1, centres d = 3 apart: L (r1 + r2) + sectors
    d, r1, r2 = 3.0, 2.0, 1.0
    beta = np.arcsin((r1 - r2) / d)
    tangent = np.sqrt(d**2 - (r1 - r2) ** 2)
    exact = (
        tangent * (r1 + r2) + 0.5 * r1**2 * (np.pi + 2 * beta) + 0.5 * r2**2 * (np.pi - 2 * beta)
    )
    assert disk_hull_area([[0, 0], [d, 0]], [r1, r2]) == pytest.approx(exact, rel=1e-12)
    # a third disk inside the first changes nothing; collinear equal disks: a stadium
    assert disk_hull_area([[0, 0], [d, 0], [0.5, 0.2]], [r1, r2, 0.5]) == pytest.approx(
        exact, rel=1e-12
    )
    assert disk_hull_area([[0, 0], [2, 0], [4, 0], [6, 0]], [1, 1, 1, 1]) == pytest.approx(
        12 + np.pi, rel=1e-12
    )


def test_solidity_compact_hex_cluster_and_l_shape():
    pos = hex_cluster(2)  # 19 touching disks
    i, j = touching_bonds(pos)
    fl = find_floes_from_arrays(np.arange(len(pos)), pos, np.ones(len(pos)), i, j)
    assert fl.n_floes == 1
    assert 0.8 < fl.solidity[0] < 1.0
    # L-shaped chain: 5 disks along x, 4 more up from the end
    lpos = np.array([(2.0 * k, 0.0) for k in range(5)] + [(8.0, 2.0 * k) for k in range(1, 5)])
    n = len(lpos)
    lfl = find_floes_from_arrays(np.arange(n), lpos, np.ones(n), np.arange(n - 1), np.arange(1, n))
    assert lfl.solidity[0] < 0.6
    assert lfl.solidity[0] < fl.solidity[0]
    # hull of the L: right triangle with legs 8 grown by r = 1 (Steiner formula)
    hull = 0.5 * 8 * 8 + (16 + 8 * np.sqrt(2)) + np.pi
    assert lfl.solidity[0] == pytest.approx(n * np.pi / hull, rel=1e-12)


# --------------------------------------------------------------------------------------------------
# periodic boxes
# --------------------------------------------------------------------------------------------------


def test_floe_crossing_periodic_boundary_matches_shifted_floe():
    box = types.SimpleNamespace(
        lo=np.array([0.0, 0.0]), hi=np.array([20.0, 15.0]), periodic=(True, True)
    )
    lpos = np.array([(2.0 * k, 0.0) for k in range(4)] + [(6.0, 2.0 * k) for k in range(1, 3)])
    n = len(lpos)
    bi, bj = np.arange(n - 1), np.arange(1, n)
    inside = lpos + np.array([5.0, 5.0])
    ref = find_floes(fake_sim(np.arange(n), inside, np.ones(n), bi, bj, box=box))
    # shift so that the floe straddles both periodic boundaries, then wrap into the box
    shift = np.array([12.0, 9.0])
    wrapped = np.mod(inside + shift, [20.0, 15.0])
    assert np.ptp(wrapped[:, 0]) > 10  # really split across the x boundary
    crossed = find_floes(fake_sim(np.arange(n), wrapped, np.ones(n), bi, bj, box=box))
    assert crossed.n_floes == 1
    assert crossed.solidity[0] == pytest.approx(ref.solidity[0], rel=1e-12)
    expected = np.mod(ref.centroids[0] + shift, [20.0, 15.0])
    np.testing.assert_allclose(crossed.centroids[0], expected, atol=1e-9)
    assert np.all(crossed.centroids[0] >= 0) and np.all(crossed.centroids[0] < [20.0, 15.0])
    # without the box the split floe looks elongated: a different (smaller) solidity
    loose = find_floes_from_arrays(np.arange(n), wrapped, np.ones(n), bi, bj)
    assert loose.solidity[0] < 0.5 * ref.solidity[0]
    # mapping form of the box, one periodic axis only
    box_x = {"lo": [0.0, 0.0], "hi": [20.0, 15.0], "periodic": [True, False]}
    xpos = np.mod(inside + np.array([12.0, 0.0]), [20.0, 1e9])
    only_x = find_floes_from_arrays(np.arange(n), xpos, np.ones(n), bi, bj, box=box_x)
    assert only_x.solidity[0] == pytest.approx(ref.solidity[0], rel=1e-12)


def test_long_chain_across_periodic_boundary_unwraps():
    # a 200-grain chain whose upper part crosses the y boundary; unwrapping walks the whole chain
    n = 200
    box = {"lo": [-5.0, -5.0], "hi": [5.0, 5.0], "periodic": True}
    x = -3.0 + 0.02 * np.arange(n)  # spans 4 m, crosses nothing
    y = 4.0 + 0.01 * np.arange(n)  # crosses the y boundary at 5
    pos = np.stack([x, y], axis=1)
    wrapped = pos.copy()
    wrapped[:, 1] = -5.0 + np.mod(pos[:, 1] + 5.0, 10.0)
    fl = find_floes_from_arrays(
        np.arange(n), wrapped, np.full(n, 0.01), np.arange(n - 1), np.arange(1, n), box=box
    )
    ref = find_floes_from_arrays(
        np.arange(n), pos, np.full(n, 0.01), np.arange(n - 1), np.arange(1, n)
    )
    assert fl.solidity[0] == pytest.approx(ref.solidity[0], rel=1e-10)
    c = ref.centroids[0].copy()
    c[1] = -5.0 + np.mod(c[1] + 5.0, 10.0)
    np.testing.assert_allclose(fl.centroids[0], c, atol=1e-9)
    np.testing.assert_allclose(fl.positions(0), pos, atol=1e-9)


# --------------------------------------------------------------------------------------------------
# bad input
# --------------------------------------------------------------------------------------------------


def test_bad_input_raises_parameter_error():
    pos = [[0.0, 0.0], [2.0, 0.0]]
    with pytest.raises(ParameterError, match="radius"):
        find_floes_from_arrays([0, 1], pos, [1.0, 0.0], [0], [1])
    with pytest.raises(ParameterError, match="position"):
        find_floes_from_arrays([0, 1, 2], pos, [1.0, 1.0, 1.0], [], [])
    with pytest.raises(ParameterError, match="bond_j"):
        find_floes_from_arrays([0, 1], pos, [1.0, 1.0], [0], [7])
    with pytest.raises(ParameterError, match="bond_j"):
        find_floes_from_arrays([0, 1], pos, [1.0, 1.0], [0, 1], [1])
    with pytest.raises(ParameterError, match="intact"):
        find_floes_from_arrays([0, 1], pos, [1.0, 1.0], [0], [1], intact=[True, False])
    with pytest.raises(ParameterError, match="ids"):
        find_floes_from_arrays([0, 0], pos, [1.0, 1.0], [], [])
    with pytest.raises(ParameterError, match="box"):
        find_floes_from_arrays(
            [0, 1], pos, [1.0, 1.0], [], [], box={"lo": [0, 0], "hi": [0, 5], "periodic": True}
        )
    fl = find_floes_from_arrays([0, 1], pos, [1.0, 1.0], [0], [1])
    with pytest.raises(ParameterError, match="k"):
        fl.members(1)
    assert issubclass(ParameterError, ValueError)


# --------------------------------------------------------------------------------------------------
# floe-size distributions
# --------------------------------------------------------------------------------------------------


def test_rank_order():
    values, rank = rank_order([3, 10, 1, 10, 4])
    np.testing.assert_array_equal(values, [10, 10, 4, 3, 1])
    np.testing.assert_array_equal(rank, [1, 2, 3, 4, 5])
    fl = find_floes_from_arrays(
        [0, 1, 2, 3], [[0, 0], [2, 0], [9, 9], [20, 0]], [1, 1, 2, 1], [0], [1]
    )
    areas, r = rank_order(fl.areas)
    np.testing.assert_allclose(areas, np.pi * np.array([4, 2, 1]))
    assert r[-1] == fl.n_floes


def test_histogram_log_bins_density():
    rng = np.random.default_rng(1)
    x = (1 - rng.random(5000)) ** (-1 / 1.5)
    h = histogram(x, bins="log", n_bins=12)
    density, edges = h
    assert len(edges) == 13 and len(density) == 12
    ratios = edges[1:] / edges[:-1]
    np.testing.assert_allclose(ratios, ratios[0])  # log spacing
    assert edges[0] == x.min() and edges[-1] == x.max()
    assert np.sum(density * h.widths) == pytest.approx(1.0)
    np.testing.assert_allclose(h.centers, np.sqrt(edges[1:] * edges[:-1]))
    # density follows x^-2.5 in the well-sampled bins
    good = density * h.widths * len(x) > 50
    slope = np.polyfit(np.log(h.centers[good]), np.log(density[good]), 1)[0]
    assert slope == pytest.approx(-2.5, abs=0.2)
    counts = histogram([1, 2, 2, 3], bins=[0.5, 1.5, 2.5, 3.5], normalized=False).density
    np.testing.assert_allclose(counts, [1, 2, 1])
    with pytest.raises(ParameterError, match="values"):
        histogram([0.0, 1.0], bins="log")
    with pytest.raises(ParameterError, match="n_bins"):
        histogram([1.0, 2.0], n_bins=0)


def test_power_law_fit_continuous_pareto():
    rng = np.random.default_rng(2024)
    alpha, x0 = 2.5, 3.0
    x = x0 * (1 - rng.random(4000)) ** (-1 / (alpha - 1))
    fit = power_law_fit(x, xmin=x0)
    assert isinstance(fit, PowerLawFit)
    assert fit.n_tail == 4000 and fit.xmin == x0 and not fit.discrete
    assert fit.sigma == pytest.approx((fit.alpha - 1) / np.sqrt(4000))
    assert abs(fit.alpha - alpha) < 3 * fit.sigma
    assert fit.ks < 0.03
    # xmin chosen by KS, with a non-power-law body below x0 that must be excluded
    body = rng.uniform(0.1, x0, 3000)
    auto = power_law_fit(np.concatenate([body, x]))
    assert 0.95 * x0 <= auto.xmin < 3 * x0  # the uniform body is cut off
    assert abs(auto.alpha - alpha) < 3 * auto.sigma


def test_power_law_fit_discrete():
    rng = np.random.default_rng(11)
    alpha = 2.5
    # rounded continuous power law (Clauset et al. 2009, App. D) for xmin = 10: the approximation
    x = np.floor((10 - 0.5) * (1 - rng.random(4000)) ** (-1 / (alpha - 1)) + 0.5)
    fit = power_law_fit(x, xmin=10, discrete=True)
    assert fit.discrete and fit.n_tail == 4000
    assert abs(fit.alpha - alpha) < 3 * fit.sigma
    # exact zeta law from xmin = 1 (scipy's zipf): the exact likelihood recovers alpha, the
    # approximation (valid for xmin >~ 6) does not
    from scipy import stats

    z = stats.zipf(alpha).rvs(4000, random_state=rng)
    exact = power_law_fit(z, xmin=1, discrete=True, exact=True)
    assert abs(exact.alpha - alpha) < 3 * exact.sigma
    approx = power_law_fit(z, xmin=1, discrete=True)
    assert abs(approx.alpha - alpha) > 5 * approx.sigma
    auto = power_law_fit(z, discrete=True, exact=True)
    assert abs(auto.alpha - alpha) < 3 * auto.sigma


def test_power_law_fit_bad_input():
    with pytest.raises(ParameterError, match="values"):
        power_law_fit([2.0])
    with pytest.raises(ParameterError, match="xmin"):
        power_law_fit([1.0, 2.0, 3.0], xmin=0.0)
    with pytest.raises(ParameterError, match="xmin"):
        power_law_fit([1.0, 2.0, 3.0], xmin=2.5)  # leaves one value
    with pytest.raises(ParameterError, match="values"):
        power_law_fit([1.5, 2.0, 3.0], discrete=True)


# --------------------------------------------------------------------------------------------------
# stresses
# --------------------------------------------------------------------------------------------------


def test_principal_stresses_of_known_tensors():
    sigma = np.array(
        [[[3.0, 4.0], [4.0, -3.0]], [[2.0, 0.0], [0.0, 2.0]], [[1e6, 0.0], [0.0, 0.0]]]
    )
    p = principal_stresses(sigma)
    np.testing.assert_allclose(p.mean, [0.0, 2.0, 5e5])
    np.testing.assert_allclose(p.max_shear, [5.0, 0.0, 5e5])
    np.testing.assert_allclose(p.sigma1, [5.0, 2.0, 1e6])
    # agree with the eigenvalues for a random symmetric tensor
    a = np.array([[1.3, -0.4], [-0.4, 0.2]])
    ev = np.linalg.eigvalsh(a)
    q = principal_stresses(a)
    assert float(q.sigma1) == pytest.approx(ev[1]) and float(q.sigma2) == pytest.approx(ev[0])
    with pytest.raises(ParameterError, match="sigma"):
        principal_stresses(np.zeros((3, 3)))


def test_volume_averaged_stress():
    sigma = np.stack([np.diag([1.0, 2.0]), np.diag([4.0, 8.0]), [[0.0, 3.0], [3.0, 0.0]]])
    r = np.array([1.0, 2.0, 1.0])
    h = np.array([1.0, 0.5, 2.0])
    w = np.pi * r**2 * h  # pi * [1, 2, 2]
    expected = np.einsum("i,ijk->jk", w, sigma) / w.sum()
    np.testing.assert_allclose(volume_averaged_stress(sigma, r, h), expected)
    np.testing.assert_allclose(expected, [[9 / 5, 6 / 5], [6 / 5, 18 / 5]])
    np.testing.assert_allclose(volume_averaged_stress(sigma, 1.0, 1.0), sigma.mean(axis=0))
    with pytest.raises(ParameterError, match="radius"):
        volume_averaged_stress(sigma, [1.0, 1.0], 1.0)
    with pytest.raises(ParameterError, match="thickness"):
        volume_averaged_stress(sigma, r, [1.0, 0.0, 1.0])
