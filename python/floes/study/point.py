"""Runs one study point: ``python -m floes.study.point RUN_DIR --threads K``.

This is ``floes run RUN_DIR/case.toml --threads K --quiet`` (the same code path, ``floes.cli.main``),
resumed with ``--restart RUN_DIR/out.ckpt.h5`` when the point has a checkpoint (``--overwrite``
when an attempt stopped before its first checkpoint left an output), plus two guards
that make a point safe to reschedule after its Dask worker died:

- an exclusive lock on RUN_DIR/.lock (``fcntl.flock``, released by the kernel when the process
  ends), taken before the restart decision: a rescheduled attempt waits until an earlier one has
  written its checkpoint and exited, so two processes never write one point's files;
- a watchdog: when the parent (the worker) dies, the run is interrupted as by Ctrl-C (a checkpoint
  is written, the output closed) and the process exits.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
import time
from pathlib import Path

from .spec import OUTPUT_NAME

_POLL_S = 0.25
_GRACE_S = 60.0  # after the interrupt, the longest wait for the checkpoint before a hard exit


def _lock(run_dir: Path):
    f = open(run_dir / ".lock", "a+")
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX: no lock
        return f
    fcntl.flock(f.fileno(), fcntl.LOCK_EX)
    return f


def _watch_parent(ppid: int) -> None:
    def watch():
        while os.getppid() == ppid:
            time.sleep(_POLL_S)
        os.kill(os.getpid(), signal.SIGINT)  # checkpoint and close, as floes run does on Ctrl-C
        time.sleep(_GRACE_S)
        os._exit(130)

    threading.Thread(target=watch, name="floes-point-watchdog", daemon=True).start()


def argv_for(run_dir: Path, threads: int | None) -> list[str]:
    """The ``floes run`` arguments of the point in `run_dir` (resuming when it has a checkpoint)."""
    out = run_dir / OUTPUT_NAME
    ckpt = out.with_name(out.stem + ".ckpt.h5")
    argv = ["run", str(run_dir / "case.toml"), "--quiet"]
    if threads is not None:
        argv += ["--threads", str(threads)]
    if ckpt.is_file() and out.is_file():
        argv += ["--restart", str(ckpt)]
    elif out.exists() or ckpt.exists():
        argv += ["--overwrite"]  # a start before its first checkpoint: its own files, replaced
    return argv


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m floes.study.point")
    ap.add_argument("run_dir")
    ap.add_argument("--threads", type=int)
    a = ap.parse_args(argv)
    run_dir = Path(a.run_dir).resolve()
    # Ctrl-C acts as on floes run, also where the worker that started us ignores it
    signal.signal(signal.SIGINT, signal.default_int_handler)
    _watch_parent(os.getppid())
    lock = _lock(run_dir)
    try:
        from floes import cli

        args = argv_for(run_dir, a.threads)
        print(f"floes study point: floes {' '.join(args)}", file=sys.stderr, flush=True)
        return cli.main(args)
    finally:
        lock.close()


if __name__ == "__main__":
    sys.exit(main())
