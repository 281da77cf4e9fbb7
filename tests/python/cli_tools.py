"""What the tests that run floes's programs in child processes share: an environment in which the
child imports the floes that the tests import (an installed one, or a dev build's stage given by a
relative PYTHONPATH), the `floes` command and `floes-sim` located and run with a timeout, and an
optional file-size limit (a full disk without root)."""

from __future__ import annotations

import os
import resource
import shutil
import subprocess
import sys
from pathlib import Path

import floes

WAIT = 120  # [s] the most any child process may take


def child_env(**extra: str) -> dict:
    """os.environ with one OpenMP thread and the imported floes first on PYTHONPATH."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(floes.__file__)))
    rest = [os.path.abspath(p) for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]
    return dict(os.environ, OMP_NUM_THREADS="1", PYTHONPATH=os.pathsep.join([here, *rest]), **extra)


ENV = child_env()


def _limit(limit_bytes):
    if limit_bytes is None:
        return None

    def apply():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit_bytes, limit_bytes))

    return apply


def run_program(argv, *, cwd=None, env=None, timeout=WAIT, limit_bytes=None, check=None, **kw):
    """Runs `argv` (captured text output, a timeout, optionally a file-size limit [bytes]);
    `check`: the exit status it must give."""
    p = subprocess.run(
        [str(a) for a in argv],
        cwd=cwd,
        env=ENV if env is None else env,
        capture_output=True,
        text=True,
        timeout=timeout,
        preexec_fn=_limit(limit_bytes),
        check=False,
        **kw,
    )
    if check is not None:
        assert p.returncode == check, (p.returncode, p.stdout[-2000:], p.stderr[-3000:])
    return p


def floes_cmd(*args, pre: str = "", **kw) -> subprocess.CompletedProcess:
    """`python -m floes.cli ARGS` (see run_program for the keywords); `pre` is Python run first
    in the same process (e.g. to hide a package)."""
    argv = [sys.executable, "-m", "floes.cli", *map(str, args)]
    if pre:
        argv = [sys.executable, "-c",
                f"{pre}\nimport sys\nfrom floes.cli import main\nsys.exit(main({list(map(str, args))!r}))"]
    return run_program(argv, **kw)


def floes_sim() -> str | None:
    """The floes-sim of this build: $FLOES_SIM, else beside a dev build's staged package, else on
    the PATH."""
    if os.environ.get("FLOES_SIM"):
        return os.environ["FLOES_SIM"]
    dev = Path(floes.__file__).parent.parent.parent / "cpp" / "app" / "floes-sim"
    if dev.exists():
        return str(dev)
    return shutil.which("floes-sim")
