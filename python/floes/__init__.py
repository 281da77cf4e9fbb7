"""floes: a discrete-element, bonded-particle sea-ice model (DESIgn, Herman 2016).

A C++17 core (grains, contacts, bonds, forcing, velocity-Verlet integration) under a Python front.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version as _version

from . import _core, analysis, sample
from .errors import NonFiniteError, OutputError, ParameterError, StabilityError
from .bonds import BondType, Ramp
from .materials import Material
from .table import Table
from .simulation import Box, Grains, Linear, Simulation
from . import fields
from .waves import Waves
from .config import Case, CaseError
from .io import CheckpointError, Trajectory, load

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


__all__ = [
    "BondType", "Box", "Grains", "Ramp", "Linear", "Material", "NonFiniteError", "ParameterError", "Simulation",
    "StabilityError", "build_info", "get_num_threads", "set_num_threads", "__version__",
]
__all__ += ["Case", "CaseError", "CheckpointError", "OutputError", "Trajectory", "load"]
__all__ += ["Table", "Waves", "fields"]
from .study import Study  # noqa: E402  parameter studies on Dask (docs/studies.md)

__all__ += ["Study"]
