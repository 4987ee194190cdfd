"""Test scene: a flume with a piston at rest and a vertical wall at the far end, and a hump of
water released on the still surface (``tests/test_absorption.py``): dx [m] spacing, absorbing
whether the piston absorbs actively."""
import numpy as np

import wsph
from wsph.motion import TimeSeries


def build(dx=0.025, h=0.2, L=1.6, hump=0.05, absorbing=True, t_end=4.0, probe_every=0.02):
    """dx [m] spacing, h [m] depth, L [m] flume length, hump [m] height of the water block released
    on [0.6 L, 0.85 L], absorbing: whether the piston at x = 0 absorbs (its target elevation is
    0: it only absorbs), t_end [s]. still_water is the level the water settles to (h plus the
    hump's volume over L), which the absorbing paddle's face gauge compares with."""
    x0, x1 = 0.6 * L, 0.85 * L
    scene = wsph.Scene(name="hump_flume", dx=dx, t_end=t_end, still_water=h + hump * (x1 - x0) / L)
    L = scene.snap(L)
    top = scene.snap(3 * h)
    back = 0.3
    scene.set_container([(-back, 0.0), (L, 0.0), (L, top), (-back, top)], open_faces=(2, 3))
    scene.set_domain(-back - 10 * dx, L + 4 * dx, -4 * dx, 3 * top)
    t = np.linspace(0.0, t_end, 401)
    scene.piston(0.0, 0.0, top, TimeSeries(t, np.zeros_like(t), eta=np.zeros_like(t)), absorbing=absorbing)
    scene.fluid_block(0.0, L, 0.0, h)
    scene.fluid_block(scene.snap(x0), scene.snap(x1), h, h + hump, label="hump")
    for k in range(1, 8):
        scene.gauge(f"g{k}", k * L / 8)
    scene.set_probes(every=probe_every)
    scene.set_output(every=t_end, figures=0, vtk=False, usd=False)
    return scene
