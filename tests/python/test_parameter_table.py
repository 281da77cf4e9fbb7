"""One table of parameters (cpp/floes/Parameters.cc, floes._core.parameter_ranges()): every range
is refused at the same value, with the same message, by the Python classes before any C++ runs,
by the case-file models, and by the core for a direct user; the docs show the table's ranges; and
the table holds the model's ranges (docs/model.md §1, §3, §4; Eqs. 10-17), written out here
independently."""

from __future__ import annotations

import ast
import math
import re
from pathlib import Path

import floes
import numpy as np
import pytest
from floes import _core
from floes import _validate as v
from floes.config import Case, CaseError, parameter_markdown

DOCS = Path(__file__).resolve().parents[2] / "docs"
TABLE = _core.parameter_ranges()
NUMERIC = [p for p in TABLE if not p["choices"]]
LAW_NAMES = [law["name"] for law in _core.contact_laws()]


def entry(group, name):
    return next(p for p in TABLE if p["group"] == group and p["name"] == name)


# --------------------------------------------------------------------- the model's ranges
# (lo, lo_open, hi, hi_open), from the model, not from the table: a mutated bound fails here
MODEL_RANGES = {
    ("material", "density"): (0, True, math.inf, True),  # m = π ρ h r² > 0
    ("material", "young"): (0, True, math.inf, True),
    ("material", "poisson"): (-1, True, 0.5, True),  # a stable isotropic solid: -1 < ν < 1/2
    ("material", "friction"): (0, False, math.inf, True),  # Eq. 10: cap μ|F_n| >= 0
    ("material", "restitution"): (0, True, 1, False),  # β = ln e / √(ln² e + π²) needs e > 0; e ≤ 1
    ("bond_type", "width_ratio"): (0, True, 1, False),  # λ_R ∈ (0, 1]
    ("bond_type", "length_ratio"): (0, True, 1, False),  # λ_b ∈ (0, 1]
    ("bond_type", "retention"): (0, True, 1, False),  # γ_d ∈ (0, 1] (Eqs. 14-17)
    ("bond_type", "thickness_spread"): (0, False, 2.0, True),  # h_m − δ_h/2 > 0: δ_h < 2 h_m
    ("bond_type", "young"): (0, True, math.inf, True),
    ("bond_type", "tensile_strength"): (0, True, math.inf, True),
    ("simulation", "dt"): (0, True, math.inf, True),
    ("simulation", "dt_safety"): (0, True, 1, False),  # docs/model.md §8: s ∈ (0, 1]
    ("linear", "stiffness"): (0, True, math.inf, True),
    ("drag", "skin_air"): (0, False, math.inf, True),  # Eqs. 28-29: coefficients >= 0
    # grains (docs/model.md §1): m_i = π ρ h_i r_i² > 0 and the contact radius r_i > 0
    ("grain", "radius"): (0, True, math.inf, True),
    ("grain", "thickness"): (0, True, math.inf, True),
    # bonding (docs/bonds.md): a gap d − r_i − r_j >= 0 (0: touching grains only); a repeat
    # interval > 0
    ("bonding", "max_gap"): (0, False, math.inf, True),
    ("bonding", "every"): (0, True, math.inf, True),
    # waves (docs/model.md §5, Eq. 31): a_n [m] of a component may be 0; ω_n = 2π/T_n > 0;
    # directions and phases are any angle [rad]; a depth H > 0 (tanh kH); S(t/t_ramp) with
    # t_ramp >= 0 (0: on at once); g > 0
    ("waves", "amplitude"): (0, False, math.inf, True),
    ("waves", "period"): (0, True, math.inf, True),
    ("wave_spec", "omega"): (0, True, math.inf, True),
    ("waves", "direction"): (-math.inf, True, math.inf, True),
    ("waves", "phase"): (-math.inf, True, math.inf, True),
    ("waves", "depth"): (0, True, math.inf, True),
    ("waves", "ramp"): (0, False, math.inf, True),
    ("waves", "gravity"): (0, True, math.inf, True),
    # JONSWAP: H_s = 4 √m0 > 0, T_p > 0, peak enhancement γ >= 1 (γ = 1: Pierson-Moskowitz),
    # cos^(2s) spreading with s > 0, at least one frequency and direction, numpy seeds >= 0
    ("jonswap", "hs"): (0, True, math.inf, True),
    ("jonswap", "tp"): (0, True, math.inf, True),
    ("jonswap", "gamma"): (1, False, math.inf, True),
    ("jonswap", "spreading"): (0, True, math.inf, True),
    ("jonswap", "n_frequencies"): (1, False, math.inf, True),
    ("jonswap", "n_directions"): (1, False, math.inf, True),
    ("jonswap", "seed"): (0, False, math.inf, True),
}


