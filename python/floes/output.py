"""Outputs, checkpoints and the construction record of ``floes.Simulation`` (``OutputMixin``).

- ``sim.add_output(path, every=100)`` (or ``interval=`` seconds): an H5MD writer whose frames are
  written during ``sim.run`` at exactly their steps (the run goes in chunks up to the next frame;
  the core is bitwise chunk-invariant). More than one output is allowed.
- ``sim.add_checkpoint(path, every= | interval=)``: periodic checkpoints; ``sim.checkpoint(path)``
  writes one now; ``floes.Simulation.restore(path)`` continues bitwise.
- The construction record (``sim.recipe``): the mixin wraps the configuration methods of the class
  it is mixed into (``__init__``, ``add_*``, ``set_*``, ``clear_*``, ``schedule_*``,
  ``prescribe_*``, ``release_*``, ``bond_neighbours``) so that each top-level call is recorded with
  its arguments as it is made. A checkpoint stores the record; a restore replays it.
"""

from __future__ import annotations

import functools
import inspect
import types
from pathlib import Path
from typing import Any, Optional

import numpy as np

from .errors import OutputError, ParameterError

_CONFIG_METHODS = {"bond_neighbours"}
_CONFIG_PREFIXES = ("add_", "set_", "clear_", "schedule_", "prescribe_", "release_")
_NOT_CONFIG = {"add_output", "add_checkpoint"}


def _snapshot(value: Any) -> Any:
    """A copy of an argument that later changes by the caller cannot alter."""
    if isinstance(value, np.ndarray):
        return value.copy()
    if isinstance(value, list):
        return [_snapshot(v) for v in value]
    if isinstance(value, tuple):
        return tuple(_snapshot(v) for v in value)
    if isinstance(value, dict):
        return {k: _snapshot(v) for k, v in value.items()}
    return value


def _split(sig: inspect.Signature, bound: inspect.BoundArguments) -> tuple[list, dict]:
    """Bound arguments as (positional, keyword) for an exact replay."""
    args: list = []
    kwargs: dict = {}
    has_var = any(p.kind is p.VAR_POSITIONAL for p in sig.parameters.values())
    for name, value in bound.arguments.items():
        p = sig.parameters[name]
        if name == "self":
            continue
        if p.kind is p.POSITIONAL_ONLY or (p.kind is p.POSITIONAL_OR_KEYWORD and has_var):
            args.append(value)
        elif p.kind is p.VAR_POSITIONAL:
            args.extend(value)
        elif p.kind is p.VAR_KEYWORD:
            kwargs.update(value)
        else:
            kwargs[name] = value
    return args, kwargs


def _recorded(name: str, fn):
    sig = inspect.signature(fn)

    @functools.wraps(fn)
    def wrapper(self, *args, **kwargs):
        d = self.__dict__
        depth = d.get("_record_depth", 0)
        entry = None
        if depth == 0:
            try:
                bound = sig.bind(self, *args, **kwargs)
            except TypeError:
                bound = None  # let the call itself raise its TypeError
            if bound is not None:
                entry = (name, *_split(sig, bound))
                entry = (entry[0], _snapshot(entry[1]), _snapshot(entry[2]))
        d["_record_depth"] = depth + 1
        try:
            result = fn(self, *args, **kwargs)
        finally:
            self.__dict__["_record_depth"] = depth
        if entry is not None:
            if name == "__init__":
                self.__dict__["_recipe"] = [entry]
            else:
                self.__dict__.setdefault("_recipe", []).append(entry)
            self.__dict__["_config_version"] = self.__dict__.get("_config_version", 0) + 1
        return result

    wrapper._floes_wrapped = True
    return wrapper


def _with_outputs(run):
    @functools.wraps(run)
    def wrapper(self, steps: Optional[int] = None, time: Optional[float] = None):
        events = self.__dict__.get("_events")
        if not events:
            return run(self, steps=steps, time=time)
        n = run_length(self.dt, steps, time)
        check_run(self, n)
        target = self.step + n
        try:
            for w in events:
                w.start(self)
            while self.step < target:
                nxt = min(min(w.next_after(self.step) for w in events), target)
                run(self, steps=nxt - self.step)
                for w in events:
                    if w.due(self.step):
                        w.fire(self)
            # run() returns with every frame of the run complete on disk (the writing overlaps
            # the stepping only inside a run)
            for w in events:
                if w.kind == "output":
                    w.flush()
        except OutputError as e:
            raise OutputError(f"{e}; {_checkpoint_note(events)}") from e.__cause__

    wrapper._floes_wrapped = True
    return wrapper


