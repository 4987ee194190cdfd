"""Multi-node fixed ghosts for thin structures (the paper's section of that name, eq. 10, Figs. 2-3)."""
import math
import os

import numpy as np
import pytest
import warp as wp

import wsph
from wsph.geometry import Polygon
from wsph.simulation import Simulation
from wsph.bodies import BodySpec, ContainerSpec, Layout, penetration
from wsph.ghosts import body_ghosts

wp.config.quiet = True
SCENES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "scenes")
G = 9.81
RG = 1000.0 * G


def layout(dx, bodies, L=1.0, Hc=0.6):
    cont = ContainerSpec(Polygon([(0, 0), (L, 0), (L, Hc), (0, Hc)]), open_faces=(2,))
    return Layout(cont, list(bodies), dx, 4 * dx)


def rect(name, x0, x1, z0, z1, **kw):
    return BodySpec(name, Polygon([(x0, z0), (x1, z0), (x1, z1), (x0, z1)]), **kw)


# -- geometry ------------------------------------------------------------------------------------
def test_wall_on_bed_nodes_match_paper_eq10():
    """A wall standing on the bed (Fig. 3, right): nodes across the left, right and top faces."""
    dx = 0.01
    xl, xr, zo = 0.48, 0.52, 0.3
    wall = rect("wall", xl, xr, 0.0, zo)
    blk = body_ghosts(layout(dx, [wall]), 0, wall)
    assert blk.mode == "multi"
    faces = {0: "bottom", 1: "right", 2: "top", 3: "left"}
    n_checked = 0
    for g, (xi, zi) in enumerate(blk.ref):
        for k in range(4):
            s = blk.sector[g, k]
            if s < 0:
                continue
            node = blk.node[g, k]
            expected = {"left": (xl - (xi - xl), zi), "right": (xr + (xr - xi), zi), "top": (xi, zo + (zo - zi))}
            assert faces[s] in expected  # the bottom face stands on the bed: no node
            assert node == pytest.approx(expected[faces[s]], abs=1e-12)
            n_checked += 1
    assert n_checked > 2 * len(blk.ref) - 1


def test_node_count_two_along_a_plate_three_at_its_ends():
    dx = 0.01
    plate = rect("plate", 0.3, 0.6, 0.2, 0.24)  # 4 dx thick, fully submerged
    blk = body_ghosts(layout(dx, [plate]), 0, plate)
    count = np.sum(blk.sector >= 0, axis=1)
    x = blk.ref[:, 0]
    middle = (x > 0.3 + 4 * dx) & (x < 0.6 - 4 * dx)
    ends = (x < 0.3 + 3 * dx) | (x > 0.6 - 3 * dx)
    assert np.all(count[middle] == 2)
    assert np.all(count[ends] == 3)
    assert len(blk.ref) == 30 * 4  # the whole plate is within R of a wetted face


def test_sector_assignment_on_both_sides_of_a_bisector():
    """The sector of x is argmax_k (x - a_k).n_k: the switch is the outward bisector at the corner."""
    dx = 0.01
    plate = rect("plate", 0.3, 0.6, 0.2, 0.24)
    sc = wsph.Scene(name="t", dx=dx, t_end=1.0)
    sc.tank(0.0, 1.0, 0.0, 0.6)
    sc.bodies.append(plate)
    sc.fluid_block(0.0, 1.0, 0.0, 0.4)
    sim = Simulation(sc, device="cpu")
    solids = sim.solver.solids.solids
    eps = 1e-4
    c = np.array([0.6, 0.24])  # top-right corner; bisector direction (1, 1)/sqrt 2
    pts = np.array([c + [0.05, 0.05 + eps], c + [0.05, 0.05 - eps], c + [0.01, 0.02], c + [0.02, 0.01],
                    [0.45, 0.3], [0.45, 0.1], [0.2, 0.22], [0.7, 0.22]], dtype=np.float32)

    @wp.kernel
    def sectors(x: wp.array(dtype=wp.vec2), s: wsph.kernels.bodies.Solids, out: wp.array(dtype=int)):
        i = wp.tid()
        out[i] = wsph.kernels.bodies.sector_of(x[i], 1, s)

    out = wp.zeros(len(pts), dtype=int, device="cpu")
    wp.launch(sectors, dim=len(pts), inputs=[wp.array(pts, dtype=wp.vec2, device="cpu"), solids], outputs=[out])
    # faces: 0 bottom, 1 right, 2 top, 3 left
    assert out.numpy().tolist() == [2, 1, 2, 1, 2, 0, 3, 1]


