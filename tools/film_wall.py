"""A thin film falling along a dry wall with a velocity towards it: does it creep into the wall?

    python tools/film_wall.py [--un 0.3] [--ghosts auto|classical] [--thickness 4] [--diffusion hybrid]

The micro-case of the breakwater failure (docs/open/paper-case-failures.md): dx = 4.5 mm (the
breakwater's s/4), a wall [0.5, 0.5 + thickness dx] x [0.1, 0.4] m in an empty 1 m tank, a film
two particles thick and 0.08 m high against its right face, moving at (-un, -1.5) m/s (towards
the face and down), c0 = 31.3 m/s. Every 5 ms: the count of particles inside solids, how far the
deepest film particle is behind the face [dx] and its density.
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import wsph  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--un", type=float, default=0.3, help="film velocity towards the wall [m/s]")
    p.add_argument("--ghosts", default="auto")
    p.add_argument("--thickness", type=int, default=4, help="wall thickness [dx]")
    p.add_argument("--diffusion", default="hybrid")
    p.add_argument("--t-end", type=float, default=0.12)
    p.add_argument("--device", default="cpu")
    a = p.parse_args(argv)
    dx = 0.0045
    sc = wsph.Scene(name="film", dx=dx, t_end=a.t_end, still_water=0.3)
    sc.tank(0.0, 1.0, 0.0, 1.0)
    x0 = sc.snap(0.5)
    x1 = x0 + a.thickness * dx
    z0, z1 = sc.snap(0.1), sc.snap(0.4)
    sc.rectangle("wall", x0, x1, z0, z1, ghosts=a.ghosts)
    sc.set_numerics(c0=31.3, diffusion=a.diffusion)
    sc.fluid_block(x1, x1 + 2 * dx, sc.snap(0.3), sc.snap(0.38), velocity=(-a.un, -1.5), hydrostatic=False)
    sc.set_output(every=a.t_end, vtk=False, usd=False, figures=0)
    sim = wsph.Simulation(sc, device=a.device)
    for t in np.arange(0.005, a.t_end + 1e-9, 0.005):
        sim.solver.advance_to(float(t))
        d = sim.fluid()
        behind = (x1 - d["x"]) / dx
        beside = (d["z"] > z0) & (d["z"] < z1) & (d["x"] > x0) & (d["x"] < x1 + dx)
        k = np.flatnonzero(beside)
        deep = k[np.argmax(behind[k])] if len(k) else None
        bad = sim.solver.check(sc.density_band, sc.domain)
        print(f"t = {t:.3f} s: inside solids {sim.particles_inside_solids()}, deepest "
              + (f"{behind[deep]:+.3f} dx behind the face, rho {d['rho'][deep]:.2f}" if deep is not None else "-")
              + f", invalid {len(bad)}", flush=True)


if __name__ == "__main__":
    main()
