"""An extra metric for tension_thickness.toml: a function of the point's trajectory
(``floes.Trajectory``) returning a number (or a dict of numbers, one column each)."""

import math


def first_failure(traj):
    """The time of the first bond failure [s] (NaN if no bond broke)."""
    t = traj.failures["time"] if len(traj.failures) else []
    return float(min(t)) if len(t) else math.nan
