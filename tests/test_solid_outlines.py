"""The solids in the VTK and USD outputs (wsph.output.outlines): the container's walls without its
open faces and each body's closed polygon, the moving ones (the piston) placed per frame at their
prescribed displacement; VTK as the series vtk/solids.pvd beside the particles', USD as BasisCurves
under /wsph/solids with a time-sampled translate on a moving body."""
import json
import os
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import wsph
from wsph.output.outlines import outlines_of

HERE = os.path.dirname(__file__)
FLUME = os.path.join(HERE, "..", "scenes", "wave_flume.py")


def test_outlines_leave_out_the_open_faces_and_close_the_bodies():
    box = [[0, 0], [2, 0], [2, 1], [0, 1]]
    geom = {"container": {"vertices": box, "open_faces": [2]},
            "bodies": [{"name": "block", "vertices": [[0.5, 0.2], [0.7, 0.2], [0.7, 0.4], [0.5, 0.4]]},
                       {"name": "paddle", "vertices": [[0.0, 0.0], [0.1, 0.0], [0.1, 1.0]], "moving": True}]}
    c, b, p = outlines_of(geom)
    assert (c.name, c.moving, c.body) == ("container", False, 0)
    # face 2, (2, 1) -> (0, 1), is open: one wall run from (0, 1) down, along the bed and up
    assert len(c.lines) == 1 and np.array_equal(c.lines[0], [[0, 1], [0, 0], [2, 0], [2, 1]])
    assert (b.name, b.body, p.body, p.moving) == ("block", 1, 2, True)
    assert np.array_equal(b.lines[0], [[0.5, 0.2], [0.7, 0.2], [0.7, 0.4], [0.5, 0.4], [0.5, 0.2]])
    # two open faces that are not neighbours: two wall runs, every closed face drawn once
    geom["container"]["open_faces"] = [1, 3]
    c = outlines_of(geom)[0]
    assert sorted(line.tolist() for line in c.lines) == [[[0, 0], [2, 0]], [[2, 1], [0, 1]]]
    geom["container"]["open_faces"] = []
    c = outlines_of(geom)[0]
    assert len(c.lines) == 1 and np.array_equal(c.lines[0], box + [box[0]])


@pytest.fixture(scope="module")
def flume(tmp_path_factory):
    """A short piston flume with VTK and USD frames at 0, 0.1, 0.2, 0.3 s."""
    from wsph.simulation import Simulation

    scene = wsph.load_scene(FLUME, dx=0.04, L=1.2, h=0.2, H=0.02, t_end=0.3, output_every=0.1,
                            gauges_in_depths="2", ramp_periods=0.5)
    scene.set_output(figures=0)
    out = tmp_path_factory.mktemp("outlines") / "run"
    sim = Simulation(scene, device="cpu", out=str(out))
    sim.run()
    return out, scene


def piston_displacement(scene, t):
    body = next(b for b in scene.bodies if b.name == "piston")
    return body.motion.sample(np.asarray(t, np.float64))[0]  # (len(t), 2)


def test_the_solids_vtk_series_has_the_piston_at_each_frame(flume):
    pv = pytest.importorskip("pyvista")
    out, scene = flume
    times = [json.loads(line)["t"] for line in (out / "log.jsonl").read_text().splitlines()]
    entries = [(float(d.get("timestep")), d.get("file")) for d in ET.parse(out / "vtk" / "solids.pvd").getroot().iter("DataSet")]
    assert [t for t, _ in entries] == times and len(times) == 4
    geo = json.loads((out / "config.json").read_text())["geometry"]
    names = ["container"] + [b["name"] for b in geo["bodies"]]
    piston = names.index("piston")
    rest = np.asarray(geo["bodies"][piston - 1]["vertices"])
    disp = piston_displacement(scene, times)
    stroke = next(b for b in scene.bodies if b.name == "piston").motion.stroke
    assert np.max(np.abs(disp[:, 0])) > 0.1 * stroke  # the piston does move over these frames
    for k, (t, name) in enumerate(entries):
        mesh = pv.read(str(out / "vtk" / name))
        solid = np.asarray(mesh.cell_data["solid"])
        assert sorted(set(solid.tolist())) == list(range(len(names)))
        cells = mesh.cell_data["moving"]
        assert np.array_equal(np.asarray(cells), [int(names[s] == "piston") for s in solid])
        pts = np.asarray(mesh.points)
        assert np.all(pts[:, 1] == 0)
        lines = _lines(mesh)
        (line,) = [ln for ln, s in zip(lines, solid) if s == piston]
        drawn = pts[line][:, [0, 2]]
        # the rest polygon (closed) shifted by the motion law's x_p(t); the device's motion table
        # interpolates the law: within 1e-4 of the stroke
        np.testing.assert_allclose(drawn, np.vstack([rest, rest[:1]]) + disp[k], atol=1e-4 * stroke + 1e-6)
        walls = [pts[ln][:, [0, 2]] for ln, s in zip(lines, solid) if s == 0]
        box = np.asarray(geo["container"]["vertices"])
        for w in walls:  # the container stays: every point one of its vertices (float32 in the file)
            assert np.all(np.min(np.linalg.norm(w[:, None] - box[None], axis=2), axis=1) < 1e-6)


