"""Shared helpers of the physics tests: the golden files and an independent implementation of the
contact laws of docs/model.md §3 (tests/golden/make_golden.py, no floes import), and a fixture that
restores the OpenMP thread count."""

from __future__ import annotations

import importlib.util
import json
import os
from pathlib import Path

# On a shared, busy machine libgomp's default spin-waiting makes 2 threads 10-40x slower than 1
# (a descheduled thread holds up every barrier of the ~10 parallel loops per step). Sleeping waits
# keep the suite fast there; results do not depend on it (they are bitwise thread-independent).
# Set before floes._core (and libgomp) is loaded; an explicit setting is kept.
os.environ.setdefault("OMP_WAIT_POLICY", "passive")

import pytest

GOLDEN_DIR = Path(__file__).resolve().parents[1] / "golden"
LAWS = ("linear", "hertz-disk", "hertz")


def _load_reference():
    spec = importlib.util.spec_from_file_location("floes_golden_reference",
                                                  GOLDEN_DIR / "make_golden.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


reference = _load_reference()  # pair_material(a, b), coefficients(law, k, delta, R*, m*, h_c, pm)


def golden(law: str) -> dict:
    return json.loads((GOLDEN_DIR / f"{law}.json").read_text())


def material_dict(m) -> dict:
    return {"density": m.density, "young": m.young, "poisson": m.poisson, "friction": m.friction,
            "restitution": m.restitution}


@pytest.fixture
def restore_threads():
    import floes

    n = floes.get_num_threads()
    yield
    floes.set_num_threads(n)
