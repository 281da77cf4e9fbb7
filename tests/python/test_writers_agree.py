"""The two H5MD writers follow one layout (docs/output.md "Layout", cpp/floes/io/H5mdLayout.h):
a case with a periodic box, bonds, failures, forcing, prescribed motion and several frames, run through
`floes run` (the Python writer) and through `floes prepare` + `floes-sim` (the C++ writer), gives
two files that hold the same groups, links, datasets, dtypes, shapes, chunks, filters, attributes
and values, bitwise, apart from the provenance listed in PROVENANCE. Both files hold exactly the
layout's datasets, and docs/output.md's layout table is the one generated from it.

Never skipped in CI: without floes-sim the test skips, which FLOES_NO_SKIP=1 turns into a failure."""

from __future__ import annotations

import re
from pathlib import Path

import floes
import h5py
import numpy as np
import pytest
from cli_tools import floes_sim, run_program
from floes import cli
from floes.io import h5md

ROOT = Path(__file__).resolve().parents[2]

# What may differ between the two files, and why: who wrote them and with what. Nothing else.
PROVENANCE = {
    # attributes (object path, name): every one of h5md/creator (name "floes" vs "floes-sim",
    # the version and git revision, the build; the Python writer adds python, numpy, h5py, hdf5)
    "attributes": {("h5md/creator", "*")},
}

CASE = """
[simulation]
dt = 5e-4
contact = "hertz-disk"
seed = 7

[box]
lo = [-100.0, -50.0]
hi = [400.0, 250.0]
periodic = [true, false]

[materials.ice]
density = 910.0
young = 6e9
poisson = 0.33
friction = 0.7
restitution = 0.5

[[grains]]
material = "ice"
thickness = 1.5
[grains.dense_packing]
size = [300.0, 200.0]
radius = [8.0, 20.0]
seed = 3

[bond_types.ice]
width_ratio = 1.0
length_ratio = 0.8
young = 6e9
stiffness_ratio = 2.5
tensile_strength = 1.5e4
compressive_strength = 1e6
shear_strength = 1e6
thickness = 1.0
thickness_spread = 0.2
retention = 0.995

[[bond_neighbours]]
max_gap = 1.0
bond_type = "ice"

[[prescribe_motion]]
name = "bottom"
band = {axis = "y", below = 30.0}
velocity = [0.0, 0.0]

[[prescribe_motion]]
name = "top édge"      # a label that is not ASCII: both writers name it top___dge
band = {axis = "y", above = 170.0}
velocity = {start = [0.0, 0.0], end = [0.0, 0.2], t0 = 0.0, t1 = 0.2}

[forcing.drag]
skin_air = 1.7e-3
skin_water = 5.5e-3
form_air = 0.1
form_water = 0.1

[forcing]
wind = [10.0, 2.0]
current = [0.1, -0.05]
latitude = 75.0

[run]
time = 0.3

[output]
every = 100
fields = ["position", "velocity", "omega", "tilt", "angle", "force", "moment"]
stress = "all"
"""


@pytest.fixture(scope="module")
def outputs(tmp_path_factory):
    """The case run by `floes run` (py.h5) and by `floes prepare` + `floes-sim` (sim.h5)."""
    exe = floes_sim()
    if exe is None:
        pytest.skip("floes-sim is not built here")
    d = tmp_path_factory.mktemp("agree")
    case = d / "case.toml"
    case.write_text(CASE)
    assert cli.main(["run", str(case), "-o", str(d / "py.h5"), "--quiet"]) == 0
    assert cli.main(["prepare", str(case), "-o", str(d / "case.h5")]) == 0
    run_program([exe, "case.h5", "-o", "sim.h5", "--threads", "1"], cwd=d, check=0)
    return d / "py.h5", d / "sim.h5"


# ----------------------------------------------------------------------------- a file's contents
def _plain_attr(f: h5py.File, obj, name: str):
    """(dtype, shape, value) of an attribute; a reference by the path it points to."""
    aid = obj.attrs.get_id(name)
    value = obj.attrs[name]
    if isinstance(value, h5py.Reference):
        value = f[value].name
    elif isinstance(value, np.ndarray):
        value = value.tolist() if value.dtype.kind == "O" else (value.dtype.str, value.tobytes())
    elif isinstance(value, np.generic):
        value = (value.dtype.str, value.tobytes())
    return (aid.dtype.str, h5py.check_string_dtype(aid.dtype), aid.shape, value)


