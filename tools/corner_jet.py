"""A jet leaving a slot over the edge of a thin wall piece: do particles cut into the corner?

    python tools/corner_jet.py [--u 1.5] [--w -0.5] [--ghosts auto|classical] [--thickness 4]

The micro-case of the breakwater's second failure signature (H200/H100, dx = s/4, 2026-12-12):
particles flowing through an opening of the front wall went up to 1.1 dx deep into the solid
piece under it, by the chamber-side corner of its top face, and one left the density band there.
Here: dx = 4.5 mm, a piece [0.5, 0.5 + thickness dx] x [0.1, 0.3] m in an empty 1 m tank
(gravity on), a jet 6 dx thick lying on its top face from 0.1 m upstream of it, moving at
(u, w) m/s (towards the chamber side and down), c0 = 31.3 m/s. Every 5 ms: the count of fluid
particles inside the piece, the deepest one's depth [dx] (distance to the nearest face) and
the largest |rho/rho0 - 1| near the piece.

Measured (CPU, --w 0, 0.07 s): a piece 10 dx thick with classical ghosts takes the jet 3.55 dx
deep through its top face by the upstream corner: the ghosts there mirror across the nearest
face, the dry left one, and leave the water on the top face without support. With multi-node
ghosts (one node per sector) 0.75 dx, as for the 4 dx piece (0.79 dx): why ghosts="auto" picks
multi-node for every static body.
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import checkout  # noqa: E402,F401  (plain checkouts: kernels/ as wsph.kernels)
import wsph  # noqa: E402


DX = 0.0045


def build(u=1.5, w=-0.5, ghosts="auto", thickness=4, layers=6, c0=31.3, diffusion="hybrid", t_end=0.15,
          keep_out=False):
    """The scene and the piece's box (x0, x1, z0, z1) [m]."""
    dx = DX
    sc = wsph.Scene(name="corner_jet", dx=dx, t_end=t_end, still_water=0.3)
    sc.tank(0.0, 1.0, 0.0, 1.0)
    x0 = sc.snap(0.5)
    x1 = x0 + thickness * dx
    z0, z1 = sc.snap(0.1), sc.snap(0.3)
    sc.rectangle("piece", x0, x1, z0, z1, ghosts=ghosts)
    sc.set_numerics(c0=c0, diffusion=diffusion, keep_out=keep_out)
    sc.fluid_block(x0 - sc.snap(0.1), x1, z1, z1 + layers * dx, velocity=(u, w), hydrostatic=False)
    sc.set_output(every=t_end, vtk=False, usd=False, figures=0)
    return sc, (x0, x1, z0, z1)


def inside_piece(d, box):
    """(mask of fluid particles inside the piece, their depth behind the nearest face [m])."""
    x0, x1, z0, z1 = box
    x, z = d["x"], d["z"]
    inside = (x > x0) & (x < x1) & (z > z0) & (z < z1)
    return inside, np.minimum.reduce([x - x0, x1 - x, z - z0, z1 - z])


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--u", type=float, default=1.5, help="jet velocity along x, towards the corner [m/s]")
    p.add_argument("--w", type=float, default=-0.5, help="jet velocity along z [m/s]")
    p.add_argument("--ghosts", default="auto")
    p.add_argument("--thickness", type=int, default=4, help="piece thickness [dx]")
    p.add_argument("--layers", type=int, default=6, help="jet thickness [dx]")
    p.add_argument("--diffusion", default="hybrid")
    p.add_argument("--t-end", type=float, default=0.15)
    p.add_argument("--c0", type=float, default=31.3, help="sound speed [m/s]")
    p.add_argument("--keep-out", action="store_true", help="Numerics.keep_out (not in the paper)")
    p.add_argument("--device", default="cpu")
    a = p.parse_args(argv)
    dx = DX
    sc, box = build(a.u, a.w, a.ghosts, a.thickness, a.layers, a.c0, a.diffusion, a.t_end, a.keep_out)
    x0, x1, z0, z1 = box
    sim = wsph.Simulation(sc, device=a.device)
    worst, moves = 0.0, 0
    for t in np.arange(0.005, a.t_end + 1e-9, 0.005):
        sim.solver.advance_to(float(t))
        d = sim.fluid()
        x, z = d["x"], d["z"]
        inside, depth = inside_piece(d, box)
        deep = float(depth[inside].max()) / dx if inside.any() else 0.0
        worst = max(worst, deep)
        near = (np.abs(x - 0.5 * (x0 + x1)) < 0.05) & (np.abs(z - z1) < 0.05)
        dev = np.abs(d["rho"][near] / 1000.0 - 1.0).max() if near.any() else 0.0
        bad = sim.solver.check(sc.density_band, sc.domain)
        moves += sim.solver.take_kept_out()
        where = ", ".join(f"({(xi - x1) / dx:+.2f}, {(zi - z1) / dx:+.2f})" for xi, zi in zip(x[inside], z[inside]))
        print(f"t = {t:.3f} s: inside {int(inside.sum())}, deepest {deep:.3f} dx, max |rho/rho0-1| near "
              f"{dev:.4f}, invalid {len(bad)}" + (f"; inside at (x - x1, z - z1) / dx = {where}" if where else ""),
              flush=True)
    print(f"deepest over the run: {worst:.3f} dx" + (f"; {moves} moves out of the piece" if a.keep_out else ""))


if __name__ == "__main__":
    main()
