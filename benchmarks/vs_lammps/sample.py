"""One sample for two codes: the generator of the floes-against-LAMMPS benchmark.

A :class:`Sample` holds everything both codes need (positions, radii, thicknesses, the grain
material, the bonded pairs and their bond type, the prescribed bands, Δt, the skin) and writes
it for each: :func:`build_floes` makes a ``floes.Simulation``, :func:`write_lammps_data` a LAMMPS
data file (atom style bpm/sphere, bond style bpm/rotational) and :func:`lammps_settings` the
input lines that choose the models. run.py runs both.

Mapping of the models (docs/benchmarks.md, "floes against LAMMPS", says where they differ):

* **Grains.** A floes grain is a disk of radius r and thickness h, mass m = π ρ h r² and
  I_z = m r²/2 (docs/model.md §1). LAMMPS bpm/sphere particles are spheres whose mass the data
  file sets through a density: LAMMPS takes m = density · (4/3) π r³ (also in 2-D), so the file
  holds density = 3 ρ h / (4 r) and LAMMPS's mass is the disk's. ``fix nve/bpm/sphere disc``
  uses I = m r²/2, the disk's I_z.
* **Bonds** (docs/model.md §1 and §4, Eqs. 11-22). Per bond: R = λ_R min(r_i, r_j),
  b = λ_b (r_i + r_j), S = 2 R h, k_n = E_b / b, k_t = k_n / λ_ns, I_z = 2 h R³/3,
  I_x = h³ R/6, J = I_x + I_z. bpm/rotational's stiffnesses are of the whole bond:
  K_r = k_n S (normal), K_s = k_t S (shear), K_b = k_n I_z (bending; in 2-D the in-plane one),
  K_t = k_t J (twist, unused in 2-D). Its strengths are critical loads: F_r,c = σ_t,max S,
  F_s,c = τ_max S, τ_b,c = σ_t,max I_z / R (the bending stress of Eq. 20 alone at σ_t,max),
  τ_t,c = τ_max J / R. LAMMPS's coefficients are per bond *type*, floes's depend on each bond's
  radii: bonds are put in types by (R, b) on a logarithmic grid of ``bins`` × ``bins`` cells,
  each type with the mean coefficients of its bonds (``bins=0``: one type per bond, exact).
* **Contacts.** Both take E, ν, μ and e of the material: LAMMPS ``hertz/material`` with
  ``damping coeff_restitution`` and ``tangential mindlin NULL x_γt μ`` is floes's ``hertz`` law
  (docs/model.md §3: k_n = (4/3) E* √(R* δ), k_t = 8 G* √(R* δ), c_n = 2 √(5/6) |β| √(S_n m*)) with
  x_γt = c_t / c_n = 2 √(G*/E*). floes's default ``hertz-disk`` law has no LAMMPS counterpart.
* **Bands.** Grains of type 2 are held at rest, type 3 move with ``driven_velocity``; both with
  ω = 0 (floes ``prescribe_motion(..., omega=0.0)``; LAMMPS: not integrated, ``fix move``).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

#: The grains' material of the benchmark samples (floes.Material's defaults, Table 1 ice).
ICE = dict(density=910.0, young=6e9, poisson=0.33, friction=0.7, restitution=0.5)

#: Table 2 bonds (docs/model.md §7), as benchmarks/bench_bonds.py makes them.
TABLE2_BOND = dict(width_ratio=1.0, length_ratio=0.4, young=9e9, stiffness_ratio=2.0,
                   tensile_strength=5e4, compressive_strength=5e5, shear_strength=5e4,
                   thickness=0.5, retention=0.995)
#: Table 2 sample: radii [12.5, 37.5] m, h = 1.5 m, bonding gap below 0.36 r_min (4.89 bonds
#: per grain as in the paper, benchmarks/bench_bonds.py).
TABLE2 = dict(radius=(12.5, 37.5), thickness=1.5, gap=0.36)

FREE, HELD, DRIVEN = 1, 2, 3  # LAMMPS atom types of the grains


@dataclasses.dataclass
class Sample:
    """A sample both codes run. Arrays are per grain (ids 0..N-1) or per bond."""

    name: str
    position: np.ndarray  # (N, 2) [m]
    radius: np.ndarray  # (N,) [m]
    thickness: np.ndarray  # (N,) [m]
    kind: np.ndarray  # (N,) FREE, HELD or DRIVEN
    velocity: np.ndarray  # (N, 2) initial [m/s]
    driven_velocity: tuple = (0.0, 0.0)  # velocity of the DRIVEN band [m/s] (also in `velocity`)
    material: dict = dataclasses.field(default_factory=lambda: dict(ICE))
    bond_i: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0, np.int64))
    bond_j: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0, np.int64))
    bond: dict | None = None  # floes.BondType arguments of every bond
    box_lo: tuple = (0.0, 0.0)  # [m]
    box_hi: tuple = (1.0, 1.0)  # [m]
    periodic: bool = False  # periodic in x and y (else unbounded)
    dt: float = 5e-4  # [s]
    skin: float = 1.0  # Verlet skin [m], the same in both codes

    @property
    def n_grains(self) -> int:
        return int(self.radius.size)

    @property
    def n_bonds(self) -> int:
        return int(self.bond_i.size)

    @property
    def mass(self) -> np.ndarray:
        """m = π ρ h r² [kg] (docs/model.md §1)."""
        return math.pi * self.material["density"] * self.thickness * self.radius**2

    def ids(self, kind: int) -> np.ndarray:
        return np.flatnonzero(self.kind == kind)


# ----------------------------------------------------------------------------- samples
def bond_pairs(position: np.ndarray, radius: np.ndarray, max_gap: float):
    """Pairs (i < j) whose gap d − r_i − r_j is below max_gap [m]: floes's bond_neighbours
    rule, computed here so that both codes get the same list."""
    tree = cKDTree(position)
    pairs = tree.query_pairs(2.0 * radius.max() + max_gap, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    gap = np.hypot(*(position[j] - position[i]).T) - radius[i] - radius[j]
    keep = gap < max_gap
    i, j = i[keep], j[keep]
    order = np.lexsort((j, i))
    return i[order].astype(np.int64), j[order].astype(np.int64)


def bonded(side: float = 8700.0, seed: int = 1, strain_rate: float = 1e-5,
           compression_field: bool = False, name: str = "bonded", cache: Path | None = None) -> Sample:
    """A Table 2 sample in a square of `side` [m] (8 700 m: about 30 000 grains and 73 400 bonds),
    bonded, with the bottom band (2 r_max) held and the top band driven down at side·strain_rate.

    compression_field: the free grains also start with the affine velocity of that compression,
    v_y = −strain_rate (y − y_0), so the whole sample is loaded at once (the fracture case).
    cache: a folder where the packing is kept between calls (it takes seconds to make).
    """
    import floes

    r0, r1 = TABLE2["radius"]
    key = f"packing_{side:g}_{seed}.npz"
    if cache is not None and (Path(cache) / key).exists():
        z = np.load(Path(cache) / key)
        pos, rad = z["position"], z["radius"]
    else:
        pos, rad = floes.sample.dense_packing(size=(side, side), radius=(r0, r1), seed=seed)
        if cache is not None:
            Path(cache).mkdir(parents=True, exist_ok=True)
            np.savez(Path(cache) / key, position=pos, radius=rad)
    n = rad.size
    i, j = bond_pairs(pos, rad, TABLE2["gap"] * r0)
    band = 2.0 * r1
    y = pos[:, 1]
    kind = np.full(n, FREE, np.int32)
    kind[y < band] = HELD
    kind[y > side - band] = DRIVEN
    vy = -side * strain_rate
    vel = np.zeros((n, 2))
    if compression_field:
        vel[kind == FREE, 1] = -strain_rate * y[kind == FREE]
    vel[kind == DRIVEN, 1] = vy
    return Sample(name=name, position=pos, radius=rad, thickness=np.full(n, TABLE2["thickness"]),
                  kind=kind, velocity=vel, driven_velocity=(0.0, vy), bond_i=i, bond_j=j,
                  bond=dict(TABLE2_BOND), box_lo=(0.0, 0.0), box_hi=(side, side), dt=5e-4,
                  skin=0.1 * r1)


def crystal(n: int = 100_000, r0: float = 50.0, squeeze: float = 0.01, seed: int = 1) -> Sample:
    """The squeezed triangular crystal of benchmarks/bench_contacts.py: equal disks of radius r0
    [m] on a periodic lattice of spacing 2 r0 (1 − squeeze), six contacts per grain, random
    velocities up to 1 cm/s, h = 1.5 m, no bonds."""
    a = 2 * r0 * (1 - squeeze)
    ratio = math.sqrt(3) / 2
    cols = max(4, int(math.sqrt(n / ratio)))
    cols += cols % 2
    rows = max(4, n // cols)
    rows += rows % 2
    hi = (cols * a, rows * a * ratio)
    r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
    x = ((c + 0.5 * (r % 2)) * a).ravel()
    y = (r * a * ratio).ravel()
    rng = np.random.default_rng(seed)
    pos = np.stack([x % hi[0], y % hi[1]], 1)
    m = x.size
    return Sample(name="contacts", position=pos, radius=np.full(m, r0), thickness=np.full(m, 1.5),
                  kind=np.full(m, FREE, np.int32), velocity=rng.uniform(-0.01, 0.01, (m, 2)),
                  box_lo=(0.0, 0.0), box_hi=hi, periodic=True, dt=5e-4, skin=0.1 * r0)


def pair(radius=(20.0, 30.0), gap: float = 1.0, velocity=((0.0, 0.0), (0.0, 0.0)),
         bond: dict | None = None, dt: float = 1e-4) -> Sample:
    """Two grains on the x axis, grain 0 at the origin, `gap` [m] apart (negative: overlapping),
    bonded with `bond` (floes.BondType arguments) or not."""
    r = np.array(radius, float)
    pos = np.array([[0.0, 0.0], [r[0] + r[1] + gap, 0.0]])
    nb = 0 if bond is None else 1
    return Sample(name="pair", position=pos, radius=r, thickness=np.full(2, 1.5),
                  kind=np.full(2, FREE, np.int32), velocity=np.array(velocity, float),
                  bond_i=np.zeros(nb, np.int64), bond_j=np.ones(nb, np.int64), bond=bond,
                  box_lo=tuple(pos.min(0) - 2 * r.max()), box_hi=tuple(pos.max(0) + 2 * r.max()),
                  dt=dt, skin=0.1 * r.max())


# ----------------------------------------------------------------------------- bonds
def bond_geometry(s: Sample) -> dict:
    """Per-bond geometry and stiffness of docs/model.md §1 (Eqs. 11-13), SI units."""
    b = s.bond
    ri, rj = s.radius[s.bond_i], s.radius[s.bond_j]
    h = np.full(ri.size, b["thickness"])  # δ_h = 0 in the benchmark samples
    R = b["width_ratio"] * np.minimum(ri, rj)
    L = b["length_ratio"] * (ri + rj)
    S = 2.0 * R * h
    kn = b["young"] / L
    kt = kn / b["stiffness_ratio"]
    Ix = h**3 * R / 6.0
    Iz = 2.0 * h * R**3 / 3.0
    return dict(R=R, b=L, h=h, S=S, kn=kn, kt=kt, Ix=Ix, Iz=Iz, J=Ix + Iz)


def lammps_bond_coefficients(s: Sample) -> dict:
    """bpm/rotational's coefficients of each bond (module docstring): K_r, K_s, K_t, K_b [N/m,
    N/m, N m, N m], F_r,c, F_s,c [N], τ_t,c, τ_b,c [N m]."""
    g = bond_geometry(s)
    b = s.bond
    return dict(Kr=g["kn"] * g["S"], Ks=g["kt"] * g["S"], Kt=g["kt"] * g["J"], Kb=g["kn"] * g["Iz"],
                Fcr=b["tensile_strength"] * g["S"], Fcs=b["shear_strength"] * g["S"],
                Tct=b["shear_strength"] * g["J"] / g["R"],
                Tcb=b["tensile_strength"] * g["Iz"] / g["R"])


COEFF_ORDER = ("Kr", "Ks", "Kt", "Kb", "Fcr", "Fcs", "Tct", "Tcb")


def lammps_bond_types(s: Sample, bins: int = 32):
    """Bond types for LAMMPS: (type of each bond 1..T, table (T, 8) in COEFF_ORDER, the largest
    relative difference of K_r between a bond and its type). Bonds are grouped by cells of a
    bins × bins logarithmic grid in (R, b); a type's coefficients are the means over its bonds.
    bins = 0: one type per bond (exact)."""
    c = lammps_bond_coefficients(s)
    per_bond = np.stack([c[k] for k in COEFF_ORDER], 1)
    if bins == 0:
        return np.arange(1, s.n_bonds + 1), per_bond, 0.0
    g = bond_geometry(s)

    def cell(x):
        lx = np.log(x)
        lo, hi = lx.min(), lx.max()
        return np.minimum(((lx - lo) / max(hi - lo, 1e-300) * bins).astype(np.int64), bins - 1)

    key = cell(g["R"]) * bins + cell(g["b"])
    _, t = np.unique(key, return_inverse=True)
    count = np.bincount(t)
    table = np.stack([np.bincount(t, weights=per_bond[:, k]) / count
                      for k in range(per_bond.shape[1])], 1)
    err = float(np.max(np.abs(table[t, 0] / per_bond[:, 0] - 1.0)))
    return t + 1, table, err


# ----------------------------------------------------------------------------- floes
def build_floes(s: Sample, contact: str = "hertz-disk", bond: dict | None = None):
    """The sample as a floes.Simulation (bonds as in s.bond, or `bond` overriding its keys)."""
    import floes

    box = floes.Box(lo=s.box_lo, hi=s.box_hi, periodic=(True, True)) if s.periodic else None
    sim = floes.Simulation(dt=s.dt, contact=contact, box=box, skin=s.skin, seed=1)
    sim.add_grains(position=s.position, radius=s.radius, thickness=s.thickness,
                   material=floes.Material(**s.material), velocity=s.velocity,
                   allow_overlap=s.periodic)
    if s.n_bonds:
        sim.add_bonds(s.bond_i, s.bond_j, floes.BondType(**{**s.bond, **(bond or {})}))
    held, driven = s.ids(HELD), s.ids(DRIVEN)
    if held.size:
        sim.prescribe_motion(held, velocity=(0.0, 0.0), omega=0.0)
    if driven.size:
        sim.prescribe_motion(driven, velocity=tuple(s.driven_velocity), omega=0.0)
    return sim


# ----------------------------------------------------------------------------- LAMMPS
def lammps_density(s: Sample) -> np.ndarray:
    """The per-atom density of the data file: LAMMPS's mass density · (4/3) π r³ is then the
    disk's mass π ρ h r² (module docstring)."""
    return 3.0 * s.material["density"] * s.thickness / (4.0 * s.radius)


