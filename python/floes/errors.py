"""Exceptions raised by floes (the C++ core's errors are translated to these)."""


class ParameterError(ValueError):
    """Bad input: the message names the parameter, its value and the allowed range."""


class StabilityError(RuntimeError):
    """The time step exceeds the stable estimate (docs/model.md §8); see ``Simulation.stable_dt``."""


class NonFiniteError(FloatingPointError):
    """A non-finite value appeared in the state; the message names the grain id, step, quantity."""


class OutputError(OSError):
    """Writing an output or checkpoint failed (a full disk, a file-size limit, a lost folder).
    The message names the file, the frame that failed and what the file still holds; the frames
    written before stay readable (docs/output.md, "Kill safety")."""


class DamagedFileError(OSError):
    """An HDF5 file of floes cannot be read: a block of its metadata fails its checksum (a write
    cut short by a kill in a file made before floes wrote metadata in whole pages, or a disk
    fault). The message names the file and the object (docs/output.md, "Kill safety")."""


class CheckpointError(ParameterError):
    """The simulation cannot be checkpointed (e.g. a Python callable in its configuration), or a
    file is not a usable checkpoint."""
