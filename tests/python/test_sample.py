"""Tests of floes.sample: dense packings, lattices and area fractions."""

import math

import numpy as np
import pytest
from scipy import stats
from scipy.spatial import cKDTree

from floes import sample
from floes.errors import ParameterError

# A broken construction shows as the module's round-off safety net (a RuntimeWarning)
# or as a numpy floating-point warning: both fail the tests.
pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")

R50 = (50.0, 150.0)  # Table 1 radii [m]
BOX = (8000.0, 8000.0)  # ~1 550 grains of R50


# ----------------------------------------------------------------------------- helpers
def pair_gaps(pos, rad, size, periodic, reach=0.0):
    """All pairs within 2 r_max + reach [m], periodic images included.

    Independent of the module's own check: periodic images are made explicitly (the
    3 x 3 tiling of the box) and searched with a plain cKDTree. Each pair appears once:
    the disk with the smaller id is the one inside the box.

    Returns:
        tuple: ids i < j (M,), gaps d - r_i - r_j (M,) [m], centre of i and centre of
        the image of j that i touches, (M, 2) each [m].
    """
    shifts = [(sx * size[0], sy * size[1])  # the box itself first
              for sx in ((0, -1, 1) if periodic[0] else (0,))
              for sy in ((0, -1, 1) if periodic[1] else (0,))]
    n = len(rad)
    pts = np.vstack([pos + np.array(s) for s in shifts])
    ids = np.tile(np.arange(n), len(shifts))
    radii = np.tile(rad, len(shifts))
    pairs = cKDTree(pts).query_pairs(2.0 * rad.max() * (1.0 + 1e-9) + reach,
                                     output_type="ndarray")
    p, q = pairs[:, 0], pairs[:, 1]
    swap = ids[p] > ids[q]
    p, q = np.where(swap, q, p), np.where(swap, p, q)
    keep = (p < n) & (ids[p] != ids[q])
    p, q = p[keep], q[keep]
    gap = np.hypot(*(pts[q] - pts[p]).T) - radii[p] - radii[q]
    return ids[p], ids[q], gap, pts[p], pts[q]


def assert_no_overlap(pos, rad, size, periodic):
    _, _, gap, _, _ = pair_gaps(pos, rad, size, periodic)
    assert len(gap) > len(rad), "too few neighbouring pairs for a dense packing"
    assert gap.min() > 0.0, f"overlap: smallest gap {gap.min():.3g} m"


def assert_inside(pos, rad, size, periodic, origin):
    for ax in (0, 1):
        lo, hi = origin[ax], origin[ax] + size[ax]
        if periodic[ax]:
            assert np.all(pos[:, ax] >= lo) and np.all(pos[:, ax] < hi)
        else:
            assert np.all(pos[:, ax] - rad >= lo), "a disk crosses the low edge"
            assert np.all(pos[:, ax] + rad <= hi), "a disk crosses the high edge"


@pytest.fixture(scope="module")
def table1():
    """~1 550 grains, radii uniform in [50, 150] m."""
    return sample.dense_packing(BOX, R50, seed=1)


@pytest.fixture(scope="module")
def table2():
    """~2 000 grains, radii uniform in [12.5, 37.5] m."""
    return sample.dense_packing((2250.0, 2250.0), (12.5, 37.5), seed=3)


# ------------------------------------------------------------------------ dense packing
def test_shapes_and_types(table1):
    pos, rad = table1
    assert pos.dtype == np.float64 and rad.dtype == np.float64
    assert pos.ndim == 2 and pos.shape[1] == 2 and rad.shape == (pos.shape[0],)
    assert 1400 < len(rad) < 1700


def test_no_overlap_bounded(table1, table2):
    assert_no_overlap(*table1, BOX, (False, False))
    assert_no_overlap(*table2, (2250.0, 2250.0), (False, False))


