"""A block of water thrown up against the underside of a thin plate: does it get into the plate?

    python tools/slam_plate.py [--U 4] [--c0 25.3] [--t-end 0.08] [--ghosts auto] [--where] [--keep-out]

The micro-case of the deck's entries (docs/open/paper-case-failures.md): dx = 2.875 mm (the
deck's H_d/4), a plate 4 dx thick and 0.2 m long at z = 0.2 m in an empty 0.4 m tank, and under
it a block 0.06 m wide and 0.04 m high rising at U (gravity on, hybrid diffusion). The slam
sends jets along the underside at about 2.4 U; they separate at the plate's ends and curl round
them. Every 1 ms: the particles inside the plate, the deepest of them [dx], the density range and
the largest speed; ``--where`` adds each inside particle's place, in dx from the plate's lower
left corner.
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import wsph  # noqa: E402
from corner_jet import inside_piece  # noqa: E402  (tools/ is the script's folder)

DX = 0.002875


def simulate(U=4.0, c0=25.3, t_end=0.08, ghosts="auto", width=0.06, keep_out=False, device="cpu"):
    """Run the slam, yielding every 1 ms a dict: t [s], sim, fluid (id order), inside (mask),
    depth (inside the plate [dx], 0 outside), plate (x0, x1, z0, z1) [m]."""
    dx = DX
    sc = wsph.Scene(name="slam", dx=dx, t_end=t_end, still_water=0.1, density_band=0.9)
    sc.tank(0.0, 0.4, 0.0, 0.4)
    z0 = sc.snap(0.2)
    z1 = z0 + 4 * dx
    x0, x1 = sc.snap(0.1), sc.snap(0.3)
    sc.rectangle("plate", x0, x1, z0, z1, ghosts=ghosts)
    sc.set_numerics(c0=c0, diffusion="hybrid", keep_out=keep_out)
    xc, half = sc.snap(0.2), sc.snap(width / 2)
    sc.fluid_block(xc - half, xc + half, z0 - sc.snap(0.04) - 2 * dx, z0 - 2 * dx, velocity=(0.0, U),
                   hydrostatic=False)
    sc.set_output(every=t_end, vtk=False, usd=False, figures=0)
    sim = wsph.Simulation(sc, device=device)
    for t in np.arange(0.001, t_end + 1e-9, 0.001):
        sim.solver.advance_to(float(t))
        d = sim.fluid()
        inside, depth = inside_piece(d, (x0, x1, z0, z1))
        depth = np.where(inside, depth, 0.0) / dx
        yield {"t": float(t), "sim": sim, "fluid": d, "inside": inside, "depth": depth, "plate": (x0, x1, z0, z1)}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--U", type=float, default=4.0, help="the block's upward speed [m/s]")
    p.add_argument("--c0", type=float, default=25.3, help="sound speed [m/s] (the deck's: 25.3)")
    p.add_argument("--t-end", type=float, default=0.08)
    p.add_argument("--ghosts", default="auto")
    p.add_argument("--width", type=float, default=0.06, help="block width [m]")
    p.add_argument("--where", action="store_true", help="print where the inside particles are")
    p.add_argument("--keep-out", action="store_true", help="Numerics.keep_out (not in the paper)")
    p.add_argument("--device", default="cpu")
    a = p.parse_args(argv)
    worst, most, moves, sim = 0.0, 0, 0, None
    for r in simulate(a.U, a.c0, a.t_end, a.ghosts, a.width, a.keep_out, a.device):
        d, inside, depth, sim = r["fluid"], r["inside"], r["depth"], r["sim"]
        x0, _, z0, _ = r["plate"]
        dev = d["rho"] / sim.numerics.rho0 - 1.0
        n = int(inside.sum())
        most, worst = max(most, n), max(worst, float(depth.max()))
        moves += sim.solver.take_kept_out()
        print(f"t = {r['t']:.3f} s: inside {n}, deepest {depth.max():.2f} dx, rho/rho0 - 1 in "
              f"[{dev.min():+.3f}, {dev.max():+.3f}], |u| max {np.hypot(d['u'], d['w']).max():.2f} m/s", flush=True)
        if a.where and n:
            print("    " + "; ".join(f"({(d['x'][j] - x0) / DX:.1f}, {(d['z'][j] - z0) / DX:.2f}) dx, u = "
                                     f"({d['u'][j]:.2f}, {d['w'][j]:.2f})" for j in np.flatnonzero(inside)[:8]))
    print(f"U = {a.U} m/s, c0 = {a.c0} m/s: at most {most} particles inside, deepest {worst:.2f} dx"
          + (f"; {moves} moves out of the plate" if a.keep_out else ""))


if __name__ == "__main__":
    main()
