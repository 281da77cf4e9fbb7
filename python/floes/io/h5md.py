"""H5MD 1.1 output (docs/output.md): the writer ``H5mdWriter`` (``sim.add_output``) and the reader
``load`` → ``Trajectory``.

Layout (N grains, T frames, B bonds):

    h5md/                    version = [1, 1]; author/name; creator/{name, version, git_revision, build_info}
    parameters/              case_toml (the case's TOML), recipe (how the simulation was built), seed, dt;
                             case/... the case as groups and attributes
    particles/ice/           id, radius, thickness, material, mass (N,): fixed, written once
                             box/ (dimension, boundary, edges, lower)
                             position/{step, time, value (T, N, 2)}, velocity, omega, tilt, ... stress
    connectivity/            bonds (B, 2) grain ids; bond_type, bond_thickness, bond_created,
                             bond_failure_time (NaN while intact), bond_failure_mode (B,);
                             failures/{time, i, j, x, y, mode, bond}
    observables/             kinetic_energy_translational, kinetic_energy_rotational, contact_count,
                             bond_count, failure_count, broken_fraction, breaking_rate, stress,
                             stress_bonds, stress_contacts, reaction_force/<group>: {step, time, value}

Every frame is flushed in SWMR mode (libver v110): a run killed by SIGKILL leaves a file that
``load`` opens with every frame written before the kill.
"""

from __future__ import annotations

import dataclasses
import functools
import getpass
import json
import math
import os
import struct
import subprocess
import weakref
from pathlib import Path
from typing import Iterable, Optional

import h5py
import numpy as np

from .. import _core
from .._record import recipe_summary
from .._validate import number
from ..errors import DamagedFileError, ParameterError
from ..table import Table

# The layout of outputs, one description for this writer and floes-sim's (cpp/floes/io/H5mdLayout.h,
# docs/output.md "Layout"): every dataset with its role, dtype, shape per frame, unit and when it
# is written; every attribute with its dtype. The writer creates what it lists, nothing else.
LAYOUT = _core.h5md_layout()
DATASETS = {d["path"]: d for d in LAYOUT["datasets"]}
ATTRIBUTES = {(a["path"], a["name"]): a for a in LAYOUT["attributes"]}
H5MD_VERSION = tuple(LAYOUT["version"])
LIBVER = ("v110", "v110")  # SWMR needs >= v110; readable by HDF5 1.10 tools and floes-sim
FORMAT_VERSION = LAYOUT["format"]


def _section(prefix: str, role: str) -> list:
    """The layout's datasets of one role whose path starts with `prefix`, in layout order."""
    return [d for d in LAYOUT["datasets"] if d["path"].startswith(prefix) and d["role"] == role]


_FIELD_SPECS = [
    d for d in _section("particles/ice/", "series") if d["when"] in ("field", "default_field")
]
FIELDS = {  # name: (components, unit)
    d["name"]: (int(np.prod(d["shape"][1:], dtype=np.int64)), d["unit"]) for d in _FIELD_SPECS
}
DEFAULT_FIELDS = tuple(d["name"] for d in _FIELD_SPECS if d["when"] == "default_field")
STRESS_SOURCES = ("all", "bonds", "contacts")
_OBSERVABLE_SPECS = [d for d in _section("observables/", "series") if d["when"] == "observables"]
SCALAR_OBSERVABLES = {  # name: (unit, dtype)
    d["name"]: (d["unit"], d["dtype"]) for d in _OBSERVABLE_SPECS if not d["shape"]
}
TENSOR_OBSERVABLES = tuple(d["name"] for d in _OBSERVABLE_SPECS if d["shape"] == (2, 2))
_GRAIN_SPECS = [d for d in _section("particles/ice/", "fixed") if "/box/" not in d["path"]]
_BOND_SPECS = [d for d in _section("connectivity/", "table") if "/failures/" not in d["path"]]
_BOND_COLUMN = {d["name"]: d["path"] for d in _BOND_SPECS}  # sim.bonds' column -> its path
_FAILURE_SPECS = _section("connectivity/failures/", "table")
FAILURE_COLUMNS = {d["name"]: (d["dtype"], d["unit"]) for d in _FAILURE_SPECS}
# The commit record: (complete frames, bond rows, failure rows), rewritten after each frame is
# flushed whole. Readers trust it over the lengths of the series (docs/output.md, "Kill safety").
COMMIT_PATH = LAYOUT["commit_path"]
COMMIT_COLUMNS = tuple(LAYOUT["commit_columns"])
_NUMPY_DTYPES = {"f8": "<f8", "i8": "<i8", "i4": "<i4", "i1": "|i1"}


def _dtype(code: str):
    if code == "str":
        return h5py.string_dtype()
    if code == "ref":
        return h5py.ref_dtype
    return np.dtype(_NUMPY_DTYPES[code])


def put_attr(obj, path: str, name: str, value) -> None:
    """Writes attribute `name` of the object at layout path `path` ("" the root, "<group>" for a
    group's) with the layout's dtype and size."""
    spec = ATTRIBUTES[(path, name)]
    dt = _dtype(spec["dtype"])
    if spec["dtype"] == "ref":
        obj.attrs.create(name, value, dtype=dt)
        return
    if spec["size"] == 0:
        data = value if spec["dtype"] == "str" else np.asarray(value, dtype=dt)
        obj.attrs.create(name, data, dtype=dt)
        return
    data = np.asarray(value, dtype=dt if spec["dtype"] != "str" else object)
    if data.ndim != 1 or (spec["size"] != "K" and len(data) != spec["size"]):
        raise ValueError(f"H5MD layout: attribute {name} of {path or '/'} must have {spec['size']} values")
    obj.attrs.create(name, data, dtype=dt)


def create_dataset(f: h5py.File, path: str, spec: dict, n: int = 0, k: int = 0, data=None,
                   compression: bool = True) -> h5py.Dataset:
    """Creates the layout's dataset `spec` at `path` (its "<group>" resolved) with n grains (k of
    its group): its dtype, shape, chunks, compression and unit; a fixed one holds `data`."""
    shape, _, chunks = _core.h5md_shape(spec["path"], n, k)
    dt = _dtype(spec["dtype"])
    if spec["extendible"]:
        comp = (
            dict(compression="gzip", compression_opts=LAYOUT["gzip_level"], shuffle=True)
            if compression and spec["compressed"]
            else {}
        )
        d = f.create_dataset(
            path, shape=shape, maxshape=(None,) + tuple(shape[1:]), dtype=dt, chunks=chunks, **comp
        )
    elif data is None:
        d = f.create_dataset(path, shape=shape, dtype=dt)
    else:
        data = data if spec["dtype"] == "str" else np.asarray(data, dtype=dt)
        if spec["dtype"] != "str" and data.shape != tuple(shape):
            raise ValueError(f"H5MD layout: {path} must have shape {tuple(shape)}, not {data.shape}")
        d = f.create_dataset(path, data=data, dtype=dt)
    if spec["unit"]:
        d.attrs["unit"] = spec["unit"]
    return d


_OPEN_WRITERS: "weakref.WeakSet" = weakref.WeakSet()  # the writers of this process


# ----------------------------------------------------------------------------- provenance
def git_revision() -> Optional[str]:
    """The git revision of the floes source tree this package runs from (None if not a checkout);
    a '-dirty' suffix when it has uncommitted changes."""
    here = Path(__file__).resolve().parent
    try:
        rev = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5
        )
        if rev.returncode != 0:
            return None
        dirty = subprocess.run(
            ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=5,
        )
        return rev.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return None


_GIT: list = []