@pytest.mark.parametrize("periodic", [(True, False), (False, True), (True, True)])
def test_no_overlap_and_inside_periodic(periodic):
    size, origin = (4000.0, 3000.0), (-1234.5, 5.0e4)
    pos, rad = sample.dense_packing(size, R50, seed=7, periodic=periodic, origin=origin)
    assert_inside(pos, rad, size, periodic, origin)
    assert_no_overlap(pos - np.array(origin), rad, size, periodic)
    # some disks do cross each periodic edge (else periodicity was not used)
    for ax in (0, 1):
        if periodic[ax]:
            rel = pos[:, ax] - origin[ax]
            assert np.any((rel < rad) | (rel + rad > size[ax]))
    assert sample.area_fraction(pos, rad, size) >= 0.80


def test_inside_box_with_origin():
    origin = (1.0e5, -2.5e3)
    size = (3000.0, 2000.0)
    pos, rad = sample.dense_packing(size, R50, seed=2, origin=origin)
    assert_inside(pos, rad, size, (False, False), origin)
    # the packing reaches the edges: disks touch the left, right and bottom edges
    assert np.isclose((pos[:, 0] - rad).min(), origin[0], atol=1e-6)
    assert np.isclose((pos[:, 1] - rad).min(), origin[1], atol=1e-6)
    assert np.isclose((pos[:, 0] + rad).max(), origin[0] + size[0], atol=1e-6)


def test_radii_within_range(table1, table2):
    for (_, rad), (lo, hi) in ((table1, R50), (table2, (12.5, 37.5))):
        assert rad.min() >= lo and rad.max() <= hi
        # both ends of the range are used
        assert rad.min() < lo + 0.02 * (hi - lo) and rad.max() > hi - 0.02 * (hi - lo)


def test_area_fraction_at_least_080(table1, table2):
    phi1 = sample.area_fraction(*table1, BOX)
    phi2 = sample.area_fraction(*table2, (2250.0, 2250.0))
    assert phi1 >= 0.80, phi1
    assert phi2 >= 0.80, phi2


def test_uniform_distribution(table1):
    _, rad = table1
    ks = stats.kstest(rad, stats.uniform(loc=50.0, scale=100.0).cdf)
    assert ks.pvalue > 1e-3, ks
    assert abs(rad.mean() - 100.0) < 3.0
    assert np.allclose(np.quantile(rad, [0.25, 0.5, 0.75]), [75.0, 100.0, 125.0], atol=5.0)


def powerlaw_cdf(r, a, b, alpha):
    if alpha == 1.0:
        return np.log(r / a) / np.log(b / a)
    return (r ** (1.0 - alpha) - a ** (1.0 - alpha)) / (b ** (1.0 - alpha) - a ** (1.0 - alpha))


@pytest.mark.parametrize("alpha", [1.0, 2.5])
def test_powerlaw_distribution(alpha):
    a, b = 20.0, 100.0
    size = (3000.0, 3000.0)
    pos, rad = sample.dense_packing(size, (a, b), seed=5, distribution="powerlaw",
                                    exponent=alpha)
    assert rad.min() >= a and rad.max() <= b
    assert len(rad) > 500
    ks = stats.kstest(rad, lambda r: powerlaw_cdf(r, a, b, alpha))
    assert ks.pvalue > 1e-3, ks
    # and it is not the uniform distribution
    assert stats.kstest(rad, stats.uniform(loc=a, scale=b - a).cdf).pvalue < 1e-6
    assert_no_overlap(pos, rad, size, (False, False))
    assert sample.area_fraction(pos, rad, size) >= 0.80


def test_powerlaw_exponent_one_is_log_uniform():
    _, rad = sample.dense_packing((2000.0, 2000.0), (10.0, 40.0), seed=4,
                                  distribution="powerlaw", exponent=1.0)
    # log r is uniform on [log 10, log 40]: median at sqrt(10 * 40) = 20
    assert abs(np.median(rad) - 20.0) < 1.5


def test_reproducible_and_seed_dependent():
    kw = dict(size=(2500.0, 2000.0), radius=R50)
    p1, r1 = sample.dense_packing(seed=11, **kw)
    p2, r2 = sample.dense_packing(seed=11, **kw)
    p3, r3 = sample.dense_packing(seed=12, **kw)
    assert np.array_equal(p1, p2) and np.array_equal(r1, r2)
    assert len(r1) != len(r3) or not np.array_equal(r1, r3)
    assert not (len(p1) == len(p3) and np.array_equal(p1, p3))


