"""Output writers (wsph.output): VTK/pvd, USD, probe CSV, atomic writes, PNG."""
from __future__ import annotations

import os
import struct
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from wsph.output import (ProbeCSV, USDPoints, VTKSeries, atomic_path, atomic_write_bytes,
                         atomic_write_json, atomic_write_text, read_probe_csv,
                         render_particles_png)


def make_snap(n: int, t: float = 0.0, ids: bool = True, seed: int = 0) -> dict:
    """A block of n particles on a dx = 0.01 m lattice in hydrostatic-ish state."""
    rng = np.random.default_rng(seed)
    nx = max(int(np.ceil(np.sqrt(n))), 1)
    k = np.arange(n)
    x = (k % nx + 0.5) * 0.01 + 0.1 * t
    z = (k // nx + 0.5) * 0.01
    snap = {
        "x": x.astype(np.float32), "z": z.astype(np.float32),
        "u": rng.normal(0, 0.1, n).astype(np.float32),
        "w": rng.normal(0, 0.1, n).astype(np.float32),
        "rho": (1000 + rng.normal(0, 1, n)).astype(np.float32),
        "p": (9810 * (z.max(initial=0) - z) + 100 * t).astype(np.float32),
    }
    if ids:
        snap["id"] = np.arange(n, dtype=np.int32)
    return snap


def listdir_tmp(folder) -> list[str]:
    return [f for f in os.listdir(folder) if ".tmp-" in f]


# (a) VTK series -------------------------------------------------------------------------

@pytest.mark.parametrize("backend", ["pyvista", "xml"])
def test_vtk_series_loads_with_pyvista(tmp_path, backend):
    pv = pytest.importorskip("pyvista")
    folder = tmp_path / "vtk"
    series = VTKSeries(folder, backend=backend)
    times, counts = [0.0, 0.05, 0.1], [100, 90, 120]
    for t, n in zip(times, counts):
        series.write(t, make_snap(n, t))
    assert sorted(os.listdir(folder)) == ["particles.pvd"] + [
        f"particles_{i:06d}.vtp" for i in range(3)]

    reader = pv.get_reader(str(folder / "particles.pvd"))
    assert list(reader.time_values) == times
    for t, n in zip(times, counts):
        reader.set_active_time_value(t)
        mesh = reader.read()[0]
        assert mesh.n_points == n
        for name in ("p", "rho", "velocity", "id"):
            assert name in mesh.point_data, name
        snap = make_snap(n, t)
        np.testing.assert_allclose(mesh.points[:, 0], snap["x"], rtol=1e-6)
        np.testing.assert_array_equal(mesh.points[:, 1], 0.0)
        np.testing.assert_allclose(mesh.points[:, 2], snap["z"], rtol=1e-6)
        np.testing.assert_allclose(mesh.point_data["p"], snap["p"], rtol=1e-6)
        np.testing.assert_allclose(mesh.point_data["velocity"][:, 2], snap["w"], rtol=1e-6)
        np.testing.assert_array_equal(mesh.point_data["id"], np.arange(n))
        assert mesh.n_cells == n  # vertex cells: ParaView renders the points

    one = pv.read(folder / "particles_000001.vtp")
    assert one.n_points == 90 and one.point_data["velocity"].shape == (90, 3)


def test_vtk_series_resume_drops_later_entries(tmp_path):
    folder = tmp_path / "vtk"
    series = VTKSeries(folder, backend="xml")
    for i in range(5):
        series.write(0.1 * i, make_snap(20, ids=False))
    resumed = VTKSeries.open(folder, t_max=0.2, backend="xml")
    assert resumed.times == [0.0, 0.1, 0.2]
    assert not (folder / "particles_000003.vtp").exists()
    resumed.write(0.3, make_snap(25, ids=False))
    root = ET.parse(folder / "particles.pvd").getroot()
    ts = [float(d.get("timestep")) for d in root.iter("DataSet")]
    files = [d.get("file") for d in root.iter("DataSet")]
    assert ts == [0.0, 0.1, 0.2, 0.3]
    assert files[-1] == "particles_000003.vtp"
    assert VTKSeries.open(tmp_path / "empty").times == []
    with pytest.raises(ValueError):
        resumed.write(0.1, make_snap(5))
    with pytest.raises(KeyError):
        resumed.write(0.4, {"x": np.zeros(3), "z": np.zeros(3)})


# (b) USD -------------------------------------------------------------------------------

def test_usd_points_opens_with_time_samples(tmp_path):
    pytest.importorskip("pxr")
    from pxr import Usd, UsdGeom

    path = tmp_path / "particles.usd"
    times, counts = [0.0, 0.025, 0.05, 0.075], [50, 60, 40, 55]
    writer = USDPoints(path, width=0.01)
    for t, n in zip(times, counts):
        writer.add(t, make_snap(n, t))
    writer.save()
    assert listdir_tmp(tmp_path) == []
    with open(path, "rb") as f:
        assert f.read(8) == b"PXR-USDC"  # binary crate

    stage = Usd.Stage.Open(str(path))
    # one time code per frame, played at the simulation's speed: 1 / 0.025 s = 40 codes per second
    assert stage.GetTimeCodesPerSecond() == pytest.approx(40.0) == stage.GetFramesPerSecond()
    assert stage.GetStartTimeCode() == 0 and stage.GetEndTimeCode() == len(times) - 1
    sim_time = stage.GetDefaultPrim().GetAttribute("wsph:time")
    assert [sim_time.Get(k) for k in range(len(times))] == times  # the simulated time of each frame
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.GetDefaultPrim().GetPath() == "/wsph"
    geom = UsdGeom.Points(stage.GetPrimAtPath("/wsph/particles"))
    assert geom
    assert list(geom.GetPointsAttr().GetTimeSamples()) == list(range(len(times)))
    assert list(geom.GetWidthsAttr().Get()) == pytest.approx([0.01])
    assert geom.GetWidthsInterpolation() == UsdGeom.Tokens.constant
    pvapi = UsdGeom.PrimvarsAPI(geom.GetPrim())
    pres, velo = pvapi.GetPrimvar("pressure"), pvapi.GetPrimvar("velocity")
    assert pres.GetInterpolation() == UsdGeom.Tokens.vertex
    assert velo.GetInterpolation() == UsdGeom.Tokens.vertex
    assert str(velo.GetTypeName()) == "float3[]"
    for k, (t, n) in enumerate(zip(times, counts)):
        pts = np.array(geom.GetPointsAttr().Get(k))
        snap = make_snap(n, t)
        assert pts.shape == (n, 3)
        np.testing.assert_allclose(pts[:, 0], snap["x"])
        np.testing.assert_array_equal(pts[:, 1], 0.0)
        np.testing.assert_allclose(np.array(pres.Get(k)), snap["p"])
        np.testing.assert_allclose(np.array(velo.Get(k))[:, 0], snap["u"])
        assert len(geom.GetIdsAttr().Get(k)) == n

    # resume: re-read, drop later samples, continue, save
    again = USDPoints.load_existing(path, t_max=0.03)
    assert again.times == times[:2] and again.width == pytest.approx(0.01)
    again.add(0.05, make_snap(33, 0.05))
    again.save()
    stage = Usd.Stage.Open(str(path))
    stage.Reload()
    attr = UsdGeom.Points(stage.GetPrimAtPath("/wsph/particles")).GetPointsAttr()
    assert list(attr.GetTimeSamples()) == [0, 1, 2]
    assert [stage.GetDefaultPrim().GetAttribute("wsph:time").Get(k) for k in range(3)] == [0.0, 0.025, 0.05]
    assert len(attr.Get(2)) == 33
    with pytest.raises(ValueError):
        again.add(0.05, make_snap(3, ids=False))  # ids in all samples or none


# (c) probe CSV -------------------------------------------------------------------------

def test_probe_csv_roundtrip_and_resume(tmp_path):
    path = tmp_path / "probes" / "pressure.csv"
    names = ["P1_Pa", "P2_Pa", "eta_m"]
    rows = [(0.01 * k, [np.float32(1.5 * k), 1e5 / 3 + k, np.nan if k == 3 else -0.1 * k])
            for k in range(10)]
    with ProbeCSV(path, names) as csv:
        for t, v in rows:
            csv.append(t, v)
        with pytest.raises(ValueError):
            csv.append(0.2, [1.0, 2.0])
    with open(path) as f:
        assert f.readline() == "t,P1_Pa,P2_Pa,eta_m\n"
    got_names, t, vals = read_probe_csv(path)
    assert got_names == names and vals.shape == (10, 3)
    np.testing.assert_array_equal(t, [r[0] for r in rows])
    np.testing.assert_array_equal(vals, np.array([r[1] for r in rows], np.float64))

    # a crash mid-row leaves an unterminated line: ignored, then removed by open()
    with open(path, "a") as f:
        f.write("0.1,1.0,2")
    assert read_probe_csv(path)[1].shape == (10,)
    csv = ProbeCSV.open(path, t_max=0.05, names=names)
    csv.append(0.06, [7.0, 8.0, 9.0])
    csv.close()
    _, t2, v2 = read_probe_csv(path)
    np.testing.assert_array_equal(t2, [0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06])
    np.testing.assert_array_equal(v2[-1], [7.0, 8.0, 9.0])
    np.testing.assert_array_equal(v2[:6], vals[:6])
    assert listdir_tmp(path.parent) == []
    with pytest.raises(ValueError):
        ProbeCSV.open(path, names=["other"])
    with pytest.raises(ValueError):
        ProbeCSV(tmp_path / "bad.csv", ["a,b"])


# (d) atomic writes ---------------------------------------------------------------------

def test_atomic_writes(tmp_path):
    target = tmp_path / "sub" / "config.json"
    atomic_write_json(target, {"dx": np.float32(0.01), "n": np.int64(3), "a": np.arange(2)})
    assert target.read_text() == '{\n  "dx": 0.009999999776482582,\n  "n": 3,\n  "a": [\n    0,\n    1\n  ]\n}\n'
    atomic_write_text(tmp_path / "a.txt", "hello\n")
    atomic_write_bytes(tmp_path / "b.bin", b"\x00\x01")
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"

    before = target.read_bytes()
    with pytest.raises(RuntimeError, match="midway"):
        with atomic_path(target) as tmp:
            assert os.path.dirname(tmp) == str(target.parent)
            with open(tmp, "wb") as f:
                f.write(b'{"truncated": ')
            raise RuntimeError("writer failed midway")
    assert target.read_bytes() == before
    with pytest.raises(FileNotFoundError):  # a writer that writes nothing is an error
        with atomic_path(target):
            pass
    assert target.read_bytes() == before
    assert listdir_tmp(tmp_path) == [] and listdir_tmp(target.parent) == []
    assert sorted(os.listdir(tmp_path)) == ["a.txt", "b.bin", "sub"]
    assert os.listdir(target.parent) == ["config.json"]
    # normal permissions, not mkstemp's 0600
    assert (target.stat().st_mode & 0o077) == ((0o666 & ~_umask()) & 0o077)


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


# (e) PNG -------------------------------------------------------------------------------

@pytest.mark.parametrize("field,quiver", [("p", False), ("u", True)])
def test_png_is_valid(tmp_path, field, quiver):
    pytest.importorskip("matplotlib")
    snap = make_snap(2500, 0.3)
    path = tmp_path / "figures" / f"{field}.png"
    render_particles_png(path, snap, field=field, dx=0.01, quiver=quiver, t=0.3)
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    w, h = struct.unpack(">II", data[16:24])
    assert w > 200 and h > 100
    import matplotlib.image as mpimg

    img = mpimg.imread(path)
    assert img.shape[:2] == (h, w)
    assert np.unique(img.reshape(-1, img.shape[-1]), axis=0).shape[0] > 10
    assert listdir_tmp(path.parent) == []


def test_png_large_snapshot_is_fast(tmp_path):
    pytest.importorskip("matplotlib")
    import time

    snap = make_snap(100_000, 0.0, ids=False)
    t0 = time.perf_counter()
    render_particles_png(tmp_path / "big.png", snap, field="rho", dx=0.01)
    assert time.perf_counter() - t0 < 20.0
    assert (tmp_path / "big.png").stat().st_size > 5000