@pytest.mark.parametrize("key", sorted(MODEL_RANGES))
def test_the_table_holds_the_models_ranges(key):
    p = entry(*key)
    lo, lo_open, hi, hi_open = MODEL_RANGES[key]
    got_hi = p["hi_of"]["factor"] if p["hi_of"] else p["hi"]
    assert (p["lo"], p["lo_open"], got_hi, p["hi_open"]) == (lo, lo_open, hi, hi_open)


def test_relative_ends_and_choices():
    assert entry("bond_type", "thickness_spread")["hi_of"] == {"parameter": "thickness", "factor": 2.0}
    assert entry("box", "hi")["lo_of"] == {"parameter": "lo", "factor": 1.0}
    assert entry("simulation", "quasi3d")["choices"] == ["planar", "design", "heave"]
    assert entry("waves", "average")["choices"] == ["diameter", "disk"]
    assert all(entry("jonswap", n)["integer"] for n in ("n_frequencies", "n_directions", "seed"))
    assert entry("simulation", "sort_every")["integer"] and entry("simulation", "sort_every")["lo"] == 1
    # the linear law's parameters are the table's group named after it
    laws = {law["name"]: law for law in _core.contact_laws()}
    assert laws["linear"]["parameters"] == [entry("linear", "stiffness")]
    assert laws["hertz-disk"]["parameters"] == laws["hertz"]["parameters"] == []


# --------------------------------------------------------------------- the same refusal everywhere
WAVE_ARRAYS = {"amplitude", "period", "direction", "phase"}  # one value per component


def label_of(group, name):
    """How a message names the parameter: per-component wave parameters by their first index."""
    return f"{name}[0]" if group == "waves" and name in WAVE_ARRAYS else name


def py_call(group, name, value):
    """The Python API with one parameter set to `value` (the rest valid)."""
    if group == "material":
        floes.Material(**{name: value})
    elif group == "bond_type":
        floes.BondType(**{name: value})
    elif group == "simulation":
        floes.Simulation(**{"dt": 1e-3, name: value})
    elif group == "linear":
        floes.Linear(**{name: value})
    elif group == "drag":
        kw = dict(skin_air=0.0, skin_water=0.0, form_air=0.0, form_water=0.0)
        kw[name] = value
        floes.Simulation(dt=1e-3).set_drag(**kw)
    elif group == "box":
        floes.Box(lo=(value, 0.0), hi=(1e9, 1.0)) if name == "lo" else floes.Box(hi=(value, 1.0))
    elif group == "grain":
        kw = {"radius": 1.0, "thickness": 1.0, name: value}
        floes.Simulation(dt=1e-3).add_grains([[0.0, 0.0]], material=floes.Material(), **kw)
    elif group == "bonding":
        sim = floes.Simulation(dt=1e-3)
        sim.add_grains([[0.0, 0.0], [2.0, 0.0]], 1.0, 1.0, floes.Material())
        if name == "max_gap":
            sim.bond_neighbours(value, floes.BondType())
        else:
            sim.schedule_bonding(0.0, floes.BondType(), every=value)
    elif group == "waves":
        kw = {"amplitude": [1.0], "period": [10.0]}
        kw[name] = [value] if name in WAVE_ARRAYS else value
        floes.Waves(**kw)
    elif group == "jonswap":
        floes.Waves.jonswap(**{"hs": 1.0, "tp": 10.0, "n_frequencies": 2, "n_directions": 2,
                               name: value})
    else:  # pragma: no cover - a new group needs its call here
        raise AssertionError(f"no Python call for group {group}")