def provenance() -> dict:
    """Creator metadata: name, version, git revision, build info, Python and library versions."""
    import platform

    from .._build import __version__, build_info

    if not _GIT:
        _GIT.append(git_revision())
    return {
        "name": "floes",
        "version": __version__,
        "git_revision": _GIT[0] or "unknown",
        "build_info": json.dumps(build_info(), sort_keys=True),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "h5py": h5py.__version__,
        "hdf5": h5py.version.hdf5_version,
    }


def author() -> str:
    """The user's name for h5md/author (as floes-sim finds it: LOGNAME, USER, LNAME, USERNAME,
    then the password database)."""
    try:
        return getpass.getuser()
    except Exception:  # no user name in some containers
        return "unknown"


def write_h5md_header(f: h5py.File) -> None:
    """The h5md/ group: version, author and creator (with floes' provenance)."""
    g = f.require_group("h5md")
    put_attr(g, "h5md", "version", H5MD_VERSION)
    a = g.require_group("author")
    put_attr(a, "h5md/author", "name", author())
    c = g.require_group("creator")
    for k, v in provenance().items():
        put_attr(c, "h5md/creator", k, v)


# ----------------------------------------------------------------------------- opening files
_FLAG_MESSAGE = "consistency flags"


def _lookup3(data: bytes, initval: int = 0) -> int:
    """Bob Jenkins' lookup3 hashlittle: HDF5's metadata checksum (H5_checksum_lookup3)."""
    M = 0xFFFFFFFF

    def rot(x, k):
        return ((x << k) | (x >> (32 - k))) & M

    length = len(data)
    a = b = c = (0xDEADBEEF + length + initval) & M
    i = 0
    while length > 12:
        a = (a + int.from_bytes(data[i : i + 4], "little")) & M
        b = (b + int.from_bytes(data[i + 4 : i + 8], "little")) & M
        c = (c + int.from_bytes(data[i + 8 : i + 12], "little")) & M
        a = (a - c) & M
        a ^= rot(c, 4)
        c = (c + b) & M  # noqa: E702
        b = (b - a) & M
        b ^= rot(a, 6)
        a = (a + c) & M  # noqa: E702
        c = (c - b) & M
        c ^= rot(b, 8)
        b = (b + a) & M  # noqa: E702
        a = (a - c) & M
        a ^= rot(c, 16)
        c = (c + b) & M  # noqa: E702
        b = (b - a) & M
        b ^= rot(a, 19)
        a = (a + c) & M  # noqa: E702
        c = (c - b) & M
        c ^= rot(b, 4)
        b = (b + a) & M  # noqa: E702
        length -= 12
        i += 12
    if length == 0:
        return c
    tail = data[i : i + length] + bytes(12 - length)
    a = (a + int.from_bytes(tail[0:4], "little")) & M
    b = (b + int.from_bytes(tail[4:8], "little")) & M
    c = (c + int.from_bytes(tail[8:12], "little")) & M
    c ^= b
    c = (c - rot(b, 14)) & M  # noqa: E702
    a ^= c
    a = (a - rot(c, 11)) & M  # noqa: E702
    b ^= a
    b = (b - rot(a, 25)) & M  # noqa: E702
    c ^= b
    c = (c - rot(b, 16)) & M  # noqa: E702
    a ^= c
    a = (a - rot(c, 4)) & M  # noqa: E702
    b ^= a
    b = (b - rot(a, 14)) & M  # noqa: E702
    c ^= b
    c = (c - rot(b, 24)) & M  # noqa: E702
    return c


def clear_status_flags(path: str | Path) -> bool:
    """Clears the 'open for (SWMR) write' flags that a writer killed before closing leaves in an
    HDF5 file's superblock (what the `h5clear -s` tool does). Returns True if flags were set."""
    sig = b"\x89HDF\r\n\x1a\n"
    with open(path, "r+b") as fh:
        for base in (0, 512, 1024, 2048, 4096, 8192):
            fh.seek(base)
            head = fh.read(64)
            if head[:8] == sig:
                break
        else:
            raise OSError(f"{path}: not an HDF5 file")
        version = head[8]
        if version < 2:
            return False  # superblocks v0/v1 have no status flags
        n = 12 + 4 * head[9]
        if struct.unpack("<I", head[n : n + 4])[0] != _lookup3(head[:n]):
            raise OSError(f"{path}: the superblock checksum does not match; the file is damaged")
        if head[11] == 0:
            return False
        block = bytearray(head[:n])
        block[11] = 0
        fh.seek(base)
        fh.write(bytes(block) + struct.pack("<I", _lookup3(bytes(block))))
    return True


_TRUNCATED_MESSAGE = "truncated file"


def check_file_path(path, what: str) -> None:
    """Refuses a path that cannot be a file to write: a folder, or one under a file."""
    path = Path(path)
    if path.is_dir():
        raise ParameterError(f"{what} = {str(path)!r} is a folder; give a file name (.h5)")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ParameterError(
                    f"{what} = {str(path)!r} is not allowed: {str(parent)!r} is a file, not a folder"
                )
            break


def _require_hdf5(path: Path, expected: str) -> None:
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file (expected {expected})")
    if path.is_dir():
        raise IsADirectoryError(f"{path} is a folder, not a file (expected {expected})")
    if not h5py.is_hdf5(path):
        with open(path, "rb") as fh:
            head = fh.read(512)
        if path.suffix.lower() == ".toml":
            what = "a case file (TOML text), not an HDF5 file: run it with `floes run` first"
        elif not head:
            what = "empty, not an HDF5 file"
        elif b"\0" not in head:
            what = "a text file, not an HDF5 file"
        else:
            what = "not an HDF5 file"
        raise ParameterError(f"{path} is {what}; expected {expected}")


# In SWMR reading, HDF5 reads a metadata entry whose checksum fails again (a live writer may be
# half-way through rewriting it), sleeping 1, 2, 4, ... ns between its default 100 attempts: the
# later sleeps alone last longer than any run, so a file whose writer died in the middle of writing
# an entry (a torn write) would hang its reader. floes bounds the attempts: 24 give a live writer
# about 17 ms to finish a write, and a damaged file an error at once (docs/output.md "Kill safety").
SWMR_READ_ATTEMPTS = 24


def _loaded_libraries() -> list:
    """Paths of the shared libraries loaded in this process (Linux and macOS; else empty)."""
    import sys

    if sys.platform.startswith("linux"):
        try:
            with open("/proc/self/maps") as fh:
                return sorted({line.split()[-1] for line in fh if "/" in line})
        except OSError:
            return []
    if sys.platform == "darwin":
        import ctypes

        dyld = ctypes.CDLL("/usr/lib/libSystem.dylib")
        dyld._dyld_image_count.restype = ctypes.c_uint32
        dyld._dyld_get_image_name.restype = ctypes.c_char_p
        dyld._dyld_get_image_name.argtypes = [ctypes.c_uint32]
        return [
            os.fsdecode(dyld._dyld_get_image_name(i)) for i in range(dyld._dyld_image_count())
        ]
    return []


@functools.cache
def _set_read_attempts():
    """HDF5's H5Pset_metadata_read_attempts from the library h5py runs on (h5py does not wrap it),
    or None where that library cannot be found (looked up once)."""
    import ctypes

    for lib in _loaded_libraries():
        name = os.path.basename(lib)
        if name.startswith("libhdf5") and not name.startswith("libhdf5_"):
            try:
                fn = ctypes.CDLL(lib).H5Pset_metadata_read_attempts
            except (OSError, AttributeError):
                continue
            fn.argtypes = [ctypes.c_int64, ctypes.c_uint]
            fn.restype = ctypes.c_int
            return fn
    return None