def test_monodisperse():
    size = (1500.0, 1500.0)
    pos, rad = sample.dense_packing(size, (40.0, 40.0), seed=1)
    assert np.all(rad == 40.0)
    assert_no_overlap(pos, rad, size, (False, False))
    assert sample.area_fraction(pos, rad, size) > 0.80


def test_contact_network_is_bondable(table1):
    """Touching pairs (the bonds of a fully bonded sample) give ~4 per grain."""
    pos, rad = table1
    _, _, gap, _, _ = pair_gaps(pos, rad, BOX, (False, False))
    n = len(rad)
    touching = 2.0 * np.sum(gap < 1e-6 * R50[0]) / n
    within_1pc = 2.0 * np.sum(gap < 0.01 * R50[0]) / n
    assert 3.7 < touching <= within_1pc < 4.6, (touching, within_1pc)
    # touching pairs keep the tiny construction clearance only
    assert np.all(gap[gap < 1e-6 * R50[0]] < 1e-6)


@pytest.mark.parametrize("periodic,axis", [((True, False), 0), ((False, True), 1)])
def test_periodic_edge_is_not_a_seam(periodic, axis):
    """About as many touching pairs cross the periodic edge as cross the box middle."""
    size = (6000.0, 6000.0)
    pos, rad = sample.dense_packing(size, R50, seed=9, periodic=periodic)
    _, _, gap, pi, pj = pair_gaps(pos, rad, size, periodic)
    touch = gap < 0.01 * R50[0]
    lo = np.minimum(pi[:, axis], pj[:, axis])[touch]
    hi = np.maximum(pi[:, axis], pj[:, axis])[touch]
    across_edge = np.sum((lo < 0.0) | (hi > size[axis]))
    across_mid = np.sum((lo < size[axis] / 2) & (hi > size[axis] / 2))
    assert across_mid > 20
    assert across_edge > 0.6 * across_mid, (across_edge, across_mid)


def test_doubly_periodic_seam_keeps_contacts():
    """Both axes periodic: the front closes onto its first row along y = 0; the
    closing disks are placed against that row, so the seam keeps > 25 % of the touching
    pairs that cross a line in the bulk (about 40 % measured)."""
    size = (6000.0, 6000.0)
    periodic = (True, True)
    pos, rad = sample.dense_packing(size, R50, seed=9, periodic=periodic)
    _, _, gap, pi, pj = pair_gaps(pos, rad, size, periodic)
    touch = gap < 0.01 * R50[0]
    lo = np.minimum(pi[:, 1], pj[:, 1])[touch]
    hi = np.maximum(pi[:, 1], pj[:, 1])[touch]
    across_seam = np.sum((lo < 0.0) | (hi > size[1]))
    across_bulk = np.mean([np.sum((lo < y) & (hi > y)) for y in (1500.0, 3000.0, 4500.0)])
    assert across_seam > 0.25 * across_bulk, (across_seam, across_bulk)


# --------------------------------------------------------------------------- bad input
BAD = [
    (dict(radius=(-1.0, 150.0)), "radius", "r_min = -1 m"),
    (dict(radius=(0.0, 150.0)), "radius", "0 < r_min"),
    (dict(radius=(150.0, 50.0)), "radius", "r_max = 50 m"),
    (dict(radius=(50.0, float("nan"))), "radius", "finite"),
    (dict(radius=50.0), "radius", "two numbers"),
    (dict(size=(200.0, 8000.0)), "size", "Lx = 200 m"),
    (dict(size=(8000.0, -1.0)), "size", "Ly = -1 m"),
    (dict(size=(1000.0, 8000.0), periodic=(True, False)), "size", "8 r_max"),
    (dict(size=(8000.0, float("inf"))), "size", "finite"),
    (dict(distribution="gaussian"), "distribution", "'uniform' or 'powerlaw'"),
    (dict(distribution="uniform", exponent=2.0), "exponent", "exponent=None"),
    (dict(distribution="powerlaw"), "exponent", "> 0"),
    (dict(distribution="powerlaw", exponent=0.0), "exponent", "0 < exponent"),
    (dict(distribution="powerlaw", exponent=-2.0), "exponent", "0 < exponent"),
    (dict(periodic=(True,)), "periodic", "two booleans"),
    (dict(periodic=("x", "y")), "periodic", "two booleans"),
    (dict(seed=-3), "seed", "integer >= 0"),
    (dict(seed=1.5), "seed", "integer >= 0"),
    (dict(origin=(0.0, float("nan"))), "origin", "finite"),
]


