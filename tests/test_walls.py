"""Solid walls (fixed ghosts, Marrone et al. 2011): geometry, motion, and CI-size physics.

The full-resolution versions of the physics checks run in ``make validate``
(tools/validation/validate.py, report in runs/validation/report.md).
"""
import math
import os

import numpy as np
import pytest
import warp as wp

import wsph
from wsph import waves
from wsph.geometry import Polygon
from wsph.motion import PistonSine, TimeSeries
from wsph.simulation import Simulation
from wsph.bodies import BodySpec, ContainerSpec, Layout
from wsph.ghosts import body_ghosts, container_ghosts

wp.config.quiet = True
SCENES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scenes")
G = 9.81


def tank_layout(dx=0.01, L=0.5, Hc=0.45, bodies=()):
    cont = ContainerSpec(Polygon([(0, 0), (L, 0), (L, Hc), (0, Hc)]), open_faces=(2,))
    return Layout(cont, list(bodies), dx, 4 * dx)


# -- geometry --------------------------------------------------------------------------------
def test_container_ghosts_mirror_and_corner():
    dx = 0.01
    lay = tank_layout(dx)
    blk = container_ghosts(lay, (0.0, 0.0))
    ref, node = blk.ref, blk.node[:, 0]
    # 4 layers under the bed and beside the walls, on the fluid's lattice
    assert np.allclose(np.sort(np.unique(np.round(ref[ref[:, 1] < 0, 1], 6)))[-4:], [-0.035, -0.025, -0.015, -0.005])
    assert ref[:, 1].min() == pytest.approx(-3.5 * dx)
    below = (ref[:, 1] < 0) & (ref[:, 0] > 0) & (ref[:, 0] < 0.5)
    assert np.allclose(node[below], np.c_[ref[below, 0], -ref[below, 1]])  # mirror across the bed
    corner = (ref[:, 0] < 0) & (ref[:, 1] < 0)
    assert corner.sum() > 0
    assert np.allclose(node[corner], -ref[corner])  # the image through the corner point (0, 0)
    # the corner block is the quarter disc of radius R around the corner, not a square
    assert np.all(np.hypot(ref[corner, 0], ref[corner, 1]) < 4 * dx)
    assert np.all(blk.sector[:, 0] == -1) and np.all(blk.sector[:, 1:] == -2)


def test_classical_body_nodes_and_bisector():
    dx = 0.01
    box = BodySpec("box", Polygon([(0.2, 0.1), (0.32, 0.1), (0.32, 0.22), (0.2, 0.22)]), ghosts="classical")
    lay = tank_layout(dx, bodies=[box])
    blk = body_ghosts(lay, 0, box)
    assert blk.mode == "classical"
    # every ghost within R of the faces, one node, mirrored across the nearest face
    for p, q in zip(blk.ref, blk.node[:, 0]):
        d = np.array([p[0] - 0.2, 0.32 - p[0], p[1] - 0.1, 0.22 - p[1]])
        k = np.argsort(d)
        if d[k[1]] - d[k[0]] < 1e-9:  # on a bisector: through the corner
            c = np.array([0.2 if k[0] == 0 or k[1] == 0 else 0.32, 0.1 if 2 in k[:2] else 0.22])
            assert np.allclose(q, 2 * c - p)
        elif k[0] == 0:
            assert np.allclose(q, [0.4 - p[0], p[1]])
        elif k[0] == 3:
            assert np.allclose(q, [p[0], 0.44 - p[1]])
    assert len(blk.ref) == 12 * 12 - 4 * 4  # 12 x 12 lattice less the 4 x 4 core deeper than R


def test_piston_corner_ghosts_take_the_corner_image():
    sc = wsph.load_scene(os.path.join(SCENES, "wave_flume.py"), dx=0.02, L=1.0, t_end=1.0, gauges_in_depths="1,2")
    num = sc.numerics()
    lay = Layout(sc.container, sc.bodies, sc.dx, num.r_cut)
    blk = body_ghosts(lay, 0, sc.bodies[0])
    below = blk.ref[:, 1] < 0
    assert below.sum() == 16  # 4 x 4 ghosts below the bed behind the piston face
    assert np.allclose(blk.node[below, 0], -blk.ref[below])  # through the corner (0, 0)
    above = (blk.ref[:, 1] > 0) & (blk.ref[:, 1] < 0.3)
    assert np.allclose(blk.node[above, 0], np.c_[-blk.ref[above, 0], blk.ref[above, 1]])