def open_swmr_read(path: str | Path) -> h5py.File:
    """Opens an HDF5 file for SWMR reading with at most ``SWMR_READ_ATTEMPTS`` reads of a metadata
    entry (HDF5's default sleeps without end on a torn entry); h5py's own SWMR open where the
    attempts cannot be set."""
    fn = _set_read_attempts()
    fapl = h5py.h5p.create(h5py.h5p.FILE_ACCESS)
    if fn is None or fn(fapl.id, SWMR_READ_ATTEMPTS) < 0:
        return h5py.File(path, "r", swmr=True)
    fapl.set_fclose_degree(h5py.h5f.CLOSE_STRONG)
    fid = h5py.h5f.open(os.fsencode(str(path)), h5py.h5f.ACC_RDONLY | h5py.h5f.ACC_SWMR_READ, fapl)
    return h5py.File(fid)


def open_for_reading(path: str | Path, expected: str = "an HDF5 file of floes") -> h5py.File:
    """Opens a floes file read-only, also one whose writer was killed (SWMR read) or stopped by a
    full disk (its last metadata missing at the end: the complete frames are before it)."""
    path = Path(path)
    _require_hdf5(path, expected)
    try:
        return h5py.File(path, "r")
    except OSError as e:
        if _FLAG_MESSAGE in str(e) or _TRUNCATED_MESSAGE in str(e):
            return open_swmr_read(path)
        raise


def _stored_eof(message: str) -> Optional[int]:
    import re

    m = re.search(r"stored_eof = (\d+)", message)
    return int(m.group(1)) if m else None


def open_for_append(path: str | Path) -> h5py.File:
    """Opens an output read-write: clears the flags a killed writer left (as `h5clear -s`) and
    restores the length of a file whose writer hit a full disk (as `h5clear --increment`, the
    missing end read as zeros); its complete frames stay."""
    path = Path(path)
    _require_hdf5(path, "an H5MD output of floes to append to")
    for _ in range(3):
        try:
            return h5py.File(path, "a", libver=LIBVER)
        except OSError as e:
            text = str(e)
            if _FLAG_MESSAGE in text:
                clear_status_flags(path)
            elif _TRUNCATED_MESSAGE in text and _stored_eof(text):
                os.truncate(path, _stored_eof(text))
            else:
                raise
    return h5py.File(path, "a", libver=LIBVER)


def io_reason(error: BaseException) -> str:
    """The system's reason for a failed write, short ("No space left on device [Errno 28]")
    rather than HDF5's error stack."""
    import re

    text = str(error)
    m = re.search(r"errno = (\d+)", text)
    code = int(m.group(1)) if m else getattr(error, "errno", None)
    if code:
        return f"{os.strerror(code)} [Errno {code}]"
    return text


def detach_hdf5(f: Optional[h5py.File]) -> None:
    """Points the descriptor of an open h5py file at /dev/null: HDF5 goes on as if it wrote, the
    real file keeps what it holds (see ``H5mdWriter._abandon``)."""
    if f is None:
        return
    try:
        fd = f.id.get_vfd_handle()
        null = os.open(os.devnull, os.O_RDWR)
        try:
            os.dup2(null, fd)
        finally:
            os.close(null)
    except Exception:
        pass


def abandon_hdf5(f: h5py.File) -> None:
    """Closes an h5py file whose writes failed, without writing anything more to the real file
    (see ``H5mdWriter._abandon``)."""
    import gc
    import sys

    hook = sys.unraisablehook
    sys.unraisablehook = lambda *a: None  # h5py reports failed releases of its objects there
    try:
        detach_hdf5(f)
        try:
            f.close()
        except Exception:
            pass
        gc.collect()
    finally:
        sys.unraisablehook = hook


def _damaged(f: h5py.File, where: str, error: BaseException) -> DamagedFileError:
    return DamagedFileError(
        f"{f.filename}: {where} cannot be read, the file is damaged ({error}). A write cut short "
        "(a kill while an older floes wrote it, or a disk fault) leaves such a file; floes now "
        "writes its metadata in whole pages so that a kill cannot (docs/output.md, \"Kill safety\")"
    )


def _series_lengths(f: h5py.File) -> list:
    """The lengths of every time series dataset (value, step, time) of an output."""
    out = []

    def walk(group, path):
        for name in group:
            try:
                obj = group[name]
                length = obj.shape[0] if isinstance(obj, h5py.Dataset) else None
            except (OSError, RuntimeError, KeyError) as e:  # h5py: KeyError if it cannot open
                raise _damaged(f, f"{path}/{name}", e) from None
            if length is None:
                walk(obj, f"{path}/{name}")
            elif name in ("value", "step", "time"):
                out.append(length)

    for top in ("particles", "observables"):
        if top in f:
            walk(f[top], top)
    return out


def committed(f: h5py.File) -> tuple:
    """What an output holds complete: (frames, bond rows, failure rows).

    Written by floes after each frame is flushed whole, so it never counts a frame a kill cut
    short. Files without the record (older floes) count the frames as the shortest series, and
    their tables whole."""
    lengths = _series_lengths(f)
    shortest = min(lengths) if lengths else 0
    con = f["connectivity"] if "connectivity" in f else None
    bond_rows = con["bonds"].shape[0] if con is not None and "bonds" in con else 0
    fail_rows = (
        min(con["failures"][k].shape[0] for k in con["failures"])
        if con is not None and "failures" in con and len(con["failures"])
        else 0
    )
    if COMMIT_PATH in f:
        c = f[COMMIT_PATH][()]
        return (
            int(min(c[0], shortest)),
            int(min(c[1], bond_rows)),
            int(min(c[2], fail_rows)),
        )
    return shortest, bond_rows, fail_rows


# ----------------------------------------------------------------------------- schedules
class Schedule:
    """Which steps an event happens at: every `every` steps (the multiples of every), or every
    `interval` seconds, which must be a whole number m of time steps (then the multiples of m:
    frames stay evenly spaced; an interval between steps is refused, see docs/output.md)."""

    def __init__(
        self, every: Optional[int] = None, interval: Optional[float] = None, what: str = "output"
    ):
        if (every is None) == (interval is None):
            raise ParameterError(f"{what}: give exactly one of every (steps) or interval [s]")
        if every is not None:
            if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
                raise ParameterError(
                    f"every = {every!r} is not allowed; it must be an integer >= 1 (steps)"
                )
            every = int(every)
        else:
            interval = number("interval", interval, "s", lo=0.0, lo_open=True)
        self.every, self.interval = every, interval
        self.what = what
        self.dt: Optional[float] = None
        self.period: Optional[int] = every  # steps between events (set by bind for an interval)

    def bind(self, dt: float) -> None:
        self.dt = float(dt)
        self.period = self.every
        if self.interval is not None:
            m = self.interval / self.dt
            q = round(m)
            if q < 1 or abs(m - q) > 1e-9 * max(1.0, m):
                lo, hi = max(1, math.floor(m)), max(1, math.ceil(m))
                options = sorted({lo * self.dt, hi * self.dt})
                raise ParameterError(
                    f"{self.what}: interval = {self.interval:g} s is not allowed: it is {m:.6g} time "
                    f"steps of dt = {self.dt:g} s, and frames must fall on steps at even spacing; "
                    f"give a whole number of steps, e.g. interval = "
                    + " or ".join(f"{x:g}" for x in options)
                    + " s, or every = N steps"
                )
            self.period = int(q)

    def due(self, step: int) -> bool:
        return step % self.period == 0

    def next_after(self, step: int) -> int:
        """The first step > `step` at which the event is due."""
        return (step // self.period + 1) * self.period

    def describe(self) -> dict:
        return {"every": self.every, "interval": self.interval}


# ----------------------------------------------------------------------------- the writer
def _check_fields(fields: Iterable[str]) -> tuple:
    if isinstance(fields, str):
        fields = (fields,)
    out = tuple(fields)
    for f in out:
        if f not in FIELDS:
            raise ParameterError(
                f"fields: {f!r} is not allowed; choose from {', '.join(map(repr, FIELDS))}"
            )
    if len(set(out)) != len(out):
        raise ParameterError(f"fields = {out!r} is not allowed; a field is repeated")
    return out


def _grain_field(grains, name: str) -> np.ndarray:
    a = np.asarray(grains[name], dtype=np.float64)
    return a.reshape(len(a), -1) if name != "angle" else a.reshape(len(a), 1)


def group_list(sim) -> list:
    """The prescribed groups of `sim` as (label, ids), in the order of their prescribe_motion calls."""
    labels = sim.group_labels
    out = []
    for name, args, kwargs in sim.recipe:
        if name != "prescribe_motion":
            continue
        ids = kwargs.get("ids", args[0] if args else None)
        k = len(out)
        out.append((labels.get(k, f"group{k}"), np.atleast_1d(np.asarray(ids, dtype=np.int64))))
    return out


def _sanitize(label: str) -> str:
    """A prescribed group's label as an HDF5 name (the layout's rule, as floes-sim's)."""
    return _core.h5md_sanitize(label)


def _group_path(path: str, label: str) -> str:
    return path.replace("<group>", _sanitize(label))


def _attr_value(v):
    if isinstance(v, (bool, np.bool_)):
        return np.bool_(v)
    if isinstance(v, (list, tuple)):
        if all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v) and v:
            return np.asarray(v)
        if all(isinstance(x, bool) for x in v) and v:
            return np.asarray(v, dtype=bool)
        if all(isinstance(x, str) for x in v) and v:
            return np.asarray(v, dtype=h5py.string_dtype())
        return json.dumps(v)
    return v