def test_rotated_plate_nodes_are_mirror_images_across_its_faces():
    """A static plate turned 30 degrees takes its ghosts on the fluid's lattice: every site inside
    it or less than dx/4 outside its faces (its contact layer), so that water and ghosts fill one lattice.
    Sites inside, along its middle, have a node across each long face; contact-layer sites one, across
    their own face (the other face's water is more than R away); each node is the mirror image
    across its face and lies in that face's sector."""
    dx = 0.01
    ang = math.radians(30.0)
    e1, e2 = np.array([math.cos(ang), math.sin(ang)]), np.array([-math.sin(ang), math.cos(ang)])
    o = np.array([0.35, 0.25])
    verts = [o, o + 0.3 * e1, o + 0.3 * e1 + 0.04 * e2, o + 0.04 * e2]
    plate = BodySpec("tilted", Polygon(verts))
    blk = body_ghosts(layout(dx, [plate]), 0, plate)
    assert blk.mode == "multi"
    poly = plate.polygon
    count = np.sum(blk.sector >= 0, axis=1)
    s_along = (blk.ref - o) @ e1
    middle = (s_along > 4 * dx) & (s_along < 0.3 - 4 * dx)
    depth = np.max(poly.signed(blk.ref), axis=1)
    inside, layer = depth < 0, (depth >= 0) & (depth < 0.25 * dx)
    assert np.all(inside | layer)
    assert np.all(count[middle & inside] == 2) and np.all(count[middle & layer] == 1)
    assert layer.sum() > 0.1 * len(blk.ref)  # a turned face passes within dx/4 of many sites
    for g in range(len(blk.ref)):
        for k in range(4):
            f = blk.sector[g, k]
            if f < 0:
                continue
            n, a = poly.normals[f], poly.a[f]
            p = blk.ref[g]
            assert blk.node[g, k] == pytest.approx(p - 2 * ((p - a) @ n) * n, abs=1e-12)
            assert int(np.argmax(poly.signed(blk.node[g, k])[0])) == f  # the node lies in its sector
    # the ghosts are the fluid lattice's sites (origin 0), each once, and all the sites in the contact layer
    ij = blk.ref / dx - 0.5
    np.testing.assert_allclose(ij, np.round(ij), atol=1e-9)
    assert len(np.unique(np.round(ij).astype(int), axis=0)) == len(blk.ref)
    from wsph.geometry import lattice_in_box

    sites = lattice_in_box(poly.vertices.min(0) - dx, poly.vertices.max(0) + dx, dx)
    assert np.sum(np.max(poly.signed(sites), axis=1) < 0.25 * dx) == len(blk.ref)


def test_junction_bed_ghosts_under_a_wall_take_the_corner_images():
    dx = 0.01
    wall = rect("wall", 0.48, 0.52, 0.0, 0.3)
    from wsph.ghosts import container_ghosts

    blk = container_ghosts(layout(dx, [wall]), (0.0, 0.0))
    under = (blk.ref[:, 0] > 0.48) & (blk.ref[:, 0] < 0.52)
    assert under.sum() == 16
    assert np.all(blk.sector_body[under] == 1)
    for g in np.flatnonzero(under):
        slots = {int(blk.sector[g, k]): blk.node[g, k] for k in range(4) if blk.sector[g, k] >= 0}
        p = blk.ref[g]
        assert set(slots) == {1, 3}  # right and left faces of the wall
        assert slots[3] == pytest.approx(2 * np.array([0.48, 0.0]) - p)
        assert slots[1] == pytest.approx(2 * np.array([0.52, 0.0]) - p)