# -- motion ----------------------------------------------------------------------------------
def test_piston_for_wave_uses_biesel_and_madsen():
    H, T, h = 0.15, 2.0, 0.66
    m = PistonSine.for_wave(H, T, h, second_order=True)
    assert m.stroke == pytest.approx(0.165832, abs=2e-6)  # Biesel's stroke for this wave
    assert m.e2 == pytest.approx(0.001642, abs=2e-6)
    m1 = PistonSine.for_wave(H, T, h, second_order=False)
    assert m1.e2 == 0.0
    t = np.linspace(4.5, 9.0, 1001)  # after the ramp
    d, v, a = m.sample(t)
    w = 2 * math.pi / T
    assert np.allclose(d[:, 0], 0.5 * m.stroke * np.sin(w * t) + m.e2 * np.sin(2 * w * t), atol=1e-12)
    # central differences (interior points) of the displacement: error ~ w^3 A dt^2 / 6
    assert np.allclose(np.gradient(d[:, 0], t)[1:-1], v[1:-1, 0], atol=1e-5)
    assert np.allclose(np.gradient(v[:, 0], t)[1:-1], a[1:-1, 0], atol=1e-4)
    d0, v0, a0 = m.sample(np.array([0.0]))
    assert d0[0, 0] == 0 and v0[0, 0] == 0  # the ramp starts from rest


def test_time_series_motion_and_device_kinematics():
    t = np.linspace(0, 2, 201)
    x = 0.01 * np.sin(3 * t)
    ts = TimeSeries(t, x)
    sc = wsph.Scene(name="ts", dx=0.01, t_end=2.0)
    sc.tank(-0.05, 0.4, 0.0, 0.3)
    sc.piston(0.0, 0.0, 0.3, ts)
    sc.fluid_block(0.0, 0.4, 0.0, 0.2)
    sim = Simulation(sc, device="cpu")
    sol = sim.solver
    sol.advance_to(0.7)
    off = sol.solids.solids.offset.numpy()[1]
    vel = sol.solids.solids.velocity.numpy()[1]
    assert off[0] == pytest.approx(0.01 * np.sin(2.1), abs=2e-6)
    assert vel[0] == pytest.approx(0.03 * np.cos(2.1), abs=2e-4)
    ghosts = sol.solids.ghosts
    body = ghosts.body.numpy()
    assert np.allclose(ghosts.x.numpy()[body == 1] - ghosts.ref.numpy()[body == 1], off, atol=1e-6)
    with pytest.raises(wsph.InputError):
        TimeSeries([0, 1, 1], [0, 1, 2])


# -- physics at CI size ------------------------------------------------------------------------


def row_drift(z0, z, x, dx, L=0.5):
    """Mean height change [dx] of each initial particle row, away from the side walls."""
    interior = (x > 4 * dx) & (x < L - 4 * dx)
    rows = np.unique(np.round(z0[interior] / dx - 0.5).astype(int))
    return np.array([np.mean((z - z0)[interior & (np.round(z0 / dx - 0.5) == r)]) for r in rows]) / dx