def write_structured(group: h5py.Group, data: dict) -> None:
    """A nested dict as groups (tables; arrays of tables as groups 0, 1, ...) and attributes
    (large arrays, such as explicit positions, as datasets)."""
    for k, v in data.items():
        if isinstance(v, dict):
            write_structured(group.require_group(str(k)), v)
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            g = group.require_group(str(k))
            for q, item in enumerate(v):
                write_structured(g.require_group(str(q)), item)
        else:
            value = _attr_value(v)
            size = (
                value.nbytes
                if isinstance(value, np.ndarray) and value.dtype.kind != "O"
                else len(str(value))
            )
            if size > 16384:
                group.create_dataset(str(k), data=value)
            else:
                group.attrs[str(k)] = value


def write_parameters(f: h5py.File, sim, groups: list) -> h5py.Group:
    """The parameters/ group: dt, seed, the construction record (abbreviated), materials, bond
    types, the prescribed groups, and for a case its TOML text (dataset case_toml) and its keys
    as groups and attributes (parameters/case/...)."""
    p = f.create_group("parameters")
    put_attr(p, "parameters", "dt", float(sim.dt))
    put_attr(p, "parameters", "seed", int(sim.seed))
    data = {"recipe": json.dumps(recipe_summary(sim.recipe))}
    case = sim.case
    if case is not None:
        data["case_toml"] = case.to_toml()
    for spec in _section("parameters/", "fixed"):
        if spec["when"] == "group":
            for label, ids in groups:
                create_dataset(f, _group_path(spec["path"], label), spec, k=len(ids), data=ids)
        elif spec["name"] in data:
            create_dataset(f, spec["path"], spec, data=data[spec["name"]])
    if case is not None:
        write_structured(p.create_group("case"), case.full_dict())
    put_attr(p, "parameters", "materials", json.dumps([dataclasses.asdict(m) for m in sim.materials]))
    put_attr(
        p,
        "parameters",
        "bond_types",
        json.dumps([dataclasses.asdict(bt) for bt in getattr(sim, "bond_types", [])]),
    )
    p.require_group("groups")
    return p


