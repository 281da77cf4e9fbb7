"""The package's version, how the core was built, and its thread count (a low module: the io and
study modules read the version from here, ``floes`` re-exports it)."""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version as _version

from . import _core
from .errors import ParameterError

try:
    __version__ = _version("floes")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = _core.build_info()["version"]


def build_info() -> dict:
    """How the core was built: version, openmp (bool), max_threads, compiler, and the
    instruction-set variant of the forcing kernels in use (simd) and the best supported."""
    info = dict(_core.build_info())
    info["max_threads"] = _core.get_num_threads()
    return info


def set_num_threads(n: int) -> None:
    """Sets the number of OpenMP threads of the core (results do not depend on it)."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ParameterError(f"threads = {n!r} is not allowed; it must be an integer >= 1")
    _core.set_num_threads(n)


def get_num_threads() -> int:
    """The number of OpenMP threads the core uses."""
    return _core.get_num_threads()


def set_adaptive_threads(on: bool) -> None:
    """Whether a run chooses its thread count (all it was given, half as many, ..., one) by
    timing windows of steps now and then (default on; results do not depend on it;
    docs/design.md, "Threads on a loaded machine").
    The environment variable FLOES_ADAPTIVE_THREADS=0 turns it off for the process."""
    if not isinstance(on, bool):
        raise ParameterError(f"adaptive_threads = {on!r} is not allowed; it must be True or False")
    _core.set_adaptive_threads(on)


def get_adaptive_threads() -> bool:
    """Whether runs choose their thread count by timing (set_adaptive_threads)."""
    return bool(_core.get_adaptive_threads())