# mc (the drift it shows) is long: make validate runs it (pytest -m validate), make test does not
@pytest.mark.parametrize("diffusion", ["hybrid", "delta", pytest.param("mc", marks=pytest.mark.validate)])
def test_still_tank_hydrostatic(diffusion):
    """After 20 sqrt(H/g) the bottom probe is within 1 % of rho0 g H and the water stays at rest.

    dx = H/15. The weakly-compressible column is denser than rho0 by up to g H / c0^2
    = 1 % at the bed, so the exact bottom pressure is rho0 c0^2 (exp(g H/c0^2) - 1), 0.5 %
    above rho0 g H; the remaining error is the free surface's kernel truncation.
    delta and hybrid: every particle row (away from the side walls) keeps its rest height
    within dx/10 on average and every particle, the side-wall columns and the free-surface rows
    included, stays within dx/10 of its rest position (the still-tank criterion, here on x and z;
    measured 0.062 dx in z on the CPU; make validate checks it at H/dx = 30,
    docs/known-issues.md gives what happens at H/dx = 60). This needs the dry ghosts
    above the surface to mirror no water, and a ghost pair's diffusive term to see only the
    hydrostatic state (zero for the delta-SPH branch). mc shows the Molteni-Colagrossi drift
    (Antuono et al. 2012): its top row rises by more than dx/10. No particle enters a wall.
    """
    H, dx = 0.3, 0.02
    sc = wsph.load_scene(os.path.join(SCENES, "still_tank.py"), dx=dx, diffusion=diffusion,
                         t_end=round(20 * math.sqrt(H / G), 3), output_every=0.5)
    sim = Simulation(sc, device="cpu")
    d0 = sim.fluid()
    z0 = d0["z"].copy()
    sim.run()
    pr = sim.probes()["pressure"]
    late = pr["t"] >= 0.8 * pr["t"][-1]
    p_bottom = pr["bottom"][late].mean()
    assert abs(p_bottom / (1000 * G * H) - 1) < 0.01
    d = sim.fluid()
    drift = row_drift(z0, d["z"], d["x"], dx)
    x0 = d0["x"]
    if diffusion == "mc":
        assert drift[-1] > 0.1  # the top row rises
        return
    assert np.abs(drift).max() < 0.1
    assert np.hypot(d["x"] - x0, d["z"] - z0).max() < 0.1 * dx
    assert np.hypot(d["u"], d["w"]).max() < 0.01 * math.sqrt(G * H)
    assert sim.particles_inside_solids() == 0
    eta = sim.probes()["gauges"]["eta_mid"][late]
    assert np.abs(eta).max() < 0.25 * dx  # the free surface stays at H


def test_shallow_still_water_four_particles_deep_stays_at_rest():
    """Water H = 4 dx deep (every particle within R of the bed, of the surface or of both) over
    20 sqrt(H/g), through the validation's still tank at ``depth``: the bottom probe within
    rho0 g dx/4 of rho0 g H (the head of a surface displaced by a quarter particle, the beaches'
    criterion: here the probe's support reaches the surface, and the deep tank's 1 % would be
    0.04 dx of head; measured -1.27 %, 0.05 dx) and every particle within dx/10 of its rest place,
    as in the deep tank. Longer runs
    rearrange (docs/known-issues.md, "Still tank": longer and shallower tanks go sooner); no water
    lies 2R below the surface, so that figure is None."""
    from tools.validation import validate

    dx = 0.015
    H = 4 * dx
    r = validate.still_tank("cpu", "full", "hybrid", dx=dx, length=0.3, depth=H, gated=False,
                            history_every=round(20 * math.sqrt(H / G), 3))
    assert r["rho0gH"] == pytest.approx(1000 * G * H)
    assert abs(r["p_bottom_error"]) * H < 0.25 * dx
    assert r["max_abs_dz_over_dx"] < 0.1 and r["max_abs_dx_over_dx"] < 0.1
    assert r["max_abs_dz_below_2R_over_dx"] is None and r["inside_solids"] == 0