class H5mdWriter:
    """Writes frames of a simulation to an H5MD 1.1 file during ``sim.run`` (``sim.add_output``).

    Args:
        path (str | Path): the output file.
        every (int | None): a frame every this many steps (the steps that are multiples of it).
        interval (float | None): a frame every this many seconds of simulated time [s].
        fields (sequence of str): per-grain time series among position, velocity, omega, tilt,
            angle, force, moment.
        stress (str | None): also the per-grain Love-Weber stress of this source ("all", "bonds",
            "contacts") [Pa].
        observables (bool): write observables/ (energies, counts, broken fraction, stresses,
            reaction forces).
        compression (str | None): "gzip" (default, level 1 with shuffle) or None.
        append (bool): continue an existing output: frames after the simulation's step are dropped
            and the bond tables are made to match the simulation (a restart).
        overwrite (bool): replace an existing file (refused otherwise, unless `append`).
    """

    kind = "output"

    def __init__(
        self,
        path,
        every: Optional[int] = None,
        interval: Optional[float] = None,
        *,
        fields=DEFAULT_FIELDS,
        stress: Optional[str] = None,
        observables: bool = True,
        compression: Optional[str] = "gzip",
        append: bool = False,
        overwrite: bool = False,
    ):
        self.path = Path(path)
        check_file_path(self.path, "add_output: path")
        if self.path.exists() and not append and not overwrite:
            raise ParameterError(
                f"add_output: {self.path} exists; give overwrite=True to replace it or "
                "append=True to continue it (floes run: --overwrite, --restart)"
            )
        self.schedule = Schedule(every, interval, "add_output")
        self.fields = _check_fields(fields)
        if stress is not None and stress not in STRESS_SOURCES:
            raise ParameterError(
                f"stress = {stress!r} is not allowed; choose one of "
                f"{', '.join(map(repr, STRESS_SOURCES))} or None"
            )
        if compression not in ("gzip", None):
            raise ParameterError(
                f"compression = {compression!r} is not allowed; choose 'gzip' or None"
            )
        self.stress = stress
        self.observables = bool(observables)
        self.compression = compression
        self.append = bool(append)
        self.f: Optional[h5py.File] = None
        self.frames_written = 0
        self._last_step: Optional[int] = None
        self._n_bonds = 0
        self._n_failures = 0
        self._prev: Optional[tuple] = None  # (time, failure count) of the previous frame
        self._groups: list = []
        self._pool = None
        self._pending = None
        self._closed = False
        self._failed: Optional[BaseException] = None  # the write error that stopped this output
        self._in_flight: Optional[tuple] = None  # (frame, step, time) being written
        self._on_disk: tuple = (0, None, None)  # complete frames, and the last one's step, time
        self._rows = [0, 0]  # bond rows, failure rows in the file
        self._commit_ds = None
        self._open_ds: dict = {}  # datasets kept open while writing (see _ds)
        _OPEN_WRITERS.add(self)

    # ---- events
    def bind(self, sim) -> None:
        self.schedule.bind(sim.dt)

    def due(self, step: int) -> bool:
        return self.schedule.due(step)

    def next_after(self, step: int) -> int:
        return self.schedule.next_after(step)

    def start(self, sim) -> None:
        """Opens the file (at the first run) and writes the current frame if it is due."""
        if self._closed:
            return
        if self.f is None:
            self._open(sim)
        self._check_grains(sim)
        if self.due(sim.step) and self._last_step != sim.step:
            self.write(sim)

    def _check_grains(self, sim) -> None:
        if sim.n_grains != self._n0:
            raise ParameterError(
                f"{self.path}: grains were added after the output started "
                f"({self._n0} -> {sim.n_grains}); add outputs after the set-up"
            )

    def fire(self, sim) -> None:
        if self._closed:
            return
        if self.f is None:
            self._open(sim)
        if self._last_step != sim.step:
            self.write(sim)

    def describe(self) -> dict:
        return {
            "path": str(self.path.resolve()),
            **self.schedule.describe(),
            "fields": list(self.fields),
            "stress": self.stress,
            "observables": self.observables,
            "compression": self.compression,
        }

    # ---- file structure (the layout's datasets: LAYOUT, cpp/floes/io/H5mdLayout.h)
    def _active(self, sim) -> list:
        """The layout's datasets this output holds, in layout order: (spec, path, name, ids),
        "<group>" resolved (ids: the group's, else None); parameters/ is write_parameters'."""
        ok = {
            "always": True,
            "bounded": sim.box is not None,
            "stress": self.stress is not None,
            "observables": self.observables,
            "case": sim.case is not None,
        }
        out = []
        for spec in LAYOUT["datasets"]:
            when = spec["when"]
            if spec["path"].startswith("parameters/"):
                continue
            if when in ("group", "group_observables"):
                if when == "group" or self.observables:
                    for label, ids in self._groups:
                        out.append(
                            (spec, _group_path(spec["path"], label),
                             _group_path(spec["name"], label), ids)
                        )
            elif when in ("field", "default_field"):
                if spec["name"] in self.fields:
                    out.append((spec, spec["path"], spec["name"], None))
            elif ok[when]:
                out.append((spec, spec["path"], spec["name"], None))
        return out

    def _open(self, sim) -> None:
        if self.schedule.dt is None:
            self.bind(sim)
        n = sim.n_grains
        if n == 0:
            raise ParameterError(
                f"add_output({str(self.path)!r}): the simulation has no grains; add "
                "them before running"
            )
        self._n0 = n
        self._groups = group_list(sim)
        self._frame_specs = [e for e in self._active(sim) if e[0]["role"] == "series"]
        for w in list(_OPEN_WRITERS):
            if w is not self and w.f is not None and w.path.resolve() == self.path.resolve():
                raise ParameterError(
                    f"{self.path} is open in this process by another output (of another "
                    "simulation); close that one first (sim.close_outputs()), or restore with "
                    "Simulation.restore(path, outputs=False)"
                )
        created = not (self.append and self.path.exists())
        # A new output is made under a temporary name and renamed once its header, fixed
        # properties, tables and commit record are on disk: a kill at any instant leaves either
        # no file or one that floes.load reads.
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp") if created else None
        try:
            if created:
                self._create(sim, tmp)
            else:
                self._open_append(sim)
            self.f.swmr_mode = True
            self.f.flush()
            if created:
                os.replace(tmp, self.path)
        except (OSError, RuntimeError) as e:  # h5py raises both for failed writes
            self._fail(e, None)
            if created and tmp.exists():
                tmp.unlink()  # it held nothing yet: leave no half-made file behind
            raise self._failed from e

    def _create(self, sim, tmp: Path) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # paged file space (docs/output.md "Kill safety"): no metadata block crosses a page
        # boundary, so a kill in the middle of a write cannot tear one
        f = self.f = h5py.File(
            tmp, "w", libver=LIBVER, fs_strategy="page", fs_page_size=LAYOUT["page_bytes"]
        )
        write_h5md_header(f)
        put_attr(f, "", "floes_kind", "output")
        put_attr(f, "", "floes_format", FORMAT_VERSION)
        write_parameters(f, sim, self._groups)
        g = sim.grains
        b = sim.box
        n = self._n0
        active = self._active(sim)
        for spec, path, _, ids in active:
            if spec["role"] == "fixed":  # grain properties by id, the box's edges
                data = b.length if spec["name"] == "edges" else g[spec["name"]]
                create_dataset(f, path, spec, n, data=data)
            elif spec["role"] != "record":  # the record: _make_commit_record
                k = 0 if ids is None else len(ids)
                create_dataset(f, path, spec, n, k, compression=self.compression is not None)
        clock = {d["name"]: f[d["path"]] for d in _section("particles/", "clock")}
        self._step_ds, self._time_ds = clock["step"], clock["time"]
        for spec, path, _, ids in active:
            if spec["links_clock"]:
                grp = f[path.rsplit("/", 1)[0]]
                for name, ds in clock.items():
                    grp[name] = ds
            if ids is not None and spec["path"].startswith("observables/"):
                put_attr(f[path.rsplit("/", 1)[0]], spec["path"].rsplit("/", 1)[0], "ids", ids)
        box = f.require_group("particles/ice/box")
        put_attr(box, "particles/ice/box", "dimension", 2)
        periodic = [False, False] if b is None else list(b.periodic)
        put_attr(box, "particles/ice/box", "boundary", ["periodic" if p else "none" for p in periodic])
        if b is not None:
            put_attr(box, "particles/ice/box", "lower", b.lo)
        if self.stress is not None:
            put_attr(f["particles/ice/stress"], "particles/ice/stress", "source", self.stress)
        put_attr(
            f["connectivity/bonds"], "connectivity/bonds", "particles_group", f["particles/ice"].ref
        )
        self._n_bonds = 0
        self._n_failures = 0
        self._prev = None
        self._rows = [0, 0]
        self._sync_bonds(sim, force=True)
        self._make_commit_record(0)

    def _make_commit_record(self, frames: int) -> None:
        if COMMIT_PATH in self.f:
            self._commit_ds = self.f[COMMIT_PATH]
        else:
            self._commit_ds = create_dataset(self.f, COMMIT_PATH, DATASETS[COMMIT_PATH])
            put_attr(self._commit_ds, COMMIT_PATH, "columns", COMMIT_COLUMNS)
        self._commit(frames)

    def _commit(self, frames: int) -> None:
        """Records `frames` complete frames (and the table rows) once they are on disk."""
        self._commit_ds[...] = np.array([frames, *self._rows], dtype=np.int64)

    def _open_append(self, sim) -> None:
        f = self.f = open_for_append(self.path)
        if f.attrs.get("floes_kind") != "output":
            f.close()
            raise ParameterError(f"{self.path}: not a floes output; cannot append to it")
        ice = f["particles/ice"]
        if len(ice["id"]) != self._n0:
            n_file = len(ice["id"])
            f.close()
            raise ParameterError(
                f"{self.path}: the file holds {n_file} grains, the simulation "
                f"{self._n0}; cannot append"
            )
        missing = [x for x in self.fields if x not in ice]
        if missing:
            f.close()
            raise ParameterError(
                f"{self.path}: the file has no {missing[0]!r} series; append with "
                "the fields it was written with"
            )
        have = {x for x in FIELDS if x in ice and "value" in ice[x]}
        if have != set(self.fields) or ("stress" in ice) != (self.stress is not None) or (
            "observables" in f
        ) != self.observables:
            f.close()
            raise ParameterError(
                f"{self.path}: the file holds the series {sorted(have)}"
                f"{' and stress' if 'stress' in ice else ''}; append with the same fields, stress "
                "and observables settings it was written with"
            )
        self._step_ds = ice["position/step"]
        self._time_ds = ice["position/time"]
        complete = committed(f)[0]  # a frame a kill cut short is dropped with the later ones
        steps = self._step_ds[()][:complete]
        keep = int(np.searchsorted(steps, sim.step, side="right"))  # frames with step <= now
        for ds in self._all_series_values():
            ds.resize(keep, axis=0)
        self._step_ds.resize(keep, axis=0)
        self._time_ds.resize(keep, axis=0)
        self.frames_written = keep
        self._last_step = int(steps[keep - 1]) if keep else None
        self._on_disk = (keep, self._last_step, float(self._time_ds[keep - 1]) if keep else None)
        if "observables" in f and keep:
            count = DATASETS["observables/failure_count/value"]["path"]
            self._prev = (float(self._time_ds[keep - 1]), int(f[count][keep - 1]))
        # the bond tables as the simulation has them now
        for spec in _BOND_SPECS + _FAILURE_SPECS:
            f[spec["path"]].resize(0, axis=0)
        self._n_bonds = 0
        self._n_failures = 0
        self._rows = [0, 0]
        self._sync_bonds(sim, force=True)
        self._make_commit_record(keep)
        if self._groups and "observables" in f:
            have = (
                set(f["observables/reaction_force"])
                if "reaction_force" in f["observables"]
                else set()
            )
            if have != {_sanitize(label) for label, _ in self._groups}:
                f.close()
                raise ParameterError(
                    f"{self.path}: the file's prescribed groups differ from the "
                    "simulation's; cannot append"
                )

    def _all_series_values(self):
        out = []

        def visit(name, obj):
            if isinstance(obj, h5py.Dataset) and name.endswith("value"):
                out.append(obj)

        self.f["particles"].visititems(visit)
        if "observables" in self.f:
            self.f["observables"].visititems(visit)
        return out

    # ---- frames
    # A frame is gathered on the calling thread (copies of the state at its step) and written by
    # one background thread while the simulation goes on (the core releases the GIL while it
    # runs), so compression and I/O overlap the next steps. One frame is in flight at a time;
    # every file access waits for it first.
    def _append(self, ds: h5py.Dataset, k: int, value) -> None:
        if ds.shape[0] < k + 1:
            ds.resize(k + 1, axis=0)
        ds[k] = value

    def _gather_bonds(self, sim, force: bool = False) -> dict:
        """The bond rows and failure rows that are new since the last frame, by layout path."""
        job: dict = {}
        fl = sim.failures
        # every bond ever made is intact or has failed once: the bond table (all its columns, a
        # copy) is read only when it has rows this file does not have yet
        if force or sim.bond_count() + len(fl) > self._n_bonds:
            b = sim.bonds
            nb = len(b)
            if nb > self._n_bonds:
                s = slice(self._n_bonds, nb)
                cols = {}
                for spec in _BOND_SPECS:  # the layout's bond table: sim.bonds' columns by name
                    if spec["name"] == "bonds":  # (B, 2): the columns i, j
                        cols[spec["path"]] = np.column_stack([b["i"][s], b["j"][s]])
                    else:
                        cols[spec["path"]] = b[spec["name"]][s]
                job["bonds"] = (self._n_bonds, nb, cols)
                self._n_bonds = nb
        nf = len(fl)
        if nf > self._n_failures:
            s = slice(self._n_failures, nf)
            rows = {spec["path"]: np.asarray(fl[spec["name"]][s]) for spec in _FAILURE_SPECS}
            bonds = np.asarray(fl["bond"][s]).astype(np.int64)
            order = np.argsort(bonds, kind="stable")
            idx = bonds[order]
            ok = idx < self._n_bonds
            uniq, first = np.unique(idx[ok], return_index=True)  # h5py needs increasing indices
            # a bond's failure_time and failure_mode columns are its first failure record's
            fixes = {
                _BOND_COLUMN[name]: np.asarray(fl[col][s])[order][ok][first]
                for name, col in (("failure_time", "time"), ("failure_mode", "mode"))
            }
            job["failures"] = (self._n_failures, nf, rows, uniq, fixes)
            self._n_failures = nf
        return job

    def _apply_bonds(self, job: dict) -> None:
        if "bonds" in job:
            lo, hi, cols = job["bonds"]
            for path, values in cols.items():
                d = self._ds(path)
                d.resize(hi, axis=0)
                d[lo:hi] = values
            self._rows[0] = hi
        if "failures" in job:
            lo, hi, rows, uniq, fixes = job["failures"]
            for path, values in rows.items():
                d = self._ds(path)
                d.resize(hi, axis=0)
                d[lo:hi] = values
            self._rows[1] = hi
            if len(uniq):
                for path, values in fixes.items():
                    self._ds(path)[uniq] = values

    def _sync_bonds(self, sim, force: bool = False) -> None:
        self._apply_bonds(self._gather_bonds(sim, force))

    def _gather(self, sim) -> dict:
        """One frame: the values of every series of the layout this output holds, by path."""
        k = self.frames_written
        step, time = int(sim.step), float(sim.time)
        g = sim.grains
        job: dict = {"k": k, "step": step, "time": time, "series": {}}
        stress: dict = {}
        if self.stress is not None or self.observables:
            stress["bonds"] = sim.grain_stress("bonds")
            stress["contacts"] = sim.grain_stress("contacts")
        if self.stress == "all":
            stress["all"] = sim.grain_stress("all")
        job["connectivity"] = self._gather_bonds(sim)
        obs: dict = {}
        if self.observables:
            ke = sim.kinetic_energy()
            nf, nb = self._n_failures, self._n_bonds
            n_intact = sim.bond_count()
            rate = (
                0.0
                if self._prev is None or time <= self._prev[0]
                else (nf - self._prev[1]) / (time - self._prev[0])
            )
            r, h = np.asarray(g.radius), np.asarray(g.thickness)
            sb = _core.h5md_volume_average(stress["bonds"], r, h)
            sc = _core.h5md_volume_average(stress["contacts"], r, h)
            obs = {
                "kinetic_energy_translational": ke["translational"],
                "kinetic_energy_rotational": ke["rotational"],
                "contact_count": sim.contact_count(),
                "bond_count": n_intact,
                "failure_count": nf,
                "broken_fraction": (nb - n_intact) / nb if nb else 0.0,
                "breaking_rate": rate,
                "stress_bonds": sb,
                "stress_contacts": sc,
                "stress": sb + sc,
            }
            self._prev = (time, nf)
        for spec, path, name, ids in self._frame_specs:
            if not path.startswith("particles/"):
                job["series"][path] = sim.group_force(ids) if ids is not None else obs[name]
            elif name == "stress":
                job["series"][path] = stress[self.stress]
            else:
                a = _grain_field(g, name)
                job["series"][path] = a[:, 0].copy() if name == "angle" else a.copy()
        return job

    def _apply(self, job: dict) -> None:
        try:
            self._apply_frame(job)
        except BaseException:
            # before the h5py objects of the failed frame are released (each release would
            # retry the failed writes): nothing more reaches the real file
            detach_hdf5(self.f)
            raise

    def _ds(self, name: str) -> h5py.Dataset:
        """A dataset of the file, kept open while the writer is: a dataset closed while the disk
        is full would fail to write its chunks, where nobody can catch it (h5py's destructors)."""
        d = self._open_ds.get(name)
        if d is None:
            d = self._open_ds[name] = self.f[name]
        return d

    def _apply_frame(self, job: dict) -> None:
        k = job["k"]
        series = job["series"]
        for path in (p for p in series if p.startswith("particles/")):
            self._append(self._ds(path), k, series[path])
        self._apply_bonds(job["connectivity"])
        for path in (p for p in series if not p.startswith("particles/")):
            self._append(self._ds(path), k, series[path])
        self._append(self._step_ds, k, job["step"])
        self._append(self._time_ds, k, job["time"])
        # The frame is complete only once all of it is on disk: flush, then count it, flush again.
        # HDF5 may write any dirty metadata at any moment, so no order of the writes above would
        # do; the commit record changes only after the flush.
        self.f.flush()
        self._commit(k + 1)
        self.f.flush()
        self._on_disk = (k + 1, job["step"], job["time"])

    def _wait(self) -> None:
        """Waits for the frame in flight; raises OutputError if writing it (or an earlier frame)
        failed."""
        fut, self._pending = self._pending, None
        if fut is not None:
            try:
                fut.result()
            except Exception as e:
                self._fail(e, self._in_flight)
        if self._failed is not None:
            raise self._failed

    def holds(self) -> str:
        """What the file holds complete, in words (for messages)."""
        k, step, time = self._on_disk
        if k == 0:
            return f"{self.path} holds no complete frame"
        return (
            f"{self.path} holds frames 0..{k - 1} (the last at step {step}, t = {time:g} s), "
            "readable with floes.load"
        )

    def _fail(self, error: BaseException, job: Optional[tuple]) -> None:
        """Stops this output after a write error: one OutputError, raised now and by every later
        use; the file is closed without further writes (what is on disk stays readable)."""
        from ..errors import OutputError

        what = f"frame {job[0]} (step {job[1]}, t = {job[2]:g} s)" if job else "the file"
        reason = io_reason(error)
        self._failed = OutputError(
            f"{self.path}: writing {what} failed: {reason}. The output stopped there: "
            f"{self.holds()}"
        )
        self._failed.__cause__ = error
        self._abandon()

    def _abandon(self) -> None:
        """Lets go of the file after a failed write, writing nothing more to it.

        HDF5 cannot close a file whose writes fail: it retries them at every later call, at the
        destruction of each h5py object and at exit (a flood of errors, then a crash). So its
        descriptor is pointed at /dev/null first: what HDF5 still writes goes nowhere, the close
        succeeds, and the file keeps what was on disk, whose commit record names only complete
        frames."""
        f, self.f = self.f, None
        if f is None:
            return
        detach_hdf5(f)
        self._step_ds = self._time_ds = self._commit_ds = None
        self._open_ds = {}
        abandon_hdf5(f)

    def write(self, sim) -> None:
        """Writes the current state as one frame (flushed to the file once written)."""
        if self._closed:
            raise ParameterError(
                f"{self.path}: the output is closed; add a new one (append=True) to go on"
            )
        if self.f is None:
            self._open(sim)
        self._check_grains(sim)
        job = self._gather(sim)
        self._wait()
        if self._pool is None:
            from concurrent.futures import ThreadPoolExecutor

            self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="floes-h5md")
        self._in_flight = (job["k"], job["step"], job["time"])
        self._pending = self._pool.submit(self._apply, job)
        self.frames_written = job["k"] + 1
        self._last_step = job["step"]

    def flush(self) -> None:
        """Waits for the frame in flight and flushes the file."""
        self._wait()
        if self.f is not None:
            self.f.flush()

    def close(self) -> None:
        """Writes the frame in flight and closes the file (a later run does not reopen it).

        Raises:
            floes.OutputError: writing the last frame or closing failed (not raised again if
                this output's failure was already raised by ``run``)."""
        self._closed = True
        reported = self._failed is not None
        try:
            try:
                self._wait()
            finally:
                if self._pool is not None:
                    self._pool.shutdown(wait=True)
                    self._pool = None
            if self.f is not None:
                try:
                    self.f.flush()
                    self.f.close()
                    self.f = None
                    self._open_ds = {}
                except Exception as e:
                    self._fail(e, None)
                    raise self._failed from e
        except Exception:
            if not reported:
                raise

    @property
    def closed(self) -> bool:
        """True once ``close`` was called (before the first run the file is not open yet either)."""
        return self._closed

    def __repr__(self):
        when = (
            f"every {self.schedule.every} steps"
            if self.schedule.every
            else f"every {self.schedule.interval:g} s"
        )
        return f"<floes.H5mdWriter {str(self.path)!r} {when}, {self.frames_written} frames>"