def coeff_file(data_file) -> Path:
    """The file of bond_coeff lines that goes with a data file."""
    return Path(str(data_file) + ".bond_coeff")


def write_lammps_data(s: Sample, path, bins: int = 32) -> dict:
    """Writes the LAMMPS data file (atom style bpm/sphere) and, with bonds, the bond_coeff lines
    of bpm/rotational (zero bond damping) beside it (coeff_file). Returns dict(bond_types=T, kr_error=largest relative K_r error of
    the typing)."""
    path = Path(path)
    n = s.n_grains
    lo, hi = np.array(s.box_lo, float), np.array(s.box_hi, float)
    if not s.periodic:  # an unbounded sample: a fixed box around it with a margin of 4 r_max
        margin = 4.0 * s.radius.max()
        lo = (s.position - s.radius[:, None]).min(0) - margin
        hi = (s.position + s.radius[:, None]).max(0) + margin
    types, table, err = (lammps_bond_types(s, bins) if s.n_bonds else
                         (np.zeros(0, int), np.zeros((0, 8)), 0.0))
    nt = len(table)
    with open(path, "w") as f:
        f.write(f"LAMMPS data file of the floes-against-LAMMPS sample '{s.name}' "
                "(benchmarks/vs_lammps/sample.py)\n\n")
        f.write(f"{n} atoms\n3 atom types\n")
        if s.n_bonds:
            f.write(f"{s.n_bonds} bonds\n{nt} bond types\n")
        f.write(f"\n{lo[0]:.17g} {hi[0]:.17g} xlo xhi\n{lo[1]:.17g} {hi[1]:.17g} ylo yhi\n"
                "-0.5 0.5 zlo zhi\n")
        f.write("\nAtoms # bpm/sphere\n\n")  # id molecule type diameter density x y z
        cols = np.stack([np.arange(1, n + 1), np.zeros(n), s.kind, 2.0 * s.radius,
                         lammps_density(s), s.position[:, 0], s.position[:, 1], np.zeros(n)], 1)
        np.savetxt(f, cols, fmt=["%d", "%d", "%d"] + ["%.17g"] * 5)
        f.write("\nVelocities\n\n")  # id vx vy vz wx wy wz
        vel = np.zeros((n, 7))
        vel[:, 0] = np.arange(1, n + 1)
        vel[:, 1:3] = s.velocity
        np.savetxt(f, vel, fmt=["%d"] + ["%.17g"] * 6)
        if s.n_bonds:
            f.write("\nBonds\n\n")
            np.savetxt(f, np.stack([np.arange(1, s.n_bonds + 1), types, s.bond_i + 1,
                                    s.bond_j + 1], 1), fmt="%d")
    if s.n_bonds:  # bond_style bpm/rotational needs the box first: coefficients in their own file
        with open(coeff_file(path), "w") as f:
            coeffs = np.concatenate([table, np.zeros((nt, 4))], 1)  # gnorm gslide groll gtwist = 0
            np.savetxt(f, np.concatenate([np.arange(1, nt + 1)[:, None], coeffs], 1),
                       fmt=["bond_coeff %d"] + ["%.17g"] * 12)
    return dict(bond_types=nt, kr_error=err)