def test_ghosts_above_the_free_surface_are_dry_at_rest():
    """A ghost mirrors the fluid at its node: the side-wall ghosts whose nodes are above the still
    water get weight 0 (no mirrored water), every other ghost (bed, corners, walls below the
    surface, top fluid row included) keeps weight 1 to float precision; the set-up reference
    Shepard sum is 1 for a node with a full disc and 0.71 for one dx/2 from the wall."""
    H, dx = 0.3, 0.02
    sc = wsph.load_scene(os.path.join(SCENES, "still_tank.py"), dx=dx, t_end=0.01)
    sim = Simulation(sc, device="cpu")
    sim.solver.step()
    sol = sim.solver.solids
    g = sol.ghosts
    used = sol.host_sector.reshape(-1) != -2
    w = g.weight.numpy()[used]
    node = g.node_ref.numpy()[used]
    full = sol.host_full_weight[used]
    above = node[:, 1] > H
    assert above.sum() > 0 and (~above).sum() > 0
    assert np.all(w[above] == 0.0)
    assert np.abs(w[~above] - 1.0).max() < 1e-6
    assert full.max() == pytest.approx(1.0, abs=1e-5)
    assert full.min() == pytest.approx(0.5065, abs=1e-3)  # the corner node dx/2 from two walls


@pytest.mark.parametrize("ghosts, thickness", [("auto", 4), ("classical", 10)])
def test_film_against_a_dry_wall_stays_out(ghosts, thickness):
    """A film two particles thick falling at 1.5 m/s along a dry wall and moving towards it at
    1 m/s (dx = 4.5 mm, the breakwater's s/4; c0 = 31.3 m/s) never gets behind the face.

    Ghosts of nodes near a free surface take no tension: with the MLS-extrapolated suction of a
    film, the wall drew the film 0.6 dx into itself within 0.03 s and 2.4 dx by 0.06 s (both
    wall kinds, measured without the rule). Checked every 5 ms over 0.06 s: no film particle behind
    the face, none inside a solid, none outside the density band."""
    dx = 0.0045
    sc = wsph.Scene(name="film", dx=dx, t_end=0.06, still_water=0.3)
    sc.tank(0.0, 1.0, 0.0, 1.0)
    x0 = sc.snap(0.5)
    x1 = x0 + thickness * dx
    z0, z1 = sc.snap(0.1), sc.snap(0.4)
    sc.rectangle("wall", x0, x1, z0, z1, ghosts=ghosts)
    sc.set_numerics(c0=31.3)
    sc.fluid_block(x1, x1 + 2 * dx, sc.snap(0.3), sc.snap(0.38), velocity=(-1.0, -1.5), hydrostatic=False)
    sim = Simulation(sc, device="cpu")
    for t in np.arange(0.005, 0.06 + 1e-9, 0.005):
        sim.solver.advance_to(float(t))
        d = sim.fluid()
        beside = (d["z"] > z0) & (d["z"] < z1) & (d["x"] > x0)
        assert np.all(d["x"][beside] > x1), f"t = {t:.3f} s: film behind the face"
        assert sim.particles_inside_solids() == 0
        assert sim.solver.check(sc.density_band, sc.domain) == []


def test_probes_out_of_the_water_read_dry_not_suction():
    """A probe above the free surface reads p = 0 (dry), not the MLS extrapolation of the
    hydrostatic field (-rho0 g d, suction); probes on the wetted bed, in a wetted corner and on
    the wetted side wall read hydrostatic within the MLS accuracy of a few % at dx = H/15."""
    H, dx, L = 0.3, 0.02, 0.5
    sc = wsph.load_scene(os.path.join(SCENES, "still_tank.py"), dx=dx, t_end=0.01)
    sc.probe("above_1dx", 0.5 * L, H + dx)  # the surface particles are dx/2 below H
    sc.probe("above_3dx", 0.5 * L, H + 3 * dx)
    sc.probe("corner", 0.0, 0.0)
    sc.probe("side_mid", 0.0, 0.5 * H)
    sim = Simulation(sc, device="cpu")
    p = sim.measure.sample()["pressure"]
    assert p["above_1dx"] == 0.0 and p["above_3dx"] == 0.0
    rg = 1000 * G
    assert p["bottom"] == pytest.approx(rg * H, rel=0.03)
    assert p["corner"] == pytest.approx(rg * H, rel=0.05)
    assert p["side_mid"] == pytest.approx(rg * 0.5 * H, rel=0.05)


