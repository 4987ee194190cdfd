"""A plate 4 dx thick standing on the bed and piercing the surface, leaning from the vertical,
with water on both sides at different depths (0.3 m and 0.2 m, dx = 10 mm, c0 = 20 m/s).

``angle`` [degrees] > 0 leans the top towards the shallow side (+x), < 0 towards the deep side.
The plate's top is 0.1 m above the deeper water at every angle (its length 0.4 m / cos(angle)),
and the plate is centred in the 1 m tank at mid-height, so its foot on the bed spans
[x0, x0 + 4 dx / cos(angle)] with x0 = 0.5 - 0.2 tan(angle) m. Each side's water fills the
lattice up to the plate's face. Used by tests/test_wall_contact.py and tests/test_multinode.py.
"""
import math

import numpy as np

import wsph

DX = 0.01
DEPTHS = (0.3, 0.2)  # left (deep), right (shallow) [m]


def build(angle=30.0, t_end=0.3, **numerics):
    """The scene; ``numerics``: further ``Scene.set_numerics`` options."""
    dx = DX
    sc = wsph.Scene(name="leaning_plate", dx=dx, t_end=t_end, still_water=max(DEPTHS))
    sc.tank(0.0, 1.0, 0.0, 0.6)
    a = math.radians(angle)
    top = max(DEPTHS) + 0.1
    w, L, x0 = 4 * dx / math.cos(a), top / math.cos(a), 0.5 - 0.5 * top * math.tan(a)
    sc.body("plate", [(x0, 0.0), (x0 + w, 0.0), (x0 + w + L * math.sin(a), L * math.cos(a)),
                      (x0 + L * math.sin(a), L * math.cos(a))])
    sc.set_numerics(c0=20.0, **numerics)
    for h, side in ((DEPTHS[0], -1.0), (DEPTHS[1], 1.0)):
        x = sc.fluid_outside_solids(sc.lattice(0.0, 1.0, 0.0, h))
        face = x0 + x[:, 1] * math.tan(a) + (w if side > 0 else 0.0)
        x = x[(x[:, 0] - face) * side > 0]
        sc.add_fluid(x, depth=h - x[:, 1], label="deep" if side < 0 else "shallow")
    sc.set_output(every=t_end, vtk=False, usd=False, figures=0)
    return sc