def _checkpoint_note(events) -> str:
    """Where the last good checkpoint of a run is, in words."""
    notes = []
    for c in events:
        if c.kind != "checkpoint":
            continue
        if c.last_step is not None:
            notes.append(f"the last checkpoint is {c.path} (step {c.last_step})")
        elif Path(c.path).exists():
            notes.append(f"the checkpoint {c.path} is from before this run")
        else:
            notes.append(f"no checkpoint was written to {c.path}")
    return "; ".join(notes) if notes else "no periodic checkpoint is attached"


MAX_STEPS = 2**63 - 1


def run_length(dt: float, steps=None, time=None) -> int:
    """The number of steps of ``run(steps=...)`` or ``run(time=...)``: `steps`, or round(time / dt)
    (docs/model.md §9.2). A time shorter than half a step, which would run no step, is refused."""
    from . import _validate as v

    if (steps is None) == (time is None):
        raise ParameterError("run: give exactly one of steps (integer >= 0) or time [s]")
    if steps is not None:
        if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
            raise ParameterError(f"steps = {steps!r} is not allowed; it must be an integer >= 0")
        if steps > MAX_STEPS:
            raise ParameterError(f"steps = {steps} is not allowed; it must be <= 2**63 - 1")
        return int(steps)
    t = v.number("time", time, "s", lo=0.0)
    n = round(t / dt)
    if t > 0 and n == 0:
        raise ParameterError(
            f"time = {t:g} s is not allowed: it is shorter than half a time step (dt = {dt:g} s) "
            f"and would run no step; the run length is round(time / dt) steps, so give time >= "
            f"{0.5 * dt:g} s, or steps"
        )
    if n > MAX_STEPS:
        raise ParameterError(
            f"time = {t:g} s is too long: {n} steps of dt = {dt:g} s exceed the step counter "
            "(at most 2**63 - 1 steps)"
        )
    return int(n)


def check_run(sim, n: int) -> None:
    """Refuses a run of `n` steps that cannot start or complete (the time step above the stable
    estimate, a forcing that does not cover the grains or the run's times, wind without drag ...)
    before any output file is made or written."""
    sim._cpp.run(0)  # the checks of a run's start, without a step
    sim._cpp.forcing_check_run((sim.step + n) * sim.dt)


def _instrument(cls) -> None:
    for name in dir(cls):
        if name in _NOT_CONFIG or (name.startswith("_") and name != "__init__"):
            continue
        if not (name == "__init__" or name in _CONFIG_METHODS or name.startswith(_CONFIG_PREFIXES)):
            continue
        attr = inspect.getattr_static(cls, name)
        if not isinstance(attr, types.FunctionType) or getattr(attr, "_floes_wrapped", False):
            continue
        if attr.__qualname__.startswith("OutputMixin."):
            continue
        setattr(cls, name, _recorded(name, attr))
    run = inspect.getattr_static(cls, "run", None)
    if isinstance(run, types.FunctionType) and not getattr(run, "_floes_wrapped", False):
        setattr(cls, "run", _with_outputs(run))


class CheckpointSchedule:
    """Periodic checkpoints of a simulation to one file (each replaces the previous)."""

    kind = "checkpoint"

    def __init__(self, path, every: Optional[int] = None, interval: Optional[float] = None):
        from .io.h5md import Schedule

        self.path = Path(path)
        self.schedule = Schedule(every, interval, "add_checkpoint")
        self.written = 0
        self.last_step: Optional[int] = None  # the step of the last checkpoint written
        self._start_step: Optional[int] = None

    def bind(self, sim) -> None:
        self.schedule.bind(sim.dt)

    def start(self, sim) -> None:
        self._start_step = sim.step

    def due(self, step: int) -> bool:
        return self.schedule.due(step)

    def next_after(self, step: int) -> int:
        return self.schedule.next_after(step)

    def fire(self, sim) -> None:
        if sim.step != self._start_step:
            sim.checkpoint(self.path)
            self.written += 1
            self.last_step = sim.step

    def describe(self) -> dict:
        return {"path": str(self.path.resolve()), **self.schedule.describe()}

    def close(self) -> None:
        pass

    def __repr__(self):
        return f"<floes checkpoint schedule {str(self.path)!r}, {self.written} written>"


