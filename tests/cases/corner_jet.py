"""A jet leaving a slot over the edge of a thin wall piece (the breakwater's corner entry in miniature).

dx = 4.5 mm (the breakwater's s/4), a piece [0.5, 0.5 + thickness dx] x [0.1, 0.3] m in an empty
1 m tank (gravity on), a jet ``layers`` dx thick lying on its top face from 0.1 m upstream of it,
moving at (u, w) m/s (towards the chamber side and down), c0 = 31.3 m/s. The particles inside
the piece: ``wsph.bodies.penetration(x, None, scene.bodies)`` deeper than ``tests.cases.ON_FACE``.
Used by tests/test_multinode.py and ``python -m tools.studies.corner_jet``.
"""
import wsph

DX = 0.0045


def build(u=1.5, w=-0.5, ghosts="auto", thickness=4, layers=6, c0=31.3, diffusion="hybrid", t_end=0.15,
          keep_out=False, dx=DX, **numerics):
    """The scene and the piece's box (x0, x1, z0, z1) [m]; ``numerics``: further ``Scene.set_numerics``
    options."""
    sc = wsph.Scene(name="corner_jet", dx=dx, t_end=t_end, still_water=0.3)
    sc.tank(0.0, 1.0, 0.0, 1.0)
    x0 = sc.snap(0.5)
    x1 = x0 + thickness * dx
    z0, z1 = sc.snap(0.1), sc.snap(0.3)
    sc.rectangle("piece", x0, x1, z0, z1, ghosts=ghosts)
    sc.set_numerics(c0=c0, diffusion=diffusion, keep_out=keep_out, **numerics)
    sc.fluid_block(x0 - sc.snap(0.1), x1, z1, z1 + layers * dx, velocity=(u, w), hydrostatic=False)
    sc.set_output(every=t_end, vtk=False, usd=False, figures=0)
    return sc, (x0, x1, z0, z1)

