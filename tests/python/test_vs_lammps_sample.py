"""The generator of the floes-against-LAMMPS benchmark (benchmarks/vs_lammps/sample.py), without LAMMPS:
the data file it writes describes the sample floes runs (grains, masses, bonds, bands, box) and the
bond coefficients are the parallel bond's (docs/model.md §1, Eqs. 11-13) computed by hand."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import floes
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """One folder for the packings of the module (dense_packing takes a second)."""
    return tmp_path_factory.mktemp("packings")


@pytest.fixture(scope="module")
def S():
    spec = importlib.util.spec_from_file_location(
        "vs_lammps_sample", ROOT / "benchmarks" / "vs_lammps" / "sample.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # its dataclass looks its module up
    spec.loader.exec_module(mod)
    yield mod
    del sys.modules[spec.name]


def read_data(path: Path) -> dict:
    """The header counts, box and sections of a LAMMPS data file, as the file says them."""
    lines = path.read_text().splitlines()
    out: dict = {"sections": {}}
    k = 1
    while k < len(lines) and not lines[k].strip()[:1].isalpha():
        words = lines[k].split()
        if len(words) >= 2 and words[-1] in ("atoms", "bonds"):
            out[words[-1]] = int(words[0])
        elif words[-2:] == ["atom", "types"] or words[-2:] == ["bond", "types"]:
            out[" ".join(words[1:])] = int(words[0])
        elif len(words) == 4 and words[2].endswith("lo"):
            out[words[2][0]] = (float(words[0]), float(words[1]))
        k += 1
    name = None
    for line in lines[k:]:
        if line.strip() and line.strip()[0].isalpha():
            name = line.split("#")[0].strip()
            out["sections"][name] = []
        elif line.strip():
            out["sections"][name].append([float(w) for w in line.split()])
    out["sections"] = {key: np.array(v) for key, v in out["sections"].items()}
    return out


def test_data_file_is_the_floes_sample(S, cache, tmp_path):
    s = S.bonded(side=700.0, cache=cache, strain_rate=1e-5)
    S.write_lammps_data(s, tmp_path / "s.data", bins=0)
    d = read_data(tmp_path / "s.data")
    sim = S.build_floes(s)
    assert d["atoms"] == s.n_grains == sim.n_grains > 100
    assert d["bonds"] == s.n_bonds == sim.bond_count() > 100
    atoms = d["sections"]["Atoms"]
    ids = atoms[:, 0].astype(int)
    assert sorted(ids) == list(range(1, s.n_grains + 1))
    # LAMMPS's bpm/sphere mass: density * (4/3) pi (diameter/2)^3, also in 2-D
    lammps_mass = atoms[:, 4] * 4.0 / 3.0 * math.pi * (atoms[:, 3] / 2) ** 3
    order = np.argsort(sim.grains.id)
    floes_mass = sim.grains.mass[order]
    np.testing.assert_allclose(lammps_mass[np.argsort(ids)], floes_mass, rtol=1e-12)
    # the disk's mass pi rho h r^2 with h = 1.5 m, rho = 910
    np.testing.assert_allclose(floes_mass, math.pi * 910.0 * 1.5 * s.radius**2, rtol=1e-12)
    # every disk inside the box
    r = atoms[:, 3] / 2
    for axis, col in (("x", 5), ("y", 6)):
        lo, hi = d[axis]
        assert np.all(atoms[:, col] - r > lo) and np.all(atoms[:, col] + r < hi)
    # bands: held at rest (type 2) at the bottom, driven down (type 3) at the top
    vel = d["sections"]["Velocities"]
    types = atoms[:, 2].astype(int)
    assert set(types) == {1, 2, 3}
    assert np.all(vel[types == 2, 1:3] == 0.0)
    np.testing.assert_allclose(vel[types == 3, 2], -700.0 * 1e-5)
    assert atoms[types == 2, 6].max() < atoms[types == 3, 6].min()
    # bonds join existing atoms, one type per bond with bins = 0
    bonds = d["sections"]["Bonds"].astype(int)
    assert bonds[:, 2:].min() >= 1 and bonds[:, 2:].max() <= s.n_grains
    assert len(set(bonds[:, 1])) == s.n_bonds


@pytest.mark.parametrize("max_gap", [0.36 * 12.5, 12.5])
def test_bond_pairs_are_floes_bonding_rule(S, cache, max_gap):
    """The generator's pairs are the ones floes's bond_neighbours makes on the same disks."""
    s = S.bonded(side=700.0, cache=cache)
    sim = floes.Simulation(dt=5e-4, seed=1)
    sim.add_grains(position=s.position, radius=s.radius, thickness=1.5, material=floes.Material())
    sim.bond_neighbours(max_gap=max_gap, bond_type=floes.BondType(**S.TABLE2_BOND))
    b = sim.bonds
    theirs = sorted(zip(np.minimum(b.i, b.j).tolist(), np.maximum(b.i, b.j).tolist()))
    i, j = S.bond_pairs(s.position, s.radius, max_gap)
    assert theirs == sorted(zip(i.tolist(), j.tolist()))
    if max_gap == 0.36 * 12.5:
        assert theirs == sorted(zip(s.bond_i.tolist(), s.bond_j.tolist()))


def test_bond_coefficients_by_hand(S, tmp_path):
    """Table 2 bond between r = 20 m and r = 30 m (λ_R = 1, λ_b = 0.4, h = 0.5 m, E_b = 9 GPa,
    λ_ns = 2, σ_t = τ = 50 kPa): R = 20 m, b = 20 m, S = 20 m², k_n = 4.5e8 Pa/m,
    I_z = 2 h R³/3 = 8000/3 m⁴, I_x = h³ R/6 = 5/12 m⁴."""
    s = S.pair(radius=(20.0, 30.0), gap=1.0, bond=dict(S.TABLE2_BOND))
    S.write_lammps_data(s, tmp_path / "p.data", bins=0)
    words = S.coeff_file(tmp_path / "p.data").read_text().split()
    assert words[:2] == ["bond_coeff", "1"]
    kr, ks, kt, kb, fcr, fcs, tct, tcb, *damping = map(float, words[2:])
    iz, ix = 8000.0 / 3.0, 5.0 / 12.0
    assert kr == pytest.approx(9e9, rel=1e-12)  # k_n S
    assert ks == pytest.approx(4.5e9, rel=1e-12)  # k_t S
    assert kb == pytest.approx(4.5e8 * iz, rel=1e-12)  # k_n I_z
    assert kt == pytest.approx(2.25e8 * (ix + iz), rel=1e-12)  # k_t J
    assert fcr == pytest.approx(5e4 * 20.0, rel=1e-12)  # σ_t S
    assert fcs == pytest.approx(5e4 * 20.0, rel=1e-12)  # τ S
    assert tcb == pytest.approx(5e4 * iz / 20.0, rel=1e-12)  # σ_t I_z / R
    assert tct == pytest.approx(5e4 * (ix + iz) / 20.0, rel=1e-12)  # τ J / R
    assert damping == [0.0] * 4
    # the hertz law's tangential damping over normal damping, 2 sqrt(G*/E*), ν = 0.33
    assert S.hertz_tangential_damping_ratio(S.ICE) == pytest.approx(0.895765, rel=1e-5)


def test_bond_types_keep_each_bins_total_stiffness(S, cache):
    """Binned LAMMPS types: each bond within the reported K_r error of its own value, and the
    total normal stiffness of the sample kept (a type's coefficients are its bonds' means)."""
    s = S.bonded(side=700.0, cache=cache)
    exact = S.lammps_bond_coefficients(s)["Kr"]
    types, table, err = S.lammps_bond_types(s, bins=8)
    assert 1 < len(table) < s.n_bonds
    kr = table[types - 1, 0]
    assert 0.0 < err < 0.2
    assert np.max(np.abs(kr / exact - 1)) == pytest.approx(err)
    assert kr.sum() == pytest.approx(exact.sum(), rel=1e-12)