def core_call(group, name, value):
    """The core directly (floes._core), with one parameter set to `value`."""
    if group == "material":
        kw = dict(density=910.0, young=6e9, poisson=0.33, friction=0.7, restitution=0.5)
        kw[name] = value
        _core.Simulation(dt=1e-3).add_material(**kw)
    elif group == "bond_type":
        names = [p["name"] for p in v.parameter_group("bond_type")]
        kw = dict(zip(names, (1.0, 0.8, 6e9, 2.5, 1e5, 1e6, 1e6, 1.0, 0.0, 1.0, 0.0)))
        kw[name] = value
        _core.Simulation(dt=1e-3).add_bond_type(*kw.values())
    elif group == "simulation":
        _core.Simulation(**{"dt": 1e-3, name: value})
    elif group == "linear":
        _core.Simulation(dt=1e-3, contact=group, linear_stiffness=value)
    elif group == "drag":
        names = [p["name"] for p in v.parameter_group("drag")]
        kw = dict(zip(names, (1.3, 1025.0, 0.0, 0.0, 0.0, 0.0)))
        kw[name] = value
        _core.Simulation(dt=1e-3).forcing_set_drag(*kw.values())
    elif group == "box":
        lo, hi = ((value, 0.0), (1e9, 1.0)) if name == "lo" else ((0.0, 0.0), (value, 1.0))
        _core.Simulation(dt=1e-3, bounded=True, lo=lo, hi=hi)
    elif group == "bonding":
        s = _core.Simulation(dt=1e-3)
        s.add_bond_type(1.0, 0.8, 6e9, 2.5, 1e5, 1e6, 1e6, 1.0, 0.0, 1.0, 0.0)
        s.bond_neighbours(value, 0) if name == "max_gap" else s.schedule_bonding(0.0, 0, value, [])
    elif group == "grain":
        kw = {"radius": 1.0, "thickness": 1.0, name: value}
        s = _core.Simulation(dt=1e-3)
        s.add_material(910.0, 6e9, 0.33, 0.7, 0.5)
        s.add_grains(np.zeros((1, 2)), np.array([kw["radius"]]), np.array([kw["thickness"]]),
                     np.zeros(1, dtype=np.int32), np.zeros((1, 2)), np.zeros((1, 3)))
    elif group in ("waves", "wave_spec"):
        kw = {"amplitude": [1.0], "omega": [2 * math.pi / 10.0], "direction": [0.0], "phase": [0.0],
              "depth": math.inf, "gravity": 9.81, "average": "diameter", "ramp": 0.0}
        kw[name] = [value] if name in WAVE_ARRAYS | {"omega"} else value
        arrays = [np.asarray(kw[k], dtype=np.float64) for k in ("amplitude", "omega", "direction", "phase")]
        _core.Simulation(dt=1e-3).forcing_set_waves(
            *arrays, kw["depth"], kw["gravity"], kw["average"], kw["ramp"], 0, 0, 0.0, 0.0)


def range_of(p, ref=1.0):
    """The range as text, formatted here (not by floes), for the messages."""
    lo = p["lo_of"]["factor"] * ref if p["lo_of"] else p["lo"]
    hi = p["hi_of"]["factor"] * ref if p["hi_of"] else p["hi"]
    return f"{'(' if p['lo_open'] else '['}{lo:g}, {hi:g}{')' if p['hi_open'] else ']'}"


def edges(p, ref=0.0):
    """(outside, inside) pairs at each finite end: the nearest doubles on either side."""
    out = []
    lo, hi = v.ends(p, ref)
    step = 1.0 if p["integer"] else None
    if lo is not None:
        below = lo - step if step else (lo if p["lo_open"] else np.nextafter(lo, -np.inf))
        above = lo + step if step and p["lo_open"] else (lo if not p["lo_open"] else np.nextafter(lo, np.inf))
        out.append((below, above))
    if hi is not None:
        beyond = hi + step if step else (hi if p["hi_open"] else np.nextafter(hi, np.inf))
        within = hi if not p["hi_open"] else np.nextafter(hi, -np.inf)
        out.append((beyond, within))
    return out


