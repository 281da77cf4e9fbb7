"""Analyses of a floes configuration: floe detection, floe-size distributions and stresses.

- :func:`find_floes`, :func:`find_floes_from_arrays` → :class:`Floes` (docs/model.md §6, §9.13)
- :func:`rank_order`, :func:`histogram`, :func:`power_law_fit` → :class:`PowerLawFit`
- :func:`principal_stresses`, :func:`volume_averaged_stress`

See docs/analysis.md for methods and units.
"""

from .breaking import breaking_rate, broken_fraction
from .floes import Floes, disk_hull_area, find_floes, find_floes_from_arrays
from .fsd import Histogram, PowerLawFit, histogram, power_law_fit, rank_order
from .stress import PrincipalStresses, principal_stresses, volume_averaged_stress

__all__ = [
    "Floes",
    "breaking_rate",
    "broken_fraction",
    "Histogram",
    "PowerLawFit",
    "PrincipalStresses",
    "disk_hull_area",
    "find_floes",
    "find_floes_from_arrays",
    "histogram",
    "power_law_fit",
    "principal_stresses",
    "rank_order",
    "volume_averaged_stress",
]
