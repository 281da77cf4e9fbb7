"""``floes.Study``: a parameter sweep of a case file, run on Dask (docs/studies.md).

    study = floes.Study.from_toml("study.toml")
    table = study.run(out="DIR")                      # a LocalCluster; or client=, scheduler=

Dask does the scheduling, the retries of a point whose worker died, and the placement on a local
machine, a running cluster or a batch system (dask-jobqueue); this module resolves the points,
submits the ones not finished, and writes the results as they come in.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time as _time
from pathlib import Path

from ..errors import ParameterError
from .results import write_results
from .spec import _CLUSTER_KINDS, Point, StudyError, StudySpec
from .task import EVENT_TOPIC, read_status, run_point, write_status
from .task import write_if_changed as _write_if_changed

__all__ = ["Study"]


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class Study:
    """A parameter study: a base case, parameters by key path, combined as a grid or zipped.

    Examples:
        >>> study = floes.Study.from_toml("study.toml")          # doctest: +SKIP
        >>> table = study.run(out="sweep")                        # doctest: +SKIP
        >>> table[["bond_types.ice.thickness", "status", "broken_fraction"]]  # doctest: +SKIP
    """

    def __init__(self, spec: StudySpec):
        self.spec = spec

    @classmethod
    def from_toml(cls, path: str | Path) -> Study:
        """Reads a study file (docs/studies.md); raises StudyError naming the bad key."""
        return cls(StudySpec.from_toml(path))

    @classmethod
    def from_dict(cls, data: dict, path: str | Path | None = None) -> Study:
        return cls(StudySpec.from_dict(data, path=path))

    @property
    def parameters(self) -> dict:
        return dict(self.spec.parameters)

    def points(self, out: str | Path) -> list[Point]:
        """The resolved points (for folders out/runs/<key>/), invalid ones with their error."""
        return self.spec.points(Path(out) / "runs")

    # ------------------------------------------------------------------ running
    def run(
        self,
        out: str | Path,
        client=None,
        *,
        scheduler: str | None = None,
        workers: int | None = None,
        threads_per_run: int | None = None,
        retry_failed: bool = False,
        progress: bool = True,
    ):
        """Runs the points not finished yet and returns the results table (a pandas DataFrame,
        also written to out/results.csv, and for grid studies out/results.nc).

        Args:
            out: the study's folder (created); each point runs in out/runs/<key>/.
            client: a ``distributed.Client`` to submit to (default: see `scheduler`).
            scheduler: address of a running Dask scheduler (tcp://host:port); default: the
                study's [study.cluster] (dask-jobqueue) if any, else a LocalCluster.
            workers: LocalCluster workers (default: cores / threads_per_run).
            threads_per_run: OpenMP threads of each run (default 1; with `workers` given,
                cores / workers).
            retry_failed: run failed points again (from their last checkpoint if they have one).
            progress: a progress bar (a terminal) or a line per point, and a summary.
        """
        for name, v in (("workers", workers), ("threads_per_run", threads_per_run)):
            if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < 1):
                raise ParameterError(f"{name} = {v!r} is not allowed; it must be an integer >= 1")
        out = Path(out)
        runs = out / "runs"
        runs.mkdir(parents=True, exist_ok=True)
        t_start = _time.perf_counter()
        points = self.points(out)
        rows: dict[str, dict] = {}  # by key
        todo: list[Point] = []
        for p in points:
            d = runs / p.key
            d.mkdir(exist_ok=True)
            _write_if_changed(d / "case.toml", p.case_toml)
            if p.error is not None:
                st = {
                    "key": p.key,
                    "status": "failed",
                    "error": p.error,
                    "worker": "",
                    "wall_s": 0.0,
                    "metrics": {},
                }
                write_status(d, st)
                rows[p.key] = st
                continue
            st = read_status(d)
            if st is not None and (
                st.get("status") == "done" or (st.get("status") == "failed" and not retry_failed)
            ):
                rows[p.key] = st
            elif p.key not in {q.key for q in todo}:
                todo.append(p)
                rows[p.key] = {
                    "key": p.key,
                    "status": "pending",
                    "error": "",
                    "worker": "",
                    "wall_s": float("nan"),
                    "metrics": {},
                }
        skipped = len(rows) - len(todo)
        ran = False
        if todo:
            ran = True
            self._submit(
                out, points, todo, rows, client, scheduler, workers, threads_per_run, progress
            )
        table = write_results(self.spec, out, points, rows, rewrite=ran)
        if progress:
            _summary(out, points, rows, skipped, len(todo), _time.perf_counter() - t_start)
        return table

    def _threads(self, workers, threads_per_run) -> tuple[int, int]:
        cores = _cores()
        if threads_per_run is None:
            threads_per_run = max(1, cores // workers) if workers else 1
        if workers is None:
            workers = max(1, cores // threads_per_run)
        return workers, threads_per_run

    def _client(self, client, scheduler, workers, threads_per_run):
        """(client, things to close, threads per run)."""
        from distributed import Client, LocalCluster

        if client is not None:
            return client, [], threads_per_run or 1
        if scheduler is not None:
            c = Client(scheduler, timeout="30s")
            return c, [c], threads_per_run or 1
        if self.spec.cluster is not None:
            return self._jobqueue(threads_per_run)
        n, k = self._threads(workers, threads_per_run)
        # the workers are started ignoring Ctrl-C: this process closes them; the runs (which
        # reset it) write their checkpoints
        main = threading.current_thread() is threading.main_thread()
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
        try:
            # the scheduler's HTTP server (dashboard, /health) on a free port: the default
            # (8787, also for dashboard_address=None) is taken by any other Dask on the machine
            cluster = LocalCluster(
                n_workers=n, threads_per_worker=1, processes=True, dashboard_address=":0"
            )
        finally:
            if main:
                signal.signal(signal.SIGINT, previous)
        c = Client(cluster)
        return c, [c, cluster], k

    def _jobqueue(self, threads_per_run):
        try:
            import dask_jobqueue
        except ImportError:
            raise StudyError(
                "study.cluster needs dask-jobqueue: pip install dask-jobqueue"
            ) from None
        from distributed import Client

        kw = dict(self.spec.cluster)
        kind = kw.pop("kind")
        jobs = kw.pop("jobs", 1)
        cls = getattr(dask_jobqueue, _CLUSTER_KINDS[kind])
        cluster = cls(**kw)
        cluster.scale(jobs=jobs)
        c = Client(cluster)
        return c, [c, cluster], threads_per_run or kw.get("cores", 1)

    def _submit(
        self, out, points, todo, rows, client, scheduler, workers, threads_per_run, progress
    ):
        from distributed import as_completed

        client, to_close, threads = self._client(client, scheduler, workers, threads_per_run)
        bar = _Progress(
            len(rows),
            sum(r["status"] == "done" for r in rows.values()),
            sum(r["status"] == "failed" for r in rows.values()),
            progress,
        )
        running: set = set()
        lock = threading.Lock()

        def on_event(event):
            msg = event[1] if isinstance(event, tuple) else event
            if not isinstance(msg, dict):
                return
            with lock:
                if msg.get("state") == "running":
                    running.add(msg.get("key"))
                else:
                    running.discard(msg.get("key"))
            bar.running(len(running))

        subscribed = False
        futures: dict = {}
        try:
            try:
                client.subscribe_topic(EVENT_TOPIC, on_event)
                subscribed = True
            except Exception:  # pragma: no cover - an old scheduler: no running count
                pass
            for p in todo:
                task = {
                    "key": p.key,
                    "run_dir": str((out / "runs" / p.key).resolve()),
                    "threads": threads,
                    "timeout": self.spec.timeout,
                    "extra": list(self.spec.extra_metrics),
                    "folder": str(self.spec.folder),
                }
                f = client.submit(run_point, task, key=f"floes-point-{p.key}", pure=False)
                futures[f] = p
            for f in as_completed(list(futures)):
                p = futures[f]
                try:
                    st = f.result()
                except Exception as e:  # the task raised, or Dask gave up (KilledWorker)
                    st = {
                        "key": p.key,
                        "status": "failed",
                        "worker": "",
                        "wall_s": float("nan"),
                        "metrics": {},
                        "error": f"{type(e).__name__}: {e}",
                    }
                    write_status(out / "runs" / p.key, st)
                rows[p.key] = st
                with lock:
                    running.discard(p.key)
                bar.finished(p, st, len(running))
                with lock:
                    now = frozenset(running)
                write_results(self.spec, out, points, rows, rewrite=True, partial=True, running=now)
        except KeyboardInterrupt:
            write_results(self.spec, out, points, rows, rewrite=True, partial=True)
            raise
        finally:
            bar.close()
            if subscribed:
                try:
                    client.unsubscribe_topic(EVENT_TOPIC)
                except Exception:  # pragma: no cover
                    pass
            for f in futures:
                if not f.done():
                    f.cancel()
            for c in to_close:
                c.close()


# ----------------------------------------------------------------------------- progress
class _Progress:
    """Points done / failed / running with an ETA: a rich bar on a terminal, else a line a point."""

    def __init__(self, total: int, done: int, failed: int, show: bool):
        self.total, self.done, self.failed, self.show = total, done, failed, show
        self.start_done = done + failed
        self.t0 = _time.perf_counter()
        self.bar = None
        if show and sys.stdout.isatty():
            from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

            self.bar = Progress(
                TextColumn("[bold]floes sweep"),
                BarColumn(),
                TextColumn(
                    "{task.completed}/{task.total} points: {task.fields[done]} done, "
                    "{task.fields[failed]} failed, {task.fields[running]} running"
                ),
                TextColumn("ETA"),
                TimeRemainingColumn(),
            )
            self.bar.start()
            self.task = self.bar.add_task(
                "sweep", total=total, completed=done + failed, done=done, failed=failed, running=0
            )

    def running(self, n: int) -> None:
        if self.bar is not None:
            self.bar.update(self.task, running=n)

    def finished(self, p: Point, st: dict, n_running: int) -> None:
        if st["status"] == "done":
            self.done += 1
        elif st["status"] == "failed":
            self.failed += 1
        if self.bar is not None:
            self.bar.update(
                self.task,
                completed=self.done + self.failed,
                done=self.done,
                failed=self.failed,
                running=n_running,
            )
        elif self.show:
            n = self.done + self.failed
            wall = _time.perf_counter() - self.t0
            k = n - self.start_done
            eta = wall * (self.total - n) / k if k else float("nan")
            from .._console import fmt_time as _fmt_time

            what = st["status"] + (f" ({st['error']})" if st["status"] != "done" else "")
            print(
                f"point {n}/{self.total} {p.key} [{p.label()}]: {what}, {st.get('wall_s', 0):.3g} s "
                f"on {st.get('worker') or '?'}; ETA {_fmt_time(eta)}",
                flush=True,
            )

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None


def _summary(out: Path, points, rows, skipped: int, submitted: int, wall: float) -> None:
    st = [rows[p.key]["status"] for p in points]
    done, failed = st.count("done"), st.count("failed")
    other = len(st) - done - failed
    files = f"{out / 'results.csv'}" + (
        f", {out / 'results.nc'}" if (out / "results.nc").exists() else ""
    )
    print(
        f"floes sweep: {len(st)} points: {done} done, {failed} failed"
        + (f", {other} not finished" if other else "")
        + f" ({submitted} run now, {skipped} finished before) in {wall:.1f} s; results {files}",
        flush=True,
    )
    for p in points:
        r = rows[p.key]
        if r["status"] == "failed":
            print(f"  failed {p.key} [{p.label()}]: {r['error']}", flush=True)