# the core's own conventions for "not given": skin < 0 is the default, relaxation_time = 0 is none;
# seed is unsigned in the core (a negative one cannot reach it)
CORE_SENTINEL = {("bond_type", "relaxation_time"): 0.0}
CORE_UNTYPED = {("simulation", "seed")}
# what only Python checks: the core takes ω_n (wave_spec.omega), not the period, and never sees a
# spectrum's parameters (Waves.jonswap makes components); wave_spec.omega is the core's alone
PYTHON_ONLY = {("waves", "period")} | {(p["group"], p["name"]) for p in TABLE if p["group"] == "jonswap"}
CORE_ONLY = {("wave_spec", "omega")}
RELATIVE = {("bond_type", "thickness_spread"), ("box", "hi")}


def cases():
    for p in NUMERIC:
        key = (p["group"], p["name"])
        if key in RELATIVE | CORE_ONLY:
            continue
        for k, (outside, inside) in enumerate(edges(p)):
            yield pytest.param(p, outside, inside, id=f"{p['group']}.{p['name']}-{k}")


@pytest.mark.parametrize("p, outside, inside", list(cases()))
def test_a_value_just_outside_is_refused_by_python_and_by_the_core(p, outside, inside):
    group, name, unit = p["group"], p["name"], p["unit"]
    if p["integer"]:
        outside, inside = int(outside), int(inside)
    if (group, name) == ("jonswap", "tp") and inside < 1:
        inside = 1e-3  # a spectrum peaked at 1 kHz (at 5e-324 s, ω_p overflows)
    if (group, name) == ("waves", "period") and inside < 1:
        inside = 1e-300  # near 0 but with ω_n = 2π/T_n a finite double (2π/5e-324 is not)
        with pytest.raises(floes.ParameterError, match=re.escape(
                "omega[0] = inf rad/s is not allowed; it must be a finite number in (0, inf) rad/s")):
            py_call(group, name, 5e-324)
    with pytest.raises(floes.ParameterError) as py_err:
        py_call(group, name, outside)
    msg = str(py_err.value)
    u = f" {unit}" if unit else ""
    assert msg.startswith(f"{label_of(group, name)} = "), msg
    assert f"{range_of(p)}{u}" in msg, msg
    if p["integer"]:
        assert msg == f"{name} = {outside} is not allowed; it must be an integer in {range_of(p)}"
    else:
        assert float(msg.split(" = ", 1)[1].split(" ")[0]) == outside  # the value, exactly
    py_call(group, name, inside)  # the nearest value inside is accepted
    if (group, name) in CORE_UNTYPED | PYTHON_ONLY:
        return
    if CORE_SENTINEL.get((group, name)) == outside:
        outside = np.nextafter(outside, -np.inf)
        with pytest.raises(floes.ParameterError) as py_err:
            py_call(group, name, outside)
        msg = str(py_err.value)
    with pytest.raises(floes.ParameterError) as core_err:
        core_call(group, name, outside)
    label = f"box: {name}[0]" if group == "box" else None
    expect = msg.replace(f"box.{name}[0]", label) if label else f"{group}: {msg}"
    assert str(core_err.value) == expect
    core_call(group, name, inside)


@pytest.mark.parametrize("bad", [math.inf, -math.inf, math.nan])
def test_non_finite_values_are_refused_with_the_range(bad):
    for p in NUMERIC:
        key = (p["group"], p["name"])
        if p["integer"] or key in RELATIVE | CORE_ONLY | {("box", "lo")}:
            continue
        with pytest.raises(floes.ParameterError, match="it must be a finite number in") as py_err:
            py_call(p["group"], p["name"], bad)
        assert str(py_err.value).startswith(f"{label_of(*key)} = ")
        if key in PYTHON_ONLY or (key == ("waves", "depth") and bad == math.inf):
            continue  # the core takes an infinite depth for deep water (Python: depth=None)
        with pytest.raises(floes.ParameterError) as core_err:
            core_call(p["group"], p["name"], bad)
        assert str(core_err.value) == f"{p['group']}: {py_err.value}"


@pytest.mark.parametrize("bad", [0.0, -1.0, math.inf, math.nan])
def test_the_core_refuses_a_wave_frequency_outside_the_tables_range(bad):
    # ω_n > 0 and finite: the core's form of a period (Python refuses the period itself)
    shown = {0.0: "0", -1.0: "-1", math.inf: "inf", math.nan: "nan"}[bad]
    how = "lie in" if math.isfinite(bad) else "be a finite number in"
    with pytest.raises(floes.ParameterError) as e:
        core_call("wave_spec", "omega", bad)
    assert str(e.value) == f"waves: omega[0] = {shown} rad/s is not allowed; it must {how} (0, inf) rad/s"
    core_call("wave_spec", "omega", 5e-324)
    core_call("waves", "depth", math.inf)  # deep water


