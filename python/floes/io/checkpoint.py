"""Checkpoints: the complete dynamic state of a simulation plus the recipe that rebuilds its
configuration (docs/model.md §8; docs/output.md).

A checkpoint file holds

    /                   floes_kind = "checkpoint", floes_format, step, time, dt, n_grains
    h5md/               provenance (as in outputs)
    state/              the arrays of ``sim.state()`` (grains by id incl. the last forces,
                        bonds with their six-scalar states, failures, schedule positions, contact and
                        wall histories); attributes rng_state, step
    recipe/             dataset calls (JSON text): the construction calls in order (Simulation kwargs,
                        add_grains, add_wall, add_bonds, bond_neighbours, schedule_bonding,
                        prescribe_motion, release_motion, forcing); its arrays as datasets a0, a1, ...
    case/               dataset toml, attributes base_dir, source (when the simulation came from a case)
    attachments/        attributes outputs, checkpoints (JSON), group_labels (JSON)

``floes.Simulation.restore`` replays the recipe on a fresh ``Simulation`` and puts the state back
with ``set_state``: the run then continues bitwise as the uninterrupted run would. This module
takes and gives plain data (the record, the state arrays, the case's TOML text): ``sim.checkpoint``
gathers them and calls ``write_checkpoint_file``.
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path

import h5py
import numpy as np

from .._record import decode_recipe, encode_recipe, read_case, recipe_summary
from ..errors import CheckpointError, OutputError
from .h5md import io_reason, open_for_reading, write_h5md_header

CHECKPOINT_FORMAT = 1


# ----------------------------------------------------------------------------- the groups
# The record and the state are written by these functions into checkpoints and prepared cases
# alike (io/prepared.py), and read back by the same pair.
def encode_record(recipe: list) -> tuple[str, list]:
    """The record as (JSON text, numeric arrays), checked before anything is written: raises
    CheckpointError naming a Python callable or a non-numeric array."""
    calls, arrays = encode_recipe(recipe)
    for q, a in enumerate(arrays):
        if np.asarray(a).dtype.kind in "OUS":
            raise CheckpointError(
                f"checkpoint: recorded array {q} has dtype {np.asarray(a).dtype}; only "
                "numeric arrays can be checkpointed"
            )
    return calls, arrays


def write_record(f: h5py.Group, encoded: tuple[str, list]) -> None:
    """recipe/: the construction record (``encode_record``) as the dataset calls (JSON text) and
    its arrays as datasets a0, a1, ..."""
    calls, arrays = encoded
    r = f.create_group("recipe")
    r.create_dataset("calls", data=calls, dtype=h5py.string_dtype())
    for q, a in enumerate(arrays):
        r.create_dataset(f"a{q}", data=np.asarray(a))


def read_record(f: h5py.Group) -> list:
    """The construction record of a file's recipe/ group."""
    r = f["recipe"]
    arrays = {k: r[k][()] for k in r if k != "calls"}
    return decode_recipe(_s(r["calls"][()]), arrays)


def write_state(f: h5py.Group, state: dict) -> None:
    """state/: the arrays of ``sim.state()`` as datasets, its scalars as attributes (rng_state
    uint64, step int64), as floes-sim reads them (cpp/app/case_file.cc)."""
    st = f.create_group("state")
    for k, v in state.items():
        if isinstance(v, np.ndarray):
            st.create_dataset(k, data=v)
        else:
            st.attrs[k] = np.uint64(v) if k == "rng_state" else np.int64(v)


def read_state(f: h5py.Group) -> dict:
    """The state of a file's state/ group (the arrays and the scalars as ints)."""
    st = f["state"]
    state = {k: st[k][()] for k in st}
    for k, v in st.attrs.items():
        state[k] = int(v)
    return state


# ----------------------------------------------------------------------------- files
def write_checkpoint(sim, path) -> Path:
    """Writes a checkpoint of `sim` to `path` (``sim.checkpoint(path)``). Returns the path."""
    return sim.checkpoint(path)