# ----------------------------------------------------------------------------- the reader
class Series:
    """A per-grain time series read lazily: ``series[k]`` is frame k (by grain id), ``series[:]``
    all frames; ``len(series)`` the number of frames."""

    def __init__(self, path: Path, name: str, n_frames: int, unit: str):
        self.path, self.name, self.n_frames, self.unit = path, name, n_frames, unit

    def __len__(self):
        return self.n_frames

    def __getitem__(self, k):
        if isinstance(k, (int, np.integer)):
            q = int(k) + (self.n_frames if k < 0 else 0)
            if not 0 <= q < self.n_frames:
                raise IndexError(
                    f"frame {k} is out of range; the file holds {self.n_frames} frames"
                )
            k = q
        elif isinstance(k, slice):
            k = slice(*k.indices(self.n_frames))
        else:
            raise TypeError("index frames with an integer or a slice")
        with open_for_reading(self.path) as f:
            return f[self.name][k]

    def __repr__(self):
        return f"<floes series {self.name}: {self.n_frames} frames [{self.unit}]>"


class Trajectory:
    """An H5MD output read back (``floes.load``). Arrays are NumPy; frames index the time series.

    Attributes:
        step (T,), time (T,) [s]: of each frame.
        id, radius [m], thickness [m], material, mass [kg] (N,): fixed grain properties by id.
        position [m], velocity [m/s], omega [rad/s], tilt [rad], ... : ``Series`` (``[k]`` → (N, ·)).
        observables (dict name → array (T, ...)): kinetic_energy_translational [J], ...,
            broken_fraction [-], breaking_rate [1/s], stress [Pa], reaction_force/<group> [N].
        bonds (Table): every bond of the run: i, j, type, thickness [m], created [s],
            failure_time [s] (NaN while intact), failure_mode.
        failures (Table): time [s], i, j, x, y [m], mode, bond.
        box (dict | None): lo, hi [m], periodic.
        case_toml (str | None), parameters (dict), creator (dict).
    """

    def __init__(self, path):
        self.path = Path(path)
        for w in list(_OPEN_WRITERS):  # a writer of this process: its frame in flight first
            if w.f is not None and w.path.resolve() == self.path.resolve():
                w.flush()
        with open_for_reading(self.path, "an H5MD output of floes") as f:
            kind = _plain(f.attrs.get("floes_kind", ""))
            if kind == "checkpoint":
                raise ParameterError(
                    f"{self.path} is a floes checkpoint, not an output; continue it with "
                    "floes.Simulation.restore(path) or `floes run --restart`"
                )
            if kind == "prepared-case":
                raise ParameterError(
                    f"{self.path} is a prepared case (floes prepare), not an output; run it with "
                    "`floes-sim`"
                )
            if "particles/ice" not in f or "h5md" not in f:
                raise ParameterError(
                    f"{self.path} is an HDF5 file but not an H5MD output of floes (it has no "
                    "particles/ice group)"
                )
            ice = f["particles/ice"]
            # only the complete frames and table rows (a killed writer may have left a part)
            n, n_bond_rows, n_failure_rows = committed(f)
            self.step = ice["position/step"][()][:n]
            self.time = ice["position/time"][()][:n]
            self.n_frames = n
            for spec in _GRAIN_SPECS:  # the fixed grain properties of the layout
                setattr(self, spec["name"], f[spec["path"]][()] if spec["path"] in f else None)
            self.fields = []
            for name in list(FIELDS) + ["stress"]:
                if name in ice and "value" in ice[name]:
                    unit = ice[name]["value"].attrs.get("unit", "")
                    setattr(self, name, Series(self.path, f"particles/ice/{name}/value", n, unit))
                    self.fields.append(name)
            self.box = None
            if "box" in ice and "edges" in ice["box"]:
                lo = np.asarray(ice["box"].attrs.get("lower", [0.0, 0.0]))
                edges = ice["box/edges"][()]
                self.box = {
                    "lo": lo,
                    "hi": lo + edges,
                    "periodic": [b == "periodic" for b in _strs(ice["box"].attrs["boundary"])],
                }
            self.observables: dict = {}
            self.units: dict = {}
            if "observables" in f:

                def visit(name, obj):
                    if isinstance(obj, h5py.Group) and "value" in obj:
                        self.observables[name] = obj["value"][()][:n]
                        self.units[name] = obj["value"].attrs.get("unit", "")

                f["observables"].visititems(visit)
            con = f["connectivity"] if "connectivity" in f else None
            if con is not None:
                nb, nf = n_bond_rows, n_failure_rows
                cols = {}  # the layout's bond table by sim.bonds' column names
                for spec in _BOND_SPECS:
                    v = f[spec["path"]][:nb]
                    if spec["name"] == "bonds":
                        cols["i"], cols["j"] = v[:, 0], v[:, 1]
                    else:
                        cols[spec["name"]] = v
                failure_time, failure_mode = cols["failure_time"], cols["failure_mode"]
                dt = float(_plain(f["parameters"].attrs["dt"])) if "parameters" in f else np.nan
                if np.isfinite(dt):
                    # a failure recorded for a frame that did not complete has not happened yet
                    last = int(self.step[-1]) if n else -1
                    later = np.isfinite(failure_time) & (
                        np.rint(np.nan_to_num(failure_time) / dt) > last
                    )
                    failure_time = np.where(later, np.nan, failure_time)
                    failure_mode = np.where(later, 0, failure_mode).astype(failure_mode.dtype)
                cols["failure_time"], cols["failure_mode"] = failure_time, failure_mode
                self.bonds = Table(cols)
                self.failures = Table({d["name"]: f[d["path"]][:nf] for d in _FAILURE_SPECS})
            else:
                self.bonds = Table(i=np.zeros(0, np.int64), j=np.zeros(0, np.int64))
                self.failures = Table()
            p = f["parameters"] if "parameters" in f else None
            self.parameters = {k: _plain(v) for k, v in p.attrs.items()} if p is not None else {}
            for name in ("case_toml", "recipe"):
                if p is not None and name in p:
                    self.parameters[name] = _plain(p[name][()])
            self.case_toml = self.parameters.get("case_toml")
            self.dt = float(self.parameters.get("dt", np.nan))
            self.creator = {k: _plain(v) for k, v in f["h5md/creator"].attrs.items()}

    def __len__(self):
        return self.n_frames

    @property
    def n_grains(self) -> int:
        return len(self.id)

    def index(self, time: float) -> int:
        """The index of the frame nearest to `time` [s]."""
        if self.n_frames == 0:
            raise ParameterError(f"{self.path}: the file holds no frame")
        t = number("time", time, "s")
        return int(np.argmin(np.abs(self.time - t)))

    def _frame(self, k: Optional[int], time: Optional[float]) -> int:
        if k is not None and time is not None:
            raise ParameterError("give a frame index or a time [s], not both")
        if time is not None:
            return self.index(time)
        k = -1 if k is None else int(k)
        q = k + self.n_frames if k < 0 else k
        if not 0 <= q < self.n_frames:
            raise IndexError(f"frame {k} is out of range; the file holds {self.n_frames} frames")
        return q

    def snapshot(self, k: Optional[int] = None, time: Optional[float] = None) -> dict:
        """All per-grain arrays of one frame (by index, default the last, or nearest to `time`)."""
        q = self._frame(k, time)
        out = {
            "step": int(self.step[q]),
            "time": float(self.time[q]),
            "id": self.id,
            "radius": self.radius,
            "thickness": self.thickness,
        }
        for name in self.fields:
            out[name] = getattr(self, name)[q]
        return out

    def _intact_at(self, q: int) -> np.ndarray:
        step = self.step[q]
        b = self.bonds
        if len(b) == 0:
            return np.zeros(0, dtype=bool)
        created = np.rint(b["created"] / self.dt).astype(np.int64)
        failed = b["failure_time"]
        broken = np.isfinite(failed) & (np.rint(np.nan_to_num(failed) / self.dt) <= step)
        return (created <= step) & ~broken

    def bonds_at(self, k: Optional[int] = None, time: Optional[float] = None) -> Table:
        """The bonds intact at frame k (or nearest to `time`): rebuilt from the bond table's
        creation and failure records. Columns as ``bonds`` plus ``index`` (row in ``bonds``)."""
        q = self._frame(k, time)
        keep = self._intact_at(q)
        out = Table({name: col[keep] for name, col in self.bonds.items()})
        out["index"] = np.flatnonzero(keep)
        return out

    def floes_at(self, k: Optional[int] = None, time: Optional[float] = None):
        """The floes at frame k (``floes.analysis.Floes``), from the intact bonds at that frame."""
        from ..analysis import find_floes_from_arrays

        q = self._frame(k, time)
        if "position" not in self.fields:
            raise ParameterError(f"{self.path}: no position series; floes need positions")
        b = self.bonds_at(q)
        return find_floes_from_arrays(
            self.id, self.position[q], self.radius, b["i"], b["j"], box=self.box
        )

    def __repr__(self):
        span = f"t = {self.time[0]:g} .. {self.time[-1]:g} s" if self.n_frames else "no frames"
        return (
            f"<floes.Trajectory {str(self.path)!r}: {len(self.id)} grains, {self.n_frames} frames "
            f"({span}), {len(self.bonds)} bonds>"
        )


