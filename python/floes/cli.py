"""The ``floes`` command line (docs/cli.md).

    floes run case.toml [-o out.h5] [--threads N] [--restart ckpt.h5] [--quiet]
    floes prepare case.toml -o case.h5          # the prepared case for floes-sim
    floes info out.h5                           # what a file holds
    floes plot out.h5 --what snapshot|stress|broken|fsd [--time t] -o fig.png
    floes export out.h5 --vtk dir/              # ParaView: .vtp per frame + .pvd
    floes sweep study.toml -o DIR [--workers N] [--threads-per-run K] [--scheduler ADDRESS]
    floes plot DIR --x KEY --y METRIC [--hue KEY] -o fig.png   # a study (docs/studies.md)

Exit status: 0 done, 1 the run failed (non-finite values, unstable time step ...), 2 bad input
(case file, arguments, files), 130 interrupted by Ctrl-C (a checkpoint was written).
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys
import time as _time
from pathlib import Path
from typing import Optional

EXIT_OK, EXIT_FAILED, EXIT_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


from floes._console import fmt_time as _fmt_time, positive_int as _positive_int  # noqa: E402


class _Progress:
    """Progress of a run: a rich bar on a terminal; plain lines (every 10 %) otherwise."""

    def __init__(
        self,
        total_steps: int,
        start_step: int,
        dt: float,
        n_grains: int,
        quiet: bool,
        log: logging.Logger,
    ):
        self.total, self.start, self.dt, self.n = total_steps, start_step, dt, n_grains
        self.quiet, self.log = quiet, log
        self.t0 = _time.perf_counter()
        self.next_report = 0.1
        self.bar = None
        if not quiet and sys.stdout.isatty():
            from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

            self.bar = Progress(
                TextColumn("[bold]floes run"),
                BarColumn(),
                TextColumn("t = {task.fields[t]:.4g} / {task.fields[T]:.4g} s"),
                TextColumn("ETA"),
                TimeRemainingColumn(),
                TextColumn("{task.fields[rate]} grain-steps/s"),
                transient=False,
            )
            self.bar.start()
            self.task = self.bar.add_task(
                "run",
                total=max(1, total_steps - start_step),
                t=start_step * dt,
                T=total_steps * dt,
                rate="-",
            )

    def rate(self, step: int) -> float:
        wall = _time.perf_counter() - self.t0
        return (step - self.start) * self.n / wall if wall > 0 else 0.0

    def update(self, step: int) -> None:
        done = step - self.start
        todo = max(1, self.total - self.start)
        frac = done / todo
        wall = _time.perf_counter() - self.t0
        rate = self.rate(step)
        eta = wall * (todo - done) / done if done else float("nan")
        if self.bar is not None:
            self.bar.update(self.task, completed=done, t=step * self.dt, rate=f"{rate:.3g}")
        if frac + 1e-12 >= self.next_report or step >= self.total:
            line = (
                f"progress: step {step}/{self.total} ({100 * step / max(1, self.total):.0f} %)  "
                f"t = {step * self.dt:.4g} / {self.total * self.dt:.4g} s  ETA {_fmt_time(eta)}  "
                f"{rate:.3g} grain-steps/s"
            )
            self.log.info(line)
            if self.bar is None and not self.quiet:
                print(line, flush=True)
            while self.next_report <= frac + 1e-12:
                self.next_report += 0.1

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None


def _logger(path: Path) -> logging.Logger:
    log = logging.getLogger(f"floes.cli.{id(path)}")
    log.setLevel(logging.INFO)
    log.propagate = False
    path.parent.mkdir(parents=True, exist_ok=True)
    h = logging.FileHandler(path, mode="a", encoding="utf-8")
    h.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    log.addHandler(h)
    return log


def _close_logger(log: logging.Logger) -> None:
    for h in list(log.handlers):
        h.close()
        log.removeHandler(h)


_PHYSICS_EXCLUDED = ("run", "output", "checkpoint")


def _same_physics(a, b) -> bool:
    da, db = a.full_dict(), b.full_dict()
    for k in _PHYSICS_EXCLUDED:
        da.pop(k, None)
        db.pop(k, None)
    return da == db


def _same_file(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and a.samefile(b)
    except OSError:
        return False


def check_outputs(writes: list, inputs: list, allowed: tuple = ()) -> None:
    """Refuses, before anything is made, an output path that is an input (it would destroy it),
    a folder, or under a file. `writes` and `inputs` are (label, path) pairs; `allowed` lists
    (write label, input label) pairs that may be the same file."""
    from floes.errors import ParameterError
    from floes.io.h5md import check_file_path

    for label, path in writes:
        check_file_path(path, label)
        for what, src in inputs:
            if src is None or (label, what) in allowed:
                continue
            if _same_file(path, src) or path.resolve() == src.resolve():
                raise ParameterError(
                    f"{label} = {str(path)!r} is {what}; writing it would destroy it: choose "
                    "another path"
                )
    for k, (la, pa) in enumerate(writes):
        for lb, pb in writes[k + 1 :]:
            if pa.resolve() == pb.resolve():
                raise ParameterError(f"{la} and {lb} are the same file {str(pa)!r}")


def _restart_paths(ck, case, output_arg, restart: Path) -> tuple:
    """The output and checkpoint of a restart: those the checkpoint remembers (so that the run
    continues its own files), unless -o names another output."""
    if output_arg is not None:
        out = Path(output_arg)
        return out, case.checkpoint_path(out)
    out = Path(ck.outputs[0]["path"]) if ck.outputs else case.output_path(None)
    ckpt = Path(ck.checkpoints[0]["path"]) if ck.checkpoints else restart
    return out, ckpt


def cmd_run(args) -> int:
    import floes
    from floes.io.checkpoint import Checkpoint

    ck = Checkpoint(args.restart) if args.restart else None
    if args.case is not None:
        case = floes.Case.from_toml(args.case)
        if ck is not None:
            ck_case = ck.case()
            if ck_case is not None and not _same_physics(case, ck_case):
                raise floes.ParameterError(
                    f"--restart {args.restart}: the checkpoint was made from a different case than "
                    f"{args.case} (they differ outside [run], [output] and [checkpoint])"
                )
    elif ck is not None:
        case = ck.case()
        if case is None:
            raise floes.ParameterError(
                f"--restart {args.restart}: the checkpoint was not made from a "
                "case file; give the case: floes run case.toml --restart ..."
            )
    else:
        raise floes.ParameterError("floes run: give a case file (or --restart ckpt.h5)")
    if ck is not None:
        out, ckpt_path = _restart_paths(ck, case, args.output, Path(args.restart))
    else:
        out = case.output_path(args.output)
        ckpt_path = case.checkpoint_path(out)
    log_path = out.with_suffix(".log")
    check_outputs(
        [("output (-o or output.path)", out), ("checkpoint.path", ckpt_path), ("log", log_path)],
        [
            ("the case file", Path(args.case) if args.case else None),
            ("the checkpoint to restart from", Path(args.restart) if args.restart else None),
        ],
        # a restart checkpoints to the file it started from (each checkpoint replaces the last)
        allowed=(("checkpoint.path", "the checkpoint to restart from"),),
    )
    if ck is None and out.exists() and not args.overwrite:
        raise floes.ParameterError(
            f"the output {out} exists; give --overwrite to replace it, or continue it with "
            f"--restart CKPT (output (-o or output.path))"
        )
    threads = args.threads if args.threads is not None else case.run.threads
    if threads is not None:
        floes.set_num_threads(threads)
    total = case.steps()
    # everything is built and checked before any file is made (a failed start leaves nothing)
    if ck is not None:
        sim = floes.Simulation.restore(args.restart, outputs=False)
        sim.case = case
        if sim.step > total:
            raise floes.ParameterError(
                f"the checkpoint is at step {sim.step}, past the case's run length of {total} "
                "steps ([run] steps or time)"
            )
        check_run = getattr(case, "check_run", None)
        if check_run is not None:
            check_run(sim)
    else:
        sim = case.build()
    from floes.output import check_run as check_startable

    check_startable(sim, total - sim.step)
    log = _logger(log_path)
    progress: Optional[_Progress] = None
    try:
        log.info(
            f"floes {floes.__version__} run: case {case.source or '(from checkpoint)'}; output {out}; "
            f"threads {floes.get_num_threads()}; build {floes.build_info()}"
        )
        if ck is not None:
            log.info(f"restarted from {args.restart} at step {sim.step} (t = {sim.time:g} s)")
        case.attach_outputs(
            sim, out, append=ck is not None, overwrite=bool(args.overwrite), checkpoint=ckpt_path
        )
        n = sim.n_grains
        start = sim.step
        log.info(
            f"{n} grains, {sim.bond_count()} bonds, dt = {sim.dt:g} s (stable estimate "
            f"{sim.stable_dt():.3g} s); steps {start} -> {total}"
        )
        progress = _Progress(total, start, sim.dt, n, args.quiet, log)
        interrupted = []

        def on_sigint(signum, frame):
            interrupted.append(signum)
            signal.signal(signal.SIGINT, signal.default_int_handler)  # a second Ctrl-C aborts

        previous = signal.signal(signal.SIGINT, on_sigint)
        t_start = _time.perf_counter()
        try:
            # chunks of ~0.2 s wall (a prompt Ctrl-C, a live bar) and at most 1 % of the run
            cap = max(1, (total - start) // 100)
            chunk = max(1, min(cap, 50_000 // max(1, n) + 1))
            while sim.step < total and not interrupted:
                t0 = _time.perf_counter()
                k = min(chunk, total - sim.step)
                sim.run(steps=k)
                wall = _time.perf_counter() - t0
                if wall > 0:
                    chunk = max(1, min(int(k * 0.2 / wall) + 1, 4 * k, cap))
                progress.update(sim.step)
        finally:
            signal.signal(signal.SIGINT, previous)
            progress.close()
        wall = _time.perf_counter() - t_start
        outputs = [w for w in sim.outputs if w.kind == "output"]
        resume = _resume_command(args, ckpt_path)
        if interrupted:
            sim.checkpoint(ckpt_path)
            sim.close_outputs()
            msg = (
                f"floes run: interrupted at step {sim.step} (t = {sim.time:g} s); checkpoint written "
                f"to {ckpt_path}; output {out} closed. Resume with: {resume}"
            )
            log.info(msg)
            print(msg, file=sys.stderr, flush=True)
            return EXIT_INTERRUPTED
        if case.checkpoint is not None and case.checkpoint.at_end:
            sim.checkpoint(ckpt_path)
            log.info(f"checkpoint written to {ckpt_path}")
        frames = sum(w.frames_written for w in outputs)
        sim.close_outputs()
        fl = sim.failures
        modes = {1: 0, 2: 0, 3: 0}
        for m in fl["mode"]:
            modes[int(m)] = modes.get(int(m), 0) + 1
        steps = sim.step - start
        rate = steps * n / wall if wall > 0 else float("nan")
        lines = [
            f"floes run: done: {steps} steps ({steps * sim.dt:g} s simulated, t = {sim.time:g} s) in "
            f"{wall:.2f} s wall, {rate:.3g} grain-steps/s, {floes.get_num_threads()} threads",
            f"  grains {n}, bonds {sim.bond_count()} intact of {len(sim.bonds)} "
            f"(broken {len(fl)}: {modes[1]} tension, {modes[2]} compression, {modes[3]} shear), "
            f"contacts {sim.contact_count()}",
            f"  output {out}: {frames} frames; log {log_path}",
        ]
        for line in lines:
            log.info(line.strip())
            if not args.quiet:
                print(line, flush=True)
        return EXIT_OK
    except BaseException as e:
        if progress is not None:
            progress.close()
        if isinstance(e, floes.OutputError) and ckpt_path.exists():
            e = floes.OutputError(
                f"{e}. Resume, once there is room, with: {_resume_command(args, ckpt_path)}"
            )
        log.error(f"{type(e).__name__}: {e}")
        try:  # keep what was written: the frames before the failure stay readable
            sim.close_outputs()
        except Exception as close_error:  # pragma: no cover - reported, the first error wins
            log.error(f"closing the output failed: {close_error}")
        if isinstance(e, floes.OutputError):
            raise e from None
        raise
    finally:
        _close_logger(log)


def _resume_command(args, ckpt_path: Path) -> str:
    """The command that continues this run: the checkpoint remembers its output and its own path,
    so the restart appends to the same output and checkpoints to the same file."""
    import shlex

    parts = ["floes", "run"]
    if args.case:
        parts.append(str(args.case))
    parts += ["--restart", str(ckpt_path)]
    if args.threads:
        parts += ["--threads", str(args.threads)]
    return " ".join(shlex.quote(x) for x in parts)


def cmd_prepare(args) -> int:
    import floes
    from floes.io.prepared import write_prepared

    check_outputs([("-o", Path(args.output))], [("the case file", Path(args.case))])
    case = floes.Case.from_toml(args.case)
    if args.threads:
        floes.set_num_threads(args.threads)
    sim = case.build()
    path = write_prepared(sim, case, args.output)
    print(
        f"floes prepare: {path}: {sim.n_grains} grains, {sim.bond_count()} bonds, {case.steps()} steps; "
        f"run it with: floes-sim {path} -o out.h5"
    )
    return EXIT_OK


def cmd_info(args) -> int:
    from floes.io.info import describe

    print(describe(args.path))
    return EXIT_OK


def cmd_plot(args) -> int:
    if Path(args.path).is_dir() or args.x is not None or args.y is not None:
        from floes.study.command import plot_command  # a study folder (docs/studies.md)

        return plot_command(args)
    from floes.plot import plot_file

    path = plot_file(args.path, what=args.what, time=args.time, output=args.output)
    print(f"floes plot: wrote {path}")
    return EXIT_OK


def cmd_export(args) -> int:
    from floes.io.vtk import export_vtk

    if _same_file(Path(args.vtk), Path(args.path)) or Path(args.vtk).resolve() == Path(
        args.path
    ).resolve():
        from floes.errors import ParameterError

        raise ParameterError(
            f"--vtk {args.vtk!r} is the output to export; writing there would destroy it: give a "
            "folder for the .vtp frames"
        )
    pvd = export_vtk(args.path, args.vtk)
    print(f"floes export: wrote {pvd} and its .vtp frames")
    return EXIT_OK


def cmd_sweep(args) -> int:
    from floes.study.command import sweep_command  # docs/studies.md

    return sweep_command(args)


def _add_sweep_arguments(s) -> None:
    from floes.study.command import add_sweep_arguments

    add_sweep_arguments(s)



def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="floes", description="floes: a bonded-particle sea-ice model (DESIgn)."
    )
    p.add_argument("--version", action="store_true", help="print the version and build and exit")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    r = sub.add_parser(
        "run", help="run a case file", description="Runs a case file, writing its H5MD output."
    )
    r.add_argument("case", nargs="?", help="the case file (.toml); optional with --restart")
    r.add_argument(
        "-o", "--output", help="output file (default: the case's [output] path or CASE.h5)"
    )
    r.add_argument(
        "--threads", type=_positive_int, help="OpenMP threads (results do not depend on it)"
    )
    r.add_argument(
        "--restart", metavar="CKPT", help="continue from a checkpoint (appends to the output)"
    )
    r.add_argument(
        "--quiet", action="store_true", help="no progress or summary (the log file has them)"
    )
    r.add_argument(
        "--overwrite",
        action="store_true",
        help="replace an existing output file (refused otherwise; --restart appends instead)",
    )
    r.set_defaults(handler=cmd_run)
    q = sub.add_parser("prepare", help="write the prepared case for floes-sim")
    q.add_argument("case", help="the case file (.toml)")
    q.add_argument("-o", "--output", required=True, help="the prepared case (.h5)")
    q.add_argument("--threads", type=_positive_int, help="OpenMP threads for building the case")
    q.set_defaults(handler=cmd_prepare)
    i = sub.add_parser("info", help="say what an output, checkpoint or prepared case holds")
    i.add_argument("path", help="an output, checkpoint or prepared case (.h5)")
    i.set_defaults(handler=cmd_info)
    pl = sub.add_parser(
        "plot",
        help="plot an output (matplotlib, Agg)",
        description="Draws one figure of a floes output (docs/cli.md).",
    )
    pl.add_argument(
        "path",
        help="the output (.h5 written by floes run, floes-sim or add_output), or a study folder "
        "(with --x, --y)",
    )
    pl.add_argument(
        "--what",
        choices=("snapshot", "stress", "broken", "fsd"),
        default="snapshot",
        help="snapshot: grains coloured by floe size, with bonds; stress: volume-averaged stress "
        "and reaction forces against time; broken: broken fraction and breaking rate; fsd: "
        "floe-size distribution (default: snapshot)",
    )
    pl.add_argument(
        "--time",
        type=_number,
        help="simulated time [s] of the frame for snapshot and fsd: the nearest frame; a time "
        "outside the frames is refused (default: the last frame)",
    )
    pl.add_argument(
        "-o",
        "--output",
        required=True,
        help="the figure; its suffix names the format (.png, .pdf, .svg, ...); without one: "
        "PNG, with .png added",
    )
    pl.add_argument("--x", metavar="KEY", help="a study folder: the parameter on the x axis")
    pl.add_argument("--y", metavar="METRIC", help="a study folder: the metric on the y axis")
    pl.add_argument("--hue", metavar="KEY", help="a study folder: a line per value of KEY")
    pl.set_defaults(handler=cmd_plot)
    sw = sub.add_parser(
        "sweep",
        help="run a parameter study on Dask",
        description="Runs the points of a study file (docs/studies.md).",
    )
    _add_sweep_arguments(sw)
    sw.set_defaults(handler=cmd_sweep)
    e = sub.add_parser("export", help="export an output to ParaView")
    e.add_argument("path")
    e.add_argument(
        "--vtk", required=True, metavar="DIR", help="folder for the .vtp frames and the .pvd index"
    )
    e.set_defaults(handler=cmd_export)
    return p


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    if args.version:
        import floes

        print(f"floes {floes.__version__} {floes.build_info()}")
        return EXIT_OK
    if args.command is None:
        parser().print_help()
        return EXIT_INPUT
    from floes.errors import NonFiniteError, OutputError, ParameterError, StabilityError

    try:
        return args.handler(args)
    except (NonFiniteError, StabilityError) as e:
        print(f"floes {args.command}: the run failed: {e}", file=sys.stderr)
        return EXIT_FAILED
    except OutputError as e:
        print(f"floes {args.command}: writing failed: {e}", file=sys.stderr)
        return EXIT_FAILED
    except (ParameterError, FileNotFoundError, IsADirectoryError, PermissionError) as e:
        print(f"floes {args.command}: error: {e}", file=sys.stderr)
        return EXIT_INPUT
    except OSError as e:
        print(f"floes {args.command}: error: {e}", file=sys.stderr)
        return EXIT_INPUT


if __name__ == "__main__":
    sys.exit(main())
