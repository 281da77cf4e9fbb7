"""floes: a discrete-element, bonded-particle sea-ice model (DESIgn, Herman 2016).

A C++17 core (grains, contacts, bonds, forcing, velocity-Verlet integration) under a Python front.
"""

from __future__ import annotations

from . import _core, analysis, sample
from ._build import (__version__, build_info, get_adaptive_threads, get_num_threads,
                     set_adaptive_threads, set_num_threads)
from .errors import DamagedFileError, NonFiniteError, OutputError, ParameterError, StabilityError
from .bonds import BondType, Ramp
from .materials import Material
from .table import Table
from .simulation import Box, Grains, Linear, Simulation
from . import fields
from .waves import Waves
from .config import Case, CaseError
from .io import CheckpointError, Trajectory, load

__all__ = [
    "BondType", "Box", "Grains", "Ramp", "Linear", "Material", "NonFiniteError", "ParameterError", "Simulation",
    "StabilityError", "build_info", "get_adaptive_threads", "get_num_threads",
    "set_adaptive_threads", "set_num_threads", "__version__",
]
__all__ += ["Case", "CaseError", "CheckpointError", "DamagedFileError", "OutputError", "Trajectory", "load"]
__all__ += ["Table", "Waves", "fields"]
from .study import Study  # noqa: E402  parameter studies on Dask (docs/studies.md)

__all__ += ["Study"]
