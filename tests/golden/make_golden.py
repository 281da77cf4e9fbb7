"""Writes the golden files of the contact laws (STYLE.md pattern 6): one JSON per law with a
configuration, the reference forces and torques on every grain, and a tolerance.

The reference values are derived here by hand from docs/model.md §3 and §9.3–9.4, independently of the
C++ core (plain Python floats, no floes import). Two evaluations per case:

- `expected`: the first force evaluation (docs/model.md §9.1: no history increments), so the
  tangential spring history is zero and the trial tangential force is the damping term c_t (v·t),
  capped by Coulomb;
- `after_one_step`: the evaluation at the end of one velocity-Verlet step of `second_dt` (half kick
  with the first forces, drift, forces): the spring history ξ = (v·t) Δt of the half-step
  velocities at the drifted positions enters as k_t ξ, or is reset by the Coulomb cap so that
  |k_t ξ| = μ|F_n| (docs/model.md §3, §2).

    python tests/golden/make_golden.py [DIR]  # rewrites DIR/{linear,hertz-disk,hertz}.json
                                              # (DIR: default tests/golden)
"""

from __future__ import annotations

import copy
import json
import math
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REL_TOL = 1e-9  # relative to the case's force (or moment) scale
SECOND_DT = 1e-3  # [s] the step before the second evaluation: k_t ξ is a few % of the shear force


# ---------------------------------------------------------------------------- materials
def pair_material(a: dict, b: dict) -> dict:
    """Effective values of docs/model.md §3 for materials a, b (min friction, min restitution)."""
    estar = 1.0 / ((1 - a["poisson"] ** 2) / a["young"] + (1 - b["poisson"] ** 2) / b["young"])
    gstar = 1.0 / (2 * (2 - a["poisson"]) * (1 + a["poisson"]) / a["young"]
                   + 2 * (2 - b["poisson"]) * (1 + b["poisson"]) / b["young"])
    e = min(a["restitution"], b["restitution"])
    beta = math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi ** 2)
    return {"Estar": estar, "Gstar": gstar, "mu": min(a["friction"], b["friction"]), "beta": beta}


def coefficients(law: str, stiffness: float, delta: float, rstar: float, mstar: float, hc: float,
                 pm: dict) -> dict:
    """k_n, k_t, c_n, c_t of docs/model.md §3."""
    E, G, b = pm["Estar"], pm["Gstar"], abs(pm["beta"])
    if law == "hertz-disk":
        x = delta * rstar / (2 * hc * hc)
        f = (0.9117 * x * x + 0.2722 * x + 0.003324) / (x * x + 1.524 * x + 0.03159)
        kn = math.pi * E * hc * f
        kt = 6 * (G / E) * kn
        cn = math.sqrt(5) * b * math.sqrt(kn * mstar)
        ct = 2 * math.sqrt(5) * b * math.sqrt(kn * mstar) * math.sqrt(G / E)
    elif law == "hertz":
        sn = 2 * E * math.sqrt(rstar * delta)
        st = 8 * G * math.sqrt(rstar * delta)
        kn = 4.0 / 3.0 * E * math.sqrt(rstar * delta)
        kt = st
        cn = 2 * math.sqrt(5.0 / 6.0) * b * math.sqrt(sn * mstar)
        ct = 2 * math.sqrt(5.0 / 6.0) * b * math.sqrt(st * mstar)
    elif law == "linear":
        kn = stiffness
        kt = 4 * (G / E) * kn  # docs/model.md §9.3
        cn = 2 * b * math.sqrt(kn * mstar)
        ct = 2 * b * math.sqrt(kt * mstar)
    else:
        raise ValueError(law)
    return {"kn": kn, "kt": kt, "cn": cn, "ct": ct}


def mass(g: dict, mats: list) -> float:
    return math.pi * mats[g["material"]]["density"] * g["thickness"] * g["radius"] ** 2


# ---------------------------------------------------------------------------- forces
def tangential(c, vt, fn, mu, dt):
    """F_t on i along t and the new history: ξ = 0 before the first step (dt None: no
    increment), ξ = (v·t) Δt after it; Coulomb (Eq. 10) caps |F_t| at μ|F_n| and resets ξ so that
    k_t ξ = F_t."""
    xi = 0.0 if dt is None else vt * dt
    ft = c["kt"] * xi + c["ct"] * vt
    cap = mu * abs(fn)
    if abs(ft) > cap:
        ft = math.copysign(cap, ft)
        if dt is not None:
            xi = ft / c["kt"]
    return ft, xi


