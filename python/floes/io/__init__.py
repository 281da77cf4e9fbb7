"""Input and output: H5MD outputs (writer and reader), checkpoints, prepared cases for floes-sim,
and the ParaView export (docs/output.md)."""

from .checkpoint import Checkpoint, CheckpointError, write_checkpoint
from .h5md import H5mdWriter, Schedule, Series, Table, Trajectory, file_kind, load, open_for_reading
from .vtk import export_vtk

__all__ = [
    "Checkpoint",
    "CheckpointError",
    "H5mdWriter",
    "Schedule",
    "Series",
    "Table",
    "Trajectory",
    "export_vtk",
    "file_kind",
    "load",
    "open_for_reading",
    "write_checkpoint",
]