def _strs(a) -> list:
    return [x.decode() if isinstance(x, bytes) else str(x) for x in np.atleast_1d(a)]


def _plain(v):
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray):
        return v.tolist() if v.dtype.kind != "O" else _strs(v)
    if isinstance(v, np.generic):
        return v.item()
    return v


def load(path) -> Trajectory:
    """Reads an H5MD output of floes (also one whose run was killed) into a ``Trajectory``.

    Examples:
        >>> traj = floes.load("out.h5")                               # doctest: +SKIP
        >>> traj.time, traj.position[-1], traj.bonds_at(-1)           # doctest: +SKIP
    """
    return Trajectory(path)


def file_kind(path) -> str:
    """'output', 'checkpoint', 'prepared-case' or 'hdf5' (another HDF5 file)."""
    with open_for_reading(path) as f:
        kind = f.attrs.get("floes_kind", None)
        if isinstance(kind, bytes):
            kind = kind.decode()
        if kind is None and "particles" in f and "h5md" in f:
            return "output"
        return kind or "hdf5"


# ----------------------------------------------------------------------------- the layout in words
_WHEN_WORDS = {
    "always": "always",
    "bounded": "with a box",
    "default_field": "in `fields` (default)",
    "field": "in `fields`",
    "stress": "`stress` given",
    "observables": "observables on",
    "group": "per group",
    "group_observables": "per group, observables on",
    "case": "from a case",
}