def test_wall_estimate_reads_the_hydrostatic_pressure_on_the_walls():
    """The wall estimate (kernel mean of the neighbours' pressures carried to the point along the
    hydrostatic gradient, ``Scene.probe(..., estimate="wall")``) is exact for a hydrostatic field:
    on the bed, in the corner and on the side wall it reads the pressure at the point as well as
    the MLS fit does at dx = H/15 (the weakly-compressible column's own g H / (2 c0^2) = 0.25 %
    and the set-up's particle density on the wall's side within 1 %), and above the water it
    reads dry (0) like MLS. A bad estimate name is refused when the scene is built."""
    H, dx, L = 0.3, 0.02, 0.5
    sc = wsph.load_scene(os.path.join(SCENES, "still_tank.py"), dx=dx, t_end=0.01)
    points = {"bed": (0.5 * L, 0.0), "corner": (0.0, 0.0), "side": (0.0, 0.5 * H), "side_low": (L, 0.2 * H),
              "above": (0.0, H + 3 * dx)}
    for name, (x, z) in points.items():
        sc.probe(f"{name}_mls", x, z)
        sc.probe(f"{name}_wall", x, z, estimate="wall")
    sim = Simulation(sc, device="cpu")
    p = sim.measure.sample()["pressure"]
    rg = 1000 * G
    for name, (x, z) in points.items():
        if name == "above":
            assert p["above_wall"] == 0.0 and p["above_mls"] == 0.0
            continue
        assert p[f"{name}_wall"] == pytest.approx(rg * (H - z), rel=0.01), name
        assert abs(p[f"{name}_wall"] / (rg * (H - z)) - 1) <= abs(p[f"{name}_mls"] / (rg * (H - z)) - 1) + 0.005, name
    with pytest.raises(wsph.InputError, match="estimate"):
        sc.probe("bad", 0.0, 0.1, estimate="linear")


def test_dam_break_surge_runs_up_the_far_wall_and_stays_inside():
    """The dam break (n = 10 across the column, the validation's smoke size) goes on past Martin &
    Moyce's span to T = t sqrt(2 g / a) = 10: the surge reaches the far wall at 6 a (about T = 4.3),
    runs up it (measured: 2.49 a at T = 7.7) and falls back, and at every 0.1 T sample no particle
    is inside a solid or through a wall (a particle more than R through one would stop the run with
    its id and place; tests/test_wall_contact.py). ``make validate`` runs it at n = 60."""
    from tools.validation import validate

    import json

    r = validate.dam_break("cpu", "smoke")
    json.dumps(r, allow_nan=False)  # the validation writes it as results json
    assert r["impact"]["T"][-1] == pytest.approx(validate.DAM_IMPACT_END)
    assert r["runup_max"] > 1.5  # the surge did reach and climb the wall (z in units of a)
    assert r["impact_inside_solids"] == 0 and r["inside_solids"] == 0