def pair_forces(law, k, gi, gj, mats, limit_force, dt=None):
    """(F_i, M_i, F_j, M_j, ξ) of the pair i, j; dt None: the first evaluation (ξ = 0), else the
    evaluation after a step of dt from ξ = 0."""
    dx = gj["position"][0] - gi["position"][0]
    dy = gj["position"][1] - gi["position"][1]
    d = math.hypot(dx, dy)
    ri, rj = gi["radius"], gj["radius"]
    delta = ri + rj - d
    if delta <= 0:
        return (0.0, 0.0), 0.0, (0.0, 0.0), 0.0, None
    n = (dx / d, dy / d)
    t = (-n[1], n[0])  # z x n
    li, lj = d * ri / (ri + rj), d * rj / (ri + rj)  # lever arms (docs/model.md §2)
    v = [gj["velocity"][c] - gi["velocity"][c] - (li * gi["omega"][2] + lj * gj["omega"][2]) * t[c]
         for c in range(2)]
    vn = v[0] * n[0] + v[1] * n[1]
    vt = v[0] * t[0] + v[1] * t[1]
    mi, mj = mass(gi, mats), mass(gj, mats)
    pm = pair_material(mats[gi["material"]], mats[gj["material"]])
    c = coefficients(law, k, delta, ri * rj / (ri + rj), mi * mj / (mi + mj),
                     gi["thickness"] + gj["thickness"], pm)
    fn = c["kn"] * delta - c["cn"] * vn  # repulsive > 0, on i along -n
    if limit_force:
        fn = max(fn, 0.0)
    ft, xi = tangential(c, vt, fn, pm["mu"], dt)
    Fi = (-fn * n[0] + ft * t[0], -fn * n[1] + ft * t[1])
    return Fi, li * ft, (-Fi[0], -Fi[1]), lj * ft, xi


def closest_point(w, p, time=0.0):
    ax, ay = (w["start"][c] + time * w["velocity"][c] for c in range(2))
    bx, by = (w["end"][c] + time * w["velocity"][c] for c in range(2))
    ex, ey = bx - ax, by - ay
    s = ((p[0] - ax) * ex + (p[1] - ay) * ey) / (ex * ex + ey * ey)
    if not w["infinite"]:
        s = min(1.0, max(0.0, s))
    return (ax + s * ex, ay + s * ey)


def wall_forces(law, k, g, w, mats, limit_force, dt=None):
    """(F, M, ξ) on grain g from wall w (docs/model.md §9.4), at t = 0 (dt None) or after a step
    of dt (the wall moved by its velocity × dt)."""
    q = closest_point(w, g["position"], 0.0 if dt is None else dt)
    dx, dy = q[0] - g["position"][0], q[1] - g["position"][1]
    d = math.hypot(dx, dy)
    r = g["radius"]
    if d >= r:
        return (0.0, 0.0), 0.0, None
    n = (dx / d, dy / d)
    t = (-n[1], n[0])
    v = [w["velocity"][c] - g["velocity"][c] - d * g["omega"][2] * t[c] for c in range(2)]
    vn = v[0] * n[0] + v[1] * n[1]
    vt = v[0] * t[0] + v[1] * t[1]
    pm = pair_material(mats[g["material"]], mats[w["material"]])
    c = coefficients(law, k, r - d, r, mass(g, mats), 2 * g["thickness"], pm)
    fn = c["kn"] * (r - d) - c["cn"] * vn
    if limit_force:
        fn = max(fn, 0.0)
    ft, xi = tangential(c, vt, fn, pm["mu"], dt)
    return (-fn * n[0] + ft * t[0], -fn * n[1] + ft * t[1]), d * ft, xi


