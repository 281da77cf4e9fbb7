"""A study's results: DIR/results.csv (one row per point), DIR/results.nc (grid studies: an
xarray Dataset with the parameters as dimensions), and plots of a metric against a parameter."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from .metrics import BUILTIN

__all__ = ["COLUMNS", "plot_study", "read_results", "write_results"]

COLUMNS = ("key", "status", "error", "worker", "wall_s")


def _cell(v):
    if isinstance(v, (list, dict)):
        return json.dumps(v)
    return v


def _metric_order(rows: dict) -> list[str]:
    names: list[str] = []
    seen = set()
    for r in rows.values():
        for k in r.get("metrics", {}):
            if k not in seen:
                seen.add(k)
                names.append(k)
    builtin = [k for k in BUILTIN if k in seen]
    peaks = sorted(k for k in names if k.endswith(("_peak", "_peak_time")))
    peaks = [k for k in peaks if k not in builtin]
    rest = [k for k in names if k not in builtin and k not in peaks]
    return builtin + peaks + rest


def results_frame(spec, points, rows: dict, running: frozenset = frozenset()):
    import pandas as pd

    metrics = _metric_order(rows)
    records = []
    for p in points:
        r = rows[p.key]
        rec = {k: _cell(p.values.get(k)) for k in spec.parameters}
        status = r.get("status", "pending")
        if status == "pending" and p.key in running:
            status = "running"
        rec.update(
            key=p.key,
            status=status,
            error=r.get("error", ""),
            worker=r.get("worker", ""),
            wall_s=r.get("wall_s", float("nan")),
        )
        m = r.get("metrics", {})
        for k in metrics:
            rec[k] = m.get(k, float("nan"))
        records.append(rec)
    cols = list(spec.parameters) + list(COLUMNS) + metrics
    return pd.DataFrame.from_records(records, columns=cols)


def _replace_if_changed(path: Path, text: str) -> bool:
    try:
        if path.read_text(encoding="utf-8") == text:
            return False
    except OSError:
        pass
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)
    return True


def write_results(
    spec,
    out: Path,
    points,
    rows: dict,
    *,
    rewrite: bool,
    partial: bool = False,
    running: frozenset = frozenset(),
):
    """Writes out/results.csv (when its text changed) and, for a grid study at the end, out/results.nc
    (when points ran, the table changed or the file is missing). Returns the table."""
    df = results_frame(spec, points, rows, running)
    changed = _replace_if_changed(out / "results.csv", df.to_csv(index=False))
    nc = out / "results.nc"
    if spec.combine == "grid" and not partial and (rewrite or changed or not nc.exists()):
        _write_netcdf(spec, points, df, nc)
    return df


def _coordinate(values: list):
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return np.asarray(values, dtype=float if any(isinstance(v, float) for v in values) else int)
    return np.asarray([v if isinstance(v, str) else json.dumps(v) for v in values], dtype=object)


def _write_netcdf(spec, points, df, path: Path) -> None:
    import pandas as pd
    import xarray as xr

    names = list(spec.parameters)
    shape = tuple(len(spec.parameters[k]) for k in names)
    coords = {k: _coordinate(spec.parameters[k]) for k in names}
    data_vars = {}
    fixed = set(names) | {"key", "status", "error", "worker"}
    for col in df.columns:
        if col in fixed:
            continue
        a = np.full(shape, np.nan)
        for p, v in zip(points, df[col]):
            a[np.unravel_index(p.index, shape)] = float(v) if v is not None else np.nan
        data_vars[col] = (names, a)
    for col in ("key", "status", "error", "worker"):
        a = np.full(shape, "", dtype=object)
        for p, v in zip(points, df[col]):
            a[np.unravel_index(p.index, shape)] = "" if v is None or pd.isna(v) else str(v)
        data_vars[col] = (names, a)
    ds = xr.Dataset(data_vars, coords=coords)
    ds.attrs["study"] = str(spec.path) if spec.path is not None else ""
    ds.attrs["base_case"] = str(spec.base)
    ds.attrs["combine"] = spec.combine
    if "wall_s" in ds:
        ds["wall_s"].attrs["units"] = "s"
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    ds.to_netcdf(tmp)
    os.replace(tmp, path)


# ----------------------------------------------------------------------------- reading, plots
def read_results(folder: str | Path):
    """The results table of a study folder (out/results.csv) as a pandas DataFrame."""
    import pandas as pd

    p = Path(folder) / "results.csv"
    if not p.is_file():
        raise ParameterError(
            f"{folder}: not a study folder (no results.csv); run floes sweep first"
        )
    return pd.read_csv(p, keep_default_na=False, na_values=[""])


def _numeric(col):
    import pandas as pd

    v = pd.to_numeric(col, errors="coerce")
    return v if v.notna().all() else col.astype(str)


def plot_study(
    folder: str | Path,
    x: str,
    y: str,
    hue: str | None = None,
    ax=None,
    output: str | Path | None = None,
):
    """Draws metric `y` against parameter `x` of the finished points of a study folder, one line
    per value of `hue` (a parameter) and per combination of the other parameters.

    Returns the matplotlib Axes (and writes `output` when given).
    """
    df = read_results(folder)
    params = [c for c in df.columns[: list(df.columns).index("key")]]
    for name, what, allowed in ((x, "--x", params), (hue, "--hue", params)):
        if name is not None and name not in allowed:
            raise ParameterError(
                f"{what} {name!r} is not a parameter of the study; it has {', '.join(allowed)}"
            )
    metrics = [c for c in df.columns if c not in params and c not in COLUMNS]
    if y not in metrics:
        raise ParameterError(f"--y {y!r} is not a metric of the study; it has {', '.join(metrics)}")
    done = df[df["status"] == "done"].copy()
    if done.empty:
        raise ParameterError(f"{folder}: no point is done yet; nothing to plot")
    done[x] = _numeric(done[x])
    others = [p for p in params if p not in (x, hue) and df[p].nunique() > 1]
    groups = ([hue] if hue else []) + others
    if ax is None:
        from ..plot import _figure

        plt = _figure()
        _, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    import matplotlib

    cmap = matplotlib.colormaps["viridis"]
    hues = list(dict.fromkeys(done[hue])) if hue else [None]
    grouped = done.groupby(groups, sort=False) if groups else [((), done)]
    styles = ["-", "--", ":", "-."]
    for n, (gkey, g) in enumerate(grouped):
        gkey = gkey if isinstance(gkey, tuple) else (gkey,)
        g = g.sort_values(x)
        label = ", ".join(f"{k} = {v}" for k, v in zip(groups, gkey)) or None
        if hue:
            i = hues.index(gkey[0])
            color = cmap(i / max(1, len(hues) - 1))
            style = styles[(n // len(hues)) % len(styles)] if others else "-"
        else:
            color, style = f"C{n % 10}", "-"
        ax.plot(g[x], g[y], style, marker="o", color=color, label=label)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    if groups:
        ax.legend(fontsize="small")
    if output is not None:
        ax.figure.savefig(output, dpi=120)
    return ax
