"""The paper's Sect. 8.1 regimes (examples/paper/sect81.py) on a small reduced sample.

Herman (2016), Sect. 8.1: a bonded sample under uniaxial compression, uniaxial tension or shear
builds up stress until an avalanche of bond breaking makes it fail; compression fails in one
event, shear in several; the compressive strength far exceeds the tensile one (sigma_c,max =
10 sigma_t,max, Table 1); grain-grain contacts carry no more than 2-3 % of the stress in the
reference compression. The test pins these regimes with the reference setting (elastic bonds
across a 2 cm gap, docs/validation.md), not the numbers of one sample: 400 grains, the paper's
4.08 bonds per grain, a faster ramp (T_run = 500 s) so that it runs in seconds.
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
N, T_RUN = 400, 500.0


def _load():
    spec = importlib.util.spec_from_file_location(
        "sect81", ROOT / "examples" / "paper" / "sect81.py"
    )
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("sect81", mod)
    spec.loader.exec_module(mod)
    return mod


sect81 = _load()

# the affine estimate of a bond's breaking strain: a bond of length b = lambda_b (r_i + r_j)
# along the load sees sigma = k_n du = E_b eps (r_i + r_j) / b = E_b eps / lambda_b
# (docs/model.md §1, Bonds), so under a uniform strain it breaks at eps* = lambda_b sigma_max / E_b
LAMBDA_B, E_B = 0.8, 6e9
EPS_COMPRESSION = LAMBDA_B * 1e6 / E_B  # 1.33e-4
EPS_TENSION = LAMBDA_B * 1e5 / E_B  # 1.33e-5


def _run(tmp_path_factory, mode: str, **kw) -> dict:
    s = dict(sect81.REFERENCE, mode=mode, grains=N, t_run=T_RUN, **kw)
    out = tmp_path_factory.mktemp(mode)
    until = mode == "shear"  # shear: on past the first failure, to see its later events
    t_end = 2.0 * sect81.time_at_strain(s, 6e-5) if until else None
    summary = sect81.run(s, out, quiet=True, figures=False, t_end=t_end, until_end=until)
    assert json.loads((out / "summary.json").read_text())["events"] == summary["events"]
    return summary


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    return {
        "compression": _run(tmp_path_factory, "compression"),
        "tension": _run(tmp_path_factory, "tension"),
        "shear": _run(tmp_path_factory, "shear"),
        "touching": _run(tmp_path_factory, "compression", gap=0.0),
    }


def test_sample_has_the_papers_bonds_per_grain(runs):
    for r in runs.values():
        assert r["bonds_per_grain"] == pytest.approx(2 * 15967 / 7829, abs=0.01)


def test_every_mode_fails_terminally(runs):
    """Build-up with isolated breaks only (under 2 % of the bonds broken when the stress passes half
    its peak), then an avalanche: the stress falls below half its peak with far more broken."""
    for mode in ("compression", "tension", "shear"):
        r = runs[mode]
        assert r["failure_time"] > r["peak_time"] > 0, mode
        assert r["broken_fraction_at_half_peak"] < 0.02, mode
        assert r["broken_fraction_end"] > 5 * r["broken_fraction_at_half_peak"] + 0.05, mode


def test_compression_is_much_stronger_than_tension(runs):
    # Table 1: sigma_c,max = 10 sigma_t,max; the sample's ratio must stay well above 1
    assert runs["compression"]["peak_stress"] > 3.0 * runs["tension"]["peak_stress"]


def test_compression_one_event_shear_several(runs):
    assert runs["compression"]["events"] == 1
    assert runs["shear"]["events"] >= 2


def test_peak_strain_below_the_affine_breaking_strain(runs):
    """Non-affine heterogeneity makes some bonds reach their strength before a uniformly strained
    bond along the load would, so the peak comes below eps*, but not by more than a factor 5."""
    for mode, eps in (("compression", EPS_COMPRESSION), ("tension", EPS_TENSION)):
        assert 0.2 * eps < runs[mode]["peak_strain"] < eps, mode


def test_contact_share_small_only_with_the_gap(runs):
    """The paper's "never exceeded 2-3 %": with the bonds made across a 2 cm gap the contacts carry
    almost nothing before the failure; with grains touching from the start they carry about half."""
    assert runs["compression"]["contact_share_at_peak"] < 0.05
    assert runs["touching"]["contact_share_at_peak"] > 0.3


def test_event_count_definition():
    """count_events on synthetic failure times: one burst, two bursts, scattered single breaks."""
    import numpy as np

    rng = np.random.default_rng(1)
    n = 1000
    one = 100.0 + 5.0 * rng.random(300)
    two = np.concatenate([one, 150.0 + 5.0 * rng.random(300)])
    scattered = 200.0 * rng.random(30)  # 3 % of the bonds, spread out: no event
    assert sect81.count_events(one, n, 100.0, 120.0) == 1
    assert sect81.count_events(two, n, 100.0, 200.0) == 2
    assert sect81.count_events(scattered, n, 100.0, 200.0) == 0
    assert sect81.count_events(np.concatenate([one, scattered]), n, 100.0, 200.0) == 1


STUDIES = sorted(
    p for p in (ROOT / "examples" / "paper").glob("sect81_*_*.toml") if "_case_" not in p.name
)


@pytest.mark.parametrize("path", STUDIES, ids=lambda p: p.stem)
def test_study_files_resolve(path, tmp_path):
    """Every Sect. 8.1 study file resolves to at least three valid points (docs/studies.md)."""
    pytest.importorskip("pandas")
    import floes

    points = floes.Study.from_toml(path).points(tmp_path)
    assert len(points) >= 3
    assert [p.error for p in points] == [None] * len(points)
    assert len({p.key for p in points}) == len(points)


@pytest.mark.parametrize("mode", ["compression", "tension", "shear"])
def test_study_metrics_read_the_mode_and_the_ramp(mode, tmp_path):
    """sect81_metrics recovers the mode, T_run and eps_e of a study base case from its output."""
    import floes

    spec = importlib.util.spec_from_file_location(
        "sect81_metrics", ROOT / "examples" / "paper" / "sect81_metrics.py"
    )
    metrics = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(metrics)
    case = floes.Case.from_toml(ROOT / "examples" / "paper" / f"sect81_case_{mode}.toml")
    sim = case.build()
    case.attach_outputs(sim, output=tmp_path / "out.h5")
    sim.run(steps=400)
    sim.close_outputs()
    traj = floes.load(tmp_path / "out.h5")
    s, section = metrics.settings_of(traj)
    assert s["mode"] == mode
    assert s["t_run"] == sect81.STUDY_T_RUN
    assert s["eps_e"] == pytest.approx(1e-4, rel=1e-9)
    assert s["eps0"] == 0.0
    side = float(traj.position[0][:, 0].max() - traj.position[0][:, 0].min())
    assert section == pytest.approx(1.5 * side, rel=0.1)