def evaluate(law, k, gs, walls, mats, lf, dt=None):
    """Forces, z-moments and histories of grains gs (and walls) in one evaluation."""
    F = [[0.0, 0.0] for _ in gs]
    M = [0.0 for _ in gs]
    hist = []
    for i in range(len(gs)):
        for j in range(i + 1, len(gs)):
            Fi, Mi, Fj, Mj, xi = pair_forces(law, k, gs[i], gs[j], mats, lf, dt)
            for c in range(2):
                F[i][c] += Fi[c]
                F[j][c] += Fj[c]
            M[i] += Mi
            M[j] += Mj
            if xi is not None:
                hist.append({"i": i, "j": j, "xi": xi})
    for wi, w in enumerate(walls):
        for i, g in enumerate(gs):
            Fw, Mw, xi = wall_forces(law, k, g, w, mats, lf, dt)
            F[i][0] += Fw[0]
            F[i][1] += Fw[1]
            M[i] += Mw
            if xi is not None:
                hist.append({"i": i, "wall": wi, "xi": xi})
    fscale = max(max(abs(f) for f in F[i]) for i in range(len(gs)))
    rmax = max(g["radius"] for g in gs)
    return ([{"force": F[i], "moment_z": M[i]} for i in range(len(gs))],
            {"force": fscale, "moment_z": fscale * rmax}, hist)


def expected(law, k, case, mats):
    exp, scale, _ = evaluate(law, k, case["grains"], case.get("walls", []), mats,
                             case.get("limit_force", False))
    return exp, scale


def after_one_step(law, k, case, mats, dt):
    """The evaluation at the end of one step of dt from the case's state (docs/model.md §2:
    half kick with the first forces, drift, forces with the half-step velocities)."""
    gs = copy.deepcopy(case["grains"])
    first, _ = expected(law, k, case, mats)
    for g, e in zip(gs, first):
        m = mass(g, mats)
        iz = m * g["radius"] ** 2 / 2  # Eq. 9
        for c in range(2):
            g["velocity"][c] += 0.5 * dt * e["force"][c] / m
        g["omega"][2] += 0.5 * dt * e["moment_z"] / iz
        for c in range(2):
            g["position"][c] += dt * g["velocity"][c]
    exp, scale, hist = evaluate(law, k, gs, case.get("walls", []), mats,
                                case.get("limit_force", False), dt)
    return {"expected": exp, "scale": scale, "xi": hist}


# ---------------------------------------------------------------------------- cases
def grain(x, y, r, h, mat, u=(0.0, 0.0), wz=0.0):
    return {"position": [x, y], "radius": r, "thickness": h, "material": mat,
            "velocity": list(u), "omega": [0.0, 0.0, wz]}


def at_angle(x, y, dist, deg):
    a = math.radians(deg)
    return x + dist * math.cos(a), y + dist * math.sin(a)


def cases_for(law: str) -> list:
    # overlaps: a few per mille of the radius, as in a dense pack
    d_pair = 50.0 + 30.0 - 0.4
    x1, y1 = at_angle(10.0, -20.0, d_pair, 35.0)
    cs = [
        {"name": "oblique mixed pair, friction not reached",
         "note": "radii 50/30 m, thicknesses 1.5/1.0 m, two materials (min friction, min "
                 "restitution), approaching with shear and spins",
         "grains": [grain(10.0, -20.0, 50.0, 1.5, 0, (0.30, -0.10), 0.010),
                    grain(x1, y1, 30.0, 1.0, 1, (-0.20, 0.25), -0.020),
                    grain(500.0, 500.0, 40.0, 1.2, 0, (1.0, 0.0), 0.3)]},
        {"name": "oblique pair, Coulomb cap",
         "note": "as above with a low-friction material: |F_t| = mu |F_n|",
         "grains": [grain(10.0, -20.0, 50.0, 1.5, 2, (0.30, -0.10), 0.010),
                    grain(x1, y1, 30.0, 1.0, 1, (-0.20, 2.50), -0.020)]},
        {"name": "separating pair, attractive damping",
         "note": "small overlap, fast separation: F_n < 0 (attractive) without limit_force",
         "grains": [grain(0.0, 0.0, 20.0, 1.0, 0, (-1.5, 0.0), 0.0),
                    grain(39.99, 0.0, 20.0, 1.0, 0, (1.5, 0.2), 0.05)]},
        {"name": "separating pair, limit_force",
         "note": "as above with limit_force: F_n clamped at 0, so no friction either",
         "limit_force": True,
         "grains": [grain(0.0, 0.0, 20.0, 1.0, 0, (-1.5, 0.0), 0.0),
                    grain(39.99, 0.0, 20.0, 1.0, 0, (1.5, 0.2), 0.05)]},
        {"name": "three grains in a row",
         "note": "the middle grain sums two contacts",
         "grains": [grain(0.0, 0.0, 10.0, 1.0, 0, (0.5, 0.0), 0.0),
                    grain(19.95, 0.3, 10.0, 1.0, 0, (0.0, 0.1), 0.02),
                    grain(39.9, 0.0, 10.0, 1.0, 1, (-0.5, 0.0), -0.01)]},
        {"name": "moving infinite wall",
         "note": "grain r = 40 m against an infinite wall moving along itself; wall of another "
                 "material; R* = r, m* = m, h_c = 2 h",
         "grains": [grain(0.0, 39.7, 40.0, 1.5, 0, (0.5, -0.3), 0.05)],
         "walls": [{"start": [-100.0, 0.0], "end": [100.0, 0.0], "velocity": [0.1, 0.0],
                    "material": 1, "infinite": True}]},
        {"name": "segment wall end point",
         "note": "the closest point is the segment's end: the contact normal is oblique",
         "grains": [grain(103.0, 29.8, 30.0, 1.0, 1, (-0.4, -0.2), -0.03)],
         "walls": [{"start": [-100.0, 0.0], "end": [100.0, 0.0], "velocity": [0.0, 0.0],
                    "material": 0, "infinite": False}]},
    ]
    return cs