def _lines(mesh):
    """Point indices of each polyline cell of a pyvista PolyData."""
    flat, out, i = np.asarray(mesh.lines), [], 0
    while i < len(flat):
        n = int(flat[i])
        out.append(flat[i + 1:i + 1 + n])
        i += n + 1
    return out


def test_the_usd_stage_has_the_solids_and_the_moving_piston(flume):
    pytest.importorskip("pxr")
    from pxr import Usd, UsdGeom

    out, scene = flume
    stage = Usd.Stage.Open(str(out / "particles.usd"))
    geo = json.loads((out / "config.json").read_text())["geometry"]
    cont = UsdGeom.BasisCurves(stage.GetPrimAtPath("/wsph/solids/container/curves"))
    assert cont and cont.GetTypeAttr().Get() == UsdGeom.Tokens.linear
    pts = np.array(cont.GetPointsAttr().Get())
    counts = list(cont.GetCurveVertexCountsAttr().Get())
    assert sum(counts) == len(pts) and np.all(pts[:, 1] == 0)
    box = np.asarray(geo["container"]["vertices"])
    assert np.all(np.min(np.linalg.norm(pts[:, None, [0, 2]] - box[None], axis=2), axis=1) < 1e-6)
    assert not cont.GetPointsAttr().GetTimeSamples()  # fixed solids: written once
    xf = stage.GetPrimAtPath("/wsph/solids/piston")
    op = xf.GetAttribute("xformOp:translate")
    codes = op.GetTimeSamples()
    sim_time = stage.GetDefaultPrim().GetAttribute("wsph:time")
    times = [sim_time.Get(k) for k in codes]
    assert codes == [0, 1, 2, 3] and times == pytest.approx([0.0, 0.1, 0.2, 0.3], abs=1e-12)
    disp = piston_displacement(scene, times)
    stroke = next(b for b in scene.bodies if b.name == "piston").motion.stroke
    got = np.array([op.Get(k) for k in codes])
    np.testing.assert_allclose(got[:, [0, 2]], disp, atol=1e-4 * stroke + 1e-6)
    assert np.all(got[:, 1] == 0)
    # the piston's world position at frame 3 is its rest polygon moved by the translate
    curve = UsdGeom.BasisCurves(stage.GetPrimAtPath("/wsph/solids/piston/curves"))
    world = UsdGeom.Xformable(curve).ComputeLocalToWorldTransform(Usd.TimeCode(3))
    p0 = np.array(curve.GetPointsAttr().Get()[0])
    moved = np.array(world.Transform(tuple(float(v) for v in p0)))
    np.testing.assert_allclose(moved[[0, 2]], p0[[0, 2]] + disp[3], atol=1e-4 * stroke + 1e-6)


def test_a_resume_keeps_the_pistons_frames(flume, tmp_path):
    """A resume re-reads the USD file with the piston's translations and continues them."""
    pytest.importorskip("pxr")
    import shutil

    from pxr import Sdf, Usd

    from wsph.simulation import Simulation

    out, scene = flume
    run = tmp_path / "run"
    shutil.copytree(out, run)
    sim = Simulation.resume(str(run), device="cpu", t_end=0.4)
    sim.run()
    stage = Usd.Stage.Open(Sdf.Layer.OpenAsAnonymous(str(run / "particles.usd")))
    op = stage.GetPrimAtPath("/wsph/solids/piston").GetAttribute("xformOp:translate")
    before = Usd.Stage.Open(Sdf.Layer.OpenAsAnonymous(str(out / "particles.usd")))
    old = before.GetPrimAtPath("/wsph/solids/piston").GetAttribute("xformOp:translate")
    assert op.GetTimeSamples() == [0, 1, 2, 3, 4]
    for k in range(4):
        assert op.Get(k) == old.Get(k)
    disp = piston_displacement(scene, [0.4])[0]
    stroke = next(b for b in scene.bodies if b.name == "piston").motion.stroke
    assert abs(op.Get(4)[0] - disp[0]) <= 1e-4 * stroke + 1e-6
    entries = [d.get("timestep") for d in ET.parse(run / "vtk" / "solids.pvd").getroot().iter("DataSet")]
    assert len(entries) == 5