def hertz_tangential_damping_ratio(material: dict) -> float:
    """x_γt = c_t / c_n = 2 √(G*/E*) of floes's ``hertz`` law for two grains of one material."""
    e, nu = material["young"], material["poisson"]
    e_star = e / (2.0 * (1.0 - nu**2))
    g_star = e / (4.0 * (2.0 - nu) * (1.0 + nu))
    return 2.0 * math.sqrt(g_star / e_star)


def lammps_settings(s: Sample, data_file: str) -> str:
    """The LAMMPS input lines that read the sample and choose the models (before any fix/run)."""
    m = s.material
    cut = 2.0 * float(s.radius.max()) + s.skin
    if s.n_bonds:  # bonds reach beyond a contact's cut-off: ghosts out to the longest bond
        d = np.hypot(*(s.position[s.bond_j] - s.position[s.bond_i]).T)
        cut = max(cut, 1.5 * float(d.max()) + s.skin)
    lines = [
        "units si",
        "dimension 2",
        f"boundary {'p p p' if s.periodic else 'f f p'}",
        "atom_style bpm/sphere",
        "atom_modify map array",
        f"comm_modify vel yes cutoff {cut:.17g}",
        "newton on off",
        # floes: a bond whose grains touch feels the bond and the contact law (docs/model.md §4):
        # LAMMPS's overlay/pair yes with all pair weights 1
        "special_bonds lj 1 1 1 coul 1 1 1",
        "pair_style granular",
    ]
    lines += [
        f"read_data {data_file}",
        (f"pair_coeff * * hertz/material {m['young']:.17g} {m['restitution']:.17g} "
         f"{m['poisson']:.17g} tangential mindlin NULL "
         f"{hertz_tangential_damping_ratio(m):.17g} {m['friction']:.17g} "
         "damping coeff_restitution"),
    ]
    if s.n_bonds:
        lines += ["bond_style bpm/rotational overlay/pair yes smooth no",
                  f"include {coeff_file(data_file)}"]
    lines += [
        f"neighbor {s.skin:.17g} bin",
        "neigh_modify delay 0 every 1 check yes",
        f"timestep {s.dt:.17g}",
        f"group free type {FREE}",
        f"group held type {HELD}",
        f"group driven type {DRIVEN}",
    ]
    return "\n".join(lines) + "\n"
