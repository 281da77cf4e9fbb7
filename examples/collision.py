"""Two ice floes (disks of radius 50 m, 1.5 m thick) collide head on at 0.5 m/s each.

Prints the measured restitution coefficient for each contact law against the input e, and the
contact duration. Run: python examples/collision.py
"""

import numpy as np

import floes


def collide(contact, e=0.5, u=0.5, r=50.0, h=1.5):
    ice = floes.Material(density=910.0, young=6e9, poisson=0.33, friction=0.0, restitution=e)
    sim = floes.Simulation(dt=5e-4, contact=contact)
    sim.add_grains(position=[[0.0, 0.0], [2 * r + 0.01, 0.0]], radius=[r, r], thickness=h,
                   material=ice, velocity=[[u, 0.0], [-u, 0.0]])
    t_touch = None
    t_free = None
    while sim.time < 30.0:
        sim.run(steps=20)
        n = sim.contact_count()
        if n and t_touch is None:
            t_touch = sim.time
        if t_touch is not None and not n:
            t_free = sim.time
            break
    v = sim.grains.velocity
    return (v[1, 0] - v[0, 0]) / (2 * u), (t_free - t_touch) if t_free else np.nan


if __name__ == "__main__":
    print(f"floes {floes.__version__}  {floes.build_info()}")
    for law in ["hertz-disk", "hertz", floes.Linear(stiffness=5e9)]:
        name = law if isinstance(law, str) else "linear"
        e_out, tc = collide(law)
        print(f"{name:>10s}: input e = 0.5, measured e = {e_out:.4f}, contact duration ~ {tc:.3f} s")
