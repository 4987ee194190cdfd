"""``Numerics.keep_out`` (not in the paper, off by default): after each step a fluid particle found
inside a static body goes onto the body's nearest face and loses its velocity into the body.

1. One step, one particle put 0.3 dx inside a plate's top face while moving into it: it ends exactly
   on the face line (float32 rounding of the face's coordinate), its normal velocity is >= 0,
   its tangential velocity is what the step gave it, and exactly one move is counted. Without
   keep_out the same particle is still inside.
2. The slam micro-case (tests/cases/slam_plate.py; water rising at 4 m/s under a plate 4 dx thick,
   c0 = 25.3 m/s) with the paper's wall (``wall_contact=False``): without keep_out up to 8
   particles go into the plate by 0.05 s (CPU); with it none is inside at any of the 1 ms checks,
   moves are counted, and mass and particle count hold.
"""
import numpy as np
import pytest
import warp as wp

import wsph
from wsph.simulation import Simulation

wp.config.quiet = True


def plate_scene(keep_out):
    dx = 0.01
    sc = wsph.Scene(name="keep_out", dx=dx, t_end=1.0, still_water=0.1)
    sc.tank(0.0, 1.0, 0.0, 1.0)
    sc.rectangle("plate", 0.4, 0.6, 0.5, 0.54)
    sc.set_numerics(c0=20.0, keep_out=keep_out, wall_contact=False)
    sc.fluid_block(0.0, 1.0, 0.0, 0.1)
    return sc, dx


@pytest.mark.parametrize("keep_out", [True, False])
def test_a_particle_inside_goes_onto_the_nearest_face(keep_out):
    sc, dx = plate_scene(keep_out)
    sim = Simulation(sc, device="cpu", use_graph=False)
    sol = sim.solver
    x = sol.state.x.numpy()
    u = sol.state.u.numpy()
    k = int(np.argmax(x[:, 1]))  # a top-row particle, far below the plate: move it into the plate
    moved = int(sol.state.ids.numpy()[k])
    x[k] = (0.5, 0.54 - 0.3 * dx)
    u[k] = (0.7, -0.5)  # along the top face and into it
    sol.state.x.assign(x)
    sol.state.u.assign(u)
    sol.step(1)
    out = sol.fluid()
    j = int(np.flatnonzero(out["id"] == moved)[0])
    if keep_out:
        assert out["z"][j] == pytest.approx(0.54, abs=float(np.spacing(np.float32(0.54))))
        assert out["w"][j] >= 0.0
        assert out["u"][j] == pytest.approx(0.7, abs=0.05)  # one step's acceleration at most
        assert sol.take_kept_out() == 1
        assert sol.take_kept_out() == 0  # the count restarts at each call
        assert sim.particles_inside_solids() == 0
    else:
        assert out["z"][j] < 0.54 - 0.2 * dx
        assert sol.take_kept_out() == 0
        assert sim.particles_inside_solids() == 1


def test_slam_under_a_plate_keeps_the_water_out():
    from tests.cases import slam_plate

    most = {}
    for keep_out in (False, True):
        moves, n0, m0 = 0, None, None
        for r in slam_plate.simulate(t_end=0.05, keep_out=keep_out, wall_contact=False):
            d, sim = r["fluid"], r["sim"]
            n0 = len(d["x"]) if n0 is None else n0
            m0 = float(np.sum(d["mass"], dtype=np.float64)) if m0 is None else m0
            assert len(d["x"]) == n0 and np.all(np.isfinite(d["x"])) and np.all(np.isfinite(d["z"]))
            assert float(np.sum(d["mass"], dtype=np.float64)) == m0
            most[keep_out] = max(most.get(keep_out, 0), int(r["inside"].sum()))
            moves += sim.solver.take_kept_out()
        if keep_out:
            assert moves > 0
        else:
            assert moves == 0
    assert most[False] > 0, "the micro-case no longer lets water into the plate: update the docstring"
    assert most[True] == 0