def write_checkpoint_file(
    path,
    *,
    recipe: list,
    state: dict,
    step: int,
    time: float,
    dt: float,
    n_grains: int,
    case: tuple | None = None,
    outputs: Sequence[dict] = (),
    checkpoints: Sequence[dict] = (),
    group_labels: dict | None = None,
) -> Path:
    """Writes a checkpoint to `path` atomically (a temporary file, then a rename), so a kill
    during the write leaves the previous checkpoint intact. Returns the path.

    Args:
        recipe: the construction record, (method, args, kwargs) calls, the constructor first.
        state: the core's state (``sim.state()``): arrays and scalars.
        step, time, dt, n_grains: the simulation's step, time [s], time step [s], grain count.
        case: (TOML text, base folder, source file or None) of the case, or None.
        outputs, checkpoints: the descriptions of the attached outputs and periodic checkpoints.
        group_labels: {k: label} of the prescribed groups.
    """
    path = Path(path)
    if not recipe or recipe[0][0] != "__init__":
        raise CheckpointError(
            "checkpoint: this simulation has no construction record (was it made "
            "with floes.Simulation(...)?)"
        )
    calls, arrays = encode_record(recipe)  # raises before anything is written
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with h5py.File(tmp, "w") as f:
            write_h5md_header(f)
            f.attrs["floes_kind"] = "checkpoint"
            f.attrs["floes_format"] = CHECKPOINT_FORMAT
            f.attrs["step"] = int(step)
            f.attrs["time"] = float(time)
            f.attrs["dt"] = float(dt)
            f.attrs["n_grains"] = int(n_grains)
            write_state(f, state)
            write_record(f, (calls, arrays))
            if case is not None:
                toml, base_dir, source = case
                c = f.create_group("case")
                c.create_dataset("toml", data=toml, dtype=h5py.string_dtype())
                c.attrs["base_dir"] = str(base_dir)
                if source is not None:
                    c.attrs["source"] = str(Path(source).resolve())
            at = f.create_group("attachments")
            at.attrs["outputs"] = json.dumps(list(outputs))
            at.attrs["checkpoints"] = json.dumps(list(checkpoints))
            at.attrs["group_labels"] = json.dumps(
                {str(k): v for k, v in (group_labels or {}).items()}
            )
        os.replace(tmp, path)
    except (OSError, RuntimeError) as e:  # h5py raises both for failed writes
        _discard(tmp)
        reason = io_reason(e)
        before = "the previous checkpoint there is intact" if path.exists() else "none was there"
        raise OutputError(
            f"checkpoint {path}: writing the state at step {step} (t = {time:g} s) "
            f"failed: {reason}; {before}"
        ) from e
    except BaseException:
        _discard(tmp)
        raise
    return path


def _discard(tmp: Path) -> None:
    """Removes a half-written temporary file (quietly: h5py may report failed closes)."""
    import gc
    import sys

    hook = sys.unraisablehook
    sys.unraisablehook = lambda *a: None
    try:
        gc.collect()
    finally:
        sys.unraisablehook = hook
    try:
        tmp.unlink()
    except FileNotFoundError:
        pass


class Checkpoint:
    """A checkpoint file read back: state (dict of arrays and scalars), recipe, case_toml, base_dir,
    outputs, checkpoints, group_labels, step, time."""

    def __init__(self, path):
        self.path = Path(path)
        with open_for_reading(self.path, "a floes checkpoint") as f:
            kind = f.attrs.get("floes_kind")
            kind = kind.decode() if isinstance(kind, bytes) else kind
            if kind != "checkpoint":
                what = {
                    "output": "an output of floes (H5MD), not a floes checkpoint",
                    "prepared-case": "a prepared case for floes-sim, not a floes checkpoint",
                }.get(kind, "an HDF5 file but not a floes checkpoint")
                raise CheckpointError(
                    f"{self.path} is {what}; checkpoints are written by sim.checkpoint, "
                    "sim.add_checkpoint and `floes run` ([checkpoint], Ctrl-C)"
                )
            fmt = int(f.attrs.get("floes_format", 0))
            if fmt > CHECKPOINT_FORMAT:
                raise CheckpointError(
                    f"{self.path}: checkpoint format {fmt} is newer than this floes "
                    f"reads ({CHECKPOINT_FORMAT})"
                )
            self.step = int(f.attrs["step"])
            self.time = float(f.attrs["time"])
            self.dt = float(f.attrs["dt"])
            self.n_grains = int(f.attrs["n_grains"])
            self.state = read_state(f)
            self.recipe = read_record(f)
            self.case_toml = _s(f["case/toml"][()]) if "case" in f else None
            self.base_dir = _s(f["case"].attrs["base_dir"]) if "case" in f else None
            self.source = (
                _s(f["case"].attrs["source"])
                if "case" in f and "source" in f["case"].attrs
                else None
            )
            at = f["attachments"]
            self.outputs = json.loads(_s(at.attrs["outputs"]))
            self.checkpoints = json.loads(_s(at.attrs["checkpoints"]))
            self.group_labels = {
                int(k): v for k, v in json.loads(_s(at.attrs["group_labels"])).items()
            }

    def case(self):
        """The case the simulation came from (``floes.Case``), or None."""
        if self.case_toml is None:
            return None
        return read_case(self.case_toml, self.base_dir, self.source)


def _s(v) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


__all__ = [
    "Checkpoint",
    "CheckpointError",
    "decode_recipe",
    "encode_recipe",
    "encode_record",
    "read_record",
    "read_state",
    "recipe_summary",
    "write_checkpoint",
    "write_checkpoint_file",
    "write_record",
    "write_state",
]
