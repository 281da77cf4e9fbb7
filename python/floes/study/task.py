"""The work of one point on a Dask worker: run it (``python -m floes.study.point``, i.e. ``floes
run`` of its resolved case, resumed from its checkpoint), compute its metrics, record its status in
RUN_DIR/status.json.

Each point runs in its own process rather than in the worker's: the run is then exactly what
``floes run RUN_DIR/case.toml`` does (the bitwise reproduction holds by construction), its OpenMP
threads are its own, a crash or a hang of the core cannot take the worker down (a timeout kills
the process, not the worker), and its memory is returned to the system when it ends.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from .spec import OUTPUT_NAME

STATUS_FILE = "status.json"
EVENT_TOPIC = "floes-study"
_KILL_GRACE_S = 30.0


def read_status(run_dir: Path) -> dict | None:
    try:
        return json.loads((Path(run_dir) / STATUS_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def write_if_changed(path: Path, text: str) -> None:
    """Writes `text` to `path` atomically (a temporary file, then a rename); leaves the file
    untouched when it already says the same."""
    try:
        if path.read_text(encoding="utf-8") == text:
            return
    except OSError:
        pass
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


def write_status(run_dir: Path, status: dict) -> None:
    """Writes RUN_DIR/status.json atomically; leaves it untouched when it already says the same."""
    write_if_changed(Path(run_dir) / STATUS_FILE, json.dumps(status, indent=1, sort_keys=True) + "\n")


def _worker_address() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return "local"


def _event(key: str, state: str, worker: str) -> None:
    try:
        from distributed import get_worker

        get_worker().log_event(EVENT_TOPIC, {"key": key, "state": state, "worker": worker})
    except (ImportError, ValueError):
        pass


def _error_message(stderr: str, code: int) -> str:
    lines = [ln.strip() for ln in stderr.splitlines() if ln.strip()]
    for ln in reversed(lines):
        if ln.startswith("floes run:"):
            return ln[len("floes run:") :].strip()
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = str(-code)
        return f"the run's process was killed by signal {name}"
    tail = lines[-1] if lines else "(no message)"
    return f"the run exited with status {code}: {tail}"


def run_point(task: dict) -> dict:
    """Runs one point (a Dask task). `task`: key, run_dir, threads, timeout [s] or None, extra
    (metric names), folder (the study file's folder). Returns the point's status: key, status
    ("done", "failed" or "pending" when interrupted), error, worker, wall_s, metrics."""
    key, run_dir = task["key"], Path(task["run_dir"])
    worker = _worker_address()
    previous = read_status(run_dir)
    if previous is not None and previous.get("status") == "done":
        return previous  # finished by an attempt whose worker died before reporting
    _event(key, "running", worker)
    cmd = [sys.executable, "-m", "floes.study.point", str(run_dir)]
    if task.get("threads"):
        cmd += ["--threads", str(int(task["threads"]))]
    env = dict(os.environ)
    t0 = time.perf_counter()
    timeout = task.get("timeout")
    with open(run_dir / "run.txt", "ab") as log:
        log.write(f"\n=== {time.strftime('%Y-%m-%d %H:%M:%S')} on {worker}\n".encode())
        log.flush()
        proc = subprocess.Popen(
            cmd, cwd=run_dir, stdout=log, stderr=subprocess.PIPE, env=env, text=True
        )
        timed_out = False
        try:
            _, err = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            timed_out = True
            proc.send_signal(signal.SIGINT)  # floes run writes a checkpoint and exits
            try:
                _, err = proc.communicate(timeout=_KILL_GRACE_S)
            except subprocess.TimeoutExpired:
                proc.kill()
                _, err = proc.communicate()
        except BaseException:
            proc.kill()
            proc.wait()
            raise
        log.write((err or "").encode())
    wall = time.perf_counter() - t0
    code = proc.returncode
    status = {"key": key, "worker": worker, "wall_s": round(wall, 3), "error": "", "metrics": {}}
    if timed_out:
        status.update(
            status="failed",
            error=f"timed out after {timeout:g} s (study.timeout); its last checkpoint is kept: "
            "floes sweep --retry-failed resumes it",
        )
    elif code == 0:
        try:
            status.update(status="done", metrics=_metrics(run_dir, task))
        except Exception as e:
            status.update(status="failed", error=f"metrics: {type(e).__name__}: {e}")
    elif code in (130, -signal.SIGINT):  # Ctrl-C: during the run (130) or before it started
        status.update(status="pending", error="interrupted; a rerun resumes it")
        return status  # not recorded: a rerun resumes it from its checkpoint
    else:
        status.update(status="failed", error=_error_message(err or "", code))
    write_status(run_dir, status)
    _event(key, status["status"], worker)
    return status


def _metrics(run_dir: Path, task: dict) -> dict:
    from ..io.h5md import load
    from .metrics import builtin_metrics, extra_metrics

    traj = load(run_dir / OUTPUT_NAME)
    out = builtin_metrics(traj)
    if task.get("extra"):
        folder = Path(task["folder"]) if task.get("folder") else None
        out.update(extra_metrics(traj, task["extra"], folder))
    return out