class OutputMixin:
    """Outputs, checkpoints and restore for ``floes.Simulation`` (see the module docstring)."""

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        _instrument(cls)

    # ------------------------------------------------------------------ outputs
    def add_output(
        self,
        path,
        every: Optional[int] = None,
        interval: Optional[float] = None,
        *,
        fields=("position", "velocity", "omega", "tilt"),
        stress: Optional[str] = None,
        observables: bool = True,
        compression: Optional[str] = "gzip",
        append: bool = False,
        overwrite: bool = False,
    ):
        """Writes an H5MD output (docs/output.md) during ``run``: a frame every `every` steps (at
        the steps that are multiples of it) or every `interval` seconds [s]. The first frame is
        the state at the start of the next run if that step is due.

        Args:
            path (str | Path): the file. An existing file is refused unless `overwrite` (replace
                it) or `append` (continue it).
            every (int | None): steps between frames, >= 1.
            interval (float | None): simulated time between frames [s], > 0.
            fields (sequence of str): per-grain series: position, velocity, omega, tilt, angle,
                force, moment.
            stress (str | None): also per-grain stress [Pa] from "all", "bonds" or "contacts".
            observables (bool): energies, counts, broken fraction, breaking rate, stresses and
                reaction forces of the prescribed groups.
            compression (str | None): "gzip" or None.
            append (bool): continue an existing output (a restart): frames after the current step
                are dropped, later frames appended.
            overwrite (bool): replace an existing file (it is replaced when the first frame is
                written, not before).

        Returns:
            floes.io.H5mdWriter: the writer (``.close()`` ends it early).
        """
        from .io.h5md import H5mdWriter

        w = H5mdWriter(
            path,
            every=every,
            interval=interval,
            fields=fields,
            stress=stress,
            observables=observables,
            compression=compression,
            append=append,
            overwrite=overwrite,
        )
        self._add_event(w)
        return w

    def add_checkpoint(self, path, every: Optional[int] = None, interval: Optional[float] = None):
        """Writes a checkpoint to `path` every `every` steps or `interval` seconds during ``run``
        (each replaces the previous one atomically)."""
        from .io.h5md import check_file_path

        check_file_path(path, "add_checkpoint: path")
        c = CheckpointSchedule(path, every=every, interval=interval)
        self._add_event(c)
        return c

    def _add_event(self, w) -> None:
        events = self.__dict__.setdefault("_events", [])
        target = Path(w.path).resolve()
        for e in events:
            if Path(e.path).resolve() == target:
                raise ParameterError(
                    f"{w.kind} path {str(w.path)!r} is already used by this simulation's {e.kind}"
                )
        w.bind(self)
        events.append(w)
        events.sort(key=lambda e: 0 if e.kind == "output" else 1)  # frames before checkpoints

    @property
    def outputs(self) -> list:
        """The attached outputs and checkpoint schedules."""
        return list(self.__dict__.get("_events", []))

    def close_outputs(self) -> None:
        """Flushes and closes every output (the simulation can go on running without them)."""
        for e in self.__dict__.get("_events", []):
            e.close()
        self.__dict__["_events"] = []

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close_outputs()
        return False

    # ------------------------------------------------------------------ checkpoints
    @property
    def recipe(self) -> list:
        """The recorded construction calls: (method, args, kwargs), the first the constructor."""
        return list(self.__dict__.get("_recipe", []))

    def checkpoint(self, path) -> Path:
        """Writes the complete state and the construction record to `path` (atomically).

        Raises:
            floes.io.CheckpointError: a configuration parameter is a Python callable (named in the
                message); checkpoints hold values only.
        """
        from .io.checkpoint import write_checkpoint

        return write_checkpoint(self, path)

    @classmethod
    def restore(cls, path, outputs: bool = True):
        """The simulation of a checkpoint: rebuilt by replaying its construction record and put in
        the checkpointed state, so that running it on is bitwise the uninterrupted run.

        Args:
            path: checkpoint file (``sim.checkpoint``, ``floes run``'s Ctrl-C or periodic ones).
            outputs (bool): reattach the outputs (appending; frames after the checkpoint are
                dropped at the next run) and periodic checkpoints.
        """
        from .io.checkpoint import restore

        return restore(cls, path, outputs=outputs)