def _shape_words(spec: dict) -> str:
    dims = [str(x) for x in spec["shape"]]
    if spec["role"] in ("series", "clock"):
        dims = ["T", *dims]
    elif spec["role"] == "table":
        dims = ["R", *dims]
    return "(" + ", ".join(dims) + ("," if len(dims) == 1 else "") + ")"


def layout_table() -> str:
    """docs/output.md's layout tables (markdown), generated from the layout (LAYOUT)."""
    lines = [
        "| dataset | role | dtype | shape | unit | written | description |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for d in LAYOUT["datasets"]:
        lines.append(
            f"| `{d['path']}` | {d['role']} | {d['dtype']} | {_shape_words(d)} | "
            f"{d['unit'] or '-'} | {_WHEN_WORDS[d['when']]} | {d['description']} |"
        )
    lines += [
        "",
        "| object | attribute | dtype | size | written | description |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for a in LAYOUT["attributes"]:
        size = "scalar" if a["size"] == 0 else str(a["size"])
        lines.append(
            f"| `/{a['path']}` | `{a['name']}` | {a['dtype']} | {size} | {_WHEN_WORDS[a['when']]} | "
            f"{a['description'].replace('|', '&#124;')}{' (provenance)' if a['provenance'] else ''} |"
        )
    return "\n".join(lines) + "\n"


__all__ = [
    "H5mdWriter",
    "Schedule",
    "Series",
    "Table",
    "Trajectory",
    "clear_status_flags",
    "file_kind",
    "git_revision",
    "load",
    "open_for_append",
    "open_for_reading",
    "provenance",
    "write_h5md_header",
    "write_structured",
]