def _dataset(d: h5py.Dataset) -> dict:
    dcpl = d.id.get_create_plist()
    out = {
        "dtype": d.dtype.str,
        "string": h5py.check_string_dtype(d.dtype),
        "shape": d.shape,
        "maxshape": d.maxshape,
        "chunks": d.chunks,
        "compression": d.compression,
        "compression_opts": d.compression_opts,
        "shuffle": d.shuffle,
        "fletcher32": d.fletcher32,
        "scaleoffset": d.scaleoffset,
        "fillvalue": np.asarray(d.fillvalue).tobytes() if d.dtype.kind != "O" else None,
        "layout": dcpl.get_layout(),
    }
    v = d[()]
    out["value"] = v if isinstance(v, (bytes, str)) else np.asarray(v).tobytes()
    return out


def contents(path: Path) -> dict:
    """Every link of the file (hard links to one object named by the first path reaching it),
    every group's and dataset's attributes, every dataset's storage and its values as bytes."""
    items: dict = {}
    seen: dict = {}
    with h5py.File(path, "r") as f:
        items["<file>"] = {"libver": f.libver, "userblock": f.userblock_size}

        def walk(group, prefix):
            for name in sorted(group):
                obj = group[name]
                p = f"{prefix}{name}"
                key = (obj.id.fileno, h5py.h5o.get_info(obj.id).addr)
                first = seen.setdefault(key, p)
                entry = {"object": first, "kind": type(obj).__name__}
                entry["attrs"] = {a: _plain_attr(f, obj, a) for a in sorted(obj.attrs)}
                if isinstance(obj, h5py.Dataset):
                    entry.update(_dataset(obj))
                items[p] = entry
                if isinstance(obj, h5py.Group) and first == p:
                    walk(obj, p + "/")

        items["/"] = {"attrs": {a: _plain_attr(f, f, a) for a in sorted(f.attrs)}}
        walk(f, "")
    return items


def _drop_provenance(items: dict) -> dict:
    out = {}
    for p, entry in items.items():
        entry = dict(entry)
        if "attrs" in entry:
            entry["attrs"] = {
                a: v
                for a, v in entry["attrs"].items()
                if (p, "*") not in PROVENANCE["attributes"] and (p, a) not in PROVENANCE["attributes"]
            }
        out[p] = entry
    return out


def differences(a: dict, b: dict) -> list:
    out = [f"only in the first: {p}" for p in sorted(a.keys() - b.keys())]
    out += [f"only in the second: {p}" for p in sorted(b.keys() - a.keys())]
    for p in sorted(a.keys() & b.keys()):
        for k in sorted(a[p].keys() | b[p].keys()):
            x, y = a[p].get(k), b[p].get(k)
            if k == "attrs":
                for n in sorted((x or {}).keys() | (y or {}).keys()):
                    if (x or {}).get(n) != (y or {}).get(n):
                        out.append(f"{p} attribute {n}: {(x or {}).get(n)!r:.200} != {(y or {}).get(n)!r:.200}")
            elif x != y:
                out.append(f"{p} {k}: {x!r:.200} != {y!r:.200}")
    return out


# ----------------------------------------------------------------------------- the tests
def test_the_exemptions_are_the_layouts_provenance():
    # the attributes the layout marks as provenance are exactly those exempted here
    marked = {(a["path"], a["name"]) for a in h5md.LAYOUT["attributes"] if a["provenance"]}
    assert marked == {k for k in h5md.ATTRIBUTES if k[0] == "h5md/creator"}
    assert not [d["path"] for d in h5md.LAYOUT["datasets"] if d["provenance"]]