def test_relative_ends_are_refused_by_python_the_case_and_the_core():
    # thickness_spread < 2 × thickness
    with pytest.raises(floes.ParameterError) as e:
        floes.BondType(thickness=0.5, thickness_spread=1.0)
    assert str(e.value) == (
        "thickness_spread = 1 m is not allowed; it must lie in [0, 1) m (below 2 × thickness)")
    floes.BondType(thickness=0.5, thickness_spread=np.nextafter(1.0, 0.0))
    s = _core.Simulation(dt=1e-3)
    with pytest.raises(floes.ParameterError) as c:
        s.add_bond_type(1.0, 0.8, 6e9, 2.5, 1e5, 1e6, 1e6, 0.5, 1.0, 1.0, 0.0)
    assert str(c.value) == f"bond_type: {e.value}"
    # box: hi > lo on each axis
    with pytest.raises(floes.ParameterError) as e:
        floes.Box(lo=(0.0, 2.0), hi=(1.0, 2.0))
    assert str(e.value) == "box.hi[1] = 2 m is not allowed; it must lie in (2, inf) m (above box.lo[1])"
    with pytest.raises(floes.ParameterError) as c:
        _core.Simulation(dt=1e-3, bounded=True, lo=(0.0, 2.0), hi=(1.0, 2.0))
    assert str(c.value) == "box: hi[1] = 2 m is not allowed; it must lie in (2, inf) m (above lo[1])"


def test_choices_and_laws_are_the_cores():
    with pytest.raises(floes.ParameterError, match="quasi3d = 'flat' is not allowed; choose one of "
                       "'planar', 'design', 'heave'"):
        floes.Simulation(dt=1e-3, quasi3d="flat")
    with pytest.raises(floes.ParameterError, match="simulation: quasi3d = 'flat' is not allowed; "
                       "choose one of 'planar', 'design' or 'heave'"):
        _core.Simulation(dt=1e-3, quasi3d="flat")
    for q in entry("simulation", "quasi3d")["choices"]:
        floes.Simulation(dt=1e-3, quasi3d=q)
    for name in LAW_NAMES:  # every law the core lists is accepted by Python and the case files
        law = next(law for law in _core.contact_laws() if law["name"] == name)
        contact = floes.Linear(stiffness=1e6) if law["parameters"] else name
        floes.Simulation(dt=1e-4, contact=contact)
        toml = ('{law = "%s", stiffness = 1e6}' % name) if law["parameters"] else f'"{name}"'
        Case.from_toml_string(f"[simulation]\ndt = 1e-4\ncontact = {toml}\n[run]\nsteps = 1\n")
    with pytest.raises(floes.ParameterError) as e:
        floes.Simulation(dt=1e-3, contact="hooke")
    assert str(e.value) == ("contact = 'hooke' is not allowed; choose one of 'hertz-disk', 'hertz' "
                            "or floes.Linear(stiffness=k_n [N/m])")
    with pytest.raises(floes.ParameterError, match=re.escape(
            "contact = 'linear' needs a stiffness: use floes.Linear(stiffness=k_n [N/m])")):
        floes.Simulation(dt=1e-3, contact="linear")


# --------------------------------------------------------------------- the case-file models
CASE = """[simulation]
dt = 1e-3
[materials.ice]
[[grains]]
material = "ice"
thickness = 1.0
position = [[0.0, 0.0]]
radius = [1.0]
[run]
steps = 1
"""
DRAG = "[forcing.drag]\nskin_air = 0.0\nskin_water = 0.0\nform_air = 0.0\nform_water = 0.0"
PATHS = {"material": "materials.ice", "bond_type": "bond_types.b", "drag": "forcing.drag",
         "simulation": "simulation", "waves": "forcing.waves", "jonswap": "forcing.waves.jonswap",
         "bonding": {"max_gap": "bond_neighbours[0]", "every": "schedule_bonding[0]"}}
