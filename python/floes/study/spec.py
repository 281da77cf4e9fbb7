"""The study file (docs/studies.md): the base case, the parameters by key path and how they
combine, and the points they make, each a fully resolved and validated case.

Nothing here needs Dask: reading a study and resolving its points is plain Python.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..config import Case, CaseError, read_toml_file

__all__ = ["Point", "StudyError", "StudySpec", "point_key", "set_key_path", "split_key_path"]

COMBINE = ("grid", "zip")
OUTPUT_NAME = "out.h5"  # every point's output, in its folder; the checkpoint is out.ckpt.h5
CHECKPOINTS_PER_RUN = 10  # periodic checkpoints of a point whose base case has none
_STUDY_KEYS = {"base", "combine", "parameters", "metrics", "timeout", "cluster"}
_CLUSTER_KINDS = {
    "slurm": "SLURMCluster",
    "pbs": "PBSCluster",
    "sge": "SGECluster",
    "lsf": "LSFCluster",
    "htcondor": "HTCondorCluster",
    "moab": "MoabCluster",
    "oar": "OARCluster",
}


class StudyError(CaseError):
    """A bad study file or point: the message names the key (path), the value and what is allowed."""


# ----------------------------------------------------------------------------- key paths
def split_key_path(path: str) -> list:
    """``"bond_types.ice.thickness"`` → ["bond_types", "ice", "thickness"]; arrays of tables by
    index: ``"grains[0].thickness"`` or ``"grains.0.thickness"`` → ["grains", 0, "thickness"]."""
    if not isinstance(path, str) or not path.strip():
        raise StudyError(f"study.parameters: a key path must be a non-empty string, not {path!r}")
    parts: list = []
    for chunk in path.split("."):
        head, bracket, rest = chunk.partition("[")
        if head == "" and not bracket:
            raise StudyError(f"study.parameters: key path {path!r} has an empty part")
        if head:
            parts.append(int(head) if head.isdigit() else head)
        while bracket:
            idx, close, rest = rest.partition("]")
            if not close or not idx.isdigit():
                raise StudyError(
                    f"study.parameters: key path {path!r}: an index must be [n] with n >= 0"
                )
            parts.append(int(idx))
            if rest and not rest.startswith("["):
                raise StudyError(f"study.parameters: key path {path!r}: '.' expected after ']'")
            _, bracket, rest = rest.partition("[")
    return parts


def _show_path(parts: list) -> str:
    out = ""
    for p in parts:
        out += f"[{p}]" if isinstance(p, int) else ("." if out else "") + str(p)
    return out


def set_key_path(data: dict, path: str, value: Any) -> None:
    """Sets `value` at the key path `path` of the case dict `data` (the parsed TOML), in place.
    Missing tables on the way are created; an index must name an existing entry of an array of
    tables. Raises StudyError naming the path."""
    parts = split_key_path(path)
    cur: Any = data
    for k, part in enumerate(parts):
        last = k == len(parts) - 1
        where = _show_path(parts[:k]) or "the case"
        if isinstance(cur, list):
            if not isinstance(part, int):
                raise StudyError(
                    f"{path}: {where} is an array of tables; give an index, e.g. {where}[0]"
                )
            if part >= len(cur):
                raise StudyError(
                    f"{path}: {where} has {len(cur)} entr{'y' if len(cur) == 1 else 'ies'} "
                    f"(indices 0 .. {len(cur) - 1}); index {part} is out of range"
                )
        elif isinstance(cur, dict):
            part = str(part)
            if not last and part not in cur:
                cur[part] = {}
        else:
            raise StudyError(f"{path}: {where} is a value ({cur!r}), not a table")
        if last:
            cur[part] = copy.deepcopy(value)
        else:
            cur = cur[part]


def _canonical(value: Any) -> Any:
    """A JSON-able form with floats spelled exactly (repr round-trips), for the point key."""
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in sorted(value.items())}
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    if isinstance(value, float):
        return {"f": repr(value)}
    return value


def point_key(resolved: dict) -> str:
    """The short hash (12 hex digits of SHA-256) of a fully resolved case dict."""
    text = json.dumps(_canonical(resolved), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:12]


def _show_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, str):
        return repr(v)
    return json.dumps(v) if isinstance(v, (list, dict)) else repr(v)


# ----------------------------------------------------------------------------- points
@dataclass
class Point:
    """One point of a study: its parameter values, its key and resolved case (or the error that
    made it invalid)."""

    index: int
    values: dict  # key path -> value
    key: str
    case_toml: str  # the resolved case (TOML text as written to runs/<key>/case.toml)
    error: str | None = None  # the validation error of an invalid point
    steps: int | None = None

    def label(self) -> str:
        return ", ".join(f"{k} = {_show_value(v)}" for k, v in self.values.items())


@dataclass
class StudySpec:
    """A parsed and checked study file."""

    path: Path | None
    base: Path
    combine: str
    parameters: dict  # key path -> list of values, in file order
    extra_metrics: list = field(default_factory=list)
    timeout: float | None = None
    cluster: dict | None = None

    @property
    def folder(self) -> Path:
        return self.path.resolve().parent if self.path is not None else Path.cwd()

    # ------------------------------------------------------------------ reading
    @classmethod
    def from_toml(cls, path: str | Path) -> StudySpec:
        p = Path(path)
        return cls.from_dict(read_toml_file(p, "the study file", StudyError), path=p)

    @classmethod
    def from_dict(cls, data: dict, path: str | Path | None = None) -> StudySpec:
        where = f"{path}: " if path is not None else ""
        folder = Path(path).resolve().parent if path is not None else Path.cwd()
        extra_top = sorted(set(data) - {"study"})
        if extra_top:
            raise StudyError(f"{where}unknown table(s) {extra_top}; a study file holds [study]")
        s = data.get("study")
        if not isinstance(s, dict):
            raise StudyError(f"{where}no [study] table")
        unknown = sorted(set(s) - _STUDY_KEYS)
        if unknown:
            raise StudyError(
                f"{where}study: unknown key(s) {unknown}; allowed: {sorted(_STUDY_KEYS)}"
            )
        base = s.get("base")
        if not isinstance(base, str) or not base:
            raise StudyError(f"{where}study.base = {base!r}: give the base case file (a path)")
        base_path = Path(base).expanduser()
        base_path = base_path if base_path.is_absolute() else folder / base_path
        if not base_path.is_file():
            raise StudyError(f"{where}study.base = {base!r}: no such file ({base_path})")
        combine = s.get("combine", "grid")
        if combine not in COMBINE:
            raise StudyError(
                f'{where}study.combine = {combine!r} is not allowed; choose "grid" (all '
                'combinations) or "zip" (the lists side by side)'
            )
        params = _flatten_parameters(s.get("parameters", {}), where)
        if combine == "zip" and params:
            lengths = {k: len(v) for k, v in params.items()}
            if len(set(lengths.values())) > 1:
                raise StudyError(
                    f'{where}study.combine = "zip" needs lists of one length; they have '
                    + ", ".join(f"{k}: {n}" for k, n in lengths.items())
                )
        metrics = s.get("metrics", {})
        if not isinstance(metrics, dict) or set(metrics) - {"extra"}:
            raise StudyError(
                f'{where}study.metrics: a table with one key, extra = ["module:function", ...]'
            )
        extra = metrics.get("extra", [])
        if not isinstance(extra, list) or not all(isinstance(m, str) and ":" in m for m in extra):
            raise StudyError(
                f'{where}study.metrics.extra = {extra!r}: give a list of "module:function" '
                '(or "file.py:function", relative to the study file)'
            )
        timeout = s.get("timeout")
        if timeout is not None:
            if (
                isinstance(timeout, bool)
                or not isinstance(timeout, (int, float))
                or not (math.isfinite(timeout) and timeout > 0)
            ):
                raise StudyError(
                    f"{where}study.timeout = {timeout!r} s is not allowed; it must lie in (0, inf) s"
                )
            timeout = float(timeout)
        cluster = s.get("cluster")
        if cluster is not None:
            if not isinstance(cluster, dict) or cluster.get("kind") not in _CLUSTER_KINDS:
                raise StudyError(
                    f"{where}study.cluster.kind = "
                    f"{cluster.get('kind') if isinstance(cluster, dict) else cluster!r} "
                    f"is not allowed; choose one of {sorted(_CLUSTER_KINDS)} (dask-jobqueue)"
                )
            jobs = cluster.get("jobs", 1)
            if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
                raise StudyError(f"{where}study.cluster.jobs = {jobs!r}: an integer >= 1")
        return cls(
            path=Path(path) if path is not None else None,
            base=base_path,
            combine=combine,
            parameters=params,
            extra_metrics=list(extra),
            timeout=timeout,
            cluster=dict(cluster) if cluster is not None else None,
        )

    # ------------------------------------------------------------------ points
    def base_dict(self) -> dict:
        return read_toml_file(self.base, "study.base, the base case", StudyError)

    def combinations(self) -> list[dict]:
        names = list(self.parameters)
        lists = [self.parameters[k] for k in names]
        if not names:
            return [{}]
        rows = itertools.product(*lists) if self.combine == "grid" else zip(*lists)
        return [dict(zip(names, row)) for row in rows]

    def points(self, runs_dir: Path) -> list[Point]:
        """The study's points, resolved for folders runs_dir/<key>/ (relative input files are
        rewritten to be found from there)."""
        base = self.base_dict()
        Case.from_dict(copy.deepcopy(base), base_dir=self.base.parent, source=self.base)  # the base
        out = []
        for index, values in enumerate(self.combinations()):
            out.append(self._point(index, values, base, Path(runs_dir)))
        return out

    def _point(self, index: int, values: dict, base: dict, runs_dir: Path) -> Point:
        data = copy.deepcopy(base)
        label = ", ".join(f"{k} = {_show_value(v)}" for k, v in values.items())
        try:
            for k, v in values.items():
                set_key_path(data, k, v)
            case = Case.from_dict(copy.deepcopy(data), base_dir=self.base.parent)
        except CaseError as e:
            import tomli_w

            msg = f"point {index} ({label}): {e}"
            try:
                text = tomli_w.dumps(data)
            except Exception:  # pragma: no cover - a value TOML cannot hold
                text = ""
            key = point_key({"invalid": data})
            return Point(index, values, key, _header(self, index, label) + text, error=msg)
        resolved = _resolve_for_run(case, self.base.parent, runs_dir)
        rcase = Case.from_dict(copy.deepcopy(resolved), base_dir=runs_dir / "_")
        key = point_key(rcase.full_dict())
        import tomli_w

        text = _header(self, index, label) + tomli_w.dumps(resolved)
        return Point(index, values, key, text, steps=rcase.steps())


def _flatten_parameters(table: Any, where: str, prefix: str = "") -> dict:
    """[study.parameters]: quoted key paths ("a.b" = [...]) or nested tables (a.b = [...]); each
    leaf a non-empty list of values."""
    if not isinstance(table, dict):
        raise StudyError(f"{where}study.parameters must be a table of key path = [values]")
    out: dict = {}
    for k, v in table.items():
        path = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            out.update(_flatten_parameters(v, where, path))
            continue
        if not isinstance(v, list) or not v:
            raise StudyError(
                f"{where}study.parameters.{path!r} = {v!r}: give a non-empty list of values"
            )
        split_key_path(path)  # checks the syntax
        out[path] = v
    return out


def _header(spec: StudySpec, index: int, label: str) -> str:
    src = spec.path.name if spec.path is not None else "(a study)"
    return (
        f"# floes study {src}, point {index}: {label or '(the base case)'}\n"
        f"# base case: {spec.base}\n"
        f"# reproduce it bit for bit: floes run case.toml -o again.h5   (the study's output is "
        f"{OUTPUT_NAME}, beside this file)\n\n"
    )


def _relative(path: str, base_dir: Path, runs_dir: Path) -> str:
    p = Path(path).expanduser()
    if p.is_absolute():
        return str(p)
    target = (base_dir / p).resolve()
    return os.path.relpath(target, (runs_dir / "_").resolve())


def _resolve_for_run(case: Case, base_dir: Path, runs_dir: Path) -> dict:
    """The case as it runs in runs_dir/<key>/: input files found from there, the output
    `out.h5` beside the case file, checkpoints beside it (periodic ones if the base case has none,
    and one at the end, whose state the metrics and a resume use)."""
    d = case.to_dict()
    for g in d.get("grains", []):
        if isinstance(g.get("file"), dict) and "path" in g["file"]:
            g["file"]["path"] = _relative(g["file"]["path"], base_dir, runs_dir)
    for name in ("wind", "current", "latitude"):
        v = d.get("forcing", {}).get(name)
        if isinstance(v, dict) and "grid" in v:
            v["grid"] = _relative(v["grid"], base_dir, runs_dir)
    out = d.setdefault("output", {})
    out["path"] = OUTPUT_NAME
    ck = d.get("checkpoint", {})
    ck.pop("path", None)
    if "every" not in ck and "interval" not in ck:
        ck["every"] = max(1, case.steps() // CHECKPOINTS_PER_RUN)
    ck["at_end"] = True
    d["checkpoint"] = ck
    return d
