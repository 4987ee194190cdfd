"""Spray that leaves the flume through an open face of the container is retired from the flow,
not fatal: mass 0, velocity 0, rates 0, sorted past the cell grid; the log accounts for it and
a limit on its mass stops the run (docs/design.md, "Spray that leaves the flume")."""
from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

import wsph
from wsph.errors import RunError, RunWarning
from wsph.fluid import FluidSolver
from wsph.numerics import Numerics
from wsph.simulation import Simulation

DX = 0.01
U_SPRAY = -2.0  # the block's speed towards the open face [m/s]


def _flume(block=True, escape_limit=1e-3, domain=(-0.05, 0.45, -0.05, 0.45)):
    """A tank 0.4 m x 0.4 m whose left side is a wall up to z = 0.15 m and open above (the
    flume behind a paddle), open at the top: faces 0 bed, 1 right wall, 2 top (open), 3 left
    above 0.15 m (open), 4 left wall below. A still pool 0.08 m deep and (``block``) a block of
    5 x 4 particles at z = 0.25-0.29 m thrown at U_SPRAY towards the open left face: it leaves
    the container at t = 0.01-0.035 s and the domain (x = -0.05 m) by t = 0.06 s, 0.15 m above
    the pool (more than R over it all the way)."""
    sc = wsph.Scene(name="escape", dx=DX, t_end=0.15, still_water=0.08, density_band=0.05,
                    escape_limit=escape_limit)
    sc.set_container([(0.0, 0.0), (0.4, 0.0), (0.4, 0.4), (0.0, 0.4), (0.0, 0.15)], open_faces=(2, 3))
    sc.set_domain(*domain)
    sc.set_numerics(c0=20.0)
    sc.fluid_block(0.0, 0.4, 0.0, 0.08)
    if block:
        sc.fluid_block(0.02, 0.07, 0.25, 0.29, velocity=(U_SPRAY, 0.0), hydrostatic=False, label="spray")
    sc.set_output(every=0.05, figures=0, vtk=False, usd=False)
    return sc


def _by_id(solver):
    """The whole state (retired particles included) in id order: x (N, 2), u (N, 2), rho, mass."""
    s = solver.save_state()
    order = np.argsort(s["ids"], kind="stable")
    return {k: s[k][order] for k in ("x", "u", "rho", "mass")}


def test_spray_through_an_open_face_is_retired_and_accounted(tmp_path):
    sc = _flume(escape_limit=0.1)  # the block is 5.9 % of the water (the default limit is 0.1 %)
    n_pool = len(_flume(block=False).fluid_arrays()[0])
    sim = Simulation(sc, device="cpu", out=str(tmp_path / "run"))
    m0 = float(sim.solver.initial_mass.sum())
    with pytest.warns(RunWarning, match=r"left the flume through an open face .* retired") as caught:
        sim.run(t_end=0.1)  # every block particle is past x = -0.05 m by t = 0.06 s
    assert len([w for w in caught if issubclass(w.category, RunWarning)]) == 1  # the first retirement only
    mid = _by_id(sim.solver)
    gone = mid["mass"] == 0.0
    assert gone.sum() == 20 and not gone[:n_pool].any()  # the whole block, none of the pool
    assert np.all(mid["u"][gone] == 0.0) and np.all(mid["x"][gone, 0] < -0.05)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RunWarning)  # no second warning
        sim.run(t_end=0.15)
    end = _by_id(sim.solver)
    # retired particles do not move, fall or change: their rates are 0 (bitwise: RK4 adds 0)
    for k in ("x", "u", "rho", "mass"):
        assert np.array_equal(end[k][gone], mid[k][gone])
    log = [json.loads(line) for line in (tmp_path / "run" / "log.jsonl").read_text().splitlines()]
    assert log[0]["particles_escaped"] == 0 and log[0]["mass_escaped"] == 0.0
    last = log[-1]
    assert last["particles_escaped"] == int(np.sum(end["mass"] == 0.0)) == 20
    assert last["particles_lost"] == 0
    # the retired mass is the block's initial mass, and the log's mass drops by exactly it (float64
    # sums of the same float32 masses in another order: 1e-12 relative)
    assert last["mass_escaped"] == pytest.approx(float(sim.solver.initial_mass[n_pool:].sum()), rel=1e-12)
    assert last["mass"] == pytest.approx(m0 - last["mass_escaped"], rel=1e-12)
    # outputs leave retired particles out
    f = sim.fluid()
    assert len(f["x"]) == n_pool and np.all(f["mass"] > 0)
    # the pool near where the spray left is as without it: the same run without the block differs
    # only by its time steps (dt follows max |u|: the block's 2 m/s against the pool's ~0; 484
    # steps against 453), measured 5.5e-7 rho0 apart (a few float32 ulps of rho), far within the
    # still pool's own departures from rho0 (1.8e-3): 1e-5 rho0
    ref = Simulation(_flume(block=False), device="cpu")
    ref.run(t_end=0.15)
    r = ref.fluid()
    near = f["x"] < 0.1  # beside the left wall under the open face
    assert np.array_equal(r["id"], f["id"])
    assert np.max(np.abs(f["rho"][near] - r["rho"][near])) < 1e-5 * 1000.0


def test_the_escape_limit_stops_the_run():
    """The block is 20 of 340 particles, 5.9 % of the water's mass: above a limit of 1 %, the
    run stops with a RunError naming the limit at the first check after the block left."""
    sc = _flume(escape_limit=0.01)
    sim = Simulation(sc, device="cpu")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RunWarning)
        with pytest.raises(RunError, match=r"above escape_limit = 0\.01 .*no longer spray") as e:
            sim.run(t_end=0.1)
    assert 0.03 < e.value.t < 0.1 and e.value.ids