# keys the case models take as one number or a list (wave components) or as a number or "none"
# (spreading): floes.Waves checks their values when the case is built
CASE_UNBOUNDED = {("waves", n) for n in WAVE_ARRAYS} | {("jonswap", "spreading")}


def case_with(group, name, value):
    text = repr(float(value)) if isinstance(value, float) else repr(value)
    line = f"{name} = {text}"
    if group == "simulation":
        return CASE.replace("dt = 1e-3", "dt = 1e-3\n" * (name != "dt") + line)
    if group == "material":
        return CASE.replace("[materials.ice]\n", f"[materials.ice]\n{line}\n")
    if group == "bond_type":
        return CASE.replace("[run]", f"[bond_types.b]\n{line}\n[run]")
    if group == "bonding":
        table = "bond_neighbours" if name == "max_gap" else "schedule_bonding"
        gap = "" if name == "max_gap" else "max_gap = 0.0\n"
        return CASE.replace("[run]", f'[bond_types.b]\n[[{table}]]\nbond_type = "b"\n{gap}{line}\n[run]')
    if group == "waves":
        return CASE.replace("[run]", f"[forcing.waves]\namplitude = 1.0\nperiod = 10.0\n{line}\n[run]")
    if group == "jonswap":
        keys = {"hs": "1.0", "tp": "10.0", name: text}
        body = "\n".join(f"{k} = {t}" for k, t in keys.items())
        return CASE.replace("[run]", f"[forcing.waves]\n[forcing.waves.jonswap]\n{body}\n[run]")
    # drag: the grains must float on any water density (Eq. 28)
    drag = "\n".join(ln for ln in DRAG.split("\n") if not ln.startswith(f"{name} ="))
    return CASE.replace("[materials.ice]\n", "[materials.ice]\ndensity = 5e-324\n").replace(
        "[run]", f"{drag}\n{line}\n[run]")


def case_cases():
    for p in NUMERIC:
        if p["group"] not in PATHS or (p["group"], p["name"]) in RELATIVE | CASE_UNBOUNDED:
            continue
        for k, (outside, inside) in enumerate(edges(p)):
            if p["integer"]:
                outside, inside = int(outside), int(inside)
            yield pytest.param(p, outside, inside, id=f"{p['group']}.{p['name']}-{k}")


@pytest.mark.parametrize("p, outside, inside", list(case_cases()))
def test_the_case_models_refuse_the_same_values(p, outside, inside):
    group, name, unit = p["group"], p["name"], p["unit"]
    u = f" {unit}" if unit else ""
    path = PATHS[group][name] if group == "bonding" else PATHS[group]
    with pytest.raises(CaseError) as e:
        Case.from_toml_string(case_with(group, name, outside))
    assert f"{path}.{name} = " in str(e.value)
    assert f"it must lie in {p['range']}{u}" in str(e.value)
    Case.from_toml_string(case_with(group, name, inside))


def test_the_case_refuses_relative_ends_from_the_table():
    text = CASE.replace("[run]", "[bond_types.b]\nthickness = 0.5\nthickness_spread = 1.0\n[run]")
    with pytest.raises(CaseError, match=re.escape(
            "bond_types.b.thickness_spread = 1 m is not allowed; it must lie in [0, 1) m "
            "(below 2 × thickness)")):
        Case.from_toml_string(text)
    text = CASE.replace("[run]", "[box]\nlo = [0.0, 0.0]\nhi = [1.0, 0.0]\n[run]")
    with pytest.raises(CaseError, match=re.escape(
            "box.hi[1] = 0 m is not allowed; it must lie in (0, inf) m (above box.lo[1])")):
        Case.from_toml_string(text)


# --------------------------------------------------------------------- the docs
@pytest.mark.parametrize("page, names", [
    ("contacts.md", {"contact-laws", "material", "simulation", "linear"}),
    ("forcing.md", {"waves", "jonswap"}),
    ("bonds.md", {"bonding"}),
])
def test_pages_hold_the_generated_tables(page, names):
    text = (DOCS / page).read_text(encoding="utf-8")
    blocks = re.findall(r"<!-- generated:([\w-]+):start -->\n(.*?)<!-- generated:\1:end -->", text,
                        flags=re.S)
    assert {name for name, _ in blocks} == names
    for name, body in blocks:
        assert body.strip() == parameter_markdown(name).strip(), (
            f"docs/{page} block {name!r} is out of date: regenerate it with "
            f"floes.config.parameter_markdown({name!r})")