@pytest.mark.parametrize("angle", [30.0, -60.0, 45.0, -45.0])
def test_junction_images_fold_into_an_acute_corner(angle):
    """A plate leaning on the bed makes an acute fluid corner (60 or 30 degrees): every ghost of the
    bed and of the plate within 2.5 dx of the corner's tip that the corner's water meets has a node for
    that water's sector, inside it, as far from the tip as the ghost (the folded images are
    reflections). The point reflection through the tip put the images of the ghosts under the tip
    inside the plate, so those ghosts served only the other side and the corner's water met a hole
    in its support (40 unserved pairs at 30 degrees, dx = 10 mm)."""
    from tests.cases import leaning_plate
    from wsph.ghosts import container_ghosts
    from wsph.kernels.bodies import ANY_SECTOR

    sc = leaning_plate.build(angle=angle, t_end=0.01)
    dx = sc.dx
    body = sc.bodies[0]
    lay = Layout(sc.container, [body], dx, 4 * dx)
    poly = body.polygon
    tip_face = 1 if angle > 0 else 3  # the face looking down
    tip = poly.a[tip_face] if angle > 0 else poly.b[tip_face]
    blocks = [container_ghosts(lay, (0.0, 0.0)), body_ghosts(lay, 0, body)]
    checked = 0
    for blk in blocks:
        for g in np.flatnonzero(np.linalg.norm(blk.ref - tip, axis=1) < 2.5 * dx):
            p = blk.ref[g]
            slots = [k for k in range(4) if blk.sector[g, k] in (tip_face, ANY_SECTOR)]
            assert len(slots) == 1, f"ghost at {p} serves no node to the corner's sector"
            q = blk.node[g, slots[0]]
            # in the water, or (a contact-layer site's node, across its own face) less than dx/4 behind it
            assert lay.in_fluid(q)[0] or poly.signed(q)[0].max() > -0.25 * dx
            if blk.sector[g, slots[0]] == tip_face:
                assert int(np.argmax(poly.signed(q)[0])) == tip_face
            assert np.linalg.norm(q - tip) == pytest.approx(np.linalg.norm(p - tip), rel=1e-9)
            checked += 1
    assert checked >= 10
    sim = Simulation(sc, device="cpu", use_graph=False)
    assert sim.solver.diagnostics()["unserved_ghost_pairs"] == 0


@pytest.mark.parametrize("angle", [45.0, -45.0])
def test_layout_does_not_depend_on_the_rounding_at_a_face(angle):
    """At 45 degrees a lattice site's mirror image across the bed falls exactly on the plate's face
    line, and its signed distance is a rounded sum of +-1e-17 m whose sign depends on how the host's
    numpy orders it: a CPU and a GPU host built different layouts from the same scene (two junction
    slots at the plate's foot served on one machine and missing on the other, so the corner particle
    beside them accelerated at 33 m/s^2 instead of 1.5). Every set-up test resolves a point within
    ON_FACE of a face one fixed way, so moving the plate by 1e-12 m either way (a thousand times
    the rounding, a thousandth of ON_FACE) leaves the layout as it is: the same ghosts, the same
    slots and sectors, the nodes moved by the shift only."""
    import dataclasses

    from tests.cases import leaning_plate
    from wsph.geometry import ON_FACE
    from wsph.ghosts import container_ghosts

    sc = leaning_plate.build(angle=angle, t_end=0.01)
    body = sc.bodies[0]
    assert 1e-12 < 1e-3 * ON_FACE

    def layout(shift):
        b = dataclasses.replace(body, polygon=Polygon(body.polygon.vertices + np.array([shift, 0.0])))
        lay = Layout(sc.container, [b], sc.dx, 4 * sc.dx)
        return [container_ghosts(lay, (0.0, 0.0)), body_ghosts(lay, 0, b)]

    ref = layout(0.0)
    for shift in (-1e-12, 1e-12):
        for a, b in zip(ref, layout(shift)):
            assert a.ref.shape == b.ref.shape and np.array_equal(a.ref, b.ref)
            assert np.array_equal(a.sector, b.sector) and np.array_equal(a.sector_body, b.sector_body)
            assert np.abs(a.node - b.node).max() < 1e-11


def test_classical_refused_on_a_thin_wall_before_any_step(tmp_path):
    with pytest.raises(wsph.InputError) as e:
        wsph.load_scene(os.path.join(SCENES, "thin_wall_tank.py"), ghosts="classical")
    msg = str(e.value)
    assert "'wall'" in msg and "0.04 m thick" in msg and "dx <= 0.005" in msg


