"""A block of water thrown up against the underside of a thin plate (the deck's entries in miniature).

dx = 2.875 mm (the deck's H_d/4), a plate 4 dx thick and 0.2 m long at z = 0.2 m in an empty
0.4 m tank, and under it a block ``width`` wide and 0.04 m high rising at U (gravity on, hybrid
diffusion). Used by tests/test_keep_out.py and ``python -m tools.studies.slam_plate``.
"""
import numpy as np

import wsph
from tests.cases import ON_FACE
from wsph.bodies import penetration

DX = 0.002875


def simulate(U=4.0, c0=25.3, t_end=0.08, ghosts="auto", width=0.06, keep_out=False, device="cpu", **numerics):
    """Run the slam, yielding every 1 ms a dict: t [s], sim, fluid (id order), inside (mask),
    depth (inside the plate [dx], 0 outside), plate (x0, x1, z0, z1) [m]; ``numerics``: further
    ``Scene.set_numerics`` options."""
    dx = DX
    sc = wsph.Scene(name="slam", dx=dx, t_end=t_end, still_water=0.1, density_band=0.9)
    sc.tank(0.0, 0.4, 0.0, 0.4)
    z0 = sc.snap(0.2)
    z1 = z0 + 4 * dx
    x0, x1 = sc.snap(0.1), sc.snap(0.3)
    sc.rectangle("plate", x0, x1, z0, z1, ghosts=ghosts)
    sc.set_numerics(c0=c0, diffusion="hybrid", keep_out=keep_out, **numerics)
    xc, half = sc.snap(0.2), sc.snap(width / 2)
    sc.fluid_block(xc - half, xc + half, z0 - sc.snap(0.04) - 2 * dx, z0 - 2 * dx, velocity=(0.0, U),
                   hydrostatic=False)
    sc.set_output(every=t_end, vtk=False, usd=False, figures=0)
    sim = wsph.Simulation(sc, device=device)
    for t in np.arange(0.001, t_end + 1e-9, 0.001):
        sim.solver.advance_to(float(t))
        d = sim.fluid()
        depth, _ = penetration(np.c_[d["x"], d["z"]], None, sc.bodies)
        inside = depth > ON_FACE
        yield {"t": float(t), "sim": sim, "fluid": d, "inside": inside, "depth": np.where(inside, depth, 0.0) / dx,
               "plate": (x0, x1, z0, z1)}
