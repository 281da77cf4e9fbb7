"""Exceptions raised by floes (the C++ core's errors are translated to these)."""


class ParameterError(ValueError):
    """Bad input: the message names the parameter, its value and the allowed range."""


class StabilityError(RuntimeError):
    """The time step exceeds the stable estimate (docs/model.md §8); see ``Simulation.stable_dt``."""


class NonFiniteError(FloatingPointError):
    """A non-finite value appeared in the state; the message names the grain id, step, quantity."""