# -- physics at CI size ------------------------------------------------------------------------


def run_wall(dx, s, ghosts, t_end):
    sc = wsph.load_scene(os.path.join(SCENES, "thin_wall_tank.py"), s=s, dx=dx, ghosts=ghosts, t_end=t_end,
                         output_every=t_end / 2)
    sim = Simulation(sc, device="cpu")
    x0 = sc.bodies[0].polygon.vertices[:, 0].min()
    left0 = sim.fluid()["x"] < x0
    sim.run()
    return sim, left0, x0


@pytest.mark.validate  # long: make validate runs it (pytest -m validate), make test does not
def test_thin_wall_between_two_reservoirs():
    """Wall s = 4 dx on the bed, water 0.30 m left and 0.20 m right, multi-node ghosts.

    Each side hydrostatic within 1 % at its bottom and on the wall (the weakly-compressible column
    adds up to g h / (2 c0^2) = 0.5 %), both levels held within dx/2 over 3 s, net horizontal load
    within 2 % of rho g (h1^2 - h2^2)/2, no particle crossing the wall or inside a solid.
    """
    dx, s = 0.02, 0.08
    sim, left0, x0 = run_wall(dx, s, "auto", 3.0)
    assert [b.mode for b in sim.solver.solids.blocks] == ["classical", "multi"]
    pr = sim.probes()
    t = pr["pressure"]["t"]
    late = t >= 0.7 * t[-1]
    p = {k: v[late].mean() for k, v in pr["pressure"].items() if k != "t"}
    assert p["left_bottom"] == pytest.approx(RG * 0.30, rel=0.01)
    assert p["right_bottom"] == pytest.approx(RG * 0.20, rel=0.01)
    assert p["wall_left_0.25h1"] == pytest.approx(RG * 0.30 * 0.75, rel=0.01)
    assert p["wall_right_0.25h2"] == pytest.approx(RG * 0.20 * 0.75, rel=0.01)
    fx = pr["loads"]["wall.Fx"][late].mean()
    assert fx == pytest.approx(RG * (0.30**2 - 0.20**2) / 2, rel=0.02)
    for name in ("eta_left", "eta_right"):
        eta = pr["gauges"][name]
        assert np.abs(eta - eta[0]).max() < 0.5 * dx
    d = sim.fluid()
    assert np.all((d["x"] < x0) == left0)  # nobody crossed
    assert sim.particles_inside_solids() == 0
    assert sim.solver.diagnostics()["unserved_ghost_pairs"] == 0


@pytest.mark.validate
def test_classical_at_s_over_8_matches_multinode_at_s_over_4():
    """The same wall with classical ghosts at dx = s/8 (4x the particles): same pressures and load.
    About 100 s on one core: run by make validate (pytest -m validate), not make test."""
    s = 0.08
    multi, _, _ = run_wall(s / 4, s, "multi", 1.0)
    classical, _, _ = run_wall(s / 8, s, "classical", 1.0)
    assert classical.solver.n > 3.5 * multi.solver.n
    res = []
    for sim in (multi, classical):
        pr = sim.probes()
        late = pr["pressure"]["t"] >= 0.6
        res.append({"Fx": pr["loads"]["wall.Fx"][late].mean(),
                    "lb": pr["pressure"]["left_bottom"][late].mean(),
                    "rb": pr["pressure"]["right_bottom"][late].mean()})
    for k in res[0]:
        assert res[0][k] == pytest.approx(res[1][k], rel=0.015)