def test_forcing_page_shows_the_wave_ranges():
    """docs/forcing.md read as a user reads it: each wave parameter's row holds the table's unit
    and range (and no hand-written range row is left beside the generated ones)."""
    page = (DOCS / "forcing.md").read_text(encoding="utf-8")
    for p in NUMERIC:
        if p["group"] in ("waves", "jonswap"):
            row = f"| `{p['name']}` | {p['symbol'] or '–'} | {p['unit'] or '–'} | {p['range']}"
            assert page.count(row) == 1, row
    assert "| `amplitude` a_n |" not in page


SECTIONS = {"[simulation]": "simulation", "[materials.NAME]": "material",
            "[bond_types.NAME]": "bond_type", "[forcing.drag]": "drag",
            'contact = {law = "linear", ...}': "linear", "[forcing.waves]": "waves",
            "[forcing.waves.jonswap]": "jonswap"}
# the reference's words after the range for keys taking more than one number
AFTER_RANGE = {**{("waves", n): ": a number or one per component" for n in WAVE_ARRAYS},
               ("jonswap", "spreading"): ' or "none" (unidirectional)'}


def test_case_file_reference_shows_the_tables_units_and_ranges():
    """docs/case-files.md, read as a user reads it: each key's unit and allowed range equal the
    table's (the page is generated, but this reads the page itself)."""
    page = (DOCS / "case-files.md").read_text(encoding="utf-8")
    seen = set()
    for title, body in re.findall(r"### `(.+?)`\n(.*?)(?=\n### |<!-- reference:end)", page, flags=re.S):
        group = SECTIONS.get(title)
        if group is None:
            continue
        for key, unit, allowed in re.findall(r"^\| `(\w+)` \| (.*?) \| (.*?) \|", body, flags=re.M):
            p = next((q for q in TABLE if q["group"] == group and q["name"] == key), None)
            if p is None or p["choices"]:
                continue
            assert unit == (p["unit"] or "–"), (title, key)
            assert allowed == p["range"] + AFTER_RANGE.get((group, key), ""), (title, key, allowed)
            seen.add((group, key))
    expected = {(p["group"], p["name"]) for p in NUMERIC if p["group"] in SECTIONS.values()}
    assert seen == expected


def test_python_holds_no_copy_of_the_law_names():
    """The law names live in the core's registry: no string in the package's code (docstrings,
    the user's examples, aside) is a law's name or a table group's choice."""
    names = set(LAW_NAMES) | {c for p in TABLE for c in p["choices"]}
    src = Path(floes.__file__).resolve().parent
    for path in sorted(src.rglob("*.py")):
        if path.name == "fsd.py":  # bins = "linear": a bin spacing, not the contact law
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                      if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
                      and node.body and isinstance(node.body[0], ast.Expr)
                      and isinstance(node.body[0].value, ast.Constant)}
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and isinstance(node.value, str) and id(node) not in docstrings:
                assert node.value not in names, f"{path.name}:{node.lineno} copies {node.value!r}"


def test_docstrings_show_the_tables_ranges():
    """The API reference (docstrings) is filled from the table: every parameter of these classes
    is shown with the table's unit and range, and no placeholder is left."""
    docs = {"material": floes.Material.__doc__, "bond_type": floes.BondType.__doc__,
            "simulation": floes.Simulation.__doc__, "linear": floes.Linear.__doc__,
            "drag": floes.Simulation.set_drag.__doc__, "waves": floes.Waves.__doc__,
            "jonswap": floes.Waves.jonswap.__doc__, "grain": floes.Simulation.add_grains.__doc__,
            "bonding": floes.Simulation.schedule_bonding.__doc__}
    for group, doc in docs.items():
        assert "${" not in doc
        for p in v.parameter_group(group):
            if p["choices"]:
                assert all(f'``"{c}"``' in doc for c in p["choices"])
            else:
                assert f"[{p['unit'] or '-'}] in {p['range']}" in doc, (group, p["name"])