@pytest.mark.parametrize("bad", [-0.1, 1.5, "a", True, float("nan")])
def test_a_bad_escape_limit_is_one_input_error(bad):
    with pytest.raises(wsph.InputError, match="escape_limit must be a number in"):
        _flume(escape_limit=bad).validate()


@pytest.mark.parametrize("where, why", [((0.47, 0.05), "through a container wall"),  # beyond R
                                        ((0.2, -0.06), "through a container wall"),  # under the bed
                                        ((0.415, 0.05), "outside the domain")])  # within R of the wall
def test_outside_the_domain_by_a_wall_still_stops_the_run(where, why):
    """A particle outside the domain whose nearest container face is a wall is a leak, not spray."""
    sim = Simulation(_flume(block=False, domain=(-0.05, 0.41, -0.05, 0.45)), device="cpu")
    assert sim.numerics.r_cut > 0.015
    s = sim.solver.save_state()
    s["x"][np.argmin(np.abs(s["x"][:, 0] - 0.2) + np.abs(s["x"][:, 1] - 0.005))] = where
    sim.solver.load_state(s)
    with pytest.raises(RunError, match=why):
        sim.run(t_end=0.01)
    assert sim.solver.retired_count == 0


def test_spray_over_the_top_of_a_wall_is_retired_not_a_leak():
    """A particle thrown high over the right wall (x = 0.4 m, its top at z = 0.4 m, open above)
    and now beyond it, outside the domain: its nearest points on the container are the corner the
    wall shares with the open top, at the same distance from both faces. It went over the wall,
    not through it: retired, the run going on (the deck's spray, 15 m above the flume, stopped a
    run as "through a container wall" when the wall came first in the faces' order)."""
    sim = Simulation(_flume(block=False, escape_limit=0.1), device="cpu")  # one particle is 0.3 % of the water
    s = sim.solver.save_state()
    s["x"][np.argmin(np.abs(s["x"][:, 0] - 0.2) + np.abs(s["x"][:, 1] - 0.005))] = (0.7, 0.9)
    sim.solver.load_state(s)
    with pytest.warns(RunWarning, match="left the flume through an open face"):
        sim.run(t_end=0.01)
    assert sim.solver.retired_count == 1


def _lattice_with_a_retired_particle(retired):
    """A 30 x 20 lattice (dx = 0.01 m) with a density ripple and a shear, and (``retired``) one
    more particle of mass 0 in its middle, between lattice sites, last in id order."""
    g = (np.arange(30) + 0.5) * DX
    x = np.stack(np.meshgrid(g, g[:20]), -1).reshape(-1, 2)
    u = np.c_[0.3 * x[:, 1], 0.1 * np.sin(20 * x[:, 0])]
    rho = 1000.0 * (1.0 + 0.002 * np.cos(30 * x[:, 0] + 10 * x[:, 1]))
    m = rho * DX**2
    if retired:
        x, u = np.r_[x, [[0.155, 0.105]]], np.r_[u, [[0.0, 0.0]]]
        rho, m = np.r_[rho, 1003.0], np.r_[m, 0.0]
    return x, u, rho, m


@pytest.mark.parametrize("search, lanes", [("cells", 1), ("cells", 2), ("hashgrid", 1)])
def test_a_retired_particle_is_no_ones_neighbour(search, lanes):
    """The cell sort puts a particle of mass 0 past the grid (key nx nz): first[nx nz] is where it
    sits, no row span or hashgrid query yields it, and the other particles' rates are those
    without it (bitwise: the same neighbours in the same order); its own rates are 0."""
    num = Numerics(dx=DX, c0=10.0, neighbour_search=search)
    bounds = (0.0, 0.3, 0.0, 0.2)
    out = {}
    for retired in (False, True):
        x, u, rho, m = _lattice_with_a_retired_particle(retired)
        sol = FluidSolver(num, x, u, rho, mass=m, device="cpu", bounds=bounds, rate_lanes=lanes)
        out[retired] = sol.rates()
        if retired:
            cl = sol.neighbours.cell_list
            first = cl.cells.first.numpy()
            assert first[cl.n_cells] == len(x) - 1  # the retired block starts at N - 1
            assert np.all(first[:cl.n_cells] <= len(x) - 1)
            assert sol.state.ids.numpy()[-1] == len(x) - 1  # sorted behind every cell
    n = len(out[False]["drho_dt"])
    for k in ("drho_dt", "diffusion", "du_dt", "dx_dt", "grad_rho", "renorm_fallback"):
        assert np.array_equal(out[True][k][:n], out[False][k]), k
        assert np.all(out[True][k][n] == 0), k


def test_a_resume_finds_the_retired_particles_in_its_checkpoint(tmp_path):
    """The checkpoint holds retired particles as mass 0; the resumed run counts them from it
    (their mass from the scene's initial masses by id), without a second warning."""
    run = tmp_path / "run"
    script = tmp_path / "flume.py"
    script.write_text("from tests.test_escape import _flume\n\n\ndef build(escape_limit=0.1):\n"
                      "    return _flume(escape_limit=escape_limit)\n")
    sim = Simulation.from_script(str(script), device="cpu", out=str(run))
    with pytest.warns(RunWarning):
        sim.run(t_end=0.1)
    escaped = sim.solver.retired_mass
    again = Simulation.resume(str(run), device="cpu")
    assert again.solver.retired_count == 20 and again.solver.retired_mass == escaped
    with warnings.catch_warnings():
        warnings.simplefilter("error", RunWarning)
        again.run(t_end=0.15)
    last = json.loads((run / "log.jsonl").read_text().splitlines()[-1])
    assert last["t"] == pytest.approx(0.15) and last["particles_escaped"] == 20 and last["mass_escaped"] == escaped
