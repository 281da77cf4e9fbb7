"""Where floes and LAMMPS compute the same physics: the same samples in both, the numbers side by side.

1. Bond stiffness of the bonded sample: every grain moved with the affine velocity of a uniaxial
   compression (prescribed, not integrated: no dynamics) to a strain of 1e-5; the reaction force
   on the top band. Bonds unbreakable and elastic (γ_d = 1), contact law ``hertz`` in floes.
   With one LAMMPS bond type per bond (exact coefficients) and with the benchmark's typing.
2. Two bonded disks (r = 20 and 30 m): grain 1 moved by 1 mm along the bond (normal), by 1 mm
   across it (shear), or turned by 1e-4 rad (bending); the force on grain 0 and the torques.
3. One bond loaded in shear with tension or compression: which code breaks it.
4. Two disks in contact, no bond: the normal force at an overlap of 1 cm (floes ``hertz`` and
   ``hertz-disk``, LAMMPS ``hertz/material``) and the restitution of a head-on collision.

    python benchmarks/vs_lammps/run.py --cases physics
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import sample as S
from run import lammps_values, run_lammps

STRONG = dict(tensile_strength=1e30, compressive_strength=1e30, shear_strength=1e30, retention=1.0)


def _row(what: str, floes_value: float, lammps_value: float, note: str = "",
         scale: float = 0.0) -> None:
    """One line; the ratio is left out ("-") where both values are below 1e-5 scale (zero in
    both codes up to round-off and second-order terms)."""
    small = max(abs(floes_value), abs(lammps_value)) <= 1e-5 * scale
    ratio = "-" if small or lammps_value == 0 else f"{floes_value / lammps_value:.4f}"
    print(f"{what:44s} {floes_value:13.6g} {lammps_value:13.6g} {ratio:>8s}  {note}", flush=True)


def _header(title: str) -> None:
    print(f"\n### {title}\n{'':44s} {'floes':>13s} {'LAMMPS':>13s} {'ratio':>8s}")


# ----------------------------------------------------------------------------- 1
def bonded_stiffness(work: Path, bins: int, side: float = 1500.0, strain: float = 1e-5,
                     steps: int = 100) -> None:
    import floes

    s = S.bonded(side=side, cache=work, name="stiffness")
    s.bond = {**s.bond, **STRONG}
    rate = strain / (steps * s.dt)
    y0 = s.position[:, 1].min()
    s.velocity = np.zeros_like(s.position)
    s.velocity[:, 1] = -rate * (s.position[:, 1] - y0)
    top, bottom = s.ids(S.DRIVEN), s.ids(S.HELD)
    _header(f"bond stiffness: {s.n_grains} grains, {s.n_bonds} bonds, affine uniaxial "
            f"compression to {strain:g} in {steps} steps (every grain prescribed)")

    sim = floes.Simulation(dt=s.dt, contact="hertz", skin=s.skin, seed=1)
    sim.add_grains(position=s.position, radius=s.radius, thickness=s.thickness,
                   material=floes.Material(**s.material))
    sim.add_bonds(s.bond_i, s.bond_j, floes.BondType(**s.bond))
    for i in range(s.n_grains):
        sim.prescribe_motion([i], velocity=tuple(s.velocity[i]), omega=0.0)
    sim.run(steps=steps)
    f_top, f_bottom = sim.group_force(top)[1], sim.group_force(bottom)[1]
    contacts = sim.contact_count()

    g = S.bond_geometry(s)
    for nbins in (0, bins):
        data = work / f"stiffness_{nbins}.data"
        info = S.write_lammps_data(s, data, bins=nbins)
        script = S.lammps_settings(s, str(data)) + "\n".join([
            "fix move all nve/noforce",
            "fix plane all enforce2d",
            "thermo 0",
            f"run {steps}",
            'print "VALUE top $(fcm(driven,y))"',
            'print "VALUE bottom $(fcm(held,y))"',
        ]) + "\n"
        v = lammps_values(run_lammps(script, work, f"stiffness_{nbins}"))
        label = "one type per bond" if nbins == 0 else (
            f"{info['bond_types']} types, K_r within {100 * info['kr_error']:.1f} %")
        _row("reaction on the top band F_y [N]", f_top, v["top"], label)
        _row("reaction on the bottom band F_y [N]", f_bottom, v["bottom"], label)
    print(f"(floes: {contacts} contacts at the end, hertz law; bonds' k_n S from "
          f"{g['kn'].min() * g['S'].min():.3g} to {(g['kn'] * g['S']).max():.3g} N/m)")


# ----------------------------------------------------------------------------- 2
def bonded_pair(work: Path, steps: int = 10) -> None:
    import floes

    bond = {**S.TABLE2_BOND, **STRONG}
    s = S.pair(radius=(20.0, 30.0), gap=1.0, bond=bond, dt=1e-3)
    g = S.bond_geometry(s)
    d0 = float(np.hypot(*(s.position[1] - s.position[0])))
    ri, rj = s.radius
    _header(f"two bonded disks, r = {ri:g} and {rj:g} m, gap 1 m (k_n S = {g['kn'][0] * g['S'][0]:.4g}"
            f" N/m, k_t S = {g['kt'][0] * g['S'][0]:.4g} N/m, k_n I_z = {g['kn'][0] * g['Iz'][0]:.4g}"
            " N m)")
    moves = {
        "stretch 1 mm": dict(velocity=(1e-3, 0.0), omega=0.0, shift=(1e-3, 0.0), turn=0.0),
        "shear 1 mm": dict(velocity=(0.0, 1e-3), omega=0.0, shift=(0.0, 1e-3), turn=0.0),
        "turn grain 1 by 1e-4 rad": dict(velocity=(0.0, 0.0), omega=1e-4, shift=(0.0, 0.0),
                                         turn=1e-4),
    }
    for what, m in moves.items():
        sim = floes.Simulation(dt=s.dt, contact="hertz", skin=s.skin, check_dt=False)
        sim.add_grains(position=s.position, radius=s.radius, thickness=s.thickness,
                       material=floes.Material(**s.material))
        sim.add_bonds([0], [1], floes.BondType(**bond))
        per_step = steps * s.dt
        sim.prescribe_motion([0], velocity=(0.0, 0.0), omega=0.0)
        sim.prescribe_motion([1], velocity=(m["velocity"][0] / per_step, m["velocity"][1] / per_step),
                             omega=m["omega"] / per_step)
        sim.run(steps=steps)
        f, mom = sim.grains.force, sim.grains.moment

        data = work / "pair_bond.data"
        S.write_lammps_data(s, data, bins=0)
        script = S.lammps_settings(s, str(data)) + "\n".join([
            "compute tq all property/atom tqz",
            "group zero id 1",
            "group one id 2",
            "compute t0 zero reduce sum c_tq",
            "compute t1 one reduce sum c_tq",
            "thermo_style custom step c_t0 c_t1",  # computed at the end of each run: printable
            "run 0",
            f"displace_atoms one move {m['shift'][0]:.17g} {m['shift'][1]:.17g} 0",
            f"set atom 2 quat 0 0 1 {math.degrees(m['turn']):.17g}",
            "run 0",
            'print "VALUE fx $(fx[1])"',
            'print "VALUE fy $(fy[1])"',
            'print "VALUE t0 $(c_t0)"',
            'print "VALUE t1 $(c_t1)"',
        ]) + "\n"
        v = lammps_values(run_lammps(script, work, "pair_bond"))
        fs = float(np.abs(f).max())
        ms = float(np.abs(mom).max())
        _row(f"{what}: F_x on grain 0 [N]", f[0, 0], v["fx"], scale=fs)
        _row(f"{what}: F_y on grain 0 [N]", f[0, 1], v["fy"], scale=fs)
        note0 = note1 = ""
        if what.startswith("shear"):
            note0 = f"lever: floes ℓ_0 = d r_0/(r_0+r_1) = {d0 * ri / (ri + rj):.4g} m, LAMMPS d/2"
            note1 = f"lever: floes ℓ_1 = {d0 * rj / (ri + rj):.4g} m, LAMMPS d/2 = {d0 / 2:.4g} m"
        if what.startswith("turn"):
            note0 = f"shear from the turn: floes ℓ_1 φ k_t S, LAMMPS (d/2) φ k_t S: {2 * rj / (ri + rj):.2f} ×"
        _row(f"{what}: M_z on grain 0 [N m]", mom[0, 2], v["t0"], note0, scale=ms)
        _row(f"{what}: M_z on grain 1 [N m]", mom[1, 2], v["t1"], note1, scale=ms)


def bond_failure(work: Path, steps: int = 10) -> None:
    """One Table 2 bond loaded to given fractions of its strengths: does it break?"""
    import floes

    bond = dict(S.TABLE2_BOND, retention=1.0)
    s = S.pair(radius=(20.0, 30.0), gap=1.0, bond=bond, dt=1e-3)
    c = {k: float(v[0]) for k, v in S.lammps_bond_coefficients(s).items()}
    print("\n### failure of one bond (r = 20 and 30 m, Table 2 strengths) under combined loads\n"
          f"{'load (fraction of the strength)':44s} {'floes':>13s} {'LAMMPS':>13s}")
    data = work / "pair_failure.data"
    S.write_lammps_data(s, data, bins=0)
    # (shear force / τ_max S, normal force / σ_t,max S: + tension, - compression)
    for shear, normal in ((1.05, 0.0), (1.05, -0.5), (0.7, 0.5), (0.4, 0.5)):
        dx = normal * c["Fcr"] / c["Kr"]  # stretch of the bond [m]
        dy = shear * c["Fcs"] / c["Ks"]  # shear displacement [m]
        sim = floes.Simulation(dt=s.dt, contact="hertz", skin=s.skin, check_dt=False)
        sim.add_grains(position=s.position, radius=s.radius, thickness=s.thickness,
                       material=floes.Material(**s.material))
        sim.add_bonds([0], [1], floes.BondType(**bond))
        sim.prescribe_motion([0], velocity=(0.0, 0.0), omega=0.0)
        sim.prescribe_motion([1], velocity=(dx / (steps * s.dt), dy / (steps * s.dt)), omega=0.0)
        sim.run(steps=steps)
        script = S.lammps_settings(s, str(data)) + "\n".join([
            "thermo_style custom step bonds", "run 0", "group one id 2",
            f"displace_atoms one move {dx:.17g} {dy:.17g} 0",
            "run 2",  # the atoms do not move (no integrator): the bond is checked at the new state
            'print "VALUE bonds $(bonds)"']) + "\n"
        v = lammps_values(run_lammps(script, work, "pair_failure"))
        kind = "tension" if normal > 0 else "compression"
        load = f"shear {shear:g}" + (f" + {kind} {abs(normal):g}" if normal else "")
        print(f"{load:44s} {'intact' if sim.bond_count() else 'broken':>13s} "
              f"{'intact' if v['bonds'] else 'broken':>13s}", flush=True)


# ----------------------------------------------------------------------------- 3
def contact_pair(work: Path) -> None:
    import floes

    overlap, r = 0.01, 20.0
    _header(f"two disks in contact, r = {r:g} m, h = 1.5 m, no bond (Table 1 ice)")
    s = S.pair(radius=(r, r), gap=-overlap, dt=1e-4)
    forces = {}
    for law in ("hertz", "hertz-disk"):
        sim = floes.Simulation(dt=s.dt, contact=law, skin=s.skin, check_dt=False)
        sim.add_grains(position=s.position, radius=s.radius, thickness=s.thickness,
                       material=floes.Material(**s.material), allow_overlap=True)
        sim.run(steps=0)
        forces[law] = -sim.grains.force[0, 0]  # the push on grain 0 (towards -x)
    data = work / "pair_contact.data"
    S.write_lammps_data(s, data)
    script = S.lammps_settings(s, str(data)) + "thermo 0\nrun 0\nprint \"VALUE fx $(fx[1])\"\n"
    v = lammps_values(run_lammps(script, work, "pair_contact"))
    _row(f"normal force at overlap {overlap:g} m [N], hertz", forces["hertz"], -v["fx"])
    _row("  the same, floes hertz-disk (paper's law)", forces["hertz-disk"], -v["fx"],
         "a different law: disks in edge contact (docs/model.md §3)")

    speed = 0.1
    steps = 4000
    s = S.pair(radius=(r, r), gap=0.0, velocity=((speed / 2, 0.0), (-speed / 2, 0.0)), dt=1e-4)
    e = {}
    for law in ("hertz", "hertz-disk"):
        sim = floes.Simulation(dt=s.dt, contact=law, skin=s.skin, check_dt=False)
        sim.add_grains(position=s.position, radius=s.radius, thickness=s.thickness,
                       material=floes.Material(**s.material), velocity=s.velocity)
        sim.run(steps=steps)
        u = sim.grains.velocity
        e[law] = (u[1, 0] - u[0, 0]) / speed
        assert sim.contact_count() == 0, "the collision has not ended"
    data = work / "pair_collision.data"
    S.write_lammps_data(s, data)
    script = S.lammps_settings(s, str(data)) + "\n".join([
        "fix integrate all nve/bpm/sphere disc", "fix plane all enforce2d", "thermo 0",
        f"run {steps}", 'print "VALUE v0 $(vx[1])"', 'print "VALUE v1 $(vx[2])"']) + "\n"
    v = lammps_values(run_lammps(script, work, "pair_collision"))
    e_l = (v["v1"] - v["v0"]) / speed
    _row(f"restitution at {speed:g} m/s (input e = {s.material['restitution']:g}), hertz",
         e["hertz"], e_l)
    _row("  the same, floes hertz-disk", e["hertz-disk"], e_l)


def main(work: Path, bins: int = 32) -> None:
    work = Path(work)
    work.mkdir(parents=True, exist_ok=True)
    print("\n## physics: the same samples in both codes")
    bonded_stiffness(work, bins)
    bonded_pair(work)
    bond_failure(work)
    contact_pair(work)


if __name__ == "__main__":
    main(Path("/tmp/floes_vs_lammps"))