def test_floes_run_and_floes_sim_write_the_same_file(outputs):
    py, sim = outputs
    a, b = contents(py), contents(sim)
    with h5py.File(py, "r") as f, h5py.File(sim, "r") as g:
        assert f["h5md/creator"].attrs["name"] == "floes" and g["h5md/creator"].attrs["name"] == "floes-sim"
    traj = floes.load(py)  # the case holds what the comparison must cover
    assert traj.n_frames == 7 and len(traj.bonds) > 50 and len(traj.failures) > 0
    assert len([n for n in traj.observables if n.startswith("reaction_force/")]) == 2
    assert "reaction_force/top___dge" in traj.observables
    assert not np.all(traj.observables["reaction_force/bottom"] == 0)
    diff = differences(_drop_provenance(a), _drop_provenance(b))
    assert not diff, "\n".join(diff[:40])


def _layout_path(path: str) -> str | None:
    """The layout entry of a file's dataset path (prescribed groups by "<group>")."""
    if path in h5md.DATASETS:
        return path
    for p in h5md.DATASETS:
        if "<group>" in p and re.fullmatch(re.escape(p).replace("<group>", "[^/]+"), path):
            return p
    return None


def test_both_files_hold_exactly_the_layouts_datasets(outputs):
    n = floes.load(outputs[0]).n_grains
    for path in outputs:
        with h5py.File(path, "r") as f:
            clock = {d["name"]: f[d["path"]] for d in h5md.DATASETS.values() if d["role"] == "clock"}
            found = []

            def visit(name, obj, f=f, clock=clock, found=found):
                if not isinstance(obj, h5py.Dataset) or name.startswith("parameters/case/"):
                    return  # parameters/case/...: the case's keys, as the case has them
                leaf = name.rsplit("/", 1)[-1]
                if leaf in clock and obj == clock[leaf]:  # the clock, by any of its hard links
                    name = next(d["path"] for d in h5md.DATASETS.values() if d["role"] == "clock" and d["name"] == leaf)
                spec = h5md.DATASETS.get(_layout_path(name))
                assert spec is not None, f"{path.name}: {name} is not in the layout"
                found.append(spec["path"])
                k = len(f[name]) if spec["when"] == "group" else len(f[name.rsplit("/", 1)[0]].attrs.get("ids", []))
                shape, _, chunks = floes._core.h5md_shape(spec["path"], n, k)
                want = h5md._dtype(spec["dtype"])
                assert obj.dtype == want, (name, obj.dtype, want)
                assert obj.chunks == chunks, (name, obj.chunks, chunks)
                assert (obj.compression == "gzip") == spec["compressed"], name
                assert obj.attrs.get("unit", "") == spec["unit"], name
                if spec["extendible"]:
                    assert obj.shape[1:] == tuple(shape[1:]) and obj.maxshape[0] is None, name
                else:
                    assert obj.shape == tuple(shape), name
                group = f[name.rsplit("/", 1)[0]]
                if spec["links_clock"]:
                    assert group["step"] == clock["step"] and group["time"] == clock["time"], name

            f.visititems(visit)
            # the case turns every entry of the layout on
            missing = set(h5md.DATASETS) - set(found)
            assert not missing, (path.name, missing)
            for (p, name), spec in h5md.ATTRIBUTES.items():
                if "<group>" in p or spec["provenance"]:
                    continue
                assert name in f[p or "/"].attrs, (path.name, p, name)
            # and no attribute outside the layout (units are the datasets' entries)
            objects = [("", f)]
            f.visititems(lambda name, obj, objects=objects: objects.append((name, obj)))
            for name, obj in objects:
                if name.startswith("parameters/case"):
                    continue
                where = re.sub(r"^observables/reaction_force/[^/]+$", "observables/reaction_force/<group>", name)
                for a in obj.attrs:
                    assert a == "unit" or (where, a) in h5md.ATTRIBUTES, (path.name, name, a)


def test_the_docs_layout_table_is_the_layouts():
    text = (ROOT / "docs" / "output.md").read_text()
    begin, end = "<!-- layout table: begin", "<!-- layout table: end -->"
    assert begin in text and end in text, "docs/output.md has no generated layout table"
    block = text[text.index(begin) : text.index(end)]
    body = block[block.index("-->") + 3 :].strip()
    assert body == h5md.layout_table().strip(), (
        "docs/output.md's layout table differs from the layout; regenerate it with "
        "`python -c 'from floes.io import h5md; print(h5md.layout_table(), end=\"\")'`"
    )