@pytest.mark.validate  # long: make validate runs it (pytest -m validate), make test does not
def test_dam_break_front_against_martin_moyce():
    """Surge front within 5 % in T of Martin & Moyce Table 2 for Z >= 1.44 after one time shift."""
    import importlib.util

    a, n = 0.1, 20
    sc = wsph.load_scene(os.path.join(SCENES, "dam_break.py"), a=a, n=n)
    sim = Simulation(sc, device="cpu")
    spec = importlib.util.spec_from_file_location("dam_break_scene", os.path.join(SCENES, "dam_break.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    scale = math.sqrt(2 * G / a)
    Ts = np.arange(1, 35) * 0.1
    Zs = []
    for T in Ts:
        sim.solver.advance_to(T / scale)
        Zs.append(mod.surge_front(sim.fluid(), a / n, a))
    t_mm = np.array([1.19, 1.43, 1.63, 1.83, 1.98, 2.20, 2.32, 2.51, 2.65, 2.83, 2.98, 3.11, 3.33])
    z_mm = np.array([1.44, 1.67, 1.89, 2.11, 2.33, 2.56, 2.78, 3.00, 3.22, 3.44, 3.67, 3.89, 4.11])
    t_sim = np.interp(z_mm, Zs, Ts)
    shift = np.mean(t_mm - t_sim)
    assert 0.0 < shift < 0.4  # the simulated front leads: the experiment's gate took time to open
    assert np.max(np.abs(t_sim + shift - t_mm) / t_mm) < 0.05
    assert sim.particles_inside_solids() == 0


def _mls_at_origin(pts, vals, h):
    """wsph.kernels.interpolation.mls_solve at the origin for fluid at pts (N, 2) carrying p = vals
    (u = w = 0), Gaussian weights, unit volumes: (p, mode)."""
    from wsph.kernels import interpolation as ki

    w = np.exp(-np.sum(pts**2, axis=1) / h**2)
    basis = np.c_[np.ones(len(pts)), pts]

    @wp.kernel
    def solve(a: wp.mat33, bp: wp.vec3, lo: wp.vec3, hi: wp.vec3, count: int, p: wp.array(dtype=float),
              mode: wp.array(dtype=wp.int32)):
        s = ki.empty_mls_sums()
        s.a = a
        s.bp = bp
        s.count = count
        s.r2_min = 0.0
        s.lo = lo
        s.hi = hi
        r = ki.mls_solve(s, ki.MLS_MIN_NEIGHBOURS, ki.MLS_MIN_DET_RATIO)
        p[0] = r.p
        mode[0] = r.mode

    p, mode = wp.zeros(1, dtype=float, device="cpu"), wp.zeros(1, dtype=wp.int32, device="cpu")
    wp.launch(solve, dim=1, device="cpu",
              inputs=[wp.mat33(*((basis.T * w) @ basis).ravel()), wp.vec3(*((basis.T * w) @ vals)),
                      wp.vec3(vals.min(), 0.0, 0.0), wp.vec3(vals.max(), 0.0, 0.0), len(pts), p, mode])
    return float(p.numpy()[0]), int(mode.numpy()[0])


def test_mls_that_extrapolates_beyond_its_data_falls_back_to_shepard():
    """First-order MLS at a node whose fluid is a thin strip 2 h to one side, h/5 wide (a corner's few
    particles, a film): a linear field is still reproduced exactly (the fit's value lies in the
    data's range), but the same strip with a scatter of 15 % of its range across its width (the
    flow's noise) tilts the fit's x-gradient and sends the node's value far out of the data:
    at the breakwater's corner such a node read -399 kPa from neighbours between -114 kPa and
    +2 kPa, and its ghost drew the water into the wall. Where the fit leaves the neighbours' range
    by more than MLS_RANGE_SLACK times its width, the node takes the Shepard value, which never
    leaves it."""
    from wsph.kernels import interpolation as ki

    h = 1.0
    z = np.linspace(-0.6, 0.6, 9)
    pts = np.r_[np.c_[np.full(9, 2.0), z], np.c_[np.full(9, 2.2), z]]
    linear = 1000.0 + 3000.0 * pts[:, 1] - 800.0 * (pts[:, 0] - 2.0)
    p, mode = _mls_at_origin(pts, linear, h)
    assert mode == int(ki.MODE_MLS) and p == pytest.approx(1000.0 + 1600.0, rel=1e-4)
    noisy = linear + np.where(pts[:, 0] > 2.1, 1.0, -1.0) * 0.15 * np.ptp(linear)
    w = np.exp(-np.sum(pts**2, axis=1) / h**2)
    basis = np.c_[np.ones(len(pts)), pts]
    a = (basis.T * w) @ basis
    assert np.linalg.det(a) / np.prod(np.diag(a)) > float(ki.MLS_MIN_DET_RATIO)  # well enough conditioned
    fit = np.linalg.solve(a, (basis.T * w) @ noisy)[0]
    span = np.ptp(noisy)
    assert fit < noisy.min() - float(ki.MLS_RANGE_SLACK) * span or fit > noisy.max() + float(ki.MLS_RANGE_SLACK) * span
    p, mode = _mls_at_origin(pts, noisy, h)
    assert mode == int(ki.MODE_SHEPARD)
    assert p == pytest.approx(np.sum(w * noisy) / np.sum(w), rel=1e-5)
    assert noisy.min() <= p <= noisy.max()