@pytest.mark.parametrize("kwargs,name,text", BAD, ids=[f"{b[1]}-{i}" for i, b in enumerate(BAD)])
def test_bad_input_raises_parameter_error(kwargs, name, text):
    args = dict(size=BOX, radius=R50)
    args.update(kwargs)
    with pytest.raises(ParameterError) as err:
        sample.dense_packing(**args)
    msg = str(err.value)
    assert isinstance(err.value, ValueError)
    assert msg.startswith(name + ":"), msg
    assert text in msg, msg
    assert "not allowed" in msg


# -------------------------------------------------------------------- triangular lattice
def test_triangular_lattice_geometry():
    r, g = 10.0, 0.5
    size, origin = (205.0, 180.0), (3.0, -7.0)
    pos, rad = sample.triangular_lattice(size, r, gap=g, origin=origin)
    assert np.all(rad == r)
    assert_inside(pos, rad, size, (False, False), origin)
    i, j, gap, _, _ = pair_gaps(pos - np.array(origin), rad, size, (False, False), reach=2 * g)
    assert np.allclose(gap.min(), g) and gap.min() > 0.0
    # interior disks have 6 neighbours at distance 2 r + g
    nbrs = np.bincount(np.concatenate((i, j))[np.tile(np.isclose(gap, g), 2)],
                       minlength=len(rad))
    assert nbrs.max() == 6
    a = 2 * r + g
    n_rows = int((size[1] - 2 * r) / (a * math.sqrt(3) / 2)) + 1
    assert len(np.unique(np.round(pos[:, 1], 6))) == n_rows
    assert np.isclose(pos[0, 0] - r, origin[0]) and np.isclose(pos[0, 1] - r, origin[1])


def test_triangular_lattice_touching_area_fraction():
    size = (2000.0, 2000.0)
    pos, rad = sample.triangular_lattice(size, 5.0)
    # hexagonal packing: pi / (2 sqrt 3) = 0.9069 less the edge losses
    assert 0.88 < sample.area_fraction(pos, rad, size) < math.pi / (2 * math.sqrt(3))
    _, _, gap, _, _ = pair_gaps(pos, rad, size, (False, False))
    assert np.abs(gap).min() < 1e-9 and gap.min() > -1e-9


@pytest.mark.parametrize("kwargs,name", [
    (dict(radius=0.0), "radius"),
    (dict(radius=-2.0), "radius"),
    (dict(gap=-0.1), "gap"),
    (dict(size=(15.0, 100.0)), "size"),
    (dict(size=(100.0,)), "size"),
])
def test_triangular_lattice_bad_input(kwargs, name):
    args = dict(size=(100.0, 100.0), radius=10.0)
    args.update(kwargs)
    with pytest.raises(ParameterError, match=f"^{name}:"):
        sample.triangular_lattice(**args)


# ------------------------------------------------------------------------ area fraction
def test_area_fraction_values():
    pos = np.array([[1.0, 1.0], [3.0, 3.0]])
    rad = np.array([1.0, 0.5])
    assert sample.area_fraction(pos, rad, (4.0, 5.0)) == pytest.approx(math.pi * 1.25 / 20.0)
    assert sample.area_fraction(np.empty((0, 2)), np.empty(0), (1.0, 1.0)) == 0.0
    with pytest.raises(ParameterError, match="^size:"):
        sample.area_fraction(pos, rad, (0.0, 1.0))
    with pytest.raises(ParameterError, match="^pos:"):
        sample.area_fraction(pos[:1], rad, (1.0, 1.0))
