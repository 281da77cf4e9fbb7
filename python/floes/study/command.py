"""The command-line side of studies (docs/studies.md): ``floes sweep`` and ``floes plot DIR``;
floes.cli holds the argument parser and calls these."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import ParameterError
from .spec import StudyError

EXIT_OK, EXIT_FAILED, EXIT_INTERRUPTED = 0, 1, 130


def add_sweep_arguments(s) -> None:
    """The arguments of ``floes sweep`` (on the argparse subparser `s`)."""
    from .._console import positive_int as _positive_int

    s.add_argument("study", help="the study file (.toml)")
    s.add_argument("-o", "--output", required=True, metavar="DIR", help="the study's folder")
    s.add_argument(
        "--workers", type=_positive_int, help="LocalCluster workers (default: cores / threads)"
    )
    s.add_argument(
        "--threads-per-run",
        type=_positive_int,
        metavar="K",
        help="OpenMP threads of each run (default 1, or cores / workers; results do not depend "
        "on it)",
    )
    s.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a running Dask scheduler (tcp://host:port) instead of a LocalCluster",
    )
    s.add_argument(
        "--retry-failed",
        action="store_true",
        help="run failed points again (from their last checkpoint)",
    )
    s.add_argument("--quiet", action="store_true", help="no progress or summary")


def sweep_command(args) -> int:
    """``floes sweep study.toml -o DIR ...``: 0 every point done, 1 a point failed, 2 bad input,
    130 interrupted (a rerun resumes)."""
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise StudyError(
            "floes sweep needs Dask: pip install 'floes[study]' (dask[distributed], xarray)"
        ) from None
    from .sweep import Study

    study = Study.from_toml(args.study)
    try:
        table = study.run(
            out=args.output,
            scheduler=args.scheduler,
            workers=args.workers,
            threads_per_run=args.threads_per_run,
            retry_failed=args.retry_failed,
            progress=not args.quiet,
        )
    except KeyboardInterrupt:
        print(
            f"floes sweep: interrupted; {Path(args.output) / 'results.csv'} holds the points so "
            "far; the same command resumes the others",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    if (table["status"] == "done").all():
        return EXIT_OK
    return EXIT_FAILED


def plot_command(args) -> int:
    """``floes plot DIR --x KEY --y METRIC [--hue KEY] -o fig.png``."""
    from .results import plot_study

    if not Path(args.path).is_dir():
        raise ParameterError(
            f"--x/--y/--hue plot a study folder; {args.path} is not a folder (for an output use "
            "--what)"
        )
    if args.x is None or args.y is None:
        raise ParameterError(
            f"{args.path} is a study folder: give --x KEY (a parameter) and --y METRIC"
        )
    out = Path(args.output)
    if not out.suffix:
        out = out.with_suffix(".png")
    plot_study(args.path, x=args.x, y=args.y, hue=args.hue, output=out)
    print(f"floes plot: wrote {out}")
    return EXIT_OK
