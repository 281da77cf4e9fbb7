"""Shared helpers of the physics tests: the golden files and an independent implementation of the
contact laws of docs/model.md §3 (tests/golden/make_golden.py, no floes import); the one fixture
for thread settings (`threads`); and FLOES_NO_SKIP=1, which turns every skip into a failure
(CI installs every optional dependency, so a skip there is a hole in the run, not a choice).

Skips whose reason starts with "hardware:" (an instruction set this CPU lacks) stay skips under
FLOES_NO_SKIP=1: no installation can remove them; they are listed by `-rs` all the same."""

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


# the core's default parallel threshold (docs/design.md, "Small loops run serially")
DEFAULT_PARALLEL_THRESHOLD = 512
HARDWARE_SKIP = "hardware:"


class ThreadSettings:
    """Thread settings of one test; the `threads` fixture restores them afterwards."""

    def set(self, n: int) -> None:
        """Runs the core's loops on n OpenMP threads, every step (the run's choice of its count
        by timing is turned off: docs/design.md, "Threads on a loaded machine")."""
        import floes

        floes.set_num_threads(n)
        floes.set_adaptive_threads(False)

    def parallel(self) -> None:
        """Makes every loop parallel, however small (the parallel threshold lowered to 0), so that
        a comparison between thread counts compares threaded loops; skips the test (with the
        reason) in a build without OpenMP, where there is nothing to compare."""
        import floes

        if not floes.build_info()["openmp"]:
            pytest.skip("built without OpenMP: one thread only, nothing to compare")
        floes._core.set_parallel_threshold(0)


@pytest.fixture
def threads():
    """The one fixture for thread settings: `threads.set(n)`, `threads.parallel()`; the thread
    count and the parallel threshold are restored when the test ends, however it ends."""
    import floes

    n = floes.get_num_threads()
    adaptive = floes.get_adaptive_threads()
    try:
        yield ThreadSettings()
    finally:
        floes.set_num_threads(n)
        floes.set_adaptive_threads(adaptive)
        floes._core.set_parallel_threshold(DEFAULT_PARALLEL_THRESHOLD)


@pytest.fixture
def restore_threads(threads):
    """The `threads` fixture under its former name."""
    return threads


# ---------------------------------------------------------------------------- FLOES_NO_SKIP
def _no_skip() -> bool:
    return os.environ.get("FLOES_NO_SKIP", "") not in ("", "0")


def _skip_reason(report) -> str:
    lr = report.longrepr
    if isinstance(lr, tuple) and len(lr) == 3:
        return str(lr[2])
    return str(lr)


def _fail_skip(report, where: str) -> None:
    reason = _skip_reason(report)
    if HARDWARE_SKIP in reason:
        return
    report.outcome = "failed"
    report.longrepr = (f"FLOES_NO_SKIP=1: {where} was skipped ({reason}); install what it needs "
                       f"(pip install .[test]) or fix the skip")


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    if _no_skip() and report.skipped and not hasattr(report, "wasxfail"):
        _fail_skip(report, item.nodeid)


@pytest.hookimpl(hookwrapper=True)
def pytest_make_collect_report(collector):
    outcome = yield
    report = outcome.get_result()
    if _no_skip() and report.skipped:
        _fail_skip(report, f"module {collector.nodeid}")


# ---------------------------------------------------------------------------- no hang in CI
# A test that hangs (a child process or a file read that never returns) must fail the run with a
# traceback, not hold CI until its time limit: every test gets a watchdog that dumps all threads'
# stacks and ends the session after FLOES_TEST_TIMEOUT seconds (default 600; 0 turns it off).
@pytest.fixture(autouse=True)
def _watchdog(request):
    import faulthandler
    import sys

    limit = float(os.environ.get("FLOES_TEST_TIMEOUT", "600"))
    try:  # the terminal's stderr, which pytest's faulthandler plugin keeps (captured otherwise)
        from _pytest.faulthandler import fault_handler_stderr_fd_key

        out = request.config.stash.get(fault_handler_stderr_fd_key, None)
    except ImportError:  # pragma: no cover - another pytest
        out = None
    if limit > 0:
        faulthandler.dump_traceback_later(
            limit, exit=True, file=out if out is not None else sys.stderr
        )
    try:
        yield
    finally:
        if limit > 0:
            faulthandler.cancel_dump_traceback_later()