MATERIALS = [
    {"density": 910.0, "young": 6e9, "poisson": 0.33, "friction": 0.7, "restitution": 0.5},
    {"density": 900.0, "young": 9e9, "poisson": 0.30, "friction": 0.9, "restitution": 0.8},
    {"density": 920.0, "young": 6e9, "poisson": 0.25, "friction": 0.05, "restitution": 0.3},
]

COEFF_GEOMETRY = [
    {"delta": 0.4, "Rstar": 18.75, "mstar": 2.0e6, "hc": 2.5, "materials": [0, 1]},
    {"delta": 0.01, "Rstar": 25.0, "mstar": 5.4e6, "hc": 3.0, "materials": [0, 0]},
    {"delta": 2.0, "Rstar": 5.0, "mstar": 1.0e5, "hc": 1.0, "materials": [1, 2]},
]


def main(out_dir: Path = HERE) -> None:
    stiffness = {"linear": 2.0e8, "hertz-disk": 0.0, "hertz": 0.0}
    for law in ("linear", "hertz-disk", "hertz"):
        k = stiffness[law]
        cases = []
        for c in cases_for(law):
            exp, scale = expected(law, k, c, MATERIALS)
            c = dict(c)
            c["expected"] = exp
            c["scale"] = scale
            c["after_one_step"] = after_one_step(law, k, c, MATERIALS, SECOND_DT)
            cases.append(c)
        coeffs = []
        for g in COEFF_GEOMETRY:
            pm = pair_material(MATERIALS[g["materials"][0]], MATERIALS[g["materials"][1]])
            coeffs.append({**g, "pair": pm,
                           "expected": coefficients(law, k, g["delta"], g["Rstar"], g["mstar"],
                                                    g["hc"], pm)})
        doc = {
            "law": law,
            "description": f"Golden forces of the '{law}' contact law (docs/model.md §3): first force "
                           "evaluation (no history increments), forces [N] and z-moments [N m] "
                           "on each grain by id; and (after_one_step) the evaluation after one "
                           "step of second_dt, with the spring history xi [m] of each contact "
                           "(i, j by id; or i and a wall index); written by make_golden.py",
            "options": {"contact": law, "linear_stiffness": k, "dt": 1e-5, "second_dt": SECOND_DT},
            "tolerance": {"rel": REL_TOL,
                          "note": "|got - expected| <= rel * scale, scale per case and quantity"},
            "materials": MATERIALS,
            "cases": cases,
            "coefficients": coeffs,
        }
        (Path(out_dir) / f"{law}.json").write_text(json.dumps(doc, indent=1) + "\n")
        print("wrote", Path(out_dir) / f"{law}.json")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else HERE)
