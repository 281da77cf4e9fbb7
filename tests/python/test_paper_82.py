"""The paper's Sect. 8.2 regimes (examples/paper/sect82.py) on a small reduced sample.

Herman (2016), Sect. 8.2: with a regular swell of a = 1.5 m, short waves (T < 23 s) leave hardly
any floe over 10 grains; long waves (T > 26 s) leave a few big floes that hold most of the grains;
the tilt variability of a grain falls with the size of its floe (Fig. 14a). The test pins these
regimes, not the numbers of one sample: ~400 grains, the paper's 4.89 bonds per grain.
"""

from __future__ import annotations

import importlib.util
import json
import math
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
N = 400


def _load():
    spec = importlib.util.spec_from_file_location(
        "sect82", ROOT / "examples" / "paper" / "sect82.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


sect82 = _load()


def _run(tmp_path_factory, period: float, *extra: str) -> dict:
    out = tmp_path_factory.mktemp(f"T{period:g}")
    args = [
        "--period",
        str(period),
        "--grains",
        str(N),
        "--out",
        str(out),
        "--no-figures",
        "--t-max",
        "150",
        *extra,
    ]
    summary = sect82.run(sect82.parser().parse_args(args))
    assert json.loads((out / "summary.json").read_text()) == json.loads(json.dumps(summary))
    return summary


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    return _run(tmp_path_factory, 20.0)


@pytest.fixture(scope="module")
def long(tmp_path_factory):
    return _run(tmp_path_factory, 30.0)


def test_sample_has_the_papers_bonds_per_grain(short):
    # 73 421 bonds for 30 000 grains: the pairs of smallest gap up to that count
    assert short["n_bonds"] == round(2 * 73421 / 30000 * short["n_grains"] / 2)
    assert 0.0 < short["max_gap_m"] < 12.5  # less than the smallest radius
    lx, ly = short["domain_m"]
    assert lx == pytest.approx(ly)  # a square by default


def test_short_waves_leave_no_big_floe(short):
    assert short["converged"]  # breaking stopped well before the cap
    assert short["largest_floe"] <= 10
    assert short["floes_over_10"] == 0
    assert short["broken_fraction"] > 0.75


def test_long_waves_leave_one_floe_with_most_grains(long):
    assert long["converged"]
    assert long["largest_fraction"] > 0.5
    assert long["largest3_fraction"] > 0.7
    assert long["broken_fraction"] < 0.4


def test_regimes_are_ordered(short, long):
    assert long["floe_count"] < short["floe_count"] / 3
    assert long["orders_of_magnitude"] > math.log10(N / 2) > short["orders_of_magnitude"]


def test_tilt_variability_falls_with_floe_size(long):
    # Fig. 14a: grains of big floes tilt less than lone grains (rank correlation < 0)
    assert long["std_omega1_size_spearman"] < -0.3
    assert long["std_omega1_median_1"] is not None  # some lone grains
    assert long["std_omega1_median_>100"] < 0.7 * long["std_omega1_median_1"]
    # the spectra: the largest floe's grains move at the wave frequency
    big = long["spectrum_omega1_large"]
    assert big["share_dominant_at_forcing"] > 0.9
