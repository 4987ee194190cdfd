"""A ghost node's neighbour loops shared among the lanes of one block give the values of one lane
(kernels/ghosts.py, ``node_slot_sums``; the loops in kernels/neighbours.py, ``fluid_neighbour_sum``).

On CUDA each node slot's MLS and foot sums run on 32 lanes (``SolidSet.GHOST_LANES``); at least as
many lanes as rows of cells (2 reach + 1) split the rows among them, fewer take whole rows in
turn (``fluid_neighbour_sum``'s ``split_rows``). The CPU backend runs the same tiled kernel on as
many lanes as asked where ``wp.config.enable_cpu_blocks`` is on (else on one: lane 0 alone), so
both ways run here against one lane, for a flow with walls at rest and in motion (the dam break
at t = 0.05 s: surge, free surface, a corner) and the cells' reaches 2 and 4.

Tolerance. Only the order of the float32 sums changes (the lanes' partial sums are added by the
block's reduction), so each slot's moment sums differ by a few ulp of their largest terms (~50
neighbours: sqrt(50) eps32 ~ 1e-6 of the largest pressure), and the fit's 3 x 3 solve can multiply
that by its matrix's condition (up to 1 / MLS_MIN_DET_RATIO = 1e3: 1e-3 at the very worst):
RTOL = 1e-4 of the largest ghost pressure for p, of the largest speed for u, with the slots' modes
and wet weights the same. A lane's candidates lost (lane 0 alone) moved p by 490 Pa of 2 kPa and
turned 7 slots from MLS to Shepard. The density gradient G is the fit's slope, a difference over the node's
cloud: the values' rounding over its size R, 10 RTOL of the largest |G| (measured: 4e-5 of it).
Measured: p within 0.018 Pa of 2 kPa (9e-6), u within 6e-7 of 0.98 m/s. A lost or doubled candidate moves a node's sums by a 50th: 1e-2 of them.
"""
import os

import numpy as np
import pytest
import warp as wp

import wsph
from wsph.simulation import Simulation

wp.config.quiet = True

SCENES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scenes")
RTOL = 1e-4


def slots(sim, lanes):
    """The ghost slot arrays after a refresh with ``lanes`` lanes a slot."""
    sol, solver = sim.solver.solids, sim.solver
    sol.ghost_lanes = lanes
    solver.refresh_neighbours()
    sol.refresh(solver.neighbours, solver.state, solver.prm, solver.time, solver.dt, 0.0)
    g = sol.ghosts
    return {k: getattr(g, k).numpy().astype(np.float64) for k in ("p", "u_slip", "u_visc", "grad_rho", "weight", "mode")}


# (reach, lanes): fewer lanes than rows (rows dealt whole), and more (rows split: 6 lanes a row of
# 5, 2 a row of 9 and one lane idle); each lane count is a kernel compiled for that block size
@pytest.mark.parametrize("reach,lane_counts", [(2, (4, 32)), (4, (19,))])
def test_shared_node_loops_give_the_one_lane_values(reach, lane_counts, monkeypatch):
    monkeypatch.setattr(wp.config, "enable_cpu_blocks", True)
    scene = wsph.load_scene(os.path.join(SCENES, "dam_break.py"), n=20, t_end=0.05)
    scene.set_output(vtk=False, usd=False, figures=0)
    scene.set_numerics(neighbour_reach=reach)
    sim = Simulation(scene, device="cpu", out=None, use_graph=False)
    sim.solver.advance_to(0.05)
    one = slots(sim, 1)
    num = sim.numerics
    used = one["mode"] == 0  # MLS slots
    assert used.sum() > 100
    p_scale = float(np.abs(one["p"]).max())  # the largest ghost pressure (the surge's impact)
    u_scale = max(float(np.abs(one["u_slip"]).max()), 1e-3)
    for lanes in lane_counts:
        many = slots(sim, lanes)
        np.testing.assert_array_equal(many["mode"], one["mode"])
        dp = np.abs(many["p"] - one["p"]).max()
        du = max(np.abs(many["u_slip"] - one["u_slip"]).max(), np.abs(many["u_visc"] - one["u_visc"]).max())
        dw = np.abs(many["weight"] - one["weight"]).max()
        print(f"reach {reach}, {lanes} lanes: |dp| {dp:.3g} Pa of {p_scale:.3g}, |du| {du:.3g} of {u_scale:.3g}, "
              f"|dweight| {dw:.3g}")
        assert dp <= RTOL * p_scale
        assert du <= RTOL * u_scale
        assert dw <= 1e-5
        dg = np.abs(many["grad_rho"] - one["grad_rho"]).max()
        g_max = float(np.abs(one["grad_rho"]).max())
        print(f"  |dG| {dg:.3g} of {g_max:.3g}")
        assert dg <= 10.0 * RTOL * g_max
