"""External forcing of the grains (SPEC.md §5): drag, Coriolis, wind and current fields, waves.

The methods live on ``floes.Simulation`` through ``ForcingMixin``.
"""

from __future__ import annotations


class ForcingMixin:
    """Forcing methods of ``floes.Simulation`` (set_drag, set_wind, set_current, set_coriolis,
    set_waves, surface_elevation)."""