@pytest.mark.validate  # long: make validate runs it (pytest -m validate), make test does not
def test_submerged_thin_plate_hydrostatic():
    """A plate 4 dx thick at mid-depth: upper and lower face pressures hydrostatic within 1 %."""
    dx = 0.02
    H = 0.4
    sc = wsph.Scene(name="plate", dx=dx, t_end=1.5, still_water=H)
    sc.tank(0.0, 0.8, 0.0, 0.6)
    sc.rectangle("plate", 0.3, 0.5, 0.16, 0.24)
    sc.fluid_block(0.0, 0.8, 0.0, H)
    for x in (0.36, 0.4, 0.44):
        sc.probe(f"top_{x:g}", x, 0.24)
        sc.probe(f"bot_{x:g}", x, 0.16)
    sc.load("plate")
    sc.set_probes(every=0.01)
    sc.set_output(every=0.75)
    sim = Simulation(sc, device="cpu")
    x0 = sim.fluid()
    above0 = x0["z"] > 0.2
    sim.run()
    pr = sim.probes()
    late = pr["pressure"]["t"] >= 1.0
    for x in (0.36, 0.4, 0.44):
        assert pr["pressure"][f"top_{x:g}"][late].mean() == pytest.approx(RG * (H - 0.24), rel=0.01)
        assert pr["pressure"][f"bot_{x:g}"][late].mean() == pytest.approx(RG * (H - 0.16), rel=0.01)
    # buoyancy: rho g times the plate's area, up
    assert pr["loads"]["plate.Fz"][late].mean() == pytest.approx(RG * 0.2 * 0.08, rel=0.03)
    d = sim.fluid()
    over = (d["x"] > 0.3) & (d["x"] < 0.5)
    assert np.all((d["z"][over] > 0.2) == above0[over])
    assert sim.particles_inside_solids() == 0


@pytest.mark.validate  # long: make validate runs it (pytest -m validate), make test does not
def test_thick_body_multi_and_classical_agree():
    """A body thicker than 2R: multi-node and classical ghosts give the same loads and pressures."""
    dx = 0.02
    out = {}
    for mode in ("multi", "classical"):
        sc = wsph.Scene(name="box", dx=dx, t_end=1.0, still_water=0.4)
        sc.tank(0.0, 0.8, 0.0, 0.6)
        sc.rectangle("box", 0.3, 0.54, 0.1, 0.3, ghosts=mode)  # 12 x 10 dx
        sc.fluid_block(0.0, 0.8, 0.0, 0.4)
        sc.probe("top", 0.42, 0.3)
        sc.probe("side", 0.3, 0.2)
        sc.load("box")
        sc.set_probes(every=0.01)
        sc.set_output(every=0.5)
        sim = Simulation(sc, device="cpu")
        sim.run()
        pr = sim.probes()
        late = pr["pressure"]["t"] >= 0.6
        out[mode] = (pr["loads"]["box.Fz"][late].mean(), pr["pressure"]["top"][late].mean(),
                     pr["pressure"]["side"][late].mean())
        assert sim.particles_inside_solids() == 0
    for a, b in zip(out["multi"], out["classical"]):
        assert a == pytest.approx(b, rel=0.01)
    assert out["multi"][0] == pytest.approx(RG * 0.24 * 0.2, rel=0.03)


def test_jet_over_the_corner_of_a_thick_body_stays_out():
    """A jet 6 dx thick sliding at 1.5 m/s over a static body 10 dx thick (dx = 4.5 mm, c0 = 31.3
    m/s, tests/cases/corner_jet.py), checked every 5 ms over 0.07 s. ghosts="auto" gives the body
    multi-node ghosts: no particle gets more than 1 dx behind a face (measured 0.75 dx: the
    water curling round the upstream corner rubs the dry face). Forced classical, the ghosts by
    the corner mirror across the dry face and the water on the top face, missing their support,
    goes over 2 dx deep (measured 3.55 dx). Both with the paper's wall (``wall_contact=False``;
    with the contact no particle gets in at all: tests/test_wall_contact.py)."""
    from tests.cases import corner_jet as cj

    deepest = {}
    for ghosts in ("auto", "classical"):
        sc, _ = cj.build(u=1.5, w=0.0, ghosts=ghosts, thickness=10, t_end=0.07, wall_contact=False)
        sim = Simulation(sc, device="cpu")
        mode = Layout(sc.container, sc.bodies, sc.dx, 4 * sc.dx).body_mode(sc.bodies[0])
        assert mode == ("multi" if ghosts == "auto" else "classical")
        worst = 0.0
        for t in np.arange(0.005, 0.07 + 1e-9, 0.005):
            sim.solver.advance_to(float(t))
            d = sim.fluid()
            depth, _ = penetration(np.c_[d["x"], d["z"]], None, sc.bodies)
            worst = max(worst, float(depth.max()))
        deepest[ghosts] = worst / cj.DX
    assert deepest["auto"] < 1.0, deepest
    assert deepest["classical"] > 2.0, deepest
