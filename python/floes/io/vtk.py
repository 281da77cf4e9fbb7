"""Export of an output to ParaView: one VTK PolyData file (.vtp, XML, binary) per frame and a .pvd
collection indexing them by time. Grains are points (with vertices) carrying radius, thickness, id,
material and the per-grain series; intact bonds at each frame are lines between their grains.

    floes.io.export_vtk("out.h5", "vtk/")     # or: floes export out.h5 --vtk vtk/

In ParaView: open vtk/<name>.pvd, apply a Glyph filter (sphere or 2-D disk, scale by radius,
scale factor 2 for diameter) to see the grains; the lines are the bonds.
Bonds across a periodic edge are drawn as straight lines between the grain centres.
"""

from __future__ import annotations

import base64
from pathlib import Path
from typing import Optional, Sequence
from xml.sax.saxutils import quoteattr

import numpy as np

from ..errors import ParameterError
from .h5md import load

_VTK_TYPES = {
    np.dtype("float64"): "Float64",
    np.dtype("float32"): "Float32",
    np.dtype("int64"): "Int64",
    np.dtype("int32"): "Int32",
    np.dtype("int8"): "Int8",
    np.dtype("uint8"): "UInt8",
}


def _array(name: Optional[str], data: np.ndarray, components: int = 1) -> str:
    a = np.ascontiguousarray(data)
    if a.dtype not in _VTK_TYPES:
        a = a.astype(np.float64)
    raw = a.astype(a.dtype.newbyteorder("<"), copy=False).tobytes()
    header = np.array([len(raw)], dtype="<u8").tobytes()
    text = (base64.b64encode(header) + base64.b64encode(raw)).decode("ascii")
    nm = f" Name={quoteattr(name)}" if name else ""
    nc = f' NumberOfComponents="{components}"' if components != 1 else ""
    return f'<DataArray type="{_VTK_TYPES[a.dtype]}"{nm}{nc} format="binary">{text}</DataArray>'


def write_vtp(path, position: np.ndarray, point_data: dict, lines: np.ndarray) -> None:
    """One PolyData file: points at `position` (N, 2) (z = 0), a vertex per point, `lines` (B, 2)
    point indices, and point arrays (N,) or (N, k)."""
    n = len(position)
    pts = np.zeros((n, 3))
    pts[:, :2] = position
    b = len(lines)
    out = [
        '<?xml version="1.0"?>',
        '<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">',
        "<PolyData>",
        f'<Piece NumberOfPoints="{n}" NumberOfVerts="{n}" NumberOfLines="{b}" NumberOfStrips="0" '
        'NumberOfPolys="0">',
    ]
    out.append('<PointData Scalars="radius">')
    for name, values in point_data.items():
        v = np.asarray(values)
        out.append(_array(name, v, 1 if v.ndim == 1 else v.shape[1]))
    out.append("</PointData>")
    out.append("<Points>" + _array("Points", pts, 3) + "</Points>")
    out.append(
        "<Verts>"
        + _array("connectivity", np.arange(n, dtype=np.int64))
        + _array("offsets", np.arange(1, n + 1, dtype=np.int64))
        + "</Verts>"
    )
    out.append(
        "<Lines>"
        + _array("connectivity", np.asarray(lines, dtype=np.int64).reshape(-1))
        + _array("offsets", 2 * np.arange(1, b + 1, dtype=np.int64))
        + "</Lines>"
    )
    out += ["</Piece>", "</PolyData>", "</VTKFile>"]
    Path(path).write_text("\n".join(out), encoding="ascii")


def export_vtk(
    h5_path, folder, frames: Optional[Sequence[int]] = None, stem: Optional[str] = None
) -> Path:
    """Writes `folder`/<stem>_<k>.vtp for the frames (default all) and `folder`/<stem>.pvd.

    Returns:
        Path: the .pvd file.
    """
    traj = load(h5_path)
    if "position" not in traj.fields:
        raise ParameterError(f"{h5_path}: the output has no position series; nothing to export")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    stem = stem or Path(h5_path).stem
    ks = (
        range(traj.n_frames) if frames is None else [int(k) % max(1, traj.n_frames) for k in frames]
    )
    index_of = np.empty(int(traj.id.max()) + 1 if len(traj.id) else 0, dtype=np.int64)
    index_of[traj.id] = np.arange(len(traj.id))
    entries = []
    for k in ks:
        snap = traj.snapshot(k)
        data = {
            "radius": traj.radius,
            "thickness": traj.thickness,
            "id": traj.id,
            "material": traj.material,
        }
        for name in traj.fields:
            if name in ("position", "stress"):
                continue
            v = snap[name]
            if name in ("velocity", "force"):  # pad in-plane vectors to 3 components for ParaView
                v = np.column_stack([v, np.zeros(len(v))])
            data[name] = v
        if "stress" in traj.fields:
            data["stress"] = snap["stress"].reshape(len(traj.id), 4)
        b = traj.bonds_at(k)
        lines = (
            np.column_stack([index_of[b["i"]], index_of[b["j"]]])
            if len(b)
            else np.zeros((0, 2), np.int64)
        )
        name = f"{stem}_{k:06d}.vtp"
        write_vtp(folder / name, snap["position"], data, lines)
        entries.append((snap["time"], name))
    pvd = folder / f"{stem}.pvd"
    body = "\n".join(
        f'<DataSet timestep="{t!r}" group="" part="0" file={quoteattr(n)}/>' for t, n in entries
    )
    pvd.write_text(
        '<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1" '
        f'byte_order="LittleEndian">\n<Collection>\n{body}\n</Collection>\n</VTKFile>\n',
        encoding="ascii",
    )
    return pvd


__all__ = ["export_vtk", "write_vtp"]
