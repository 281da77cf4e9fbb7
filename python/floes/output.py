"""Outputs and checkpoints of ``floes.Simulation`` (``Outputs``, held by the simulation).

- ``sim.add_output(path, every=100)`` (or ``interval=`` seconds): an H5MD writer whose frames are
  written during ``sim.run`` at exactly their steps (the run goes in chunks up to the next frame;
  the core is bitwise chunk-invariant). More than one output is allowed.
- ``sim.add_checkpoint(path, every= | interval=)``: periodic checkpoints; ``sim.checkpoint(path)``
  writes one now; ``floes.Simulation.restore(path)`` continues bitwise.
- The construction record (``sim.recipe``) is kept by the simulation: the configuration methods
  are marked ``floes._record.recorded``. A checkpoint stores the record; a restore replays it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np

from ._record import not_recorded
from .errors import OutputError, ParameterError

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
    """Refuses a run of `n` steps that cannot start or complete (``sim.check_run``) before any
    output file is made or written."""
    sim.check_run(n)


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


class Outputs:
    """The outputs and periodic checkpoints attached to one simulation (``sim.outputs``), and
    the runs that write them at exactly their steps.

    Args:
        sim (floes.Simulation): the simulation they write (they read it through its public
            accessors).
    """

    def __init__(self, sim):
        self._sim = sim
        self._events: list = []  # outputs first, then checkpoint schedules (frames before checkpoints)

    def run(self, advance, n: int) -> None:
        """Runs `n` steps by ``advance(steps)`` in chunks up to the next frame or checkpoint and
        writes them; without attachments, one ``advance(n)``."""
        events = self._events
        sim = self._sim
        if not events:
            advance(n)
            return
        sim.check_run(n)
        target = sim.step + n
        try:
            for w in events:
                w.start(sim)
            while sim.step < target:
                nxt = min(min(w.next_after(sim.step) for w in events), target)
                advance(nxt - sim.step)
                for w in events:
                    if w.due(sim.step):
                        w.fire(sim)
            # run() returns with every frame of the run complete on disk (the writing overlaps
            # the stepping only inside a run)
            for w in events:
                if w.kind == "output":
                    w.flush()
        except OutputError as e:
            raise OutputError(f"{e}; {_checkpoint_note(events)}") from e.__cause__

    @not_recorded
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

    @not_recorded
    def add_checkpoint(self, path, every: Optional[int] = None, interval: Optional[float] = None):
        """Writes a checkpoint to `path` every `every` steps or `interval` seconds during ``run``
        (each replaces the previous one atomically)."""
        from .io.h5md import check_file_path

        check_file_path(path, "add_checkpoint: path")
        c = CheckpointSchedule(path, every=every, interval=interval)
        self._add_event(c)
        return c

    def _add_event(self, w) -> None:
        events = self._events
        target = Path(w.path).resolve()
        for e in events:
            if Path(e.path).resolve() == target:
                raise ParameterError(
                    f"{w.kind} path {str(w.path)!r} is already used by this simulation's {e.kind}"
                )
        w.bind(self._sim)
        events.append(w)
        events.sort(key=lambda e: 0 if e.kind == "output" else 1)  # frames before checkpoints

    def attached(self) -> list:
        """The attached outputs and checkpoint schedules."""
        return list(self._events)

    @not_recorded
    def close_outputs(self) -> None:
        """Flushes and closes every output (the simulation can go on running without them)."""
        for e in self._events:
            e.close()
        self._events = []

    @not_recorded
    def checkpoint(self, path) -> Path:
        """Writes the complete state and the construction record to `path` (atomically).

        Raises:
            floes.io.CheckpointError: a configuration parameter is a Python callable (named in the
                message); checkpoints hold values only.
        """
        from .io.checkpoint import write_checkpoint_file

        sim = self._sim
        events = self._events
        for w in events:
            if w.kind == "output":
                w.flush()  # the outputs are complete up to the checkpoint's step
        case = sim.case
        return write_checkpoint_file(
            path,
            recipe=sim.recipe,
            state=sim.state(),
            step=sim.step,
            time=sim.time,
            dt=sim.dt,
            n_grains=sim.n_grains,
            case=None if case is None else (case.to_toml(), case.base_dir, case.source),
            outputs=[w.describe() for w in events if w.kind == "output"],
            checkpoints=[w.describe() for w in events if w.kind == "checkpoint"],
            group_labels=sim.group_labels,
        )
